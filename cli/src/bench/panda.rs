//! `panda-teleop`: the Franka Panda (`fixtures/robots/panda.urdf`, built in) under the
//! teleoperation fixture set of `examples/teleop_plane/teleop.vf` (6-D follow,
//! a table plane, absolute and speed joint limits), loaded through the language.
//! Every cycle computes the chain's forward kinematics and Jacobian from the
//! joint positions into the registry, moves the goal, and runs the controller's
//! whole cycle; the time covers both.

use super::rng::Rng;
use super::{Outcome, Runner, Workload};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::state::{FrameId, JointsId, Registry};

const FIXTURES: &str = include_str!("../../../examples/teleop_plane/teleop.vf");
const PANDA: &str = include_str!("../../../fixtures/robots/panda.urdf");
/// The Panda's "ready" configuration, rad.
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

struct Instance {
    q: [f64; 7],
    goal: Isometry3<f64>,
}

/// The scenario: a smooth joint trajectory about the ready pose, and goals
/// within 5 cm and 0.1 rad of the tip.
pub struct PandaTeleop {
    chain: Chain,
    instances: Vec<Instance>,
}

impl PandaTeleop {
    /// `count` goal instances about the Panda's ready pose, drawn from `seed`.
    pub fn new(count: usize, seed: u64) -> Self {
        let mut chain = Chain::from_urdf_str(PANDA, None, Some("panda_link8"))
            .expect("the built-in Panda model is a valid chain");
        let mut rng = Rng::new(seed);
        let phase: Vec<f64> = (0..7)
            .map(|_| rng.uniform(0.0, std::f64::consts::TAU))
            .collect();
        let instances = (0..count)
            .map(|k| {
                let t = k as f64 / count as f64 * std::f64::consts::TAU;
                let q = std::array::from_fn(|i| {
                    let j = &chain.joints[i];
                    (READY[i] + 0.3 * (t * (1.0 + i as f64 * 0.3) + phase[i]).sin())
                        .clamp(j.lower, j.upper)
                });
                let tip = chain.pose(&q);
                let dp = Vector3::from_fn(|_, _| rng.uniform(-0.05, 0.05));
                let dr = UnitQuaternion::from_scaled_axis(Vector3::from_fn(|_, _| {
                    rng.uniform(-0.1, 0.1)
                }));
                let goal = Isometry3::from_parts(
                    Translation3::from(tip.translation.vector + dp),
                    dr * tip.rotation,
                );
                Instance { q, goal }
            })
            .collect();
        Self { chain, instances }
    }
}

struct PandaRunner<'a> {
    instances: &'a [Instance],
    chain: Chain,
    registry: Registry,
    controller: Controller,
    joints: JointsId,
    tip: FrameId,
    goal: FrameId,
}

impl Runner for PandaRunner<'_> {
    fn cycle(&mut self, i: usize) -> Outcome {
        let inst = &self.instances[i];
        self.registry
            .joints_mut(self.joints)
            .position
            .copy_from_slice(&inst.q);
        self.chain
            .update(&inst.q, &[], self.registry.frame_mut(self.tip));
        self.registry.frame_mut(self.goal).pose = inst.goal;
        self.registry.update_derived();
        Outcome::of_controller(&mut self.controller, &self.registry)
    }
}

impl Workload for PandaTeleop {
    fn name(&self) -> &str {
        "panda-teleop"
    }

    fn instances(&self) -> usize {
        self.instances.len()
    }

    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        let chain = self.chain.clone();
        let mut registry = Registry::new();
        let state = chain
            .joint_state()
            .expect("the URDF's limits were checked when it was read");
        let joints = registry
            .add_joints(Chain::JOINT_SET, state)
            .expect("a fresh registry takes any name");
        let tip = registry
            .add_frame("tip", joints)
            .expect("a fresh registry takes any name");
        let goal = registry
            .add_frame("goal", joints)
            .expect("a fresh registry takes any name");
        let mut controller = Controller::new(chain.dofs(), kind);
        if let Err(e) = controller.load_str("teleop.vf", FIXTURES, &registry) {
            panic!(
                "the bundled teleoperation fixtures (tested in tests/examples.rs) did not load: {e}"
            );
        }
        Box::new(PandaRunner {
            instances: &self.instances,
            chain,
            registry,
            controller,
            joints,
            tip,
            goal,
        })
    }
}
