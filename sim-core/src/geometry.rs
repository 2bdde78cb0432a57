//! Small 2-D geometry kernels with Chipmunk's semantics: segment queries against circles and
//! boxes (a segment that starts inside a shape does not hit it), closest points, angle helpers.

use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Normalises an angle to [-pi, pi).
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let r = rem_tau(a + PI) - PI;
    if r >= PI { r - TAU } else { r }
}

/// `x.rem_euclid(TAU)`, bit for bit, without the `fmod` call for |x| < 2 TAU. `fmod` is exact, and
/// so is `x - TAU` for x in [TAU, 2 TAU) (Sterbenz's lemma; likewise `x + TAU` for x in
/// (-2 TAU, -TAU)), so each branch returns exactly what `rem_euclid` computes.
#[inline]
fn rem_tau(x: f64) -> f64 {
    if (0.0..TAU).contains(&x) {
        x
    } else if x < 0.0 && x > -TAU {
        // fmod returns x itself; rem_euclid then adds TAU.
        x + TAU
    } else if (TAU..2.0 * TAU).contains(&x) {
        x - TAU
    } else if x < -TAU && x > -2.0 * TAU {
        // fmod returns x + TAU (exact, still negative); rem_euclid then adds TAU.
        (x + TAU) + TAU
    } else {
        x.rem_euclid(TAU)
    }
}

/// Unit vector at angle `a`.
#[inline]
pub fn dir(a: f64) -> DVec2 {
    let (s, c) = a.sin_cos();
    DVec2::new(c, s)
}

/// 2-D cross product (z component of a x b).
#[inline]
pub fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Segment `a -> a + d` against the circle (`c`, `r`): the parameter t in [0, 1] where the
/// segment enters the circle, or `None`. Only the entry root counts, so a segment that starts
/// inside the circle does not hit it (Chipmunk's circle segment query).
#[inline]
pub fn segment_circle(a: DVec2, d: DVec2, c: DVec2, r: f64) -> Option<f64> {
    let f = a - c;
    let qa = d.dot(d);
    let qb = 2.0 * f.dot(d);
    let qc = f.dot(f) - r * r;
    let det = qb * qb - 4.0 * qa * qc;
    if det < 0.0 || qa == 0.0 {
        return None;
    }
    let t = (-qb - det.sqrt()) / (2.0 * qa);
    (0.0..=1.0).contains(&t).then_some(t)
}

/// A static box (an arena wall), stored in its local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBox {
    /// Centre of the box, m.
    pub centre: DVec2,
    /// Unit vector along the long side.
    pub along: DVec2,
    /// Unit vector along the short side (the wall's normal).
    pub across: DVec2,
    /// Half of the long side, m.
    pub half_length: f64,
    /// Half of the thickness, m.
    pub half_thickness: f64,
    /// Height, m (for 3-D ray queries).
    pub height: f64,
}

impl WallBox {
    /// Point `p` in the box frame (along, across).
    #[inline]
    fn local(&self, p: DVec2) -> DVec2 {
        let q = p - self.centre;
        DVec2::new(q.dot(self.along), q.dot(self.across))
    }

    /// Closest point of the box (its area) to `p`.
    #[inline]
    pub fn closest_point(&self, p: DVec2) -> DVec2 {
        let l = self.local(p);
        let a = l.x.clamp(-self.half_length, self.half_length);
        let b = l.y.clamp(-self.half_thickness, self.half_thickness);
        self.centre + self.along * a + self.across * b
    }

    /// For `p` inside the box: the outward normal of the face nearest to it and the distance to
    /// that face (ties go to the long faces).
    pub fn nearest_face(&self, p: DVec2) -> (DVec2, f64) {
        let l = self.local(p);
        let to_long = self.half_thickness - l.y.abs();
        let to_short = self.half_length - l.x.abs();
        if to_long <= to_short {
            let sign = if l.y >= 0.0 { 1.0 } else { -1.0 };
            (self.across * sign, to_long.max(0.0))
        } else {
            let sign = if l.x >= 0.0 { 1.0 } else { -1.0 };
            (self.along * sign, to_short.max(0.0))
        }
    }

    /// Distance from `p` to the box's centre line segment (cheap pre-test).
    #[inline]
    pub fn distance_to_axis(&self, p: DVec2) -> f64 {
        let l = self.local(p);
        let a = l.x.clamp(-self.half_length, self.half_length);
        DVec2::new(l.x - a, l.y).length()
    }

