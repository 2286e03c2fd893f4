//! The robot-state registry: offset frames checked against finite differences of
//! an independently computed chain, offset wrenches against the power they
//! transmit, the safety check's errors, and allocation-free updates.

use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use vfc::alloc_counter::allocations;
use vfc::state::{Entry, Field, JointState, Part, Registry, SensorKind, StateError};

/// A 4-joint spatial chain: joint i turns about `axes[i]` (in its own frame),
/// then a link `links[i]` follows.
fn chain_pose(q: &[f64]) -> Isometry3<f64> {
    let axes = [Vector3::z(), Vector3::y(), Vector3::y(), Vector3::x()];
    let links = [
        Vector3::new(0.0, 0.0, 0.3),
        Vector3::new(0.4, 0.0, 0.0),
        Vector3::new(0.3, 0.1, 0.0),
        Vector3::new(0.1, 0.0, 0.05),
    ];
    let mut t = Isometry3::identity();
    for i in 0..4 {
        let rot = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axes[i]), q[i]);
        t = t
            * Isometry3::from_parts(Translation3::identity(), rot)
            * Isometry3::translation(links[i].x, links[i].y, links[i].z);
    }
    t
}

/// The geometric Jacobian of `chain_pose` by central differences.
fn fd_jacobian(pose: impl Fn(&[f64]) -> Isometry3<f64>, q: &[f64]) -> DMatrix<f64> {
    let h = 1e-6;
    let mut jac = DMatrix::zeros(6, q.len());
    for j in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[j] += h;
        qm[j] -= h;
        let (tp, tm) = (pose(&qp), pose(&qm));
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        // Angular velocity from R' R^T over the step.
        let dr = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        for r in 0..3 {
            jac[(r, j)] = v[r];
            jac[(3 + r, j)] = dr[r];
        }
    }
    jac
}

#[test]
fn offset_frame_jacobian_matches_finite_differences() {
    let mut reg = Registry::new();
    let arm = reg
        .add_joints("arm", JointState::new(["a", "b", "c", "d"]))
        .unwrap();
    let flange = reg.add_frame("flange", arm).unwrap();
    let offset = Isometry3::from_parts(
        Translation3::new(0.02, -0.03, 0.15),
        UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
    );
    let tip = reg.add_offset_frame("tip", flange, offset).unwrap();
    for q in [[0.1, -0.4, 0.7, 0.2], [1.2, 0.3, -0.9, -1.1]] {
        let dq = [0.3, -0.5, 0.2, 0.8];
        {
            let f = reg.frame_mut(flange);
            f.pose = chain_pose(&q);
            f.jacobian = fd_jacobian(chain_pose, &q);
            let twist = &f.jacobian * DVector::from_column_slice(&dq);
            f.linear_velocity = Vector3::new(twist[0], twist[1], twist[2]);
            f.angular_velocity = Vector3::new(twist[3], twist[4], twist[5]);
        }
        reg.update_derived();
        let tip_pose = |q: &[f64]| chain_pose(q) * offset;
        let want = fd_jacobian(tip_pose, &q);
        let got = &reg.frame(tip).jacobian;
        assert!((got - &want).amax() < 1e-6, "J = {got}\nwant {want}");
        assert!(
            (reg.frame(tip).pose.translation.vector - tip_pose(&q).translation.vector).norm()
                < 1e-12
        );
        let twist = &want * DVector::from_column_slice(&dq);
        assert!(
            (reg.frame(tip).linear_velocity - Vector3::new(twist[0], twist[1], twist[2])).norm()
                < 1e-6
        );
    }
}

#[test]
fn offset_wrench_transmits_the_same_power() {
    let mut reg = Registry::new();
    let ft = reg.add_sensor("ft", SensorKind::Wrench).unwrap();
    let rot = Rotation3::from_euler_angles(0.4, 0.1, -0.7);
    let p = Vector3::new(0.05, -0.02, 0.12);
    let offset = Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    let tool = reg.add_offset_sensor("tool", ft, offset).unwrap();
    let (f, t) = (Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.1, 0.2, -0.3));
    reg.sensor_mut(ft)
        .values
        .copy_from_slice(&[f.x, f.y, f.z, t.x, t.y, t.z]);
    reg.update_derived();
    let w = &reg.sensor(tool).values;
    let (f2, t2) = (
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
    );
    // A rigid motion given at the tool origin, in tool axes...
    let (v_tool, omega_tool) = (Vector3::new(0.3, -0.1, 0.2), Vector3::new(-0.5, 0.4, 0.9));
    // ...is, at the sensor origin in sensor axes:
    let omega = rot * omega_tool;
    let v = rot * v_tool + omega.cross(&(-p));
    let power_sensor = f.dot(&v) + t.dot(&omega);
    let power_tool = f2.dot(&v_tool) + t2.dot(&omega_tool);
    assert!((power_sensor - power_tool).abs() < 1e-12);
}

