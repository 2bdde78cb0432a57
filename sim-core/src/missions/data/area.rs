//! Regions prepared for the simulation's hot path: [`Area`] answers the same containment
//! tests as [`Region::contains`] on the same numbers, with squares and axes worked out once.

use super::region::{Boundary, Contains, Region, v};
use glam::DVec2;

/// The side of an axis-aligned line that an [`Area::AxisHalfPlane`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// x > value.
    AboveX,
    /// x < value.
    BelowX,
    /// y > value.
    AboveY,
    /// y < value.
    BelowY,
}

/// A region prepared for the simulation's hot path (floor reads, per-step counts): the same
/// tests as [`Region::contains`] on the same numbers (so the same answers, bit for bit), with
/// squares, sines and vectors computed once.
#[derive(Debug, Clone, PartialEq)]
pub enum Area {
    /// See [`Region::Circle`]; `r2` is the squared radius.
    Circle(DVec2, f64, bool),
    /// See [`Region::Annulus`].
    Annulus(DVec2, f64, f64, bool),
    /// See [`Region::Rectangle`].
    Rectangle(DVec2, DVec2, bool),
    /// See [`Region::RotatedRectangle`]: centre, (sin, cos), half sizes.
    Rotated(DVec2, (f64, f64), DVec2, bool),
    /// See [`Region::Polygon`] (kept as the region).
    Polygon(Region),
    /// See [`Region::HalfPlane`]: point, normal.
    HalfPlane(DVec2, DVec2, bool),
    /// A [`Region::HalfPlane`] whose normal is a unit axis: `sign * (p[axis] - value) > 0` (or
    /// `>=`). The same answers as the general form: a product by 0 or ±1 is exact, and the
    /// rounded difference has the sign of the exact one.
    AxisHalfPlane(Axis, f64, bool),
}

#[inline(always)]
fn within(inclusive: bool, a: f64, b: f64) -> bool {
    if inclusive { a <= b } else { a < b }
}

impl Region {
    /// The region prepared for the hot path.
    pub fn compile(&self) -> Area {
        let inc = |b: &Boundary| *b == Boundary::Included;
        match self {
            Region::Circle {
                centre,
                radius,
                boundary,
            } => Area::Circle(v(*centre), radius * radius, inc(boundary)),
            Region::Annulus {
                centre,
                inner,
                outer,
                boundary,
            } => Area::Annulus(v(*centre), *inner, *outer, inc(boundary)),
            Region::Rectangle { min, max, boundary } => {
                Area::Rectangle(v(*min), v(*max), inc(boundary))
            }
            Region::RotatedRectangle {
                centre,
                size,
                angle_deg,
                boundary,
            } => Area::Rotated(
                v(*centre),
                angle_deg.to_radians().sin_cos(),
                DVec2::new(size[0] / 2.0, size[1] / 2.0),
                inc(boundary),
            ),
            Region::Polygon { .. } => Area::Polygon(self.clone()),
            Region::HalfPlane {
                point,
                normal,
                boundary,
            } => match *normal {
                [0.0, 1.0] => Area::AxisHalfPlane(Axis::AboveY, point[1], inc(boundary)),
                [0.0, -1.0] => Area::AxisHalfPlane(Axis::BelowY, point[1], inc(boundary)),
                [1.0, 0.0] => Area::AxisHalfPlane(Axis::AboveX, point[0], inc(boundary)),
                [-1.0, 0.0] => Area::AxisHalfPlane(Axis::BelowX, point[0], inc(boundary)),
                _ => Area::HalfPlane(v(*point), v(*normal), inc(boundary)),
            },
        }
    }
}

impl Contains for Area {
    #[inline(always)]
    fn contains(&self, p: DVec2) -> bool {
        match self {
            Area::Circle(c, r2, inc) => within(*inc, (p - *c).length_squared(), *r2),
            Area::Annulus(c, inner, outer, inc) => {
                let d = (p - *c).length();
                within(*inc, *inner, d) && within(*inc, d, *outer)
            }
            Area::Rectangle(lo, hi, inc) => {
                within(*inc, lo.x, p.x)
                    && within(*inc, p.x, hi.x)
                    && within(*inc, lo.y, p.y)
                    && within(*inc, p.y, hi.y)
            }
            Area::Rotated(c, (s, cs), half, inc) => {
                let q = p - *c;
                let (x, y) = (cs * q.x + s * q.y, -s * q.x + cs * q.y);
                within(*inc, x.abs(), half.x) && within(*inc, y.abs(), half.y)
            }
            Area::Polygon(r) => r.contains(p),
            Area::HalfPlane(point, n, inc) => {
                let d = p - *point;
                within(*inc, 0.0, d.x * n.x + d.y * n.y)
            }
            Area::AxisHalfPlane(axis, value, inc) => match axis {
                Axis::AboveX => within(*inc, 0.0, p.x - value),
                Axis::BelowX => within(*inc, p.x - value, 0.0),
                Axis::AboveY => within(*inc, 0.0, p.y - value),
                Axis::BelowY => within(*inc, p.y - value, 0.0),
            },
        }
    }
}
