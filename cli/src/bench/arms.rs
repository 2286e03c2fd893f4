//! Several arms in one controller, with self-collision over every pair of
//! the model's URDF bodies on links that are not adjacent, each tool
//! following its goal, and the joint limits. The timed cycle writes every link
//! frame the fixtures use and runs the controller.
//!
//! - `bimanual14`: two arms on one torso (`fixtures/robots/bimanual.urdf`, 91
//!   candidate pairs), both reaching toward the middle where they meet.
//! - `arms7`, `arms14`, `arms28`: 1, 2, 4 lbr7 arms joined from the URDF in
//!   a row 60 cm apart (how the cost grows with the joints: 15 pairs per arm,
//!   and 49 between each two arms, which the bounding test culls).

use super::avoid::damper;
use super::rng::Rng;
use super::{Outcome, Runner, Workload};
use nalgebra::{Isometry3, Translation3, Vector3};
use vfc::fixture::{Follow, FollowRows, JointLimits, LimitMode, Obstacle, Softness, self_pairs};
use vfc::model::{Chain, Mount};
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::sim::SimRobot;
use vfc::state::{Frame, FrameId, Registry};

/// The models, built in (the same text as `fixtures/robots/`).
const BIMANUAL: &str = include_str!("../../../fixtures/robots/bimanual.urdf");
const LBR7: &str = include_str!("../../../fixtures/robots/lbr7.urdf");

#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// Two arms on one torso, meeting in the middle.
    Torso,
    /// This many separate arms in a row.
    Row(usize),
}

pub struct Arms {
    layout: Layout,
    name: String,
    /// The tool links, one per arm.
    tools: Vec<String>,
    q: Vec<Vec<f64>>,
    goals: Vec<Vec<Isometry3<f64>>>,
}

impl Layout {
    fn model(self) -> Chain {
        match self {
            Layout::Torso => Chain::from_urdf_tree(BIMANUAL, None, &["left_tool", "right_tool"]),
            Layout::Row(k) => Chain::from_mounts(
                &(0..k)
                    .map(|i| Mount {
                        prefix: format!("a{i}_"),
                        urdf: LBR7.into(),
                        pose: Isometry3::from(Translation3::new(0.0, 0.6 * i as f64, 0.0)),
                        tip: None,
                    })
                    .collect::<Vec<_>>(),
            ),
        }
        .expect("the built-in URDF")
    }

    fn tools(self) -> Vec<String> {
        match self {
            Layout::Torso => vec!["left_tool".into(), "right_tool".into()],
            Layout::Row(k) => (0..k).map(|i| format!("a{i}_tool")).collect(),
        }
    }
}

impl Arms {
    /// Two arms on one torso reaching toward the middle, where they meet: 7
    /// pairs within the influence distance on average.
    pub fn bimanual(count: usize, seed: u64) -> Self {
        Self::new(Layout::Torso, "bimanual14".into(), count, seed)
    }

    /// `arms` separate arms, each bent at random.
    pub fn row(arms: usize, count: usize, seed: u64) -> Self {
        Self::new(Layout::Row(arms), format!("arms{}", 7 * arms), count, seed)
    }

    fn new(layout: Layout, name: String, count: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let mut model = layout.model();
        let tools = layout.tools();
        let links: Vec<usize> = tools
            .iter()
            .map(|t| {
                model
                    .links
                    .iter()
                    .position(|l| &l.name == t)
                    .expect("a link")
            })
            .collect();
        let n = model.dofs();
        let mut frame = Frame::new(n);
        let (mut q, mut goals) = (Vec::new(), Vec::new());
        for _ in 0..count {
            let mut qi: Vec<f64> = model
                .joints
                .iter()
                .map(|j| rng.uniform(0.3 * j.lower, 0.3 * j.upper))
                .collect();
            for arm in 0..n / 7 {
                let a = 7 * arm;
                if layout == Layout::Torso {
                    qi[a] += if arm == 0 { -0.6 } else { 0.6 };
                }
                qi[a + 1] += 0.8;
                qi[a + 3] -= 1.2;
            }
            model.move_to(&qi);
            let mut g = Vec::new();
            for &k in &links {
                model.write_link(k, &[], &mut frame);
                let step = Vector3::from_fn(|_, _| rng.uniform(-0.03, 0.03));
                g.push(Isometry3::from_parts(
                    (frame.pose.translation.vector + step).into(),
                    frame.pose.rotation,
                ));
            }
            q.push(qi);
            goals.push(g);
        }
        Self {
            layout,
            name,
            tools,
            q,
            goals,
        }
    }
}

struct ArmsRunner<'a> {
    bench: &'a Arms,
    robot: SimRobot,
    registry: Registry,
    controller: Controller,
    goals: Vec<FrameId>,
}

impl Runner for ArmsRunner<'_> {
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

impl Workload for Arms {
    fn name(&self) -> &str {
        &self.name
    }

    fn instances(&self) -> usize {
        self.q.len()
    }

    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        let model = self.layout.model();
        let n = model.dofs();
        let mut robot = SimRobot::new(model, &self.q[0], 0.002).expect("q within limits");
        let mut registry = Registry::new();
        let (joints, _) = robot
            .register(&mut registry, Chain::JOINT_SET, Chain::TIP)
            .expect("a fresh registry");
        let goals: Vec<FrameId> = (0..self.tools.len())
            .map(|i| {
                registry
                    .add_frame(&format!("goal{i}"), joints)
                    .expect("a fresh name")
            })
            .collect();
        let tools: Vec<FrameId> = self
            .tools
            .iter()
            .map(|t| registry.frame_id(t).expect("a link of the model"))
            .collect();
        // Self-collision as `self_collision urdf` loads it.
        let pairs = self_pairs(&registry);
        let mut used = tools.clone();
        for p in &pairs {
            used.push(p.frame);
            if let Obstacle::Body(other, _) = p.obstacle {
                used.push(other);
            }
        }
        robot.keep_frames(|id| used.contains(&id));
        let mut controller = Controller::new(n, kind);
        for (i, (&tool, &goal)) in tools.iter().zip(&goals).enumerate() {
            let follow = Follow {
                current: tool,
                goal,
                rows: FollowRows::Both,
                gain: 0.5,
                weight: 1.0,
            };
            controller
                .add(&format!("follow{i}"), Box::new(follow), true)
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
        controller
            .add("self_collision", Box::new(damper(pairs)), true)
            .expect("distinct names");
        Box::new(ArmsRunner {
            bench: self,
            robot,
            registry,
            controller,
            goals,
        })
    }
}