#[test]
fn offset_sensor_needs_a_wrench() {
    let mut reg = Registry::new();
    let force = reg.add_sensor("force", SensorKind::Force).unwrap();
    let err = reg
        .add_offset_sensor("f2", force, Isometry3::identity())
        .unwrap_err();
    assert!(matches!(err, StateError::NotAWrench { .. }), "{err}");
}

#[test]
fn names_resolve_to_handles_once() {
    let mut reg = Registry::new();
    let arm = reg.add_joints("arm", JointState::new(["a", "b"])).unwrap();
    let tip = reg.add_frame("tip", arm).unwrap();
    let s = reg.add_sensor("grip", SensorKind::Vector(4)).unwrap();
    assert_eq!(reg.frame_id("tip").unwrap(), tip);
    assert_eq!(reg.sensor_id("grip").unwrap(), s);
    assert_eq!(reg.joints_id("arm").unwrap(), arm);
    assert_eq!(
        reg.add_frame("grip", arm).unwrap_err(),
        StateError::Duplicate("grip".into())
    );
    let err = reg.frame_id("tool").unwrap_err();
    assert_eq!(err.to_string(), "no frame named `tool` is registered");
    let schema = reg.schema();
    assert_eq!(schema.get("tip"), Some(&Entry::Frame { dofs: 2 }));
    assert_eq!(
        schema.get("grip"),
        Some(&Entry::Sensor(SensorKind::Vector(4)))
    );
    assert_eq!(
        schema.get("arm"),
        Some(&Entry::Joints(vec!["a".into(), "b".into()]))
    );
    assert_eq!(reg.sensor(s).values.len(), 4);
}

#[test]
fn safety_check_names_what_is_wrong() {
    let mut reg = Registry::new();
    let arm = reg.add_joints("arm", JointState::new(["a", "b"])).unwrap();
    reg.joints_mut(arm).set_limits(0, -1.0, 1.0, 2.0).unwrap();
    let tip = reg.add_frame("tip", arm).unwrap();
    let ft = reg.add_sensor("ft", SensorKind::Wrench).unwrap();
    let tool = reg
        .add_offset_frame("tool", tip, Isometry3::translation(0.0, 0.0, 0.1))
        .unwrap();
    assert!(reg.check(0.0).is_ok());

    reg.frame_mut(tip).jacobian[(4, 1)] = f64::NAN;
    let err = reg.check(0.0).unwrap_err();
    assert_eq!(
        err,
        StateError::NotFinite {
            name: "tip".into(),
            field: Field::Jacobian { row: 4, column: 1 }
        }
    );
    assert!(
        err.to_string()
            .starts_with("`tip`: Jacobian row 4 column 1 is not finite"),
        "{err}"
    );
    reg.frame_mut(tip).jacobian = DMatrix::zeros(6, 3);
    reg.update_derived(); // must not panic on the wrong size
    let err = reg.check(0.0).unwrap_err();
    assert!(
        matches!(&err, StateError::Shape { part: Part::Jacobian, name, expected: 12, found: 18 } if &**name == "tip"),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "Jacobian (6 x joints) of frame `tip`: expected 12 entries, found 18"
    );
    reg.frame_mut(tip).jacobian = DMatrix::zeros(6, 2);
    reg.update_derived();
    assert!(reg.frame(tool).first_non_finite().is_none());

    reg.sensor_mut(ft).values[3] = f64::INFINITY;
    assert_eq!(
        reg.check(0.0).unwrap_err(),
        StateError::NotFinite {
            name: "ft".into(),
            field: Field::Value(3)
        }
    );
    reg.sensor_mut(ft).values[3] = 0.0;

    reg.joints_mut(arm).position[0] = 1.5;
    assert!(
        matches!(reg.check(0.0).unwrap_err(), StateError::OutOfRange { ref name, .. } if &**name == "arm.a")
    );
    assert!(reg.check(0.6).is_ok());
    reg.joints_mut(arm).position[1] = f64::NAN;
    assert!(
        matches!(reg.check(1.0).unwrap_err(), StateError::NotFinite { ref name, field: Field::Position } if &**name == "arm.b")
    );

    assert!(matches!(
        reg.joints_mut(arm).set_limits(1, 2.0, 1.0, 1.0),
        Err(StateError::BadLimits { .. })
    ));
}

