//! Regions of the floor plane: the shapes a mission file uses for floor patches, for the places
//! a score counts robots in, and for placement. Every test is on a robot centre or a sensor point
//! in 2-D; whether a region's boundary belongs to it is part of its definition, because the
//! reference's loop functions differ on it from mission to mission.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Whether the points of a region's boundary belong to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    /// The boundary belongs to the region (`<=`).
    #[default]
    Included,
    /// It does not (`<`).
    Excluded,
}

impl Boundary {
    /// `a <= b` or `a < b`.
    #[inline]
    fn within(self, a: f64, b: f64) -> bool {
        match self {
            Boundary::Included => a <= b,
            Boundary::Excluded => a < b,
        }
    }
}

/// A region of the plane, m (angles in degrees, counter-clockwise).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Region {
    /// Points within `radius` of `centre`.
    Circle {
        /// Centre.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
        /// Whether distance = radius counts.
        #[serde(default)]
        boundary: Boundary,
    },
    /// Points whose distance from `centre` lies between `inner` and `outer`.
    Annulus {
        /// Centre.
        centre: [f64; 2],
        /// Smallest distance.
        inner: f64,
        /// Largest distance.
        outer: f64,
        /// Whether the two circles count.
        #[serde(default)]
        boundary: Boundary,
    },
    /// An axis-aligned rectangle, `min <= p <= max` component-wise.
    Rectangle {
        /// Lower-left corner.
        min: [f64; 2],
        /// Upper-right corner.
        max: [f64; 2],
        /// Whether the edges count.
        #[serde(default)]
        boundary: Boundary,
    },
    /// A rectangle of `size` centred on `centre`, turned by `angle_deg`.
    RotatedRectangle {
        /// Centre.
        centre: [f64; 2],
        /// Side lengths before the rotation (along x, along y).
        size: [f64; 2],
        /// Rotation, degrees counter-clockwise.
        angle_deg: f64,
        /// Whether the edges count.
        #[serde(default)]
        boundary: Boundary,
    },
    /// A simple polygon (even-odd rule; a point exactly on an edge may fall either way).
    Polygon {
        /// Vertices in order (at least three).
        vertices: Vec<[f64; 2]>,
    },
    /// The side of the line through `point` that `normal` points to: `(p - point) . normal > 0`.
    HalfPlane {
        /// A point of the line.
        point: [f64; 2],
        /// The direction the region lies in (need not be unit length).
        normal: [f64; 2],
        /// Whether the line counts.
        #[serde(default)]
        boundary: Boundary,
    },
}

pub(crate) fn v(a: [f64; 2]) -> DVec2 {
    DVec2::new(a[0], a[1])
}

