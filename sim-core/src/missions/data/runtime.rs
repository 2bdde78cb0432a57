//! A mission file's loop functions: [`DataMission`] builds the arena, floor and score terms of a
//! [`MissionDef`] scaled for a run, keeps the per-step state of its terms, and scores the run.

use super::area::Area;
use super::terms::{self, Deliveries, Term};
use super::{MissionDef, PlacementDef, Walls};
use crate::arena::{Arena, Light, Placement};
use crate::geometry::{WallBox, dir};
use crate::missions::{Mission, MissionSpec};
use crate::rng::{Rng, Stream};
use crate::world::World;
use glam::{DVec2, DVec3};
use std::sync::{Arc, Mutex};

/// A term's running state.
#[derive(Debug, Clone)]
enum TermState {
    /// Computed from the final positions only.
    AtEnd,
    /// A per-step count, summed.
    Steps(u64),
    /// FORAGING's loads and deliveries.
    Deliveries(Deliveries),
}

/// The regions a term reads after every step, prepared for the hot path.
#[derive(Debug)]
enum StepAreas {
    /// None (the term is computed at the end).
    None,
    /// Where robots count.
    Count(Area),
    /// Sources and nest.
    Deliveries(Vec<Area>, Area),
}

/// The floor and terms of a definition, scaled for a run (shared by the runs of one spec).
#[derive(Debug)]
struct Scaled {
    floor: super::floor::Floor,
    arena: Arena,
    terms: Vec<Term>,
    step_areas: Vec<StepAreas>,
    offset: f64,
}

/// The loop functions of a mission file.
#[derive(Debug, Clone)]
pub struct DataMission {
    scaled: Arc<Scaled>,
    state: Vec<TermState>,
    seed: u64,
}

impl DataMission {
    /// The mission `def` for the run `spec` with seed `seed` (the seed gives the stream of the
    /// terms that sample points at the end).
    pub fn new(def: &MissionDef, spec: &MissionSpec, seed: u64) -> DataMission {
        Self::with(
            Arc::new(Scaled::new(def, spec.arena_scale)),
            def,
            spec,
            seed,
        )
    }

    /// [`DataMission::new`] for a definition that lives as long as the process (built-in and
    /// registered files): its scaled geometry and floor index are built once per arena scale
    /// and shared by every run (they are read-only), not rebuilt per run.
    pub fn shared(def: &'static MissionDef, spec: &MissionSpec, seed: u64) -> DataMission {
        type Cache = Vec<(usize, u64, Arc<Scaled>)>;
        static CACHE: Mutex<Cache> = Mutex::new(Vec::new());
        let key = (std::ptr::from_ref(def) as usize, spec.arena_scale.to_bits());
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        let scaled = match cache.iter().find(|(d, s, _)| (*d, *s) == key) {
            Some((_, _, scaled)) => Arc::clone(scaled),
            None => {
                let scaled = Arc::new(Scaled::new(def, spec.arena_scale));
                if cache.len() >= 64 {
                    cache.remove(0);
                }
                cache.push((key.0, key.1, Arc::clone(&scaled)));
                scaled
            }
        };
        drop(cache);
        Self::with(scaled, def, spec, seed)
    }

    fn with(scaled: Arc<Scaled>, def: &MissionDef, spec: &MissionSpec, seed: u64) -> DataMission {
        let state = def
            .score
            .terms
            .iter()
            .map(|t| match t {
                Term::RobotsInRegionPerStep { .. } => TermState::Steps(0),
                Term::Deliveries { .. } => {
                    TermState::Deliveries(Deliveries::new(spec.robots as usize))
                }
                _ => TermState::AtEnd,
            })
            .collect();
        DataMission {
            scaled,
            state,
            seed,
        }
    }
}

impl Scaled {
    fn new(def: &MissionDef, s: f64) -> Scaled {
        let terms: Vec<Term> = def.score.terms.iter().map(|t| scale_term(t, s)).collect();
        let arena = arena(def, s);
        let patches: Vec<(super::Region, f64)> = def
            .floor
            .patches
            .iter()
            .map(|p| (p.region.scaled(s), p.colour.grey()))
            .collect();
        Scaled {
            floor: super::floor::Floor::new(&patches, def.floor.default.grey(), arena.extent, s),
            arena,
            step_areas: terms
                .iter()
                .map(|t| match t {
                    Term::RobotsInRegionPerStep { region, .. } => {
                        StepAreas::Count(region.compile())
                    }
                    Term::Deliveries { sources, nest, .. } => StepAreas::Deliveries(
                        sources.iter().map(|r| r.compile()).collect(),
                        nest.compile(),
                    ),
                    _ => StepAreas::None,
                })
                .collect(),
            terms,
            offset: def.score.offset,
        }
    }
}

/// The arena of `def` at scale `s`.
pub(super) fn arena(def: &MissionDef, s: f64) -> Arena {
    let mut a = match &def.arena.walls {
        Walls::Dodecagon { scale } => Arena::dodecagon(scale * s),
        Walls::Polygon {
            vertices,
            thickness,
            height,
        } => {
            let pts: Vec<DVec2> = vertices
                .iter()
                .map(|p| DVec2::new(p[0] * s, p[1] * s))
                .collect();
            Arena::polygon(&pts, *thickness, *height, super::check::is_convex(&pts))
        }
    };
    a.placement = match &def.placement {
        PlacementDef::Disc { radius } => Placement::Disc(radius * s),
        PlacementDef::Rectangle { min, max } => Placement::Rectangle(
            DVec2::new(min[0] * s, min[1] * s),
            DVec2::new(max[0] * s, max[1] * s),
        ),
    };
    a.light = match &def.light {
        Some(l) => Light {
            position: DVec3::new(l.position[0] * s, l.position[1] * s, l.position[2]),
            intensity: l.intensity,
        },
        None => Light {
            position: DVec3::new(0.0, 0.0, 1.0),
            intensity: 0.0,
        },
    };
    // Boxes present at placement first, then those the loop functions add after it.
    for late in [false, true] {
        for b in def.arena.boxes.iter().filter(|b| b.after_placement == late) {
            a = a.with_box(wall_box(b, s), !late);
        }
    }
    a
}

