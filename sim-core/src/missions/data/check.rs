//! The checks of a mission file beyond its syntax: every value in range (the error names the
//! key and what is allowed), and geometry that can work: patches and boxes inside the arena, a
//! placement region with room for the robots, and walls that do not trap robots.

use super::region::Region;
use super::runtime::wall_box;
use super::terms::{Sampler, Term};
use super::{FORMAT, MissionDef, PlacementDef, Walls};
use crate::missions::{MAX_DURATION_S, MAX_ROBOTS};
use crate::params::BODY_RADIUS_M;
use glam::DVec2;

fn positive(key: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!("`{key}` = {x} must be a number > 0"))
    }
}

fn finite(key: &str, xs: &[f64]) -> Result<(), String> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("`{key}` = {xs:?} must be finite numbers"))
    }
}

fn region(key: &str, r: &Region) -> Result<(), String> {
    r.check().map_err(|e| format!("{key}: {e}"))
}

/// Whether the polygon `pts` is convex (either orientation).
pub(super) fn is_convex(pts: &[DVec2]) -> bool {
    let n = pts.len();
    let mut sign = 0.0;
    for i in 0..n {
        let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
        let z = crate::geometry::cross(b - a, c - b);
        if z != 0.0 {
            if sign != 0.0 && z.signum() != sign {
                return false;
            }
            sign = z.signum();
        }
    }
    true
}

/// The value checks of [`MissionDef::check`].
pub(super) fn check_def(d: &MissionDef) -> Result<(), String> {
    if d.format != FORMAT {
        return Err(format!(
            "`format` = {:?}: this version reads only {FORMAT:?}",
            d.format
        ));
    }
    let name_ok = !d.name.is_empty()
        && d.name.len() <= 64
        && d.name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if !name_ok {
        return Err(format!(
            "`name` = {:?} must be 1 to 64 lower-case letters, digits or `-`",
            d.name
        ));
    }
    if d.robots == 0 || d.robots > MAX_ROBOTS {
        return Err(format!(
            "`robots` = {} is outside 1..={MAX_ROBOTS}",
            d.robots
        ));
    }
    if d.duration_s == 0 || d.duration_s > MAX_DURATION_S {
        return Err(format!(
            "`duration_s` = {} is outside 1..={MAX_DURATION_S}",
            d.duration_s
        ));
    }
    match &d.arena.walls {
        Walls::Dodecagon { scale } => {
            if !(scale.is_finite() && (0.5..=100.0).contains(scale)) {
                return Err(format!(
                    "`arena.walls.scale` = {scale} is outside [0.5, 100]"
                ));
            }
        }
        Walls::Polygon {
            vertices,
            thickness,
            height,
        } => {
            if vertices.len() < 3 {
                return Err(format!(
                    "`arena.walls.vertices` has {} points; a polygon needs at least 3",
                    vertices.len()
                ));
            }
            for p in vertices {
                finite("arena.walls.vertices", p)?;
            }
            positive("arena.walls.thickness", *thickness)?;
            positive("arena.walls.height", *height)?;
        }
    }
    for (k, b) in d.arena.boxes.iter().enumerate() {
        let key = format!("arena.boxes[{k}]");
        finite(&format!("{key}.centre"), &b.centre)?;
        finite(&format!("{key}.angle_deg"), &[b.angle_deg])?;
        positive(&format!("{key}.size[0]"), b.size[0])?;
        positive(&format!("{key}.size[1]"), b.size[1])?;
        positive(&format!("{key}.height"), b.height)?;
    }
    for (k, p) in d.floor.patches.iter().enumerate() {
        region(&format!("floor.patches[{k}].region"), &p.region)?;
    }
    if let Some(l) = &d.light {
        finite("light.position", &l.position)?;
        if !(l.intensity.is_finite() && l.intensity >= 0.0) {
            return Err(format!("`light.intensity` = {} must be >= 0", l.intensity));
        }
    }
    match &d.placement {
        PlacementDef::Disc { radius } => positive("placement.radius", *radius)?,
        PlacementDef::Rectangle { min, max } => {
            finite("placement.min", min)?;
            finite("placement.max", max)?;
            if !(min[0] < max[0] && min[1] < max[1]) {
                return Err(format!(
                    "`placement.min` = {min:?} must be below and left of `placement.max` = {max:?}"
                ));
            }
        }
    }
    finite("score.offset", &[d.score.offset])?;
    if d.score.terms.is_empty() {
        return Err("`score.terms` is empty; a score needs at least one term".into());
    }
    for (k, t) in d.score.terms.iter().enumerate() {
        check_term(&format!("score.terms[{k}]"), t)?;
    }
    Ok(())
}

