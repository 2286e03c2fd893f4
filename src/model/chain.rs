//! A serial kinematic chain read from a URDF: forward kinematics and the 6 x n
//! Jacobian of its tip and of every link on it, in the DESIGN.md convention.
//!
//! Walking from the base link, each joint first applies its fixed origin
//! `T_i = (R_i, p_i)` and then its motion about (or along) its unit axis `a_i`:
//!
//! ```text
//! T = T_0 M_0(q_0) T_1 M_1(q_1) ...,   M(q) = Rot(a, q) (revolute) or Trans(a q) (prismatic)
//! ```
//!
//! With `z_i` the axis and `o_i` the origin of joint `i` in base coordinates and
//! `p` the tip position, the Jacobian's columns are
//!
//! ```text
//! revolute:  [z_i x (p - o_i); z_i]        prismatic:  [z_i; 0]
//! ```
//!
//! A link between joints `k - 1` and `k` moves with the first `k` joints only:
//! its columns `i >= k` are zero, and `p` is the link's own origin.

use crate::state::{Entry, Frame, JointState, Schema, StateError};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// How a chain joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation within limits.
    Revolute,
    /// Rotation without limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// The URDF word: `revolute`, `continuous` or `prismatic`.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// One actuated joint of the chain, with the fixed transforms before it folded
/// into its origin.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// The URDF joint's name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Pose of the joint frame in its parent's frame (fixed joints before it included).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits (rad or m); infinite for continuous joints.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); infinite when the file gives none.
    pub velocity: f64,
    /// The actuated joint before it toward the base (`None`: the first on its
    /// path). In a serial chain joint `i`'s parent is `i - 1`; in a tree two
    /// arms' first joints share the torso's.
    pub parent: Option<usize>,
}

/// Why a URDF chain could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The file could not be read or parsed.
    #[error("cannot read URDF: {0}")]
    Urdf(String),
    /// A link name that the file does not have.
    #[error("no link named `{name}` in the URDF; links: {known}")]
    UnknownLink {
        /// The name given.
        name: String,
        /// The links the file has.
        known: String,
    },
    /// The tip is not below the base.
    #[error("link `{tip}` is not below `{base}`; choose a tip on a chain from the base")]
    NotBelow {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// Following parents from the tip never ended.
    #[error("the joints form a cycle through link `{0}`")]
    Cycle(String),
    /// A joint type a serial chain cannot hold.
    #[error(
        "joint `{joint}` is {kind}; only revolute, continuous, prismatic and fixed joints are supported"
    )]
    Unsupported {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
}

/// A link of the model: its pose is the pose after the motion of its joint
/// (and so of that joint's ancestors), then the fixed `offset` (fixed joints
/// folded in).
#[derive(Debug, Clone, PartialEq)]
pub struct ChainLink {
    /// The URDF link's name.
    pub name: String,
    /// How many actuated joints move it (0: the base and links fixed to it).
    pub after: usize,
    /// The last actuated joint on its path from the base (`None`: fixed to the
    /// base); it and that joint's ancestors move the link.
    pub joint: Option<usize>,
    /// Fixed transform from the frame after that joint's motion.
    pub offset: Isometry3<f64>,
}

/// A serial chain from a base link to a tip link.
#[derive(Debug, Clone)]
pub struct Chain {
    /// The base link (poses are expressed in it).
    pub base: String,
    /// The tip link.
    pub tip: String,
    /// The actuated joints, base to tip.
    pub joints: Vec<ChainJoint>,
    /// Fixed transform from the last actuated joint's frame to the tip link.
    pub tip_offset: Isometry3<f64>,
    /// The links from the base to the tip, in order (base first, tip last).
    pub links: Vec<ChainLink>,
    /// Collision bodies from the URDF, each with the index of its link in
    /// [`Chain::links`] (see [`collision`](super::collision) for how
    /// cylinders and boxes become capsules).
    pub bodies: Vec<(usize, crate::geometry::Body)>,
    origins: Vec<Vector3<f64>>,
    axes: Vec<Vector3<f64>>,
    /// `moved[i + 1]`: the pose after joint `i`'s motion; `moved[0]` is the base.
    moved: Vec<Isometry3<f64>>,
}

