//! The ensemble figure of each mission, `<mission>-ensemble.svg` and `.png`: per method the
//! drop in each member of the pseudo-reality ensemble (median over the designs) as points over
//! a box of their quartiles and whiskers to the extremes, with the drop in the single
//! pseudo-reality as a red diamond and a dashed line at no drop.

use super::ensemble::{EnsembleReport, MissionEnsemble};
use super::plot::{Chart, FAMILY, SIZE, draw_error, register_font};
use crate::cli::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Half the width of a box, in x units (one method per unit).
const HALF_WIDTH: f64 = 0.3;
/// The marker of the single pseudo-reality.
const SINGLE: RGBColor = RGBColor(200, 30, 30);
/// Fill of the boxes.
const FILL: RGBColor = RGBColor(220, 220, 220);

/// Writes the ensemble figure of every mission into `dir`; returns the paths.
pub fn write_all(report: &EnsembleReport, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    register_font()?;
    let mut written = Vec::new();
    for m in &report.missions {
        let svg_path = dir.join(format!("{}-ensemble.svg", m.mission));
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
            draw(&root, m, report.members).map_err(|e| draw_error(&svg_path, e))?;
        }
        super::results::write_atomic(&svg_path, &svg)?;
        written.push(svg_path);
        let png_path = dir.join(format!("{}-ensemble.png", m.mission));
        {
            let root = BitMapBackend::new(&png_path, SIZE).into_drawing_area();
            draw(&root, m, report.members).map_err(|e| draw_error(&png_path, e))?;
        }
        written.push(png_path);
    }
    Ok(written)
}

/// The lowest and highest drop drawn, padded (more at the top), and always including 0.
fn y_range(m: &MissionEnsemble) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    for r in &m.methods {
        for x in r.member_drops.iter().chain([&r.pseudo_reality_drop]) {
            if x.is_finite() {
                lo = lo.min(*x);
                hi = hi.max(*x);
            }
        }
    }
    let pad = if hi > lo { 0.08 * (hi - lo) } else { 1.0 };
    // Room at the top for the legend.
    (lo - pad, hi + 3.0 * pad)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    m: &MissionEnsemble,
    members: usize,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let n = m.methods.len().max(1);
    let (y0, y1) = y_range(m);
    let x1 = n as f64 - 0.4;
    let caption = format!("{}: drops across {members} pseudo-realities", m.mission);
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.6..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc("drop: median over the designs")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(DashedLineSeries::new(
            vec![(-0.6, 0.0), (x1, 0.0)],
            6,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    for (i, r) in m.methods.iter().enumerate() {
        let x = i as f64;
        if let Some(s) = &r.drop {
            draw_spread(&mut chart, x, [s.min, s.q1, s.median, s.q3, s.max]).map_err(err)?;
        }
        let finite: Vec<f64> = r
            .member_drops
            .iter()
            .copied()
            .filter(|y| y.is_finite())
            .collect();
        let step = if finite.len() > 1 {
            1.6 * HALF_WIDTH / (finite.len() - 1) as f64
        } else {
            0.0
        };
        let start = if finite.len() > 1 {
            -0.8 * HALF_WIDTH
        } else {
            0.0
        };
        chart
            .draw_series(finite.iter().enumerate().map(|(j, y)| {
                Circle::new((x + start + step * j as f64, *y), 3, BLACK.stroke_width(1))
            }))
            .map_err(err)?;
        if r.pseudo_reality_drop.is_finite() {
            let (px, py) = chart.backend_coord(&(x, r.pseudo_reality_drop));
            root.draw(&diamond((px, py))).map_err(err)?;
        }
        let (px, py) = chart.backend_coord(&(x, y0));
        let style = TextStyle::from((FAMILY, 16).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top))
            .color(&BLACK);
        root.draw(&Text::new(r.method.clone(), (px, py + 8), style))
            .map_err(err)?;
    }
    legend(root, &chart, x1, y1).map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// A filled diamond centred on `(x, y)` pixels.
fn diamond(c: (i32, i32)) -> Polygon<(i32, i32)> {
    let (x, y) = c;
    Polygon::new(
        vec![(x, y - 7), (x + 7, y), (x, y + 7), (x - 7, y)],
        SINGLE.filled(),
    )
}

/// The box between the quartiles with the median, and whiskers to the extremes.
fn draw_spread<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x: f64,
    [min, q1, median, q3, max]: [f64; 5],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let w = HALF_WIDTH;
    let line = BLACK.stroke_width(1);
    chart.draw_series([
        Rectangle::new([(x - w, q1), (x + w, q3)], FILL.filled()),
        Rectangle::new([(x - w, q1), (x + w, q3)], line),
    ])?;
    chart.draw_series([
        PathElement::new(
            vec![(x - w, median), (x + w, median)],
            BLACK.stroke_width(3),
        ),
        PathElement::new(vec![(x, q1), (x, min)], line),
        PathElement::new(vec![(x, q3), (x, max)], line),
        PathElement::new(vec![(x - w / 2.0, min), (x + w / 2.0, min)], line),
        PathElement::new(vec![(x - w / 2.0, max), (x + w / 2.0, max)], line),
    ])?;
    Ok(())
}

/// Legend, top right inside the plot.
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    x1: f64,
    y1: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (lx, ly) = chart.backend_coord(&(x1, y1));
    let left = lx - 250;
    let style = || {
        TextStyle::from((FAMILY, 14).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center))
            .color(&BLACK)
    };
    let top = ly + 16;
    root.draw(&Circle::new((left + 8, top), 3, BLACK.stroke_width(1)))?;
    root.draw(&Text::new("one ensemble member", (left + 22, top), style()))?;
    let top = top + 22;
    root.draw(&diamond((left + 8, top)))?;
    root.draw(&Text::new(
        "the single pseudo-reality",
        (left + 22, top),
        style(),
    ))?;
    Ok(())
}
