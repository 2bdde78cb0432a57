//! The score primitives of mission files. Each term is one documented function of the robots'
//! positions (at the end of the run, or at every step); a mission's score is `offset + sum of
//! weight x term`. The functions take plain positions, so their tests use hand-made layouts.

use super::region::{Contains, Region, v};
use crate::rng::Rng;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

fn one() -> f64 {
    1.0
}

/// One term of a score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Term {
    /// Robots whose centre lies in `region` at the end ([`count_in`]).
    RobotsInRegionAtEnd {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// Where robots count.
        region: Region,
    },
    /// The same count after every step, summed over the run (AAC, SCA).
    RobotsInRegionPerStep {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// Where robots count.
        region: Region,
    },
    /// The largest of the counts in several regions at the end ([`fuller_count`]), divided by
    /// the number of robots if `per_robot` (AGGREGATION-XOR).
    FullerRegionAtEnd {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// The regions.
        regions: Vec<Region>,
        /// Divide by the number of robots.
        per_robot: bool,
    },
    /// Deliveries: a robot in a source becomes loaded; a loaded robot in the nest (and in no
    /// source) scores one and unloads; checked after every step (FORAGING, [`Deliveries`]).
    Deliveries {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// Where robots load.
        sources: Vec<Region>,
        /// Where they deliver.
        nest: Region,
    },
    /// At the end, the distance from sampled points to the nearest counted robot, capped
    /// ([`distance_to_nearest`]): CFA's and SPC's coverage measures.
    DistanceToNearestRobot {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// How the points are drawn.
        sampler: Sampler,
        /// How many.
        samples: u32,
        /// Distances above this count as this (also the value with no counted robot), m.
        cap: f64,
        /// Only robots in this region count (absent: every robot).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        robots_in: Option<Region>,
        /// Robots in any of these regions do not count.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        robots_not_in: Vec<Region>,
        /// How the distances make the term.
        estimate: Estimate,
    },
    /// At the end, the area covered by the largest network ([`largest_network_area`]): LCN.
    LargestNetworkArea {
        /// Weight of the term.
        #[serde(default = "one")]
        weight: f64,
        /// Two robots are linked when their centres are closer than this (strict), m.
        link_distance: f64,
        /// Each member covers the disc of this radius about its centre, m.
        cover_radius: f64,
        /// Coverage counts only inside this origin-centred open disc, m.
        within_radius: f64,
    },
}

/// How the points of [`Term::DistanceToNearestRobot`] are drawn (from the mission's stream).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Sampler {
    /// Radius ~ U[0, radius), then angle ~ U[0, 2 pi): not area-uniform, the density falls as
    /// 1/r (the reference's CFA sampler).
    PolarDisc {
        /// Centre, m.
        centre: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
    /// x ~ U[min.x, max.x), then y ~ U[min.y, max.y).
    Rectangle {
        /// Lower-left corner, m.
        min: [f64; 2],
        /// Upper-right corner, m.
        max: [f64; 2],
    },
    /// Angle ~ U[0, 2 pi) on the circle of `radius` about `centre` (SPC's perimeter).
    Circle {
        /// Centre, m.
        centre: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
}

/// How [`distance_to_nearest`] turns the capped distances into a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimate {
    /// Their mean.
    Mean,
    /// The reference CFA's quirk: the sum is overwritten instead of accumulated, so the value
    /// is the last sample's distance divided by the number of samples.
    LastSampleOverCount,
}

impl Term {
    /// The term's weight.
    pub fn weight(&self) -> f64 {
        match self {
            Term::RobotsInRegionAtEnd { weight, .. }
            | Term::RobotsInRegionPerStep { weight, .. }
            | Term::FullerRegionAtEnd { weight, .. }
            | Term::Deliveries { weight, .. }
            | Term::DistanceToNearestRobot { weight, .. }
            | Term::LargestNetworkArea { weight, .. } => *weight,
        }
    }
}

/// Robots whose centre lies in `region`.
pub fn count_in<R: Contains>(region: &R, pos: &[DVec2]) -> usize {
    pos.iter().filter(|p| region.contains(**p)).count()
}

/// The largest of the counts of robots in each region (a robot in two regions counts in both).
pub fn fuller_count<R: Contains>(regions: &[R], pos: &[DVec2]) -> usize {
    regions.iter().map(|r| count_in(r, pos)).max().unwrap_or(0)
}

/// FORAGING's bookkeeping: each robot's load and the deliveries so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Deliveries {
    /// Whether each robot carries an item.
    pub carrying: Vec<bool>,
    /// Deliveries so far.
    pub count: u64,
}

impl Deliveries {
    /// No robot loaded, nothing delivered.
    pub fn new(robots: usize) -> Deliveries {
        Deliveries {
            carrying: vec![false; robots],
            count: 0,
        }
    }

    /// One step: a robot in a source loads; else a robot in the nest delivers if loaded and
    /// unloads.
    pub fn step<R: Contains>(&mut self, sources: &[R], nest: &R, pos: &[DVec2]) {
        for (p, carrying) in pos.iter().zip(self.carrying.iter_mut()) {
            if sources.iter().any(|s| s.contains(*p)) {
                *carrying = true;
            } else if nest.contains(*p) {
                if *carrying {
                    self.count += 1;
                }
                *carrying = false;
            }
        }
    }
}

