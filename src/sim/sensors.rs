//! Simulated sensors: a scripted wrench profile and a spring contact with a
//! plane, which together give a wrench sensor's values with no hardware.
//!
//! ```text
//! profile:  w(t) linear between keyframes (t_k, w_k), held before the first and after the last
//! contact:  depth = n'(p0 - p);   f = k depth n  when depth > 0, else 0;   torque 0
//! ```

use nalgebra::{Unit, Vector3, Vector6};

/// A wrench `[f; t]` (N, N m) scripted over time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WrenchProfile {
    /// `(time s, wrench)` keyframes in increasing time.
    pub keys: Vec<(f64, Vector6<f64>)>,
}

impl WrenchProfile {
    /// The wrench at time `t`.
    pub fn at(&self, t: f64) -> Vector6<f64> {
        let Some(first) = self.keys.first() else {
            return Vector6::zeros();
        };
        if t <= first.0 {
            return first.1;
        }
        for w in self.keys.windows(2) {
            let ((t0, a), (t1, b)) = (w[0], w[1]);
            if t <= t1 {
                let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
                return a + (b - a) * s;
            }
        }
        self.keys[self.keys.len() - 1].1
    }
}

/// A spring pushing the tip out of a plane it presses into.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringContact {
    /// A point of the plane, m.
    pub point: Vector3<f64>,
    /// The plane's normal, pointing out of the surface.
    pub normal: Unit<Vector3<f64>>,
    /// Stiffness, N/m.
    pub stiffness: f64,
}

impl SpringContact {
    /// The contact wrench on a tip at `p` (base coordinates).
    pub fn wrench(&self, p: &Vector3<f64>) -> Vector6<f64> {
        let depth = self.normal.dot(&(self.point - p));
        let mut w = Vector6::zeros();
        if depth > 0.0 {
            w.fixed_rows_mut::<3>(0)
                .copy_from(&(self.normal.into_inner() * (self.stiffness * depth)));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_interpolates_and_holds() {
        let p = WrenchProfile {
            keys: vec![
                (1.0, Vector6::zeros()),
                (3.0, Vector6::new(2.0, 0.0, -4.0, 0.0, 0.0, 1.0)),
            ],
        };
        assert_eq!(p.at(0.0), Vector6::zeros());
        assert_eq!(p.at(2.0), Vector6::new(1.0, 0.0, -2.0, 0.0, 0.0, 0.5));
        assert_eq!(p.at(9.0), Vector6::new(2.0, 0.0, -4.0, 0.0, 0.0, 1.0));
        assert_eq!(WrenchProfile::default().at(1.0), Vector6::zeros());
    }

    #[test]
    fn contact_pushes_out_only_when_pressed_in() {
        let c = SpringContact {
            point: Vector3::new(0.0, 0.0, 0.1),
            normal: Unit::new_normalize(Vector3::z()),
            stiffness: 1000.0,
        };
        assert_eq!(c.wrench(&Vector3::new(0.3, 0.0, 0.2)), Vector6::zeros());
        let w = c.wrench(&Vector3::new(0.3, 0.0, 0.09));
        assert!((w[2] - 10.0).abs() < 1e-9 && w[0] == 0.0 && w[5] == 0.0);
    }
}
