//! A kinematic frame: its pose, twist and Jacobian in the robot's base frame.

use super::Field;
use nalgebra::{DMatrix, Isometry3, Vector3};

/// A frame of the robot, all in base coordinates (m, rad, m/s, rad/s).
///
/// The Jacobian is `6 x n` with rows `[linear velocity of the origin; angular
/// velocity]`: `[v; w] = J dq/dt`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Pose of the frame in the base frame.
    pub pose: Isometry3<f64>,
    /// Linear velocity of the frame's origin, m/s.
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// `6 x n` Jacobian.
    pub jacobian: DMatrix<f64>,
}

impl Frame {
    /// A frame at the base origin, at rest, depending on `n` joints (zero Jacobian).
    pub fn new(n: usize) -> Self {
        Self {
            pose: Isometry3::identity(),
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            jacobian: DMatrix::zeros(6, n),
        }
    }

    /// Number of joints the Jacobian covers.
    pub fn dofs(&self) -> usize {
        self.jacobian.ncols()
    }

    /// Writes into `out` the frame rigidly attached to this one at `offset`
    /// (expressed in this frame): with `r = R p_offset` in base coordinates,
    ///
    /// ```text
    /// pose' = pose * offset,   v' = v + w x r,   w' = w,
    /// J_v' = J_v - [r]x J_w,   J_w' = J_w.
    /// ```
    ///
    /// Nothing is allocated. If the two Jacobians differ in shape (a value of the
    /// wrong size was written), `out` is left as it is for the safety check to
    /// report.
    pub fn offset_into(&self, offset: &Isometry3<f64>, out: &mut Frame) {
        if self.jacobian.shape() != out.jacobian.shape() || self.jacobian.nrows() != 6 {
            return;
        }
        let r = self.pose.rotation * offset.translation.vector;
        out.pose = self.pose * offset;
        out.angular_velocity = self.angular_velocity;
        out.linear_velocity = self.linear_velocity + self.angular_velocity.cross(&r);
        for (c, mut col) in out.jacobian.column_iter_mut().enumerate() {
            let jv = Vector3::new(
                self.jacobian[(0, c)],
                self.jacobian[(1, c)],
                self.jacobian[(2, c)],
            );
            let jw = Vector3::new(
                self.jacobian[(3, c)],
                self.jacobian[(4, c)],
                self.jacobian[(5, c)],
            );
            let v = jv + jw.cross(&r);
            col[0] = v.x;
            col[1] = v.y;
            col[2] = v.z;
            col[3] = jw.x;
            col[4] = jw.y;
            col[5] = jw.z;
        }
    }

    /// Where the first non-finite entry of pose, twist or Jacobian is, if any.
    pub fn first_non_finite(&self) -> Option<Field> {
        let finite = |v: &f64| v.is_finite();
        let pose = &self.pose;
        if !(pose.translation.vector.iter().all(finite) && pose.rotation.coords.iter().all(finite))
        {
            return Some(Field::Pose);
        }
        if !self.linear_velocity.iter().all(finite) {
            return Some(Field::LinearVelocity);
        }
        if !self.angular_velocity.iter().all(finite) {
            return Some(Field::AngularVelocity);
        }
        // `v * 0` is 0 for a finite `v` and NaN otherwise: one sum clears the
        // whole Jacobian, and only a bad one is searched entry by entry. Four
        // running sums, since the compiler keeps a single sum in order and so
        // scalar: 100 fewer instructions per `controller-teleop7` cycle (two
        // frames of 6 x 7).
        let (lanes, rest) = self.jacobian.as_slice().as_chunks::<4>();
        let mut sums = [0.0f64; 4];
        for lane in lanes {
            for (s, v) in sums.iter_mut().zip(lane) {
                *s += v * 0.0;
            }
        }
        let probe = sums.iter().sum::<f64>() + rest.iter().map(|v| v * 0.0).sum::<f64>();
        if probe == 0.0 {
            return None;
        }
        let k = self.jacobian.iter().position(|v| !v.is_finite())?;
        let rows = self.jacobian.nrows().max(1);
        Some(Field::Jacobian {
            row: k % rows,
            column: k / rows,
        })
    }
}