fn check_term(key: &str, t: &Term) -> Result<(), String> {
    finite(&format!("{key}.weight"), &[t.weight()])?;
    match t {
        Term::RobotsInRegionAtEnd { region: r, .. }
        | Term::RobotsInRegionPerStep { region: r, .. } => region(&format!("{key}.region"), r),
        Term::FullerRegionAtEnd { regions, .. } => {
            if regions.is_empty() {
                return Err(format!("`{key}.regions` is empty"));
            }
            for (i, r) in regions.iter().enumerate() {
                region(&format!("{key}.regions[{i}]"), r)?;
            }
            Ok(())
        }
        Term::Deliveries { sources, nest, .. } => {
            if sources.is_empty() {
                return Err(format!("`{key}.sources` is empty"));
            }
            for (i, r) in sources.iter().enumerate() {
                region(&format!("{key}.sources[{i}]"), r)?;
            }
            region(&format!("{key}.nest"), nest)
        }
        Term::DistanceToNearestRobot {
            sampler,
            samples,
            cap,
            robots_in,
            robots_not_in,
            ..
        } => {
            match sampler {
                Sampler::PolarDisc { centre, radius } | Sampler::Circle { centre, radius } => {
                    finite(&format!("{key}.sampler.centre"), centre)?;
                    positive(&format!("{key}.sampler.radius"), *radius)?;
                }
                Sampler::Rectangle { min, max } => {
                    finite(&format!("{key}.sampler.min"), min)?;
                    finite(&format!("{key}.sampler.max"), max)?;
                    if !(min[0] < max[0] && min[1] < max[1]) {
                        return Err(format!(
                            "`{key}.sampler.min` must be below and left of `max`"
                        ));
                    }
                }
            }
            if *samples == 0 || *samples > 1_000_000 {
                return Err(format!(
                    "`{key}.samples` = {samples} is outside 1..=1000000"
                ));
            }
            positive(&format!("{key}.cap"), *cap)?;
            if let Some(r) = robots_in {
                region(&format!("{key}.robots_in"), r)?;
            }
            for (i, r) in robots_not_in.iter().enumerate() {
                region(&format!("{key}.robots_not_in[{i}]"), r)?;
            }
            Ok(())
        }
        Term::LargestNetworkArea {
            link_distance,
            cover_radius,
            within_radius,
            ..
        } => {
            positive(&format!("{key}.link_distance"), *link_distance)?;
            positive(&format!("{key}.cover_radius"), *cover_radius)?;
            positive(&format!("{key}.within_radius"), *within_radius)
        }
    }
}

