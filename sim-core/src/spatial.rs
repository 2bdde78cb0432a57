//! A uniform grid over the arena for neighbour queries, rebuilt once per control step by a
//! counting sort (no allocation after the first build). It replaces all-pairs tests so that the
//! per-robot cost stays flat from 20 to 1000 robots.

use crate::geometry::WallBox;
use glam::DVec2;

/// Robots bucketed by cell, in robot-index order within each cell (deterministic).
#[derive(Debug, Clone, Default)]
pub struct Grid {
    cell: f64,
    inv_cell: f64,
    origin: f64,
    side: usize,
    /// `start[c]..start[c + 1]` indexes `items` for cell `c`.
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

impl Grid {
    /// An empty grid of square cells of side `cell` covering [-extent, extent]^2.
    pub fn new(cell: f64, extent: f64) -> Grid {
        let side = ((2.0 * extent / cell).ceil() as usize).max(1) + 2;
        Grid {
            cell,
            inv_cell: 1.0 / cell,
            origin: -extent - cell,
            side,
            start: vec![0; side * side + 1],
            items: Vec::new(),
            cell_of: Vec::new(),
            fill: Vec::new(),
        }
    }

    /// Cell side, m.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    #[inline]
    fn coord(&self, v: f64) -> usize {
        (((v - self.origin) * self.inv_cell) as isize).clamp(0, self.side as isize - 1) as usize
    }

    /// Rebuilds the buckets from `pos`.
    pub fn build(&mut self, pos: &[DVec2]) {
        self.start.fill(0);
        self.cell_of.clear();
        for p in pos {
            let c = self.coord(p.y) * self.side + self.coord(p.x);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..self.side * self.side {
            self.start[c + 1] += self.start[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        self.items.resize(pos.len(), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.items[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Calls `f(j)` for every robot in the cells that a disc of radius `r` around `p` touches
    /// (a superset of the robots within `r`), in a deterministic order.
    #[inline]
    pub fn for_each_near(&self, p: DVec2, r: f64, mut f: impl FnMut(usize)) {
        let (x0, x1) = (self.coord(p.x - r), self.coord(p.x + r));
        let (y0, y1) = (self.coord(p.y - r), self.coord(p.y + r));
        for cy in y0..=y1 {
            let row = cy * self.side;
            let (a, b) = (
                self.start[row + x0] as usize,
                self.start[row + x1 + 1] as usize,
            );
            for &j in &self.items[a..b] {
                f(j as usize);
            }
        }
    }
}

/// For each square cell of the arena, the walls within a given reach of any point of the cell;
/// built once per run, so that sensors and physics test one or two walls instead of all.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WallIndex {
    inv_cell: f64,
    origin: f64,
    side: usize,
    start: Vec<u32>,
    items: Vec<u16>,
}

impl WallIndex {
    /// Cell side, m.
    const CELL_M: f64 = 0.25;

    /// Indexes `walls` over [-extent, extent]^2 for queries of reach `reach`.
    pub fn build(walls: &[WallBox], extent: f64, reach: f64) -> WallIndex {
        let cell = Self::CELL_M;
        let side = ((2.0 * extent / cell).ceil() as usize).max(1) + 2;
        let origin = -extent - cell;
        let half_diag = cell * std::f64::consts::FRAC_1_SQRT_2;
        let mut hits: Vec<(u32, u16)> = Vec::new();
        let coord = |v: f64| (((v - origin) / cell) as isize).clamp(0, side as isize - 1) as usize;
        for (w, wall) in walls.iter().enumerate() {
            let span = wall.along * wall.half_length + wall.across * wall.half_thickness;
            let pad = span.abs() + DVec2::splat(reach + cell);
            let (lo, hi) = (wall.centre - pad, wall.centre + pad);
            for cy in coord(lo.y)..=coord(hi.y) {
                for cx in coord(lo.x)..=coord(hi.x) {
                    let c = DVec2::new(
                        origin + (cx as f64 + 0.5) * cell,
                        origin + (cy as f64 + 0.5) * cell,
                    );
                    if (wall.closest_point(c) - c).length() < reach + half_diag {
                        hits.push(((cy * side + cx) as u32, w as u16));
                    }
                }
            }
        }
        hits.sort_unstable();
        let mut start = vec![0u32; side * side + 1];
        for &(c, _) in &hits {
            start[c as usize + 1] += 1;
        }
        for c in 0..side * side {
            start[c + 1] += start[c];
        }
        WallIndex {
            inv_cell: 1.0 / cell,
            origin,
            side,
            start,
            items: hits.into_iter().map(|h| h.1).collect(),
        }
    }

    /// The walls listed for the cell of `p` (empty if nothing was indexed).
    #[inline]
    pub fn near(&self, p: DVec2) -> &[u16] {
        if self.side == 0 {
            return &[];
        }
        let coord = |v: f64| {
            (((v - self.origin) * self.inv_cell) as isize).clamp(0, self.side as isize - 1) as usize
        };
        let c = coord(p.y) * self.side + coord(p.x);
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_index_lists_every_wall_within_reach() {
        let arena = crate::arena::Arena::dodecagon(1.0);
        let index = WallIndex::build(&arena.walls, arena.extent, 0.3);
        for k in 0..20_000 {
            let p = DVec2::new((k % 141) as f64 / 50.0 - 1.4, (k / 141) as f64 / 50.0 - 1.4);
            let near = index.near(p);
            for (w, wall) in arena.walls.iter().enumerate() {
                if (wall.closest_point(p) - p).length() < 0.3 {
                    assert!(near.contains(&(w as u16)), "wall {w} missing at {p}");
                }
            }
            assert!(near.len() <= 4);
        }
    }

    #[test]
    fn finds_every_neighbour_within_range() {
        let mut pts = Vec::new();
        let mut s = 1u64;
        for _ in 0..500 {
            s = crate::rng::mix64(s);
            let x = (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0;
            s = crate::rng::mix64(s);
            let y = (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0;
            pts.push(DVec2::new(x, y));
        }
        let mut g = Grid::new(0.35, 2.0);
        g.build(&pts);
        g.build(&pts); // rebuilding is idempotent
        for (i, p) in pts.iter().enumerate() {
            let mut near = Vec::new();
            g.for_each_near(*p, 0.7, |j| near.push(j));
            let expect: Vec<usize> = (0..pts.len())
                .filter(|&j| (pts[j] - *p).length() < 0.7)
                .collect();
            for j in &expect {
                assert!(near.contains(j), "robot {i} misses {j}");
            }
        }
    }
}
