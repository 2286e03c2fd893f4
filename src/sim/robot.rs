//! A simulated robot: a kinematic chain whose joints follow the commanded
//! increments exactly, within their position limits, and that writes its joint
//! state and the frames of its links into a registry every cycle.
//!
//! ```text
//! q_{k+1} = clamp(q_k + dq_k, lower, upper),     qd_{k+1} = (q_{k+1} - q_k) / dt
//! ```

use crate::model::{Chain, ModelError};
use crate::state::{FrameId, JointsId, Registry, StateError};
use nalgebra::DVector;

/// A robot that integrates the controller's `dq`.
#[derive(Debug, Clone)]
pub struct SimRobot {
    /// Its kinematics.
    pub chain: Chain,
    /// Joint positions, rad or m.
    pub q: DVector<f64>,
    /// Joint velocities of the last step, rad/s or m/s.
    pub qd: DVector<f64>,
    /// Cycle time, s.
    pub dt: f64,
    handles: Option<Handles>,
}

/// What [`SimRobot::register`] registered: the joint set and every link
/// frame (the `tip` alias included) with its link index.
#[derive(Debug, Clone)]
struct Handles {
    joints: JointsId,
    frames: Vec<(usize, FrameId)>,
}

/// Why a simulated robot could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The initial positions do not fit the chain.
    #[error("the initial q has {found} values, and the chain has {expected} joints")]
    Size {
        /// Joints of the chain.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// An initial position outside its limits, or not finite.
    #[error("initial position of joint `{joint}` is {value}, outside [{lower}, {upper}]")]
    OutOfRange {
        /// The joint.
        joint: String,
        /// Its initial position.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// The cycle time is not a positive number.
    #[error("the cycle time must be positive and finite, not {0}")]
    Rate(f64),
    /// The registry refused a name.
    #[error(transparent)]
    State(#[from] StateError),
    /// The model is unusable.
    #[error(transparent)]
    Model(#[from] ModelError),
}

impl SimRobot {
    /// A robot at `q0` stepping every `dt` seconds.
    pub fn new(chain: Chain, q0: &[f64], dt: f64) -> Result<Self, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::Rate(dt));
        }
        if q0.len() != chain.dofs() {
            return Err(SimError::Size {
                expected: chain.dofs(),
                found: q0.len(),
            });
        }
        for (j, &q) in chain.joints.iter().zip(q0) {
            if !(q.is_finite() && q >= j.lower && q <= j.upper) {
                return Err(SimError::OutOfRange {
                    joint: j.name.clone(),
                    value: q,
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        let n = chain.dofs();
        Ok(Self {
            chain,
            q: DVector::from_column_slice(q0),
            qd: DVector::zeros(n),
            dt,
            handles: None,
        })
    }

    /// Registers the joint set `joints` (with the chain's names and limits),
    /// every link from the base to the tip as a frame under its URDF name, and
    /// the tip again as `tip` (unless a link has that name); writes the
    /// current state. Returns the joint set and the `tip` frame.
    pub fn register(
        &mut self,
        registry: &mut Registry,
        joints: &str,
        tip: &str,
    ) -> Result<(JointsId, FrameId), SimError> {
        let state = self.chain.joint_state()?;
        let j = registry.add_joints(joints, state)?;
        let mut frames = Vec::new();
        for (k, link) in self.chain.links.iter().enumerate() {
            let id = registry.add_frame(&link.name, j)?;
            registry.set_bodies(id, self.chain.link_bodies(&link.name).collect());
            frames.push((k, id));
        }
        let pairs = self.chain.self_pairs();
        registry.set_self_pairs(
            pairs
                .iter()
                .map(|&(a, b)| (frames[a].1, frames[b].1))
                .collect(),
        );
        let last = self.chain.tip_link();
        let t = match registry.frame_id(tip) {
            Ok(t) => t,
            Err(_) => {
                let t = registry.add_frame(tip, j)?;
                let bodies = self
                    .chain
                    .links
                    .last()
                    .map_or(Vec::new(), |l| self.chain.link_bodies(&l.name).collect());
                registry.set_bodies(t, bodies);
                frames.push((last, t));
                t
            }
        };
        self.handles = Some(Handles { joints: j, frames });
        self.write(registry);
        Ok((j, t))
    }

    /// From now on writes only the link frames `keep` selects (the fixtures'
    /// frames), so that a cycle pays for the frames it uses.
    pub fn keep_frames(&mut self, keep: impl Fn(FrameId) -> bool) {
        if let Some(h) = &mut self.handles {
            h.frames.retain(|&(_, id)| keep(id));
        }
    }

    /// Writes joint positions, velocities and the pose, twist and Jacobian of
    /// every link frame kept into the registry (no allocation).
    pub fn write(&mut self, registry: &mut Registry) {
        let Some(Handles { joints, frames }) = &self.handles else {
            return;
        };
        let joints = registry.joints_mut(*joints);
        joints.position.copy_from(&self.q);
        joints.velocity.copy_from(&self.qd);
        self.chain.move_to(self.q.as_slice());
        for &(k, id) in frames {
            self.chain
                .write_link(k, self.qd.as_slice(), registry.frame_mut(id));
        }
    }

    /// Applies one cycle's increment within the position limits; returns how
    /// many joints were stopped at a limit. Non-finite entries are not applied.
    pub fn step(&mut self, dq: &DVector<f64>) -> usize {
        let mut clamped = 0;
        for (i, joint) in self.chain.joints.iter().enumerate() {
            let step = dq.get(i).copied().filter(|d| d.is_finite()).unwrap_or(0.0);
            let target = self.q[i] + step;
            let next = target.clamp(joint.lower, joint.upper);
            clamped += usize::from(next != target);
            self.qd[i] = (next - self.q[i]) / self.dt;
            self.q[i] = next;
        }
        clamped
    }

    /// Holds still for a cycle.
    pub fn hold(&mut self) {
        self.qd.fill(0.0);
    }
}