fn actuated(j: &urdf_rs::Joint) -> bool {
    !matches!(j.joint_type, urdf_rs::JointType::Fixed)
}

/// The root link: the one no joint has as its child.
pub(super) fn root(robot: &urdf_rs::Robot) -> Result<&str, ModelError> {
    let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .find(|l| !children.contains(l))
        .ok_or_else(|| {
            ModelError::Cycle(robot.links.first().map_or("?".into(), |l| l.name.clone()))
        })
}

/// Most actuated joints on any path down from `link` (bounded by `budget` steps
/// against cycles).
fn depth(robot: &urdf_rs::Robot, link: &str, budget: usize) -> usize {
    if budget == 0 {
        return 0;
    }
    robot
        .joints
        .iter()
        .filter(|j| j.parent.link == link)
        .map(|j| usize::from(actuated(j)) + depth(robot, &j.child.link, budget - 1))
        .max()
        .unwrap_or(0)
}

/// The default tip: from `base`, descend into the child whose subtree holds the
/// most actuated joints while that child is the only such one; stop where the
/// tree branches into equal subtrees (a gripper's fingers) or ends.
pub(super) fn default_tip<'a>(robot: &'a urdf_rs::Robot, base: &'a str) -> &'a str {
    let mut at = base;
    for _ in 0..=robot.joints.len() {
        let children: Vec<(&urdf_rs::Joint, usize)> = robot
            .joints
            .iter()
            .filter(|j| j.parent.link == at)
            .map(|j| {
                (
                    j,
                    usize::from(actuated(j)) + depth(robot, &j.child.link, robot.joints.len()),
                )
            })
            .collect();
        let best = children.iter().map(|c| c.1).max().unwrap_or(0);
        let leaders: Vec<&(&urdf_rs::Joint, usize)> =
            children.iter().filter(|c| c.1 == best).collect();
        if children.is_empty() || (leaders.len() > 1) || (best == 0 && children.len() > 1) {
            break;
        }
        at = leaders[0].0.child.link.as_str();
    }
    at
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let (x, r) = (p.xyz.0, p.rpy.0);
    Isometry3::from_parts(
        Translation3::new(x[0], x[1], x[2]),
        UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
    )
}

