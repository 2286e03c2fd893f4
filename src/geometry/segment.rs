//! Closest points on segments (Ericson, Real-Time Collision Detection, 5.1.2
//! and 5.1.9): a segment `a + t (b - a)`, `t` in `[0, 1]`; a point segment
//! (`a = b`) is allowed everywhere.

use nalgebra::Vector3;

/// Below this squared length (m^2) a segment is a point.
const POINT: f64 = 1e-24;

/// The parameter `t` of the point of segment `a..b` closest to `p`.
pub fn closest_to_point(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 <= POINT {
        return 0.0;
    }
    ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
}

/// Parameters `(s, t)` of the closest points of segments `p1..q1` and `p2..q2`.
/// Parallel segments have a line of closest pairs; the one returned is at the
/// middle of their overlap, so that it moves continuously with them.
pub fn closest_between(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (f64, f64) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    if a <= POINT && e <= POINT {
        return (0.0, 0.0);
    }
    if a <= POINT {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= POINT {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    if denom <= 1e-12 * a * e {
        // Parallel: the middle of the overlap of segment 2 projected on 1.
        let (t0, t1) = ((p2 - p1).dot(&d1) / a, (q2 - p1).dot(&d1) / a);
        let (lo, hi) = (t0.min(t1).max(0.0), t0.max(t1).min(1.0));
        let s = if lo <= hi {
            0.5 * (lo + hi)
        } else if t0.max(t1) < 0.0 {
            0.0
        } else {
            1.0
        };
        let t = closest_to_point(&(p1 + d1 * s), p2, q2);
        return (s, t);
    }
    let mut s = ((b * f - c * e) / denom).clamp(0.0, 1.0);
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Against a brute-force search over both parameters.
    #[test]
    fn closest_pairs_match_a_grid_search() {
        let cases = [
            (
                v(0., 0., 0.),
                v(1., 0., 0.),
                v(0.5, 1., -1.),
                v(0.5, 1., 1.),
            ),
            (v(0., 0., 0.), v(1., 0., 0.), v(2., 1., 0.), v(3., 2., 0.)),
            (v(0., 0., 0.), v(0., 0., 0.), v(-1., 1., 0.), v(1., 1., 0.)),
            (v(0., 0., 0.), v(1., 1., 1.), v(1., 0., 0.), v(0., 1., 0.)),
        ];
        for (p1, q1, p2, q2) in cases {
            let (s, t) = closest_between(&p1, &q1, &p2, &q2);
            let dist = |s: f64, t: f64| ((p1 + (q1 - p1) * s) - (p2 + (q2 - p2) * t)).norm();
            let mut best = f64::INFINITY;
            for i in 0..=400 {
                for j in 0..=400 {
                    best = best.min(dist(i as f64 / 400.0, j as f64 / 400.0));
                }
            }
            assert!(dist(s, t) <= best + 1e-9, "{} > {best}", dist(s, t));
        }
    }

    /// Parallel segments: the pair is at the middle of the overlap.
    #[test]
    fn parallel_segments_meet_at_the_middle_of_their_overlap() {
        let (s, t) = closest_between(
            &v(0., 0., 0.),
            &v(1., 0., 0.),
            &v(0.5, 1., 0.),
            &v(2., 1., 0.),
        );
        assert!(
            (s - 0.75).abs() < 1e-12 && (t - 1.0 / 6.0).abs() < 1e-12,
            "{s} {t}"
        );
    }
}