/// Checks that `d`'s geometry can work for `robots` robots at arena scale `scale`: every patch
/// and box has a part inside the arena, the placement region has room for the robots, and the
/// walls leave the robots one connected free space. Computed on a grid of robot-centre points
/// (1 cm at the reference scale); the error says what is wrong and where.
pub fn check_geometry(d: &MissionDef, robots: u32, scale: f64) -> Result<(), String> {
    let mut arena = super::runtime::arena(d, scale);
    arena.index_walls();
    let half = arena.extent;
    let cell = (2.0 * half / 400.0).max(0.01 * scale);
    let side = (2.0 * half / cell).ceil() as usize;
    let at = |i: usize, j: usize| {
        DVec2::new(
            -half + (i as f64 + 0.5) * cell,
            -half + (j as f64 + 0.5) * cell,
        )
    };
    // Points a robot centre can occupy: inside the enclosing walls and off every wall.
    let inside = |p: DVec2| -> bool {
        match &d.arena.walls {
            Walls::Dodecagon { .. } => (0..12).all(|k| {
                let w = &arena.walls[k];
                (p - w.centre).dot(w.across) < 0.0
            }),
            Walls::Polygon { vertices, .. } => Region::Polygon {
                vertices: vertices
                    .iter()
                    .map(|q| [q[0] * scale, q[1] * scale])
                    .collect(),
            }
            .contains(p),
        }
    };
    let free: Vec<bool> = (0..side * side)
        .map(|k| {
            let p = at(k % side, k / side);
            inside(p) && !arena.overlaps_wall(p)
        })
        .collect();
    let cell_area = cell * cell;
    for (k, patch) in d.floor.patches.iter().enumerate() {
        let r = patch.region.scaled(scale);
        let hit = (0..side * side)
            .any(|c| inside(at(c % side, c / side)) && r.contains(at(c % side, c / side)));
        if !hit {
            return Err(format!(
                "floor.patches[{k}] ({:?} {}) lies entirely outside the arena's walls",
                patch.colour,
                shape_name(&r)
            ));
        }
    }
    for (k, b) in d.arena.boxes.iter().enumerate() {
        let w = wall_box(b, scale);
        if !inside(w.centre) {
            return Err(format!(
                "arena.boxes[{k}] (centre {:?}) is outside the arena's walls",
                b.centre
            ));
        }
    }
    // The free space's connected parts (4-neighbour flood fill).
    let mut part = vec![usize::MAX; side * side];
    let mut sizes = Vec::new();
    for start in 0..side * side {
        if !free[start] || part[start] != usize::MAX {
            continue;
        }
        let id = sizes.len();
        let mut stack = vec![start];
        part[start] = id;
        let mut size = 0usize;
        while let Some(c) = stack.pop() {
            size += 1;
            let (i, j) = (c % side, c / side);
            let mut push = |n: usize| {
                if free[n] && part[n] == usize::MAX {
                    part[n] = id;
                    stack.push(n);
                }
            };
            if i > 0 {
                push(c - 1);
            }
            if i + 1 < side {
                push(c + 1);
            }
            if j > 0 {
                push(c - side);
            }
            if j + 1 < side {
                push(c + side);
            }
        }
        sizes.push(size);
    }
    if sizes.is_empty() {
        return Err("the walls leave no room for a robot".into());
    }
    // Placement: free points of the placement region (walls present at placement only).
    let in_placement = |p: DVec2| match arena.placement {
        crate::arena::Placement::Disc(r) => p.length() <= r,
        crate::arena::Placement::Rectangle(lo, hi) => p.cmpge(lo).all() && p.cmple(hi).all(),
    };
    let mut placeable = 0usize;
    let mut parts_reached = std::collections::BTreeSet::new();
    for (c, &in_part) in part.iter().enumerate() {
        let p = at(c % side, c / side);
        if in_placement(p) && inside(p) && !arena.overlaps_placement_wall(p) {
            placeable += 1;
            if in_part != usize::MAX {
                parts_reached.insert(in_part);
            }
        }
    }
    let room = placeable as f64 * cell_area;
    // Random sequential placement jams near 55 % of the plane covered by bodies; ask for room
    // for twice the robots' discs.
    let need = f64::from(robots) * std::f64::consts::PI * BODY_RADIUS_M * BODY_RADIUS_M * 2.0;
    if room < need {
        return Err(format!(
            "the placement region has {room:.3} m² where robots can start; {robots} robots need at least {need:.3} m² (use fewer robots or a larger region)"
        ));
    }
    if parts_reached.len() > 1 {
        let mut areas: Vec<String> = parts_reached
            .iter()
            .map(|&p| format!("{:.3} m²", sizes[p] as f64 * cell_area))
            .collect();
        areas.sort();
        return Err(format!(
            "the walls split the space where robots start into {} separate parts ({}); robots placed in one would be trapped there",
            parts_reached.len(),
            areas.join(", ")
        ));
    }
    Ok(())
}

fn shape_name(r: &Region) -> &'static str {
    match r {
        Region::Circle { .. } => "circle",
        Region::Annulus { .. } => "annulus",
        Region::Rectangle { .. } => "rectangle",
        Region::RotatedRectangle { .. } => "rotated-rectangle",
        Region::Polygon { .. } => "polygon",
        Region::HalfPlane { .. } => "half-plane",
    }
}