/// A box of the file as a wall (the long side is `along`).
pub(super) fn wall_box(b: &super::BoxDef, s: f64) -> WallBox {
    let angle = b.angle_deg.to_radians();
    let (x, y) = (b.size[0] * s, b.size[1] * s);
    let (along, long, short) = if x >= y {
        (dir(angle), x, y)
    } else {
        (dir(angle + std::f64::consts::FRAC_PI_2), y, x)
    };
    WallBox {
        centre: DVec2::new(b.centre[0] * s, b.centre[1] * s),
        along,
        across: DVec2::new(-along.y, along.x),
        half_length: long / 2.0,
        half_thickness: short / 2.0,
        height: b.height,
    }
}

/// `t` with every length scaled by `s`.
fn scale_term(t: &Term, s: f64) -> Term {
    match t {
        Term::RobotsInRegionAtEnd { weight, region } => Term::RobotsInRegionAtEnd {
            weight: *weight,
            region: region.scaled(s),
        },
        Term::RobotsInRegionPerStep { weight, region } => Term::RobotsInRegionPerStep {
            weight: *weight,
            region: region.scaled(s),
        },
        Term::FullerRegionAtEnd {
            weight,
            regions,
            per_robot,
        } => Term::FullerRegionAtEnd {
            weight: *weight,
            regions: regions.iter().map(|r| r.scaled(s)).collect(),
            per_robot: *per_robot,
        },
        Term::Deliveries {
            weight,
            sources,
            nest,
        } => Term::Deliveries {
            weight: *weight,
            sources: sources.iter().map(|r| r.scaled(s)).collect(),
            nest: nest.scaled(s),
        },
        Term::DistanceToNearestRobot {
            weight,
            sampler,
            samples,
            cap,
            robots_in,
            robots_not_in,
            estimate,
        } => Term::DistanceToNearestRobot {
            weight: *weight,
            sampler: sampler.scaled(s),
            samples: *samples,
            cap: cap * s,
            robots_in: robots_in.as_ref().map(|r| r.scaled(s)),
            robots_not_in: robots_not_in.iter().map(|r| r.scaled(s)).collect(),
            estimate: *estimate,
        },
        Term::LargestNetworkArea {
            weight,
            link_distance,
            cover_radius,
            within_radius,
        } => Term::LargestNetworkArea {
            weight: *weight,
            link_distance: *link_distance,
            cover_radius: *cover_radius,
            within_radius: within_radius * s,
        },
    }
}

impl Mission for DataMission {
    fn arena(&self) -> Arena {
        self.scaled.arena.clone()
    }

    #[inline]
    fn floor(&self, p: DVec2) -> f64 {
        self.scaled.floor.grey(p)
    }

    fn post_step(&mut self, world: &World) {
        for (areas, state) in self.scaled.step_areas.iter().zip(self.state.iter_mut()) {
            match (areas, state) {
                (StepAreas::Count(area), TermState::Steps(sum)) => {
                    *sum += terms::count_in(area, &world.pos) as u64;
                }
                (StepAreas::Deliveries(sources, nest), TermState::Deliveries(d)) => {
                    d.step(sources, nest, &world.pos);
                }
                _ => {}
            }
        }
    }

    /// `offset + sum of weight x term`, the terms in file order (each sampling term draws from
    /// its own stream, so their order does not matter).
    fn score(&self, world: &World) -> f64 {
        let pos = &world.pos;
        let mut score = self.scaled.offset;
        for (k, (term, state)) in self.scaled.terms.iter().zip(&self.state).enumerate() {
            let value = match (term, state) {
                (Term::RobotsInRegionAtEnd { region, .. }, _) => {
                    terms::count_in(region, pos) as f64
                }
                (_, TermState::Steps(sum)) => *sum as f64,
                (_, TermState::Deliveries(d)) => d.count as f64,
                (
                    Term::FullerRegionAtEnd {
                        regions, per_robot, ..
                    },
                    _,
                ) => {
                    let c = terms::fuller_count(regions, pos) as f64;
                    if *per_robot {
                        c / world.len() as f64
                    } else {
                        c
                    }
                }
                (
                    Term::DistanceToNearestRobot {
                        sampler,
                        samples,
                        cap,
                        robots_in,
                        robots_not_in,
                        estimate,
                        ..
                    },
                    _,
                ) => {
                    let counted: Vec<DVec2> = pos
                        .iter()
                        .copied()
                        .filter(|p| robots_in.as_ref().is_none_or(|r| r.contains(*p)))
                        .filter(|p| !robots_not_in.iter().any(|r| r.contains(*p)))
                        .collect();
                    let mut rng = Rng::stream(self.seed, Stream::Mission, k as u64);
                    terms::distance_to_nearest(
                        sampler, *samples, *cap, *estimate, &counted, &mut rng,
                    )
                }
                (
                    Term::LargestNetworkArea {
                        link_distance,
                        cover_radius,
                        within_radius,
                        ..
                    },
                    _,
                ) => {
                    terms::largest_network_area(pos, *link_distance, *cover_radius, *within_radius)
                }
                (
                    Term::RobotsInRegionPerStep { .. } | Term::Deliveries { .. },
                    TermState::AtEnd,
                ) => 0.0,
            };
            score += term.weight() * value;
        }
        score
    }
}
