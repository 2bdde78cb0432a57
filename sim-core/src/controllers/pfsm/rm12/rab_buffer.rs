//! The RM1.2 range-and-bearing message buffer: per-step dedup, neighbour count, time-to-live
//! ageing and the attraction vector summed over every buffered entry.

use std::collections::VecDeque;

use glam::DVec2;

use crate::robot_api::RabPacket;

/// Time-to-live of the RAB message buffer, in control steps: an entry received at step t is used
/// up to step t + 10 included.
pub const RAB_TIME_TO_LIVE: u32 = 10;

/// Number of control steps whose packets are in the buffer at once: the current one and the 10
/// before it.
const LIVE_STEPS: usize = RAB_TIME_TO_LIVE as usize + 1;

/// One entry of the RAB message buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RabEntry {
    /// Sender id.
    pub sender: u32,
    /// Range in cm, as received.
    pub range_cm: f64,
    /// Bearing in radians, as received.
    pub bearing: f64,
    /// Buffer time (control step counter) at which the entry was added.
    pub time: u32,
}

/// The reference's `RabMessageBuffer` together with the DAO's per-step packet handling.
#[derive(Debug, Clone)]
pub struct RabBuffer {
    /// Packets kept this step (scratch, reused).
    kept: Vec<RabPacket>,
    neighbours: u32,
    /// Entries in arrival order, hence in time order: expired ones are always at the front.
    entries: VecDeque<RabEntry>,
    /// Σ polar(1 / (1 + range_cm), bearing) over the entries added at each of the last 11 steps,
    /// indexed by time modulo 11: a slot is overwritten exactly when its entries expire, so
    /// A(alpha) costs 11 additions whatever the number of entries.
    step_sums: [DVec2; LIVE_STEPS],
    /// Buffer clock: the number of [`RabBuffer::receive`] calls since the last reset.
    time: u32,
}

impl Default for RabBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl RabBuffer {
    /// An empty buffer at time 0.
    pub fn new() -> Self {
        RabBuffer {
            kept: Vec::with_capacity(32),
            neighbours: 0,
            entries: VecDeque::with_capacity(128),
            step_sums: [DVec2::ZERO; LIVE_STEPS],
            time: 0,
        }
    }

    /// Empties the buffer and sets its clock back to 0, keeping the allocated capacity.
    pub fn reset(&mut self) {
        self.kept.clear();
        self.neighbours = 0;
        self.entries.clear();
        self.step_sums = [DVec2::ZERO; LIVE_STEPS];
        self.time = 0;
    }

    /// Handles this step's packets: dedup, neighbour count, buffering and ageing.
    ///
    /// Dedup (reference behaviour, the opposite of what its comments say): packets from `own_id`
    /// are dropped; the first packet from a sender is kept only if its bearing is not exactly 0; a
    /// later packet from an already kept sender replaces it unconditionally. The kept packets are
    /// appended in increasing sender id (the reference iterates an ordered map) with the current
    /// buffer time, and the neighbour count becomes their number.
    ///
    /// Ageing (time-to-live [`RAB_TIME_TO_LIVE`]): after adding at time t, entries older than
    /// t - 10 are erased, then the clock advances, every step, packets or not. The buffer keeps
    /// duplicates: up to 11 entries per neighbour (the last 11 steps).
    pub fn receive(&mut self, packets: &[RabPacket], own_id: u32) {
        self.kept.clear();
        for p in packets.iter().filter(|p| p.sender != own_id) {
            if let Some(k) = self.kept.iter_mut().find(|k| k.sender == p.sender) {
                *k = *p;
            } else if p.bearing != 0.0 {
                self.kept.push(*p);
            }
        }
        self.kept.sort_unstable_by_key(|k| k.sender);
        self.neighbours = self.kept.len() as u32;
        let time = self.time;
        let mut sum = DVec2::ZERO;
        for p in &self.kept {
            sum += DVec2::from_angle(p.bearing) / (1.0 + p.range_cm);
            self.entries.push_back(RabEntry {
                sender: p.sender,
                range_cm: p.range_cm,
                bearing: p.bearing,
                time,
            });
        }
        self.step_sums[time as usize % LIVE_STEPS] = sum;
        if time >= RAB_TIME_TO_LIVE {
            let oldest = time - RAB_TIME_TO_LIVE;
            while self.entries.front().is_some_and(|e| e.time < oldest) {
                self.entries.pop_front();
            }
        }
        self.time += 1;
    }

    /// Number of distinct neighbours heard in the last [`RabBuffer::receive`].
    #[inline]
    pub fn neighbour_count(&self) -> u32 {
        self.neighbours
    }

