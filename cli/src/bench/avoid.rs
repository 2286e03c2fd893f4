//! Collision avoidance on a 7-joint arm: 8 capsule bodies on its links against
//! 10 obstacles (80 candidate pairs), with a follow objective and the joint
//! limits, on the lbr7 URDF's kinematics. The timed cycle writes every link
//! frame the fixtures use and runs the controller: bounding-ball culling, exact
//! distances of the pairs within the influence distance, the damper rows, the
//! solve.

use super::rng::Rng;
use super::{Outcome, Runner, Workload};
use nalgebra::{Isometry3, Vector3};
use vfc::fixture::{Avoid, Follow, FollowRows, JointLimits, LimitMode, Obstacle, Pair, Softness};
use vfc::geometry::{Body, Shape};
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::sim::SimRobot;
use vfc::state::{FrameId, Registry};

/// The arm's URDF, built in (the same text as `fixtures/robots/lbr7.urdf`).
const LBR7: &str = include_str!("../../../fixtures/robots/lbr7.urdf");

/// Links carrying a body (for the two-arm bench, without the side), the end
/// of its segment from the link's origin, and its radius.
pub(super) const BODIES: [(&str, [f64; 3], f64); 8] = [
    ("link1", [0.0, 0.0, 0.19], 0.08),
    ("link2", [0.0, 0.0, 0.21], 0.07),
    ("link3", [0.0, 0.0, 0.19], 0.07),
    ("link4", [0.0, 0.0, 0.21], 0.06),
    ("link5", [0.0, 0.0, 0.19], 0.06),
    ("link6", [0.0, 0.0, 0.08], 0.05),
    ("link7", [0.0, 0.0, 0.05], 0.05),
    ("tool", [0.0, 0.0, 0.0], 0.02),
];

/// The benches' damper: 1 cm safety, 10 cm influence, 2 mm per cycle, each
/// row softened by its own slack (cost 100, at most 5 cm).
pub(super) fn damper(pairs: Vec<Pair>) -> Avoid {
    Avoid::new(
        pairs,
        0.01,
        0.1,
        0.002,
        Softness::Own {
            cost: 100.0,
            limit: 0.05,
        },
    )
}

pub struct Avoidance {
    /// Joint positions of each instance.
    q: Vec<[f64; 7]>,
    /// The goal of each instance.
    goals: Vec<Isometry3<f64>>,
    obstacles: Vec<Shape>,
    /// `Some(k)`: the scaling variant, the tool alone against `k` spheres all
    /// within the influence distance (`k` rows every cycle).
    near: Option<usize>,
}

/// The scaling variants' pose: the arm bent over, the tool at about
/// (0.55, 0, 0.37) m.
const BENT: [f64; 7] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0];

impl Avoidance {
    pub fn new(count: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let chain = Chain::from_urdf_str(LBR7, None, None).expect("the built-in URDF");
        let mut at = chain.clone();
        let (mut q, mut goals) = (Vec::new(), Vec::new());
        for _ in 0..count {
            let qi: [f64; 7] = std::array::from_fn(|j| {
                let (lo, hi) = (chain.joints[j].lower, chain.joints[j].upper);
                rng.uniform(0.5 * lo, 0.5 * hi)
            });
            let tip = at.pose(&qi);
            let dp = Vector3::from_fn(|_, _| rng.uniform(-0.05, 0.05));
            goals.push(Isometry3::from_parts(
                (tip.translation.vector + dp).into(),
                tip.rotation,
            ));
            q.push(qi);
        }
        // Obstacles around the workspace: some always near, most far.
        let mut obstacles = Vec::new();
        for k in 0..10 {
            let c = Vector3::new(
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.6, 0.6),
                rng.uniform(0.1, 1.0),
            );
            obstacles.push(match k % 4 {
                0 => Shape::Sphere {
                    center: c,
                    radius: rng.uniform(0.03, 0.1),
                },
                1 => Shape::Capsule {
                    a: c,
                    b: c + Vector3::new(0.0, 0.0, 0.4),
                    radius: rng.uniform(0.03, 0.08),
                },
                2 => Shape::Cuboid {
                    pose: Isometry3::translation(c.x, c.y, c.z),
                    half: Vector3::new(0.1, 0.1, 0.05),
                },
                _ => Shape::HalfSpace {
                    normal: Vector3::z_axis(),
                    point: Vector3::new(0.0, 0.0, 0.05 * rng.uniform(0.0, 1.0)),
                },
            });
        }
        Self {
            q,
            goals,
            obstacles,
            near: None,
        }
    }

    /// The tool against `k` small spheres 5 to 8 cm from it, every cycle at
    /// the same pose: how the cost grows with the rows within `d_i`.
    pub fn near(count: usize, seed: u64, k: usize) -> Self {
        let mut rng = Rng::new(seed);
        let mut chain = Chain::from_urdf_str(LBR7, None, None).expect("the built-in URDF");
        let tip = chain.pose(&BENT);
        let obstacles = (0..k)
            .map(|_| {
                let dir = Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)).normalize();
                Shape::Sphere {
                    center: tip.translation.vector + dir * rng.uniform(0.075, 0.1),
                    radius: 0.005,
                }
            })
            .collect();
        Self {
            q: vec![BENT; count],
            goals: vec![tip; count],
            obstacles,
            near: Some(k),
        }
    }
}