#[test]
fn updating_values_in_place_allocates_nothing() {
    let mut reg = Registry::new();
    let arm = reg
        .add_joints("arm", JointState::new(["a", "b", "c", "d"]))
        .unwrap();
    let flange = reg.add_frame("flange", arm).unwrap();
    reg.add_offset_frame("tip", flange, Isometry3::translation(0.0, 0.0, 0.1))
        .unwrap();
    let ft = reg.add_sensor("ft", SensorKind::Wrench).unwrap();
    reg.add_offset_sensor("tool", ft, Isometry3::translation(0.0, 0.0, 0.1))
        .unwrap();
    let before = allocations();
    for k in 0..100 {
        let q = [0.01 * k as f64, 0.2, -0.1, 0.3];
        reg.joints_mut(arm).position.copy_from_slice(&q);
        let f = reg.frame_mut(flange);
        f.pose = chain_pose(&q);
        f.jacobian.fill(0.1);
        reg.sensor_mut(ft).values[0] = k as f64;
        reg.update_derived();
        assert!(reg.check(0.0).is_ok());
    }
    assert_eq!(allocations() - before, 0);
}

/// Every fault the per-cycle safety check can find is reported without a heap
/// allocation (the refused cycle must hold still as deterministically as a good
/// one runs), names the entry at fault, and a joint vector of the wrong size is
/// an error, not a panic.
#[test]
fn a_refused_check_allocates_nothing_and_names_the_fault() {
    let mut reg = Registry::new();
    let arm = reg.add_joints("arm", JointState::new(["a", "b"])).unwrap();
    reg.joints_mut(arm).set_limits(0, -1.0, 1.0, 2.0).unwrap();
    reg.add_frame("tip", arm).unwrap();
    reg.add_sensor("ft", SensorKind::Wrench).unwrap();
    assert!(reg.check(0.0).is_ok());

    type Fault = fn(&mut Registry);
    let faults: [(&str, Fault, &str); 7] = [
        (
            "joint state replaced by one of another size",
            |r| *r.joints_mut(r.joints_id("arm").unwrap()) = JointState::new(["a", "b", "c"]),
            "positions, velocities or limits of joint state `arm`: expected 2 entries, found 3",
        ),
        (
            "NaN Jacobian entry",
            |r| r.frame_mut(r.frame_id("tip").unwrap()).jacobian[(5, 1)] = f64::NAN,
            "`tip`: Jacobian row 5 column 1 is not finite",
        ),
        (
            "Jacobian of the wrong size",
            |r| r.frame_mut(r.frame_id("tip").unwrap()).jacobian = DMatrix::zeros(6, 3),
            "Jacobian (6 x joints) of frame `tip`: expected 12 entries, found 18",
        ),
        (
            "infinite sensor value",
            |r| r.sensor_mut(r.sensor_id("ft").unwrap()).values[4] = f64::INFINITY,
            "`ft`: value 4 is not finite",
        ),
        (
            "NaN joint velocity",
            |r| r.joints_mut(r.joints_id("arm").unwrap()).velocity[1] = f64::NAN,
            "`arm.b`: velocity is not finite",
        ),
        (
            "joint past its limit",
            |r| r.joints_mut(r.joints_id("arm").unwrap()).position[0] = 1.5,
            "`arm.a` = 1.5 is outside its limits [-1, 1]",
        ),
        (
            "joint positions of the wrong size",
            |r| r.joints_mut(r.joints_id("arm").unwrap()).position = DVector::zeros(1),
            "positions, velocities or limits of joint state `arm`: expected 2 entries, found 1",
        ),
    ];
    for (what, break_it, message) in faults {
        let healthy = reg.clone();
        break_it(&mut reg);
        let before = allocations();
        let err = reg.check(0.0).unwrap_err();
        assert_eq!(allocations() - before, 0, "{what}: the check allocated");
        assert!(err.to_string().starts_with(message), "{what}: {err}");
        reg = healthy;
        assert!(reg.check(0.0).is_ok());
    }
}

/// A NaN or an infinity anywhere in a 6 x 7 Jacobian (in the four-lane sums
/// and in their remainder of two) is found and placed at its row and column.
#[test]
fn every_bad_jacobian_entry_is_found_where_it_is() {
    let mut reg = Registry::new();
    let arm = reg
        .add_joints("arm", JointState::new(["a", "b", "c", "d", "e", "f", "g"]))
        .unwrap();
    let tip = reg.add_frame("tip", arm).unwrap();
    for k in 0..42 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            reg.frame_mut(tip).jacobian = DMatrix::from_element(6, 7, 1e300);
            reg.frame_mut(tip).jacobian[(k % 6, k / 6)] = bad;
            assert_eq!(
                reg.frame(tip).first_non_finite(),
                Some(Field::Jacobian {
                    row: k % 6,
                    column: k / 6
                }),
                "entry {k}: {bad}"
            );
        }
    }
    reg.frame_mut(tip).jacobian = DMatrix::from_element(6, 7, f64::MAX);
    assert_eq!(reg.frame(tip).first_non_finite(), None, "huge is finite");
}
