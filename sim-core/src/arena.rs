//! The arena: the dodecagon of AutoMoDe's experiments (walls), its one light, and the random
//! initial placement of the robots.

use crate::geometry::{WallBox, dir};
use crate::params::BODY_RADIUS_M;
use crate::rng::Rng;
use crate::spatial::WallIndex;
use glam::{DVec2, DVec3};
use std::f64::consts::{PI, TAU};

/// Distance of each wall centre from the origin, m (every AutoMoDe scenario file).
pub const DODECAGON_APOTHEM_M: f64 = 1.231;
/// Length of each wall, m.
pub const WALL_LENGTH_M: f64 = 0.66;
/// Thickness of each wall, m.
pub const WALL_THICKNESS_M: f64 = 0.01;
/// Height of each wall, m.
pub const WALL_HEIGHT_M: f64 = 0.08;
/// Radius of the disc in which robots are placed (`dist_radius`), m.
pub const PLACEMENT_RADIUS_M: f64 = 1.2;
/// Placement attempts per robot before giving up (`CoreLoopFunctions::MoveRobots`).
pub const PLACEMENT_TRIES: u32 = 1000;

/// Distance up to which [`Arena::walls_near`] is complete, m: covers the proximity rays, the
/// physics broad phase and the part of a light's occlusion ray that is low enough to be blocked.
pub const WALL_QUERY_REACH_M: f64 = 0.3;

/// A point light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Position, m (z up).
    pub position: DVec3,
    /// Intensity; 0 means off (ARGoS still needs the light entity for the sensor).
    pub intensity: f64,
}

/// Where the robots are placed at the start of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// The origin-centred disc of this radius, m, drawn as the reference's `CoreLoopFunctions`
    /// draws it (see [`Arena::place_robots`]).
    Disc(f64),
    /// Uniformly in the axis-aligned rectangle `min..max`, m (x then y drawn).
    Rectangle(DVec2, DVec2),
}

/// The static environment of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Arena {
    /// Static walls: the arena's own, then any extra boxes.
    pub walls: Vec<WallBox>,
    /// How many of `walls` (a prefix) enclose the arena (the rest are boxes inside it).
    pub enclosing_walls: usize,
    /// How many of `walls` (a prefix) exist when the robots are placed: boxes that a mission's
    /// loop functions add after placement (SCA's shelter) come after them.
    pub placement_walls: usize,
    /// The light.
    pub light: Light,
    /// Where robots start.
    pub placement: Placement,
    /// Radius of the largest origin-centred disc that no wall enters, m: a robot whose sensing
    /// reach stays inside it needs no wall test.
    pub interior_radius: f64,
    /// Half side of an origin-centred square that contains the whole arena, m.
    pub extent: f64,
    /// Whether the free space is convex (then walls can never occlude a segment between robots).
    pub convex: bool,
    /// Which walls lie near each point, built by [`Arena::index_walls`].
    wall_index: WallIndex,
    /// The tallest wall's height, kept by [`Arena::index_walls`] (`None` before).
    max_wall_height: Option<f64>,
}

impl Arena {
    /// The dodecagon of every AutoMoDe mission, scaled by `scale` (1 = the reference arena;
    /// benchmarks scale it to keep the robot density). Wall thickness and height do not scale.
    pub fn dodecagon(scale: f64) -> Arena {
        let apothem = DODECAGON_APOTHEM_M * scale;
        let walls = (0..12)
            .map(|k| {
                let radial = dir(f64::from(k) * PI / 6.0);
                WallBox {
                    centre: radial * apothem,
                    along: DVec2::new(-radial.y, radial.x),
                    across: radial,
                    half_length: WALL_LENGTH_M * scale / 2.0,
                    half_thickness: WALL_THICKNESS_M / 2.0,
                    height: WALL_HEIGHT_M,
                }
            })
            .collect();
        Arena {
            walls,
            enclosing_walls: 12,
            placement_walls: 12,
            light: Light {
                position: DVec3::new(0.0, -5.0, 0.4),
                intensity: 0.0,
            },
            placement: Placement::Disc(PLACEMENT_RADIUS_M * scale),
            interior_radius: apothem - WALL_THICKNESS_M / 2.0,
            extent: apothem / (PI / 12.0).cos() + WALL_LENGTH_M * scale,
            convex: true,
            wall_index: WallIndex::default(),
            max_wall_height: None,
        }
    }