fn scaled(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

impl Region {
    /// The region with every length multiplied by `s` about the origin (angles and normals kept).
    pub fn scaled(&self, s: f64) -> Region {
        match self {
            Region::Circle {
                centre,
                radius,
                boundary,
            } => Region::Circle {
                centre: scaled(*centre, s),
                radius: radius * s,
                boundary: *boundary,
            },
            Region::Annulus {
                centre,
                inner,
                outer,
                boundary,
            } => Region::Annulus {
                centre: scaled(*centre, s),
                inner: inner * s,
                outer: outer * s,
                boundary: *boundary,
            },
            Region::Rectangle { min, max, boundary } => Region::Rectangle {
                min: scaled(*min, s),
                max: scaled(*max, s),
                boundary: *boundary,
            },
            Region::RotatedRectangle {
                centre,
                size,
                angle_deg,
                boundary,
            } => Region::RotatedRectangle {
                centre: scaled(*centre, s),
                size: scaled(*size, s),
                angle_deg: *angle_deg,
                boundary: *boundary,
            },
            Region::Polygon { vertices } => Region::Polygon {
                vertices: vertices.iter().map(|p| scaled(*p, s)).collect(),
            },
            Region::HalfPlane {
                point,
                normal,
                boundary,
            } => Region::HalfPlane {
                point: scaled(*point, s),
                normal: *normal,
                boundary: *boundary,
            },
        }
    }

    /// Checks the shape's numbers; the error names the field.
    pub fn check(&self) -> Result<(), String> {
        let finite = |name: &str, xs: &[f64]| {
            if xs.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(format!("`{name}` must be finite numbers"))
            }
        };
        match self {
            Region::Circle { centre, radius, .. } => {
                finite("centre", centre)?;
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(format!("`radius` = {radius} must be > 0"));
                }
            }
            Region::Annulus {
                centre,
                inner,
                outer,
                ..
            } => {
                finite("centre", centre)?;
                if !(inner.is_finite() && outer.is_finite() && 0.0 <= *inner && inner < outer) {
                    return Err(format!(
                        "`inner` = {inner} and `outer` = {outer} must satisfy 0 <= inner < outer"
                    ));
                }
            }
            Region::Rectangle { min, max, .. } => {
                finite("min", min)?;
                finite("max", max)?;
                if !(min[0] < max[0] && min[1] < max[1]) {
                    return Err(format!(
                        "`min` = {min:?} must be below and left of `max` = {max:?}"
                    ));
                }
            }
            Region::RotatedRectangle {
                centre,
                size,
                angle_deg,
                ..
            } => {
                finite("centre", centre)?;
                finite("angle_deg", &[*angle_deg])?;
                if !(size.iter().all(|x| x.is_finite() && *x > 0.0)) {
                    return Err(format!("`size` = {size:?} must be two lengths > 0"));
                }
            }
            Region::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return Err(format!(
                        "`vertices` has {} points; a polygon needs at least 3",
                        vertices.len()
                    ));
                }
                for p in vertices {
                    finite("vertices", p)?;
                }
            }
            Region::HalfPlane { point, normal, .. } => {
                finite("point", point)?;
                finite("normal", normal)?;
                if normal[0] == 0.0 && normal[1] == 0.0 {
                    return Err("`normal` must not be [0, 0]".into());
                }
            }
        }
        Ok(())
    }

    /// Whether `p` lies in the region.
    #[inline]
    pub fn contains(&self, p: DVec2) -> bool {
        match self {
            Region::Circle {
                centre,
                radius,
                boundary,
            } => boundary.within((p - v(*centre)).length_squared(), radius * radius),
            Region::Annulus {
                centre,
                inner,
                outer,
                boundary,
            } => {
                let d = (p - v(*centre)).length();
                boundary.within(*inner, d) && boundary.within(d, *outer)
            }
            Region::Rectangle { min, max, boundary } => {
                boundary.within(min[0], p.x)
                    && boundary.within(p.x, max[0])
                    && boundary.within(min[1], p.y)
                    && boundary.within(p.y, max[1])
            }
            Region::RotatedRectangle {
                centre,
                size,
                angle_deg,
                boundary,
            } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                let q = p - v(*centre);
                let (x, y) = (c * q.x + s * q.y, -s * q.x + c * q.y);
                boundary.within(x.abs(), size[0] / 2.0) && boundary.within(y.abs(), size[1] / 2.0)
            }
            Region::Polygon { vertices } => {
                let mut inside = false;
                let mut j = vertices.len() - 1;
                for i in 0..vertices.len() {
                    let (a, b) = (v(vertices[i]), v(vertices[j]));
                    if (a.y > p.y) != (b.y > p.y)
                        && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x
                    {
                        inside = !inside;
                    }
                    j = i;
                }
                inside
            }
            Region::HalfPlane {
                point,
                normal,
                boundary,
            } => {
                let d = p - v(*point);
                boundary.within(0.0, d.x * normal[0] + d.y * normal[1])
            }
        }
    }

    /// A box that contains the region (`None` for a half-plane, which is unbounded).
    pub fn bounds(&self) -> Option<(DVec2, DVec2)> {
        match self {
            Region::Circle { centre, radius, .. } => {
                Some((v(*centre) - *radius, v(*centre) + *radius))
            }
            Region::Annulus { centre, outer, .. } => {
                Some((v(*centre) - *outer, v(*centre) + *outer))
            }
            Region::Rectangle { min, max, .. } => Some((v(*min), v(*max))),
            Region::RotatedRectangle { centre, size, .. } => {
                let h = 0.5 * (size[0] * size[0] + size[1] * size[1]).sqrt();
                Some((v(*centre) - h, v(*centre) + h))
            }
            Region::Polygon { vertices } => {
                let pts = vertices.iter().map(|p| v(*p));
                let lo = pts.clone().fold(DVec2::splat(f64::INFINITY), DVec2::min);
                let hi = pts.fold(DVec2::splat(f64::NEG_INFINITY), DVec2::max);
                Some((lo, hi))
            }
            Region::HalfPlane { .. } => None,
        }
    }

    /// The region's area, m² (infinite for a half-plane).
    pub fn area(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Region::Circle { radius, .. } => PI * radius * radius,
            Region::Annulus { inner, outer, .. } => PI * (outer * outer - inner * inner),
            Region::Rectangle { min, max, .. } => (max[0] - min[0]) * (max[1] - min[1]),
            Region::RotatedRectangle { size, .. } => size[0] * size[1],
            Region::Polygon { vertices } => {
                let n = vertices.len();
                let twice: f64 = (0..n)
                    .map(|i| {
                        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum();
                twice.abs() / 2.0
            }
            Region::HalfPlane { .. } => f64::INFINITY,
        }
    }
}

/// What a score or a floor asks of a region: whether it holds a point.
pub trait Contains {
    /// Whether `p` lies in the region.
    fn contains(&self, p: DVec2) -> bool;
}

impl Contains for Region {
    #[inline]
    fn contains(&self, p: DVec2) -> bool {
        Region::contains(self, p)
    }
}
