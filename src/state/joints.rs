//! The joint state of one robot: names, positions, velocities and their limits.

use super::error::{Field, Part, StateError};
use nalgebra::DVector;
use std::sync::Arc;

/// Positions (rad or m), velocities (rad/s or m/s) and limits of `n` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    names: Vec<String>,
    /// Joint positions `q`.
    pub position: DVector<f64>,
    /// Joint velocities `dq/dt`.
    pub velocity: DVector<f64>,
    /// Lower position limits (`-inf` for none).
    pub lower: DVector<f64>,
    /// Upper position limits (`+inf` for none).
    pub upper: DVector<f64>,
    /// Velocity limits, symmetric: `|dq/dt| <= velocity_limit` (`+inf` for none).
    pub velocity_limit: DVector<f64>,
}

impl JointState {
    /// Joints with the given names, at zero, without limits.
    pub fn new<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Self {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        let n = names.len();
        Self {
            names,
            position: DVector::zeros(n),
            velocity: DVector::zeros(n),
            lower: DVector::from_element(n, f64::NEG_INFINITY),
            upper: DVector::from_element(n, f64::INFINITY),
            velocity_limit: DVector::from_element(n, f64::INFINITY),
        }
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no joints.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Joint names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Index of the joint called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Sets the position limits of joint `i`.
    pub fn set_limits(
        &mut self,
        i: usize,
        lower: f64,
        upper: f64,
        velocity: f64,
    ) -> Result<(), StateError> {
        if i >= self.len() {
            return Err(StateError::Size {
                what: "joint index".into(),
                expected: self.len(),
                found: i,
            });
        }
        if lower.is_nan() || upper.is_nan() || lower > upper || velocity.is_nan() || velocity < 0.0
        {
            return Err(StateError::BadLimits {
                joint: self.names[i].clone(),
                lower,
                upper,
                velocity,
            });
        }
        self.lower[i] = lower;
        self.upper[i] = upper;
        self.velocity_limit[i] = velocity;
        Ok(())
    }

    /// Checks that the position, velocity and limit vectors have one entry per
    /// joint, positions and velocities are finite and positions lie within the
    /// limits (with `slack` of tolerance). Errors name the joint state `owner`
    /// or the joint at fault by its entry of `names`, one per joint (shared, so
    /// that nothing allocates).
    pub(super) fn check(
        &self,
        owner: &Arc<str>,
        names: &[Arc<str>],
        slack: f64,
    ) -> Result<(), StateError> {
        // `names` has the joints as registered; a joint state replaced in
        // place by one of another size is caught here too.
        let n = names.len();
        let lengths = [
            self.len(),
            self.position.len(),
            self.velocity.len(),
            self.lower.len(),
            self.upper.len(),
            self.velocity_limit.len(),
        ];
        if let Some(&found) = lengths.iter().find(|&&len| len != n) {
            return Err(StateError::Shape {
                part: Part::JointValues,
                name: owner.clone(),
                expected: n,
                found,
            });
        }
        for (i, name) in names.iter().enumerate() {
            let (q, v) = (self.position[i], self.velocity[i]);
            if !q.is_finite() || !v.is_finite() {
                let field = if q.is_finite() {
                    Field::Velocity
                } else {
                    Field::Position
                };
                return Err(StateError::NotFinite {
                    name: name.clone(),
                    field,
                });
            }
            if q < self.lower[i] - slack || q > self.upper[i] + slack {
                return Err(StateError::OutOfRange {
                    name: name.clone(),
                    value: q,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        Ok(())
    }
}