    /// The arena with one more static box. `at_placement`: whether it exists when the robots are
    /// placed (else it appears just after, and placement ignores it). The box keeps every
    /// shortcut exact: the interior radius shrinks to the box's distance from the origin, the
    /// extent grows to cover it, and the free space is no longer taken to be convex.
    pub fn with_box(mut self, b: WallBox, at_placement: bool) -> Arena {
        let reach = b.centre.length() + b.half_length.hypot(b.half_thickness);
        self.extent = self.extent.max(reach + WALL_QUERY_REACH_M);
        self.interior_radius = self
            .interior_radius
            .min(b.closest_point(DVec2::ZERO).length());
        self.convex = false;
        if at_placement {
            self.walls.insert(self.placement_walls, b);
            self.placement_walls += 1;
        } else {
            self.walls.push(b);
        }
        self
    }

    /// A closed polygon of walls of `thickness` and `height` centred on its edges (vertices in
    /// order, m); `convex` says whether the polygon is convex.
    pub fn polygon(vertices: &[DVec2], thickness: f64, height: f64, convex: bool) -> Arena {
        let n = vertices.len();
        let walls: Vec<WallBox> = (0..n)
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let along = (b - a).normalize();
                WallBox {
                    centre: (a + b) * 0.5,
                    along,
                    across: DVec2::new(-along.y, along.x),
                    // Walls overlap at the corners by half a thickness, closing them.
                    half_length: (b - a).length() / 2.0 + thickness / 2.0,
                    half_thickness: thickness / 2.0,
                    height,
                }
            })
            .collect();
        let interior_radius = walls
            .iter()
            .map(|w| w.closest_point(DVec2::ZERO).length())
            .fold(f64::INFINITY, f64::min);
        let extent = vertices
            .iter()
            .map(|p| p.abs().max_element())
            .fold(0.0, f64::max)
            + thickness
            + WALL_QUERY_REACH_M;
        Arena {
            enclosing_walls: walls.len(),
            placement_walls: walls.len(),
            walls,
            light: Light {
                position: DVec3::new(0.0, -5.0, 0.4),
                intensity: 0.0,
            },
            placement: Placement::Disc(PLACEMENT_RADIUS_M),
            interior_radius,
            extent,
            convex,
            wall_index: WallIndex::default(),
            max_wall_height: None,
        }
    }

    /// Builds the index behind [`Arena::walls_near`]; call it after the last change to `walls`.
    pub fn index_walls(&mut self) {
        self.wall_index = WallIndex::build(&self.walls, self.extent, WALL_QUERY_REACH_M);
        self.max_wall_height = Some(Self::tallest(&self.walls));
    }

    /// The height of the tallest wall (0 without walls), m.
    #[inline]
    pub fn max_wall_height(&self) -> f64 {
        self.max_wall_height
            .unwrap_or_else(|| Self::tallest(&self.walls))
    }

    fn tallest(walls: &[WallBox]) -> f64 {
        walls.iter().map(|w| w.height).fold(0.0, f64::max)
    }

    /// Indices of the walls that may lie within [`WALL_QUERY_REACH_M`] of `p` (every wall within
    /// that distance is listed; a few farther ones may be). Empty until [`Arena::index_walls`].
    #[inline]
    pub fn walls_near(&self, p: DVec2) -> &[u16] {
        self.wall_index.near(p)
    }

    /// Whether a robot body at `p` would overlap a wall.
    pub fn overlaps_wall(&self, p: DVec2) -> bool {
        self.overlaps(p, &self.walls)
    }

    /// Whether a robot body at `p` would overlap a wall that exists at placement.
    pub fn overlaps_placement_wall(&self, p: DVec2) -> bool {
        self.overlaps(p, &self.walls[..self.placement_walls])
    }

    fn overlaps(&self, p: DVec2, walls: &[WallBox]) -> bool {
        p.length() + BODY_RADIUS_M > self.interior_radius
            && walls
                .iter()
                .any(|w| (w.closest_point(p) - p).length() < BODY_RADIUS_M)
    }

    /// Places `n` robots with uniform headings, redrawing any pose that overlaps a wall present
    /// at placement or an already placed robot, as AutoMoDe's loop functions do (up to
    /// [`PLACEMENT_TRIES`] per robot). In a [`Placement::Disc`] the point is drawn as
    /// (b R cos(2 pi a / b), b R sin(2 pi a / b)) with a <= b two uniforms, which is area-uniform;
    /// draw order per try: the two uniforms, then the heading.
    ///
    /// Unlike the reference, robots not yet placed do not sit at their XML pose during the
    /// draws (a tiny bias of the reference that depends on its scenario file).
    pub fn place_robots(&self, n: usize, rng: &mut Rng) -> Result<Vec<(DVec2, f64)>, String> {
        let mut poses: Vec<(DVec2, f64)> = Vec::with_capacity(n);
        for i in 0..n {
            let mut placed = false;
            for _ in 0..PLACEMENT_TRIES {
                let p = match self.placement {
                    Placement::Disc(radius) => {
                        let (mut a, mut b) = (rng.uniform(), rng.uniform());
                        if b < a {
                            std::mem::swap(&mut a, &mut b);
                        }
                        let heading = rng.uniform_range(0.0, TAU);
                        if b == 0.0 {
                            continue;
                        }
                        (dir(TAU * a / b) * (b * radius), heading)
                    }
                    Placement::Rectangle(lo, hi) => {
                        let x = rng.uniform_range(lo.x, hi.x);
                        let y = rng.uniform_range(lo.y, hi.y);
                        (DVec2::new(x, y), rng.uniform_range(0.0, TAU))
                    }
                };
                let free = !self.overlaps_placement_wall(p.0)
                    && poses
                        .iter()
                        .all(|(q, _)| (*q - p.0).length_squared() >= (2.0 * BODY_RADIUS_M).powi(2));
                if free {
                    poses.push(p);
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(format!(
                    "could not place robot {} of {n} without overlap in {PLACEMENT_TRIES} tries; use fewer robots",
                    i + 1
                ));
            }
        }
        Ok(poses)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    #[test]
    fn dodecagon_geometry_matches_the_scenario_files() {
        let a = Arena::dodecagon(1.0);
        assert_eq!(a.walls.len(), 12);
        for w in &a.walls {
            assert!((w.centre.length() - 1.231).abs() < 1e-12);
            assert!((w.half_length - 0.33).abs() < 1e-12);
        }
        // A robot centre must keep r cos(phi - k 30 deg) <= 1.191 m.
        assert!(!a.overlaps_wall(DVec2::new(1.190, 0.0)));
        assert!(a.overlaps_wall(DVec2::new(1.1925, 0.0)));
        // Corners are closed: no gap between neighbouring walls.
        let corner = dir(PI / 12.0) * (1.231 / (PI / 12.0).cos());
        assert!(
            a.walls
                .iter()
                .any(|w| (w.closest_point(corner) - corner).length() < 1e-3)
        );
    }

    #[test]
    fn placement_is_uniform_and_overlap_free() {
        let a = Arena::dodecagon(1.0);
        let mut rng = Rng::stream(3, Stream::Placement, 0);
        let mut inner = 0;
        let total = 200 * 20;
        for _ in 0..200 {
            let poses = a.place_robots(20, &mut rng).unwrap();
            for (i, (p, _)) in poses.iter().enumerate() {
                assert!(p.length() <= 1.2 && !a.overlaps_wall(*p));
                for (q, _) in &poses[i + 1..] {
                    assert!((*p - *q).length() >= 0.07);
                }
                if p.length() < 0.6 {
                    inner += 1;
                }
            }
        }
        // Area-uniform: a quarter of the disc area lies within half the radius.
        let frac = inner as f64 / total as f64;
        assert!((frac - 0.25).abs() < 0.03, "{frac}");
    }
}