    /// The buffered entries, oldest first.
    pub fn entries(&self) -> impl ExactSizeIterator<Item = &RabEntry> + '_ {
        self.entries.iter()
    }

    /// Number of buffered entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The buffer clock (the time the next received packets will carry).
    pub fn time(&self) -> u32 {
        self.time
    }

    /// A(alpha) = Σ over every buffered entry (duplicates included) of
    /// polar(alpha / (1 + range_cm), bearing), in Cartesian form (zero for an empty buffer).
    ///
    /// Computed as alpha times the sum of the per-step sums, which equals the reference's
    /// entry-by-entry sum up to floating-point rounding.
    #[inline]
    pub fn attraction_vector(&self, alpha: f64) -> DVec2 {
        self.step_sums.iter().fold(DVec2::ZERO, |s, &v| s + v) * alpha
    }

    /// A(alpha) summed entry by entry in buffer order, as the reference does (slower; for tests
    /// and diagnostics).
    pub fn attraction_vector_by_entry(&self, alpha: f64) -> DVec2 {
        self.entries.iter().fold(DVec2::ZERO, |s, e| {
            s + DVec2::from_angle(e.bearing) * (alpha / (1.0 + e.range_cm))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn packet(sender: u32, range_cm: f64, bearing: f64) -> RabPacket {
        RabPacket {
            sender,
            range_cm,
            bearing,
        }
    }

    #[test]
    fn dedup_rules() {
        let mut b = RabBuffer::new();
        let packets = [
            packet(4, 10.0, 0.5),
            packet(7, 20.0, 0.0),  // first from 7 with bearing 0: dropped
            packet(7, 30.0, 0.3),  // now the first kept one from 7
            packet(4, 40.0, 0.0),  // later from 4: replaces, even with bearing 0
            packet(9, 50.0, 1.0),  // own id: dropped
            packet(2, 60.0, -0.0), // -0 == 0: dropped
        ];
        b.receive(&packets, 9);
        assert_eq!(b.neighbour_count(), 2);
        let e: Vec<RabEntry> = b.entries().copied().collect();
        assert_eq!(e.len(), 2);
        assert_eq!((e[0].sender, e[0].range_cm, e[0].bearing), (4, 40.0, 0.0));
        assert_eq!((e[1].sender, e[1].range_cm, e[1].bearing), (7, 30.0, 0.3));
        b.receive(&[], 9);
        assert_eq!(b.neighbour_count(), 0);
        assert_eq!(b.len(), 2);
    }

    #[test]
    fn ageing_and_duplicates() {
        let mut b = RabBuffer::new();
        let p = [packet(1, 13.0, PI / 2.0)];
        for _ in 0..5 {
            b.receive(&[], 0);
        }
        b.receive(&p, 0); // received at t = 5
        for t in 6..=15 {
            b.receive(&[], 0);
            assert_eq!(b.len(), 1, "still used at step {t}");
        }
        b.receive(&[], 0); // t = 16 = 5 + 11
        assert!(b.is_empty());
        assert_eq!(b.attraction_vector(3.0), DVec2::ZERO);
        // Duplicates accumulate: one packet per step from one neighbour -> 11 entries.
        for _ in 0..30 {
            b.receive(&p, 0);
            assert!(b.len() <= 11);
        }
        assert_eq!(b.len(), 11);
        assert_eq!(b.neighbour_count(), 1);
        let a = b.attraction_vector(2.0);
        assert!(a.x.abs() < 1e-12 && (a.y - 11.0 * 2.0 / 14.0).abs() < 1e-12);
        assert_eq!(b.time(), 47);
        b.reset();
        assert!(b.is_empty());
        assert_eq!((b.neighbour_count(), b.time()), (0, 0));
    }

    #[test]
    fn neighbour_count_is_this_step_only() {
        let mut b = RabBuffer::new();
        let ps: Vec<RabPacket> = (1..=5)
            .map(|i| packet(i, 20.0, 0.1 * f64::from(i)))
            .collect();
        b.receive(&ps, 3);
        assert_eq!(b.neighbour_count(), 4);
        b.receive(&ps[..1], 3);
        assert_eq!(b.neighbour_count(), 1);
        assert_eq!(b.len(), 5);
        // The sender order of the percept does not matter: entries are in sender order.
        let mut c = RabBuffer::new();
        c.receive(&[ps[4], ps[0], ps[2]], 0);
        let senders: Vec<u32> = c.entries().map(|e| e.sender).collect();
        assert_eq!(senders, [1, 3, 5]);
    }

    #[test]
    fn step_sums_match_the_entry_by_entry_sum() {
        let mut rng = crate::rng::Rng::stream(3, crate::rng::Stream::Model, 0);
        let mut b = RabBuffer::new();
        let mut packets = Vec::new();
        for step in 0..300 {
            packets.clear();
            for sender in 1..12 {
                if rng.uniform() < 0.3 {
                    let range_cm = rng.uniform_range(-5.0, 63.0);
                    let bearing = rng.uniform_range(-PI, PI);
                    packets.push(RabPacket {
                        sender,
                        range_cm,
                        bearing,
                    });
                }
            }
            b.receive(&packets, 0);
            for alpha in [1.0, 3.0, 5.0] {
                let (fast, slow) = (
                    b.attraction_vector(alpha),
                    b.attraction_vector_by_entry(alpha),
                );
                assert!(
                    (fast - slow).length() < 1e-12,
                    "step {step}: {fast} vs {slow}"
                );
            }
            if step % 50 == 0 {
                (0..11).for_each(|_| b.receive(&[], 0)); // everything expires
                assert!(b.is_empty());
                assert!(b.attraction_vector(2.0).length() < 1e-15);
            }
        }
    }
}