impl Chain {
    /// Reads a URDF file and selects the chain from `base` (default: the root
    /// link) to `tip` (default: down the most actuated branch until the tree
    /// splits into equal branches, such as a gripper's fingers, or ends).
    pub fn from_urdf_file(
        path: &Path,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Urdf(format!("{}: {e}", path.display())))?;
        Self::from_urdf_str(&text, base, tip)
    }

    /// As [`Chain::from_urdf_file`], from the file's text. Meshes are ignored.
    pub fn from_urdf_str(
        text: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Urdf(e.to_string()))?;
        let base = match base {
            Some(b) => b.to_string(),
            None => root(&robot)?.to_string(),
        };
        let tip = match tip {
            Some(t) => t.to_string(),
            None => default_tip(&robot, &base).to_string(),
        };
        Self::build(&robot, &base, &[tip.as_str()])
    }

    /// A tree: every link and joint on the paths from `base` (default: the
    /// root link) to each of `tips` (two arms' tool links, a hand's
    /// fingertips), with one joint set over all their actuated joints, in path
    /// order. [`Chain::tip`] is the first tip.
    pub fn from_urdf_tree(
        text: &str,
        base: Option<&str>,
        tips: &[&str],
    ) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Urdf(e.to_string()))?;
        let base = match base {
            Some(b) => b.to_string(),
            None => root(&robot)?.to_string(),
        };
        if tips.is_empty() {
            return Err(ModelError::Urdf(
                "a tree needs at least one tip link".into(),
            ));
        }
        Self::build(&robot, &base, tips)
    }

    pub(super) fn build(
        robot: &urdf_rs::Robot,
        base: &str,
        tips: &[&str],
    ) -> Result<Self, ModelError> {
        let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        let known = || links.join(", ");
        let by_child: HashMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let check = |name: &str| {
            if links.contains(&name) {
                Ok(())
            } else {
                Err(ModelError::UnknownLink {
                    name: name.to_string(),
                    known: known(),
                })
            }
        };
        check(base)?;
        let mut joints: Vec<ChainJoint> = Vec::new();
        let mut chain_links = vec![ChainLink {
            name: base.to_string(),
            after: 0,
            joint: None,
            offset: Isometry3::identity(),
        }];
        let mut tip_offset = Isometry3::identity();
        for (t, tip) in tips.iter().enumerate() {
            check(tip)?;
            // Walk up from the tip to the base.
            let mut path = Vec::new();
            let mut at = *tip;
            while at != base {
                let Some(j) = by_child.get(at) else {
                    return Err(ModelError::NotBelow {
                        base: base.to_string(),
                        tip: tip.to_string(),
                    });
                };
                path.push(*j);
                if path.len() > robot.joints.len() {
                    return Err(ModelError::Cycle(at.to_string()));
                }
                at = j.parent.link.as_str();
            }
            path.reverse();
            // Down the path: joints and links met on an earlier path are shared.
            let mut pending = Isometry3::identity();
            let mut last: Option<usize> = None;
            let mut depth = 0;
            for j in path {
                let origin = pending * pose(&j.origin);
                let seen = chain_links.iter().position(|l| l.name == j.child.link);
                let kind = match j.joint_type {
                    urdf_rs::JointType::Fixed => {
                        pending = origin;
                        if seen.is_none() {
                            chain_links.push(ChainLink {
                                name: j.child.link.clone(),
                                after: depth,
                                joint: last,
                                offset: pending,
                            });
                        }
                        continue;
                    }
                    urdf_rs::JointType::Revolute => JointKind::Revolute,
                    urdf_rs::JointType::Continuous => JointKind::Continuous,
                    urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                    ref other => {
                        return Err(ModelError::Unsupported {
                            joint: j.name.clone(),
                            kind: format!("{other:?}").to_lowercase(),
                        });
                    }
                };
                pending = Isometry3::identity();
                depth += 1;
                if let Some(i) = joints.iter().position(|k| k.name == j.name) {
                    last = Some(i);
                    continue;
                }
                let a = Vector3::from(j.axis.xyz.0);
                let axis = Unit::try_new(a, 1e-12).unwrap_or(Vector3::x_axis());
                let (lower, upper) = match kind {
                    JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                    _ => (j.limit.lower, j.limit.upper),
                };
                let velocity = if j.limit.velocity > 0.0 {
                    j.limit.velocity
                } else {
                    f64::INFINITY
                };
                joints.push(ChainJoint {
                    name: j.name.clone(),
                    kind,
                    origin,
                    axis,
                    lower,
                    upper,
                    velocity,
                    parent: last,
                });
                last = Some(joints.len() - 1);
                if seen.is_none() {
                    chain_links.push(ChainLink {
                        name: j.child.link.clone(),
                        after: depth,
                        joint: last,
                        offset: Isometry3::identity(),
                    });
                }
            }
            if t == 0 {
                tip_offset = pending;
            }
        }
        let n = joints.len();
        let mut bodies = Vec::new();
        for (k, l) in chain_links.iter().enumerate() {
            if let Some(link) = robot.links.iter().find(|u| u.name == l.name) {
                let (found, _meshes) =
                    super::collision::link_bodies(link).map_err(ModelError::Urdf)?;
                bodies.extend(found.into_iter().map(|b| (k, b)));
            }
        }
        Ok(Self {
            base: base.to_string(),
            tip: tips[0].to_string(),
            joints,
            tip_offset,
            links: chain_links,
            bodies,
            origins: vec![Vector3::zeros(); n],
            axes: vec![Vector3::zeros(); n],
            moved: vec![Isometry3::identity(); n + 1],
        })
    }

    /// The index of the tip link in [`Chain::links`].
    pub fn tip_link(&self) -> usize {
        self.links
            .iter()
            .position(|l| l.name == self.tip)
            .unwrap_or(self.links.len().saturating_sub(1))
    }

    /// Number of actuated joints.
    pub fn dofs(&self) -> usize {
        self.joints.len()
    }

    /// The chain as the language checker sees it: the joint set `joints` (the
    /// chain's joints in order) and the frames of its base and tip links.
    pub fn schema(&self) -> Schema {
        let dofs = self.dofs();
        let names = self.joints.iter().map(|j| j.name.clone()).collect();
        let mut entries = vec![(Self::JOINT_SET.to_string(), Entry::Joints(names))];
        for name in self.frame_names() {
            entries.push((name.to_string(), Entry::Frame { dofs }));
        }
        let bodies = self
            .frame_names()
            .filter_map(|name| {
                let count = self.link_bodies(name).count();
                (count > 0).then(|| (name.to_string(), count))
            })
            .collect();
        let self_pairs = self
            .self_pairs()
            .into_iter()
            .map(|(a, b)| (self.links[a].name.clone(), self.links[b].name.clone()))
            .collect();
        Schema {
            entries,
            bodies,
            self_pairs,
            ..Schema::default()
        }
    }

    /// The collision bodies of the link registered as `frame` (a link name, or
    /// [`Chain::TIP`] for the tip's).
    pub fn link_bodies<'a>(
        &'a self,
        frame: &'a str,
    ) -> impl Iterator<Item = crate::geometry::Body> + 'a {
        let k = self
            .links
            .iter()
            .position(|l| l.name == frame)
            .or((frame == Self::TIP).then_some(self.tip_link()));
        self.bodies
            .iter()
            .filter(move |(link, _)| Some(*link) == k)
            .map(|(_, b)| *b)
    }

    /// The pairs of links whose bodies may touch, as indices into
    /// [`Chain::links`] (lower first): both carry collision bodies, and they
    /// are not adjacent. Two links are adjacent when the same actuated joint
    /// moves them last (links joined by fixed joints) or when one's joint is
    /// the parent of the other's (the links either side of a joint, whose
    /// bodies meet at its axis). Links of different branches of a tree (two
    /// arms) are never adjacent, except the first links of the branches with
    /// the base they share.
    pub fn self_pairs(&self) -> Vec<(usize, usize)> {
        let parent = |joint: Option<usize>| joint.and_then(|j| self.joints[j].parent);
        let adjacent = |a: &ChainLink, b: &ChainLink| {
            a.joint == b.joint
                || (b.joint.is_some() && parent(b.joint) == a.joint)
                || (a.joint.is_some() && parent(a.joint) == b.joint)
        };
        let has_bodies = |k: usize| self.bodies.iter().any(|(link, _)| *link == k);
        let mut pairs = Vec::new();
        for (i, a) in self
            .links
            .iter()
            .enumerate()
            .filter(|(i, _)| has_bodies(*i))
        {
            for (j, b) in self.links.iter().enumerate().skip(i + 1) {
                if has_bodies(j) && !adjacent(a, b) {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    /// The name under which the tip is registered besides its link name.
    pub const TIP: &'static str = "tip";

    /// The frames a chain registers: every link from the base to the tip under
    /// its URDF name, then the tip again as [`Chain::TIP`] (unless a link is
    /// called so).
    pub fn frame_names(&self) -> impl Iterator<Item = &str> {
        let alias = (!self.links.iter().any(|l| l.name == Self::TIP)).then_some(Self::TIP);
        self.links.iter().map(|l| l.name.as_str()).chain(alias)
    }

    /// The registry name of a URDF chain's joint set.
    pub const JOINT_SET: &'static str = "joints";

    /// A joint state with the chain's names and limits, at zero.
    pub fn joint_state(&self) -> Result<JointState, StateError> {
        let mut js = JointState::new(self.joints.iter().map(|j| j.name.clone()));
        for (i, j) in self.joints.iter().enumerate() {
            js.set_limits(i, j.lower, j.upper, j.velocity)?;
        }
        Ok(js)
    }

    /// The tip pose at `q` (missing entries count as 0).
    pub fn pose(&mut self, q: &[f64]) -> Isometry3<f64> {
        self.walk(q)
    }

    /// Moves the chain to joint positions `q` (missing entries count as 0), for
    /// [`Chain::write_link`]. Allocates nothing.
    pub fn move_to(&mut self, q: &[f64]) {
        self.walk(q);
    }

    fn walk(&mut self, q: &[f64]) -> Isometry3<f64> {
        self.moved[0] = Isometry3::identity();
        for (i, j) in self.joints.iter().enumerate() {
            let t = self.moved[j.parent.map_or(0, |p| p + 1)] * j.origin;
            self.origins[i] = t.translation.vector;
            self.axes[i] = t.rotation * j.axis.into_inner();
            let qi = q.get(i).copied().unwrap_or(0.0);
            self.moved[i + 1] = t * match j.kind {
                JointKind::Prismatic => Isometry3::from_parts(
                    Translation3::from(j.axis.into_inner() * qi),
                    UnitQuaternion::identity(),
                ),
                _ => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&j.axis, qi),
                ),
            };
        }
        let tip = &self.links[self.tip_link()];
        self.moved[tip.joint.map_or(0, |j| j + 1)] * tip.offset
    }

    /// Writes link `k`'s pose, Jacobian and twist at the joint positions of the
    /// last [`Chain::move_to`] and velocities `qd` into `frame`. Columns of
    /// joints that do not move the link are zero; columns past the chain's
    /// joints are left untouched. Allocates nothing; `k` past the links is ignored.
    pub fn write_link(&self, k: usize, qd: &[f64], frame: &mut Frame) {
        let Some(link) = self.links.get(k) else {
            return;
        };
        let pose = self.moved[link.joint.map_or(0, |j| j + 1)] * link.offset;
        frame.pose = pose;
        self.write_jacobian(link.joint, pose.translation.vector, qd, frame);
    }

    /// The Jacobian columns of `joint` and its ancestors at point `p`, zeros
    /// for the other joints, and the twist `J qd`.
    fn write_jacobian(&self, joint: Option<usize>, p: Vector3<f64>, qd: &[f64], frame: &mut Frame) {
        frame.linear_velocity = Vector3::zeros();
        frame.angular_velocity = Vector3::zeros();
        let cols = frame.jacobian.ncols().min(self.joints.len());
        for i in 0..cols {
            for r in 0..6 {
                frame.jacobian[(r, i)] = 0.0;
            }
        }
        let mut at = joint;
        while let Some(i) = at {
            at = self.joints[i].parent;
            if i >= cols {
                continue;
            }
            let z = self.axes[i];
            let (v, w) = match self.joints[i].kind {
                JointKind::Prismatic => (z, Vector3::zeros()),
                _ => (z.cross(&(p - self.origins[i])), z),
            };
            for r in 0..3 {
                frame.jacobian[(r, i)] = v[r];
                frame.jacobian[(3 + r, i)] = w[r];
            }
            let rate = qd.get(i).copied().unwrap_or(0.0);
            frame.linear_velocity += v * rate;
            frame.angular_velocity += w * rate;
        }
    }

    /// Writes the tip pose, Jacobian and twist `J qd` at joint positions `q` and
    /// velocities `qd` (missing entries count as 0) into `frame`, whose Jacobian
    /// should have one column per joint (extra columns are left untouched).
    /// Allocates nothing.
    pub fn update(&mut self, q: &[f64], qd: &[f64], frame: &mut Frame) {
        let tip = self.walk(q);
        frame.pose = tip;
        let joint = self.links[self.tip_link()].joint;
        self.write_jacobian(joint, tip.translation.vector, qd, frame);
    }
}
