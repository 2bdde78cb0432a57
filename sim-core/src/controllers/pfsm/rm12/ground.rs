//! The reference models' ground history (RM1.1 and RM1.2 share it): the last 5 steps of the 3
//! ground samples and the 11-of-15 majority that turns them into black, gray or white.

use super::{GROUND_BLACK_SAMPLE, GROUND_HISTORY_STEPS, GROUND_MAJORITY, GROUND_WHITE_SAMPLE};

/// A ring of the (black, white) sample counts of the last [`GROUND_HISTORY_STEPS`] steps (zero
/// for steps not yet seen) and their running totals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GroundHistory {
    counts: [[u32; 2]; GROUND_HISTORY_STEPS],
    totals: [u32; 2],
    next: usize,
}

impl GroundHistory {
    /// Back to empty.
    pub fn reset(&mut self) {
        *self = GroundHistory::default();
    }

    /// Pushes one step's 3 samples: a sample is black if below 0.03, else white if above 0.85.
    pub fn push(&mut self, ground: [f64; 3]) {
        let mut counts = [0u32; 2];
        for sample in ground {
            if sample < GROUND_BLACK_SAMPLE {
                counts[0] += 1;
            } else if sample > GROUND_WHITE_SAMPLE {
                counts[1] += 1;
            }
        }
        // The step leaving the 5-step window (all zero while the window is filling up).
        let old = std::mem::replace(&mut self.counts[self.next], counts);
        self.next = (self.next + 1) % GROUND_HISTORY_STEPS;
        for k in 0..2 {
            self.totals[k] = self.totals[k] + counts[k] - old[k];
        }
    }

    /// The majority reading: 0 (more than 10 of the stored samples black), else 1 (more than 10
    /// white), else 0.5. Deciding needs at least 11 samples, so it is gray for the first 3 steps.
    pub fn majority(&self) -> f64 {
        if self.totals[0] > GROUND_MAJORITY {
            0.0
        } else if self.totals[1] > GROUND_MAJORITY {
            1.0
        } else {
            0.5
        }
    }
}