impl Sampler {
    /// The sampler with every length multiplied by `s` about the origin.
    pub fn scaled(&self, s: f64) -> Sampler {
        let sc = |p: &[f64; 2]| [p[0] * s, p[1] * s];
        match self {
            Sampler::PolarDisc { centre, radius } => Sampler::PolarDisc {
                centre: sc(centre),
                radius: radius * s,
            },
            Sampler::Rectangle { min, max } => Sampler::Rectangle {
                min: sc(min),
                max: sc(max),
            },
            Sampler::Circle { centre, radius } => Sampler::Circle {
                centre: sc(centre),
                radius: radius * s,
            },
        }
    }

    /// One point.
    pub fn draw(&self, rng: &mut Rng) -> DVec2 {
        match self {
            Sampler::PolarDisc { centre, radius } => {
                let r = rng.uniform_range(0.0, *radius);
                let a = rng.uniform_range(0.0, TAU);
                v(*centre) + DVec2::new(a.cos(), a.sin()) * r
            }
            Sampler::Rectangle { min, max } => {
                let x = rng.uniform_range(min[0], max[0]);
                let y = rng.uniform_range(min[1], max[1]);
                DVec2::new(x, y)
            }
            Sampler::Circle { centre, radius } => {
                let a = rng.uniform_range(0.0, TAU);
                v(*centre) + DVec2::new(a.cos(), a.sin()) * *radius
            }
        }
    }
}

/// The distance from `q` to the nearest of `robots`, capped at `cap` (`cap` when there are none).
pub fn nearest_capped(q: DVec2, robots: &[DVec2], cap: f64) -> f64 {
    robots.iter().map(|p| (*p - q).length()).fold(cap, f64::min)
}

/// [`Term::DistanceToNearestRobot`] on the counted robots `robots`: `samples` points drawn by
/// `sampler` from `rng`, each point's [`nearest_capped`] distance, combined by `estimate`. With
/// [`Estimate::LastSampleOverCount`] only the last point matters, so only it is drawn (the
/// same distribution as drawing them all).
pub fn distance_to_nearest(
    sampler: &Sampler,
    samples: u32,
    cap: f64,
    estimate: Estimate,
    robots: &[DVec2],
    rng: &mut Rng,
) -> f64 {
    let n = f64::from(samples.max(1));
    match estimate {
        Estimate::Mean => {
            let sum: f64 = (0..samples)
                .map(|_| nearest_capped(sampler.draw(rng), robots, cap))
                .sum();
            sum / n
        }
        Estimate::LastSampleOverCount => nearest_capped(sampler.draw(rng), robots, cap) / n,
    }
}

/// The members of the largest network: robots are linked when closer than `link` (strict), a
/// network is a connected component, and ties go to the component whose first member comes
/// first in robot order (a robot alone is a network of one). Indices in robot order.
pub fn largest_network(pos: &[DVec2], link: f64) -> Vec<usize> {
    let n = pos.len();
    let mut comp = vec![usize::MAX; n];
    let mut best: Vec<usize> = Vec::new();
    for start in 0..n {
        if comp[start] != usize::MAX {
            continue;
        }
        comp[start] = start;
        let mut members = vec![start];
        let mut k = 0;
        while k < members.len() {
            let i = members[k];
            for j in 0..n {
                if comp[j] == usize::MAX && (pos[i] - pos[j]).length() < link {
                    comp[j] = start;
                    members.push(j);
                }
            }
            k += 1;
        }
        if members.len() > best.len() {
            best = members;
        }
    }
    best.sort_unstable();
    best
}

/// Row height of [`covered_area`]'s integration, m: its error is far below the reference
/// estimator's Monte-Carlo noise (about 0.002 m²).
pub const AREA_ROW_M: f64 = 2.5e-4;

/// The area of the union of discs of `radius` about `centres`, inside the origin-centred disc
/// of `within` radius, m². Computed row by row (exact along each row, midpoint rule across
/// rows of [`AREA_ROW_M`]) instead of the reference's Monte-Carlo estimate with about 10⁵
/// points per m²: both estimate the same area, this one with far less noise.
pub fn covered_area(centres: &[DVec2], radius: f64, within: f64) -> f64 {
    if centres.is_empty() {
        return 0.0;
    }
    let lo = centres.iter().map(|p| p.y).fold(f64::INFINITY, f64::min) - radius;
    let hi = centres
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max)
        + radius;
    let (lo, hi) = (lo.max(-within), hi.min(within));
    if hi <= lo {
        return 0.0;
    }
    let rows = ((hi - lo) / AREA_ROW_M).ceil() as usize;
    let h = (hi - lo) / rows as f64;
    let mut spans: Vec<(f64, f64)> = Vec::with_capacity(centres.len());
    let mut area = 0.0;
    for k in 0..rows {
        let y = lo + (k as f64 + 0.5) * h;
        let w_in = (within * within - y * y).max(0.0).sqrt();
        spans.clear();
        for c in centres {
            let dy = y - c.y;
            if dy.abs() < radius {
                let w = (radius * radius - dy * dy).sqrt();
                let (a, b) = ((c.x - w).max(-w_in), (c.x + w).min(w_in));
                if a < b {
                    spans.push((a, b));
                }
            }
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut len, mut end) = (0.0, f64::NEG_INFINITY);
        for &(a, b) in &spans {
            if b > end {
                len += b - a.max(end);
                end = b;
            }
        }
        area += len * h;
    }
    area
}

/// [`Term::LargestNetworkArea`]: the [`covered_area`] of the [`largest_network`].
pub fn largest_network_area(pos: &[DVec2], link: f64, cover: f64, within: f64) -> f64 {
    let members: Vec<DVec2> = largest_network(pos, link)
        .into_iter()
        .map(|i| pos[i])
        .collect();
    covered_area(&members, cover, within)
}
