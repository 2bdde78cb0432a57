//! The SVG drawing of a recorded run: the static scene (floor sampled from the mission, walls,
//! light) shared with the HTML replay, and the picture with trajectories and final poses.
//! Coordinates are metres; the SVG y axis points down, so y is negated.

use super::Recording;
use sim_core::arena::Arena;
use sim_core::params::BODY_RADIUS_M;
use std::collections::HashMap;
use std::fmt::Write;

/// Side of a floor sample, m.
const FLOOR_CELL_M: f64 = 0.005;
/// Height of the title band above the arena, m.
pub(crate) const TITLE_BAND_M: f64 = 0.16;

/// The floor of a mission, sampled on a square grid and stored as rectangles of one grey level
/// over a background level.
pub(crate) struct Floor {
    /// Half side of the sampled square, m (centred on the origin).
    half: f64,
    /// The most common grey level (0 black .. 255 white).
    background: u8,
    /// Rectangles in cells: column, row (from the top), width, height, grey level.
    rects: Vec<(usize, usize, usize, usize, u8)>,
}

impl Floor {
    /// Samples `floor(x, y)` (grey level in [0, 1]) over the square that holds the arena's walls.
    pub fn sample(arena: &Arena, floor: impl Fn(f64, f64) -> f64) -> Floor {
        let half = radius(arena);
        let n = (2.0 * half / FLOOR_CELL_M).ceil() as usize;
        let level = |i: usize, j: usize| {
            let x = -half + (i as f64 + 0.5) * FLOOR_CELL_M;
            let y = half - (j as f64 + 0.5) * FLOOR_CELL_M;
            (floor(x, y).clamp(0.0, 1.0) * 255.0).round() as u8
        };
        let rows: Vec<Vec<(usize, usize, u8)>> = (0..n)
            .map(|j| {
                let mut runs: Vec<(usize, usize, u8)> = Vec::new();
                for i in 0..n {
                    let g = level(i, j);
                    match runs.last_mut() {
                        Some((_, end, last)) if *last == g => *end = i + 1,
                        _ => runs.push((i, i + 1, g)),
                    }
                }
                runs
            })
            .collect();
        let mut counts = [0usize; 256];
        for &(a, b, g) in rows.iter().flatten() {
            counts[usize::from(g)] += b - a;
        }
        let background = (0..=255u8)
            .max_by_key(|&g| counts[usize::from(g)])
            .unwrap_or(128);
        // Merge runs that repeat row after row into one rectangle.
        let mut rects: Vec<(usize, usize, usize, usize, u8)> = Vec::new();
        let mut open: HashMap<(usize, usize, u8), usize> = HashMap::new();
        for (j, runs) in rows.iter().enumerate() {
            let mut next = HashMap::new();
            for &(a, b, g) in runs.iter().filter(|r| r.2 != background) {
                let k = match open.get(&(a, b, g)) {
                    Some(&k) => {
                        rects[k].3 += 1;
                        k
                    }
                    None => {
                        rects.push((a, j, b - a, 1, g));
                        rects.len() - 1
                    }
                };
                next.insert((a, b, g), k);
            }
            open = next;
        }
        Floor {
            half,
            background,
            rects,
        }
    }
}

/// Radius of the disc that holds every wall, m.
fn radius(arena: &Arena) -> f64 {
    arena
        .walls
        .iter()
        .map(|w| (w.centre.length() + w.half_thickness).hypot(w.half_length) + w.half_thickness)
        .fold(0.0, f64::max)
}

/// The viewBox: the walls, the light when it is on, and a title band on top.
pub(crate) fn view_box(arena: &Arena) -> (f64, f64, f64, f64) {
    let mut r = radius(arena) + 0.05;
    if arena.light.intensity > 0.0 {
        r = r.max(arena.light.position.truncate().length() + 0.15);
    }
    (-r, -r - TITLE_BAND_M, 2.0 * r, 2.0 * r + TITLE_BAND_M)
}

fn grey(g: u8) -> String {
    format!("#{g:02x}{g:02x}{g:02x}")
}

