//! Sensors: named vectors of values with a kind that fixes their dimension.

use nalgebra::{DVector, Isometry3, Vector3};
use std::fmt;

/// What a sensor measures, and so how many values it has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SensorKind {
    /// Force then torque, `[fx fy fz tx ty tz]` in N and N m (6 values).
    Wrench,
    /// A force in N (3 values).
    Force,
    /// A torque in N m (3 values).
    Torque,
    /// One value.
    Scalar,
    /// A general vector of `k` values.
    Vector(usize),
}

impl SensorKind {
    /// Number of values.
    pub fn dim(self) -> usize {
        match self {
            SensorKind::Wrench => 6,
            SensorKind::Force | SensorKind::Torque => 3,
            SensorKind::Scalar => 1,
            SensorKind::Vector(k) => k,
        }
    }
}

impl fmt::Display for SensorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SensorKind::Wrench => f.write_str("wrench"),
            SensorKind::Force => f.write_str("force"),
            SensorKind::Torque => f.write_str("torque"),
            SensorKind::Scalar => f.write_str("scalar"),
            SensorKind::Vector(k) => write!(f, "vector[{k}]"),
        }
    }
}

/// A sensor's current values.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    kind: SensorKind,
    /// The values, `kind.dim()` of them.
    pub values: DVector<f64>,
}

impl Sensor {
    /// A sensor of `kind` reading zero.
    pub fn new(kind: SensorKind) -> Self {
        Self {
            kind,
            values: DVector::zeros(kind.dim()),
        }
    }

    /// The sensor's kind.
    pub fn kind(&self) -> SensorKind {
        self.kind
    }

    /// Writes into `out` this wrench re-expressed in a frame at `offset` from the
    /// sensor's frame: with `offset = (R, p)`,
    ///
    /// ```text
    /// f' = R' f,   t' = R' (t - p x f)
    /// ```
    ///
    /// (the torque about the new origin, both in the new axes). Both sensors must
    /// be wrenches; nothing is allocated. Values of the wrong size leave `out` as it
    /// is, for the safety check to report.
    pub fn offset_wrench_into(&self, offset: &Isometry3<f64>, out: &mut Sensor) {
        if self.values.len() != 6 || out.values.len() != 6 {
            return;
        }
        let v = &self.values;
        let f = Vector3::new(v[0], v[1], v[2]);
        let t = Vector3::new(v[3], v[4], v[5]);
        let p = offset.translation.vector;
        let inv = offset.rotation.inverse();
        let f2 = inv * f;
        let t2 = inv * (t - p.cross(&f));
        out.values.as_mut_slice()[..3].copy_from_slice(f2.as_slice());
        out.values.as_mut_slice()[3..6].copy_from_slice(t2.as_slice());
    }
}
