//! The floor of a mission file prepared for the ground sensors, which read it three times per
//! robot and step: a uniform grid over the arena lists, per cell, the patches whose (padded)
//! bounds meet the cell, in file order. A read tests only those, so most reads (a cell that no
//! patch touches) cost one index computation. The answer is the first patch in file order that
//! contains the point, exactly as testing every patch: the lists only leave out patches that
//! cannot contain any point of the cell.

use super::area::Area;
use super::region::{Contains, Region};
use glam::DVec2;

/// Side of a cell, m (at arena scale 1; it scales with the arena).
const CELL_M: f64 = 0.05;
/// The length of a cell that one patch covers wholly.
const FULL: u32 = u32::MAX;
/// 1.5 x 2^52: adding it to a real of magnitude below 2^31 leaves the nearest integer in the
/// low bits of the sum.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Padding of every patch's bounds, m: far above any rounding in the containment tests, so a
/// point a test could count as inside is always in a listed cell.
const PAD_M: f64 = 1e-6;

/// A mission file's floor, ready for reads.
#[derive(Debug, Clone)]
pub struct Floor {
    patches: Vec<(Area, f64)>,
    default_grey: f64,
    origin: DVec2,
    inv_cell: f64,
    side: usize,
    side_f: f64,
    /// Per cell: start and length in `lists`; a length of [`FULL`] means the cell lies wholly
    /// inside patch `start`, the first patch that meets it.
    cells: Vec<(u32, u32)>,
    lists: Vec<u16>,
}

impl Floor {
    /// The floor of `patches` (regions already scaled, in file order, with their grey) over
    /// the square of half side `extent` about the origin.
    pub fn new(patches: &[(Region, f64)], default_grey: f64, extent: f64, scale: f64) -> Floor {
        let cell = CELL_M * scale;
        let side = ((2.0 * extent / cell).ceil() as usize).clamp(1, 4096);
        let origin = DVec2::splat(-extent);
        let mut cells = Vec::with_capacity(side * side);
        let mut lists = Vec::new();
        for j in 0..side {
            for i in 0..side {
                let lo = origin + DVec2::new(i as f64, j as f64) * cell;
                let hi = lo + DVec2::splat(cell);
                let start = lists.len() as u32;
                for (k, (region, _)) in patches.iter().enumerate() {
                    if may_meet(region, lo, hi) {
                        lists.push(k as u16);
                    }
                }
                let first = lists.get(start as usize).copied();
                match first {
                    Some(k) if covers(&patches[usize::from(k)].0, lo, hi) => {
                        lists.truncate(start as usize);
                        cells.push((u32::from(k), FULL));
                    }
                    _ => cells.push((start, lists.len() as u32 - start)),
                }
            }
        }
        Floor {
            patches: patches.iter().map(|(r, g)| (r.compile(), *g)).collect(),
            default_grey,
            origin,
            inv_cell: 1.0 / cell,
            side,
            side_f: side as f64,
            cells,
            lists,
        }
    }

    /// The grey level at `p`: the first patch (in file order) that contains it, else the
    /// default. Small enough to inline into the ground sensors: a cell no patch meets answers
    /// at once, the others (and points beyond the grid) call out.
    #[inline(always)]
    pub fn grey(&self, p: DVec2) -> f64 {
        let q = (p - self.origin) * self.inv_cell;
        // Range-checked as reals first (NaN fails and takes the slow path), then the cell
        // index by rounding q - 1/2 with ROUNDER: the floor of q except when q is a whole
        // number, a point on the border of two closed cells, whose lists both hold every patch
        // that can contain it. (f64::floor is a library call on baseline x86-64, and Rust's
        // saturating conversions cost more than the rest of the read.)
        let n = self.side_f;
        if q.x >= 0.0 && q.y >= 0.0 && q.x < n && q.y < n {
            let i = ((q.x - 0.5) + ROUNDER).to_bits() as u32 as usize;
            let j = ((q.y - 0.5) + ROUNDER).to_bits() as u32 as usize;
            let (start, len) = self.cells[j * self.side + i];
            if len == 0 {
                return self.default_grey;
            }
            if len == FULL {
                return self.patches[start as usize].1;
            }
            return self.first_of(start as usize, len as usize, p);
        }
        self.beyond_the_grid(p)
    }

    /// The first listed patch of a cell that contains `p`.
    #[inline(never)]
    fn first_of(&self, start: usize, len: usize, p: DVec2) -> f64 {
        for &k in &self.lists[start..start + len] {
            let (area, grey) = &self.patches[usize::from(k)];
            if area.contains(p) {
                return *grey;
            }
        }
        self.default_grey
    }

    /// Every patch in order (a point beyond the walls).
    #[cold]
    #[inline(never)]
    fn beyond_the_grid(&self, p: DVec2) -> f64 {
        for (area, grey) in &self.patches {
            if area.contains(p) {
                return *grey;
            }
        }
        self.default_grey
    }
}

/// Whether `region` surely contains every point of the box `lo..hi`, with a margin far above
/// rounding (convex shapes only: their corners inside means the box inside).
fn covers(region: &Region, lo: DVec2, hi: DVec2) -> bool {
    let (lo, hi) = (lo - PAD_M, hi + PAD_M);
    let corners = [lo, hi, DVec2::new(lo.x, hi.y), DVec2::new(hi.x, lo.y)];
    match region {
        Region::Circle { centre, radius, .. } => {
            let c = DVec2::new(centre[0], centre[1]);
            corners.iter().all(|q| (*q - c).length() < radius - PAD_M)
        }
        Region::Rectangle { min, max, .. } => {
            lo.x > min[0] + PAD_M
                && lo.y > min[1] + PAD_M
                && hi.x < max[0] - PAD_M
                && hi.y < max[1] - PAD_M
        }
        Region::HalfPlane { point, normal, .. } => {
            let (p, n) = (
                DVec2::new(point[0], point[1]),
                DVec2::new(normal[0], normal[1]),
            );
            corners.iter().all(|q| (*q - p).dot(n) > PAD_M * n.length())
        }
        _ => false,
    }
}

/// Whether `region` may contain a point of the box `lo..hi` (false only when it cannot).
fn may_meet(region: &Region, lo: DVec2, hi: DVec2) -> bool {
    match region {
        Region::HalfPlane { point, normal, .. } => {
            // The box meets the closed half-plane unless every corner is clearly outside.
            let n = DVec2::new(normal[0], normal[1]);
            let p = DVec2::new(point[0], point[1]);
            let best = [lo, hi, DVec2::new(lo.x, hi.y), DVec2::new(hi.x, lo.y)]
                .iter()
                .map(|c| (*c - p).dot(n))
                .fold(f64::NEG_INFINITY, f64::max);
            best >= -PAD_M * n.length().max(1.0)
        }
        _ => match region.bounds() {
            Some((a, b)) => {
                a.x - PAD_M <= hi.x
                    && b.x + PAD_M >= lo.x
                    && a.y - PAD_M <= hi.y
                    && b.y + PAD_M >= lo.y
            }
            None => true,
        },
    }
}
