//! Several robots in one model: each URDF under a name prefix, mounted at a
//! pose in a shared `world` link. The robots are joined into one tree, so one
//! joint set holds all their joints (the first robot's, then the next's) and
//! one controller drives them: a link's Jacobian has its own robot's columns
//! and zeros in the others'.

use super::chain::{Chain, ModelError, default_tip, root};
use nalgebra::Isometry3;

/// One robot of a joined model.
#[derive(Debug, Clone)]
pub struct Mount {
    /// Put before each of its link and joint names (`left_` makes `link4`
    /// `left_link4`); must make every name of the joined model unique.
    pub prefix: String,
    /// The URDF text.
    pub urdf: String,
    /// Where its root link sits in `world`.
    pub pose: Isometry3<f64>,
    /// Its tip link, without the prefix (`None`: as for a single robot).
    pub tip: Option<String>,
}

/// The root link of a joined model.
pub const WORLD: &str = "world";

impl Chain {
    /// Joins `mounts` under [`WORLD`] and builds the tree to each robot's
    /// tip (prefixed); [`Chain::tip`] is the first robot's.
    pub fn from_mounts(mounts: &[Mount]) -> Result<Self, ModelError> {
        let mut world = urdf_rs::Robot {
            name: WORLD.into(),
            version: None,
            links: vec![urdf_rs::Link {
                name: WORLD.into(),
                inertial: Default::default(),
                visual: Vec::new(),
                collision: Vec::new(),
            }],
            joints: Vec::new(),
            materials: Vec::new(),
        };
        let mut tips = Vec::new();
        for m in mounts {
            let robot =
                urdf_rs::read_from_string(&m.urdf).map_err(|e| ModelError::Urdf(e.to_string()))?;
            let base = root(&robot)?;
            let tip = m
                .tip
                .as_deref()
                .unwrap_or_else(|| default_tip(&robot, base));
            let name = |n: &str| format!("{}{n}", m.prefix);
            tips.push(name(tip));
            let (xyz, (r, p, y)) = (m.pose.translation.vector, m.pose.rotation.euler_angles());
            world.joints.push(urdf_rs::Joint {
                name: name("mount"),
                joint_type: urdf_rs::JointType::Fixed,
                origin: urdf_rs::Pose {
                    xyz: urdf_rs::Vec3([xyz.x, xyz.y, xyz.z]),
                    rpy: urdf_rs::Vec3([r, p, y]),
                },
                parent: urdf_rs::LinkName { link: WORLD.into() },
                child: urdf_rs::LinkName { link: name(base) },
                axis: Default::default(),
                limit: Default::default(),
                calibration: None,
                dynamics: None,
                mimic: None,
                safety_controller: None,
            });
            for mut link in robot.links {
                link.name = name(&link.name);
                world.links.push(link);
            }
            for mut joint in robot.joints {
                joint.name = name(&joint.name);
                joint.parent.link = name(&joint.parent.link);
                joint.child.link = name(&joint.child.link);
                world.joints.push(joint);
            }
        }
        let mut seen = std::collections::HashSet::new();
        let names = world.links.iter().map(|l| &l.name);
        if let Some(twice) = names
            .chain(world.joints.iter().map(|j| &j.name))
            .find(|n| !seen.insert(n.as_str()))
        {
            return Err(ModelError::Urdf(format!(
                "the joined robots both have `{twice}`: give them different prefixes"
            )));
        }
        if tips.is_empty() {
            return Err(ModelError::Urdf("no robot to join".into()));
        }
        let tips: Vec<&str> = tips.iter().map(String::as_str).collect();
        Self::build(&world, WORLD, &tips)
    }
}
