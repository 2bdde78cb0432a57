//! A uniform grid over the arena for neighbour queries, rebuilt once per control step by a
//! counting sort (no allocation after the first build). It replaces all-pairs tests so that the
//! per-robot cost stays flat from 20 to 1000 robots.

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

#[cfg(test)]
mod tests {
    use super::*;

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
