//! Two arms on one torso, 14 joints in one controller: self-collision over
//! the URDF's bodies (7 on each arm, 1 on the torso: 91 candidate pairs of
//! links not adjacent, within each arm, between the arms and with the torso),
//! each tool following its goal, the joint limits. The timed cycle writes
//! every link frame the fixtures use and runs the controller.

use super::avoid::damper;
use super::rng::Rng;
use super::{Outcome, Runner, Workload};
use nalgebra::{Isometry3, Vector3};
use vfc::fixture::{Follow, FollowRows, JointLimits, LimitMode, Obstacle, Softness, self_pairs};
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::sim::SimRobot;
use vfc::state::{FrameId, Registry};

/// The model, built in (the same text as `fixtures/robots/bimanual.urdf`).
const BIMANUAL: &str = include_str!("../../../fixtures/robots/bimanual.urdf");

fn tree() -> Chain {
    Chain::from_urdf_tree(BIMANUAL, None, &["left_tool", "right_tool"]).expect("the built-in URDF")
}

pub struct Bimanual {
    q: Vec<[f64; 14]>,
    goals: Vec<[Isometry3<f64>; 2]>,
}

impl Bimanual {
    pub fn new(count: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let mut model = tree();
        let right = model
            .links
            .iter()
            .position(|l| l.name == "right_tool")
            .expect("a link");
        let mut frame = vfc::state::Frame::new(14);
        let (mut q, mut goals) = (Vec::new(), Vec::new());
        for _ in 0..count {
            // Both arms reaching toward the middle, where they meet: 7 pairs
            // within the influence distance on average, none in a third.
            let mut qi = [0.0; 14];
            for (j, v) in qi.iter_mut().enumerate() {
                let (lo, hi) = (model.joints[j].lower, model.joints[j].upper);
                *v = rng.uniform(0.3 * lo, 0.3 * hi);
            }
            qi[0] -= 0.6;
            qi[7] += 0.6;
            qi[1] += 0.8;
            qi[8] += 0.8;
            qi[3] -= 1.2;
            qi[10] -= 1.2;
            let left = model.pose(&qi);
            model.move_to(&qi);
            model.write_link(right, &[], &mut frame);
            let step = |rng: &mut Rng| Vector3::from_fn(|_, _| rng.uniform(-0.03, 0.03));
            let l = Isometry3::from_parts(
                (left.translation.vector + step(&mut rng)).into(),
                left.rotation,
            );
            let r = Isometry3::from_parts(
                (frame.pose.translation.vector + step(&mut rng)).into(),
                frame.pose.rotation,
            );
            q.push(qi);
            goals.push([l, r]);
        }
        Self { q, goals }
    }
}

struct BimanualRunner<'a> {
    bench: &'a Bimanual,
    robot: SimRobot,
    registry: Registry,
    controller: Controller,
    goals: [FrameId; 2],
}

impl Runner for BimanualRunner<'_> {
    fn cycle(&mut self, i: usize) -> Outcome {
        self.robot.q.copy_from_slice(&self.bench.q[i]);
        self.robot.write(&mut self.registry);
        for (id, pose) in self.goals.iter().zip(&self.bench.goals[i]) {
            self.registry.frame_mut(*id).pose = *pose;
        }
        self.registry.update_derived();
        Outcome::of_controller(&mut self.controller, &self.registry)
    }
}

impl Workload for Bimanual {
    fn name(&self) -> &str {
        "bimanual14"
    }

    fn instances(&self) -> usize {
        self.q.len()
    }

    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        let mut robot = SimRobot::new(tree(), &self.q[0], 0.002).expect("q within limits");
        let mut registry = Registry::new();
        let (joints, _) = robot
            .register(&mut registry, Chain::JOINT_SET, Chain::TIP)
            .expect("a fresh registry");
        let goals = ["left_goal", "right_goal"]
            .map(|g| registry.add_frame(g, joints).expect("a fresh name"));
        let frame = |name: String| registry.frame_id(&name).expect("a link of the tree");
        // Self-collision as `self_collision urdf` loads it: every pair of the
        // URDF's bodies on links that are not adjacent.
        let pairs = self_pairs(&registry);
        let mut used: Vec<FrameId> = pairs.iter().map(|p| p.frame).collect();
        used.extend(pairs.iter().filter_map(|p| match p.obstacle {
            Obstacle::Body(other, _) => Some(other),
            Obstacle::Shape(_) => None,
        }));
        used.extend(["left_tool", "right_tool"].map(|t| frame(t.to_string())));
        robot.keep_frames(|id| used.contains(&id));
        let mut controller = Controller::new(14, kind);
        for (side, goal) in ["left", "right"].into_iter().zip(goals) {
            let tool = frame(format!("{side}_tool"));
            let follow = Follow {
                current: tool,
                goal,
                rows: FollowRows::Both,
                gain: 0.5,
                weight: 1.0,
            };
            controller
                .add(&format!("follow_{side}"), Box::new(follow), true)
                .expect("distinct names");
        }
        let limits = JointLimits {
            joints,
            only: None,
            mode: LimitMode::Absolute { margin: 0.0 },
            softness: Softness::Hard,
        };
        controller
            .add("limits", Box::new(limits), true)
            .expect("distinct names");
        let avoid = damper(pairs);
        controller
            .add("self_collision", Box::new(avoid), true)
            .expect("distinct names");
        Box::new(BimanualRunner {
            bench: self,
            robot,
            registry,
            controller,
            goals,
        })
    }
}