    /// Segment `a -> a + d` against the box: entry parameter t in [0, 1], or `None`. Faces whose
    /// plane the start point lies behind are skipped, as in Chipmunk's polygon query, so a segment
    /// that starts inside the box does not hit it.
    pub fn segment_entry(&self, a: DVec2, d: DVec2) -> Option<f64> {
        let q = a - self.centre;
        // Separating axis: both ends beyond the same face plane means no hit (cheap, and true for
        // most rays near a wall). The thin axis first, before the rest is computed: every test
        // that returns `None` is pure, so their order cannot change the result.
        let (sy, vy) = (q.dot(self.across), d.dot(self.across));
        let (ey, end_y) = (self.half_thickness, sy + vy);
        if (sy > ey && end_y > ey) || (sy < -ey && end_y < -ey) {
            return None;
        }
        let s = DVec2::new(q.dot(self.along), sy);
        let v = DVec2::new(d.dot(self.along), vy);
        let ext = [self.half_length, self.half_thickness];
        let (sa, va) = ([s.x, s.y], [v.x, v.y]);
        let inside = sa[0].abs() <= ext[0] && sa[1].abs() <= ext[1];
        if inside {
            return None;
        }
        let end_x = s.x + v.x;
        if (s.x > ext[0] && end_x > ext[0]) || (s.x < -ext[0] && end_x < -ext[0]) {
            return None;
        }
        let mut t_enter = 0.0f64;
        let mut t_exit = 1.0f64;
        for k in 0..2 {
            if va[k] == 0.0 {
                if sa[k].abs() > ext[k] {
                    return None;
                }
                continue;
            }
            let t1 = (-ext[k] - sa[k]) / va[k];
            let t2 = (ext[k] - sa[k]) / va[k];
            let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
            t_enter = t_enter.max(lo);
            t_exit = t_exit.min(hi);
            if t_enter > t_exit {
                return None;
            }
        }
        Some(t_enter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_query_ignores_a_start_inside() {
        let c = DVec2::new(1.0, 0.0);
        let t = segment_circle(DVec2::ZERO, DVec2::new(2.0, 0.0), c, 0.5).unwrap();
        assert!((t - 0.25).abs() < 1e-12);
        assert_eq!(
            segment_circle(DVec2::new(0.9, 0.0), DVec2::new(2.0, 0.0), c, 0.5),
            None
        );
        assert_eq!(
            segment_circle(DVec2::ZERO, DVec2::new(0.4, 0.0), c, 0.5),
            None
        );
        assert_eq!(
            segment_circle(DVec2::ZERO, DVec2::new(0.0, 2.0), c, 0.5),
            None
        );
    }

    #[test]
    fn box_query_and_closest_point() {
        let w = WallBox {
            centre: DVec2::new(1.0, 0.0),
            along: DVec2::new(0.0, 1.0),
            across: DVec2::new(1.0, 0.0),
            half_length: 0.33,
            half_thickness: 0.005,
            height: 0.08,
        };
        let t = w.segment_entry(DVec2::ZERO, DVec2::new(2.0, 0.0)).unwrap();
        assert!((t - 0.4975).abs() < 1e-12);
        assert_eq!(
            w.segment_entry(DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.0)),
            None
        );
        assert_eq!(
            w.segment_entry(DVec2::new(0.0, 0.5), DVec2::new(2.0, 0.0)),
            None
        );
        let q = w.closest_point(DVec2::new(0.9, 0.1));
        assert!((q - DVec2::new(0.995, 0.1)).length() < 1e-12);
        assert!(
            (w.distance_to_axis(DVec2::new(0.9, 0.5)) - (0.01f64 + 0.17 * 0.17).sqrt()).abs()
                < 1e-12
        );
    }

    /// The box query as first written: every test in the order of the axes.
    fn segment_entry_in_axis_order(w: &WallBox, a: DVec2, d: DVec2) -> Option<f64> {
        let s = w.local(a);
        let v = DVec2::new(d.dot(w.along), d.dot(w.across));
        let ext = [w.half_length, w.half_thickness];
        let (sa, va) = ([s.x, s.y], [v.x, v.y]);
        if sa[0].abs() <= ext[0] && sa[1].abs() <= ext[1] {
            return None;
        }
        for k in 0..2 {
            let e = sa[k] + va[k];
            if (sa[k] > ext[k] && e > ext[k]) || (sa[k] < -ext[k] && e < -ext[k]) {
                return None;
            }
        }
        let (mut t_enter, mut t_exit) = (0.0f64, 1.0f64);
        for k in 0..2 {
            if va[k] == 0.0 {
                if sa[k].abs() > ext[k] {
                    return None;
                }
                continue;
            }
            let t1 = (-ext[k] - sa[k]) / va[k];
            let t2 = (ext[k] - sa[k]) / va[k];
            let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
            t_enter = t_enter.max(lo);
            t_exit = t_exit.min(hi);
            if t_enter > t_exit {
                return None;
            }
        }
        Some(t_enter)
    }

    #[test]
    fn box_query_is_the_axis_order_one_bit_for_bit() {
        let arena = crate::arena::Arena::dodecagon(1.0);
        let mut s = 11u64;
        let mut next = || {
            s = crate::rng::mix64(s);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..100_000 {
            let a = DVec2::new(next(), next()) * 1.3;
            let d = DVec2::new(next(), next()) * if next() > 0.0 { 0.1 } else { 2.0 };
            for w in &arena.walls {
                assert_eq!(
                    w.segment_entry(a, d).map(f64::to_bits),
                    segment_entry_in_axis_order(w, a, d).map(f64::to_bits),
                    "{a} {d}"
                );
            }
        }
    }

    #[test]
    fn rem_tau_matches_rem_euclid_bit_for_bit() {
        let mut s = 7u64;
        let check = |x: f64| {
            assert_eq!(rem_tau(x).to_bits(), x.rem_euclid(TAU).to_bits(), "{x:e}");
        };
        for x in [
            0.0,
            -0.0,
            TAU,
            -TAU,
            2.0 * TAU,
            -2.0 * TAU,
            PI,
            -PI,
            1e-300,
            -1e-300,
        ] {
            for k in -4..=4i64 {
                let mut y = x;
                for _ in 0..k.abs() {
                    y = if k > 0 { y.next_up() } else { y.next_down() };
                }
                check(y);
            }
        }
        for _ in 0..200_000 {
            s = crate::rng::mix64(s);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            check((u - 0.5) * 5.0 * TAU);
        }
        check(f64::NAN);
        check(f64::INFINITY);
        check(1e300);
    }

    #[test]
    fn wrap_pi_is_in_range() {
        for k in -20..20 {
            let a = wrap_pi(k as f64 * 0.7);
            assert!((-PI..PI).contains(&a));
        }
        assert_eq!(wrap_pi(PI), -PI);
    }
}
