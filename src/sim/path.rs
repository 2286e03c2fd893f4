//! Goal paths for simulated runs: where a goal frame is at time `t`.
//!
//! ```text
//! waypoints: p(t) linear between p_k at t_k = k T / (m - 1), held after T
//! circle:    p(t) = c + r (cos(2 pi t / T) u + sin(2 pi t / T) v),   u, v normal to the axis
//! ```
//!
//! The orientation is fixed.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// How a goal moves.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Path {
    /// Through the points in equal times over `duration` seconds, then still.
    Waypoints {
        /// The points, m.
        points: Vec<Vector3<f64>>,
        /// Time to the last point, s.
        duration: f64,
    },
    /// Round a circle once per `period` seconds.
    Circle {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
        /// The circle's axis.
        axis: Unit<Vector3<f64>>,
        /// Seconds per turn.
        period: f64,
    },
}

/// A moving goal: a path and a fixed orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Where it goes.
    pub path: Path,
    /// Its orientation, base coordinates.
    pub orientation: UnitQuaternion<f64>,
}

impl Path {
    /// The position at time `t`, s.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        match self {
            Path::Waypoints { points, duration } => {
                let Some(last) = points.last() else {
                    return Vector3::zeros();
                };
                if points.len() == 1 || duration.is_nan() || *duration <= 0.0 || t >= *duration {
                    return *last;
                }
                let s = (t.max(0.0) / duration) * (points.len() - 1) as f64;
                let k = (s.floor() as usize).min(points.len() - 2);
                points[k] + (points[k + 1] - points[k]) * (s - k as f64)
            }
            Path::Circle {
                center,
                radius,
                axis,
                period,
            } => {
                let helper = if axis.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                let u = axis.cross(&helper).normalize();
                let v = axis.cross(&u);
                let a = 2.0 * std::f64::consts::PI * t / period;
                center + (u * a.cos() + v * a.sin()) * *radius
            }
        }
    }
}

impl Goal {
    /// The goal frame's pose at time `t`.
    pub fn pose(&self, t: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.path.at(t)), self.orientation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_are_reached_in_equal_times_then_held() {
        let p = Path::Waypoints {
            points: vec![Vector3::zeros(), Vector3::x(), Vector3::new(1.0, 1.0, 0.0)],
            duration: 2.0,
        };
        assert_eq!(p.at(0.0), Vector3::zeros());
        assert_eq!(p.at(0.5), Vector3::new(0.5, 0.0, 0.0));
        assert_eq!(p.at(1.5), Vector3::new(1.0, 0.5, 0.0));
        assert_eq!(p.at(5.0), Vector3::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn a_circle_keeps_its_radius_and_period() {
        let c = Vector3::new(0.5, 0.0, 0.3);
        let p = Path::Circle {
            center: c,
            radius: 0.1,
            axis: Unit::new_normalize(Vector3::z()),
            period: 4.0,
        };
        for k in 0..8 {
            let x = p.at(k as f64 * 0.7);
            assert!(((x - c).norm() - 0.1).abs() < 1e-12 && (x.z - 0.3).abs() < 1e-12);
        }
        assert!((p.at(4.0) - p.at(0.0)).norm() < 1e-12);
    }
}
