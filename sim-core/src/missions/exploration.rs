//! EXPLORATION, the objective of Arlequin's exploration module: F = Σ over robots of the number of
//! distinct cells of a 20 x 20 grid that the robot's centre has been in, counted after every step.
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light at (0, -1.5, 0.4) switched off. 20 robots, 120 s by default.
//!
//! The grid covers the dodecagon's bounding square, [-1.231, 1.231]² m (the wall centre lines;
//! scaled with the arena), so each cell is 12.31 cm wide. A centre outside the square (impossible
//! inside the walls) counts in the nearest border cell.
//!
//! Deviation: the 20 x 20 grid is what this project's issue asks for. The reference's 2020 loop
//! function uses a finer grid, 20 cells per metre (5 cm cells) over the 3 x 3 m ARGoS arena box,
//! i.e. 60 x 60 cells; its 2019 version used a shared 1 cm grid scored every step. Only
//! [`GRID_CELLS`] and the square would change to follow the 2020 reference.

use super::{Mission, MissionSpec, training_arena};
use crate::arena::{Arena, DODECAGON_APOTHEM_M};
use crate::sensors::ground::grey;
use crate::world::World;
use glam::DVec2;

/// Cells per side of the occupancy grid.
pub const GRID_CELLS: usize = 20;

/// Words of one robot's visited-cell bit set.
const WORDS: usize = (GRID_CELLS * GRID_CELLS).div_ceil(64);

/// The loop functions of EXPLORATION: one visited-cell set per robot.
#[derive(Debug, Clone)]
pub struct Exploration {
    scale: f64,
    /// Half side of the grid's square, m.
    half_side: f64,
    /// Side of a cell, m.
    cell: f64,
    visited: Vec<[u64; WORDS]>,
    cells: u64,
}

impl Exploration {
    /// The mission for `spec` (the grid scaled with the arena).
    pub fn new(spec: &MissionSpec) -> Self {
        let half_side = DODECAGON_APOTHEM_M * spec.arena_scale;
        Exploration {
            scale: spec.arena_scale,
            half_side,
            cell: 2.0 * half_side / GRID_CELLS as f64,
            visited: vec![[0; WORDS]; spec.robots as usize],
            cells: 0,
        }
    }

    /// The (column, row) of the grid cell holding `p`: column 0 at x = -1.231 m, row 0 at
    /// y = -1.231 m (clamped to the grid).
    pub fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let index = |v: f64| {
            let k = ((v + self.half_side) / self.cell).floor();
            k.clamp(0.0, (GRID_CELLS - 1) as f64) as usize
        };
        (index(p.x), index(p.y))
    }

    /// Side of a grid cell, m.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Distinct cells visited so far, summed over robots.
    pub fn visited_cells(&self) -> u64 {
        self.cells
    }
}

impl Mission for Exploration {
    fn arena(&self) -> Arena {
        training_arena(self.scale, false)
    }

    #[inline]
    fn floor(&self, _p: DVec2) -> f64 {
        grey::GRAY50
    }

    /// Marks each robot's current cell as visited by it.
    fn post_step(&mut self, world: &World) {
        if self.visited.len() < world.len() {
            self.visited.resize(world.len(), [0; WORDS]);
        }
        for (i, p) in world.pos.iter().enumerate() {
            let (col, row) = self.cell_of(*p);
            let bit = row * GRID_CELLS + col;
            let word = &mut self.visited[i][bit / 64];
            let mask = 1u64 << (bit % 64);
            if *word & mask == 0 {
                *word |= mask;
                self.cells += 1;
            }
        }
    }

    fn score(&self, _world: &World) -> f64 {
        self.cells as f64
    }
}