struct AvoidanceRunner<'a> {
    bench: &'a Avoidance,
    robot: SimRobot,
    registry: Registry,
    controller: Controller,
    goal: FrameId,
}

impl Runner for AvoidanceRunner<'_> {
    fn cycle(&mut self, i: usize) -> Outcome {
        self.robot.q.copy_from_slice(&self.bench.q[i]);
        self.robot.write(&mut self.registry);
        self.registry.frame_mut(self.goal).pose = self.bench.goals[i];
        self.registry.update_derived();
        Outcome::of_controller(&mut self.controller, &self.registry)
    }
}

impl Workload for Avoidance {
    fn name(&self) -> &str {
        match self.near {
            None => "avoid7-80",
            Some(1) => "avoid7-near1",
            Some(10) => "avoid7-near10",
            Some(_) => "avoid7-near50",
        }
    }

    fn instances(&self) -> usize {
        self.q.len()
    }

    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        let chain = Chain::from_urdf_str(LBR7, None, None).expect("the built-in URDF");
        let mut robot = SimRobot::new(chain, &self.q[0], 0.002).expect("q within limits");
        let mut registry = Registry::new();
        let (joints, tip) = robot
            .register(&mut registry, Chain::JOINT_SET, Chain::TIP)
            .expect("a fresh registry");
        let goal = registry.add_frame("goal", joints).expect("a fresh name");
        let frame = |name: &str| registry.frame_id(name).expect("a link of the chain");
        let mut pairs = Vec::new();
        let mut used = vec![tip];
        let bodies: &[(&str, [f64; 3], f64)] = match self.near {
            None => &BODIES,
            Some(_) => &BODIES[7..],
        };
        for &(link, b, radius) in bodies {
            let id = frame(link);
            used.push(id);
            let body = Body::capsule(Vector3::zeros(), Vector3::from(b), radius);
            for o in &self.obstacles {
                pairs.push(Pair {
                    frame: id,
                    body,
                    obstacle: Obstacle::Shape(*o),
                });
            }
        }
        robot.keep_frames(|id| used.contains(&id));
        let mut controller = Controller::new(7, kind);
        let follow = Follow {
            current: tip,
            goal,
            rows: FollowRows::Both,
            gain: 0.5,
            weight: 1.0,
        };
        let limits = JointLimits {
            joints,
            only: None,
            mode: LimitMode::Absolute { margin: 0.0 },
            softness: Softness::Hard,
        };
        let avoid = damper(pairs);
        controller
            .add("follow", Box::new(follow), true)
            .expect("distinct names");
        controller
            .add("limits", Box::new(limits), true)
            .expect("distinct names");
        controller
            .add("avoid", Box::new(avoid), true)
            .expect("distinct names");
        Box::new(AvoidanceRunner {
            bench: self,
            robot,
            registry,
            controller,
            goal,
        })
    }
}