/// The static scene: floor (clipped to the arena's inside), walls and the light if it is on.
pub(crate) fn scene(rec: &Recording) -> String {
    let arena = &rec.arena;
    let mut s = String::new();
    // The arena's inside: the walls' inner corners, by angle.
    let mut corners: Vec<(f64, f64)> = arena.walls[..arena.enclosing_walls.min(arena.walls.len())]
        .iter()
        .flat_map(|w| {
            let inner = w.centre - w.across * w.half_thickness;
            [-1.0, 1.0].map(|side| {
                let p = inner + w.along * (side * w.half_length);
                (p.x, p.y)
            })
        })
        .collect();
    corners.sort_by(|a, b| a.1.atan2(a.0).total_cmp(&b.1.atan2(b.0)));
    let points: Vec<String> = corners
        .iter()
        .map(|(x, y)| format!("{x:.4},{:.4}", -y))
        .collect();
    let f = &rec.floor;
    let _ = write!(
        s,
        "<defs><clipPath id=\"arena-inside\"><polygon points=\"{}\"/></clipPath></defs>\n\
         <g id=\"floor\" clip-path=\"url(#arena-inside)\" shape-rendering=\"crispEdges\">\n\
         <polygon points=\"{}\" fill=\"{}\"/>\n",
        points.join(" "),
        points.join(" "),
        grey(f.background)
    );
    for &(i, j, w, h, g) in &f.rects {
        let _ = writeln!(
            s,
            "<rect x=\"{:.4}\" y=\"{:.4}\" width=\"{:.4}\" height=\"{:.4}\" fill=\"{}\"/>",
            -f.half + i as f64 * FLOOR_CELL_M,
            -f.half + j as f64 * FLOOR_CELL_M,
            w as f64 * FLOOR_CELL_M,
            h as f64 * FLOOR_CELL_M,
            grey(g)
        );
    }
    s.push_str("</g>\n<g id=\"walls\" stroke=\"#333\" stroke-linecap=\"square\">\n");
    for w in &arena.walls {
        let (a, b) = (
            w.centre - w.along * w.half_length,
            w.centre + w.along * w.half_length,
        );
        let _ = writeln!(
            s,
            "<line x1=\"{:.4}\" y1=\"{:.4}\" x2=\"{:.4}\" y2=\"{:.4}\" stroke-width=\"{:.4}\"/>",
            a.x,
            -a.y,
            b.x,
            -b.y,
            2.0 * w.half_thickness
        );
    }
    s.push_str("</g>\n");
    let light = &arena.light;
    if light.intensity > 0.0 {
        let _ = writeln!(
            s,
            "<g id=\"light\"><circle cx=\"{x:.4}\" cy=\"{y:.4}\" r=\"0.04\" fill=\"#ffd400\" \
             stroke=\"#c08000\" stroke-width=\"0.006\"/>{}</g>",
            label(light.position.x, -light.position.y + 0.1, 0.05, "light"),
            x = light.position.x,
            y = -light.position.y,
        );
    }
    s
}

/// Centred text at (x, y) of height `size` (m), drawn at 100 times the size and scaled down:
/// some renderers hint fonts badly at sizes below one unit.
fn label(x: f64, y: f64, size: f64, text: &str) -> String {
    format!(
        "<text transform=\"scale(0.01)\" x=\"{:.1}\" y=\"{:.1}\" font-size=\"{:.1}\" \
         text-anchor=\"middle\" font-family=\"sans-serif\">{text}</text>",
        100.0 * x,
        100.0 * y,
        100.0 * size
    )
}

/// A distinct colour for robot `i` of `n`.
pub(crate) fn robot_colour(i: usize, n: usize) -> String {
    let hue = (i as f64 * 360.0 / n.max(1) as f64) % 360.0;
    format!("hsl({hue:.0},75%,42%)")
}

/// The title line: mission, seed and final score.
pub(crate) fn title(rec: &Recording) -> String {
    format!("{}, seed {}: score {}", rec.mission, rec.seed, rec.score)
}

/// The SVG picture: scene, one trajectory polyline per robot, final poses with heading ticks.
pub(crate) fn picture(rec: &Recording) -> String {
    let (x, y, w, h) = view_box(&rec.arena);
    let n = rec.frames.first().map_or(0, |f| f.poses.len());
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{x:.3} {y:.3} {w:.3} {h:.3}\" \
         width=\"800\" height=\"{:.0}\" data-mission=\"{}\" data-seed=\"{}\" data-score=\"{}\">\n\
         <title>{}</title>\n",
        800.0 * h / w,
        rec.mission,
        rec.seed,
        rec.score,
        title(rec)
    );
    let _ = writeln!(
        s,
        "<rect x=\"{x:.3}\" y=\"{y:.3}\" width=\"{w:.3}\" height=\"{h:.3}\" fill=\"#fff\"/>"
    );
    s.push_str(&scene(rec));
    s.push_str(&label(0.0, y + 0.1, 0.07, &title(rec)));
    s.push('\n');
    s.push_str("<g id=\"trajectories\" fill=\"none\" stroke-width=\"0.006\" opacity=\"0.85\">\n");
    for i in 0..n {
        let points: Vec<String> = rec
            .frames
            .iter()
            .map(|f| format!("{:.3},{:.3}", f.poses[i][0], -f.poses[i][1]))
            .collect();
        let _ = writeln!(
            s,
            "<polyline stroke=\"{}\" points=\"{}\"/>",
            robot_colour(i, n),
            points.join(" ")
        );
    }
    s.push_str("</g>\n<g id=\"robots\" stroke=\"#000\" stroke-width=\"0.004\">\n");
    if let Some(last) = rec.frames.last() {
        for (i, p) in last.poses.iter().enumerate() {
            let (cx, cy) = (p[0], -p[1]);
            let (tx, ty) = (
                cx + BODY_RADIUS_M * p[2].cos(),
                cy - BODY_RADIUS_M * p[2].sin(),
            );
            let _ = writeln!(
                s,
                "<circle cx=\"{cx:.4}\" cy=\"{cy:.4}\" r=\"{BODY_RADIUS_M}\" fill=\"{}\"/>\
                 <line x1=\"{cx:.4}\" y1=\"{cy:.4}\" x2=\"{tx:.4}\" y2=\"{ty:.4}\"/>",
                robot_colour(i, n)
            );
        }
    }
    s.push_str("</g>\n</svg>\n");
    s
}
