//! `controller-teleop7`: the anchor's full teleoperation loop through the
//! controller. A 7-joint arm follows a goal frame (6 rows) under absolute joint
//! limits (14 rows) and a plane keeping the tip above z = -0.02 m with one slack
//! (cost 1, limit 0.01 m). Every cycle writes the joint positions, the tip's pose
//! and Jacobian and the goal into the registry, then runs the controller's whole
//! cycle (commands, safety check, reserve, allocate, fill, solve).
//!
//! Two variants measure the priority levels:
//!
//! - `teleop7-levels`: the same set in three strict levels: the joint limits
//!   (1); the plane, hard, and the goal's position (2); the goal's orientation
//!   (3), optimised only where it leaves the position's optimum.
//! - `teleop7-recover`: the default levels with the plane hard and 3 to 13 cm
//!   above the tip, and joint steps of at most 1 mrad (14 more rows): the plane
//!   cannot hold, and every cycle is the recovery step.

use super::rng::Rng;
use super::{Outcome, Runner, Workload};
use nalgebra::{DMatrix, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use vfc::fixture::{Follow, FollowRows, JointLimits, LimitMode, Plane, Softness};
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::state::{FrameId, JointState, JointsId, Registry};

pub(super) const N: usize = 7;
pub(super) const LIMIT: f64 = 2.5;

pub(super) struct Instance {
    pub(super) q: [f64; N],
    pub(super) tip: Isometry3<f64>,
    pub(super) jacobian: DMatrix<f64>,
    pub(super) goal: Isometry3<f64>,
}

/// Which fixture set a [`Teleop`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// `controller-teleop7`: one level's worth, the default levels.
    Single,
    /// `teleop7-levels`: three strict levels.
    Levels,
    /// `teleop7-recover`: a hard plane out of reach, every cycle recovering.
    Recover,
}

/// The scenario's instances.
pub struct Teleop {
    pub(super) instances: Vec<Instance>,
    variant: Variant,
}

impl Teleop {
    /// `count` random instances: J uniform(-1, 1), tip uniform(-0.05, 0.05)^3,
    /// goal within 0.1 m and 0.1 rad of the tip, q within the limits.
    pub fn new(count: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let small_rotation = |rng: &mut Rng, size: f64| {
            UnitQuaternion::from_scaled_axis(Vector3::from_fn(|_, _| rng.uniform(-size, size)))
        };
        let instances = (0..count)
            .map(|_| {
                let q = [0.0; N].map(|_| rng.uniform(-0.9 * LIMIT, 0.9 * LIMIT));
                let jacobian = DMatrix::from_fn(6, N, |_, _| rng.uniform(-1.0, 1.0));
                let p = Vector3::from_fn(|_, _| rng.uniform(-0.05, 0.05));
                let tip =
                    Isometry3::from_parts(Translation3::from(p), small_rotation(&mut rng, 1.0));
                let dp = Vector3::from_fn(|_, _| rng.uniform(-0.1, 0.1));
                let goal = Isometry3::from_parts(
                    Translation3::from(p + dp),
                    small_rotation(&mut rng, 0.1) * tip.rotation,
                );
                Instance {
                    q,
                    tip,
                    jacobian,
                    goal,
                }
            })
            .collect();
        Self {
            instances,
            variant: Variant::Single,
        }
    }

    /// The same instances with the fixture set of `variant`.
    #[must_use]
    pub fn with(mut self, variant: Variant) -> Self {
        self.variant = variant;
        self
    }
}

struct TeleopRunner<'a> {
    instances: &'a [Instance],
    registry: Registry,
    controller: Controller,
    arm: JointsId,
    tip: FrameId,
    goal: FrameId,
}

impl Runner for TeleopRunner<'_> {
    fn cycle(&mut self, i: usize) -> Outcome {
        let inst = &self.instances[i];
        self.registry
            .joints_mut(self.arm)
            .position
            .copy_from_slice(&inst.q);
        let tip = self.registry.frame_mut(self.tip);
        tip.pose = inst.tip;
        tip.jacobian.copy_from(&inst.jacobian);
        self.registry.frame_mut(self.goal).pose = inst.goal;
        self.registry.update_derived();
        Outcome::of_controller(&mut self.controller, &self.registry)
    }
}

impl Workload for Teleop {
    fn name(&self) -> &str {
        match self.variant {
            Variant::Single => "controller-teleop7",
            Variant::Levels => "teleop7-levels",
            Variant::Recover => "teleop7-recover",
        }
    }

    fn instances(&self) -> usize {
        self.instances.len()
    }

    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        let mut registry = Registry::new();
        let mut joints = JointState::new((1..=N).map(|i| format!("j{i}")));
        for i in 0..N {
            // The names are fresh and the limits valid, so this cannot fail.
            let _ = joints.set_limits(i, -LIMIT, LIMIT, 2.0);
        }
        let arm = registry
            .add_joints("arm", joints)
            .expect("a fresh registry takes any name");
        let tip = registry
            .add_frame("tip", arm)
            .expect("a fresh registry takes any name");
        let goal = registry
            .add_frame("goal", arm)
            .expect("a fresh registry takes any name");
        let mut controller = Controller::new(N, kind);
        let follow = |rows| Follow {
            current: tip,
            goal,
            rows,
            gain: 1.0,
            weight: 1.0,
        };
        let limits = |mode| JointLimits {
            joints: arm,
            only: None,
            mode,
            softness: Softness::Hard,
        };
        let plane = |z, softness| Plane {
            frame: tip,
            normal: Unit::new_normalize(Vector3::z()),
            point: Vector3::new(0.0, 0.0, z),
            softness,
        };
        let soft = Softness::Own {
            cost: 1.0,
            limit: 0.01,
        };
        let mut add = |name: &str, f: Box<dyn vfc::fixture::Fixture>, level: Option<u8>| {
            let id = controller
                .add(name, f, true)
                .expect("the names are distinct");
            controller.set_priority(id, level);
        };
        match self.variant {
            Variant::Single => {
                add("follow", Box::new(follow(FollowRows::Both)), None);
                add(
                    "limits",
                    Box::new(limits(LimitMode::Absolute { margin: 0.0 })),
                    None,
                );
                add("plane", Box::new(plane(-0.02, soft)), None);
            }
            Variant::Levels => {
                add(
                    "position",
                    Box::new(follow(FollowRows::Translation)),
                    Some(2),
                );
                add(
                    "orientation",
                    Box::new(follow(FollowRows::Rotation)),
                    Some(3),
                );
                add(
                    "limits",
                    Box::new(limits(LimitMode::Absolute { margin: 0.0 })),
                    Some(1),
                );
                add("plane", Box::new(plane(-0.02, Softness::Hard)), Some(2));
            }
            Variant::Recover => {
                let step = LimitMode::Step {
                    lower: -1e-3,
                    upper: 1e-3,
                };
                add("follow", Box::new(follow(FollowRows::Both)), None);
                add(
                    "limits",
                    Box::new(limits(LimitMode::Absolute { margin: 0.0 })),
                    None,
                );
                add("steps", Box::new(limits(step)), None);
                add("plane", Box::new(plane(0.08, Softness::Hard)), None);
            }
        }
        Box::new(TeleopRunner {
            instances: &self.instances,
            registry,
            controller,
            arm,
            tip,
            goal,
        })
    }
}
