//! The figures of the report: per mission, notched boxplots of the designs' mean assessment
//! scores, methods side by side and, per method, the design model next to pseudo-reality;
//! drawn with plotters (box, notches, median, whiskers and outliers drawn here) as SVG and PNG
//! with the bundled DejaVu Sans font.

use super::report::{MissionReport, Report};
use crate::cli::CliError;
use coordinator::stats::BoxStats;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
/// The family name the figures use.
pub(super) const FAMILY: &str = "sans-serif";
/// Figure size, pixels.
pub(super) const SIZE: (u32, u32) = (900, 560);
/// Half the width of a box, in x units (a box every unit, a gap between methods).
const HALF_WIDTH: f64 = 0.35;
/// Fill of the design-model boxes and of the pseudo-reality boxes.
const FILLS: [RGBColor; 2] = [RGBColor(255, 255, 255), RGBColor(170, 170, 170)];
/// Legend of the two models.
const MODELS: [&str; 2] = ["simulation (design model)", "pseudo-reality"];

pub(super) fn register_font() -> Result<(), CliError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(CliError {
            code: 1,
            message: "the bundled font cannot be read".to_owned(),
        })
    }
}

/// Writes `<mission>.svg` and `<mission>.png` into `dir` for every mission; returns the paths.
pub fn write_all(report: &Report, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    register_font()?;
    let mut written = Vec::new();
    for m in &report.missions {
        let svg_path = dir.join(format!("{}.svg", m.mission));
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
            draw(&root, m).map_err(|e| draw_error(&svg_path, e))?;
        }
        super::results::write_atomic(&svg_path, &svg)?;
        written.push(svg_path);
        let png_path = dir.join(format!("{}.png", m.mission));
        {
            let root = BitMapBackend::new(&png_path, SIZE).into_drawing_area();
            draw(&root, m).map_err(|e| draw_error(&png_path, e))?;
        }
        written.push(png_path);
    }
    if let Some(e) = &report.ensemble {
        written.extend(super::ensemble_plot::write_all(e, dir)?);
    }
    Ok(written)
}

pub(super) fn draw_error(path: &Path, e: String) -> CliError {
    CliError {
        code: 1,
        message: format!("cannot draw {}: {e}", path.display()),
    }
}

/// The x position of the box of method `i` in model `model` (0 design, 1 pseudo-reality).
fn x_of(i: usize, model: usize) -> f64 {
    2.5 * i as f64 + model as f64
}

fn y_range(m: &MissionReport) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in &m.methods {
        for s in [&r.design_model, &r.pseudo_reality].into_iter().flatten() {
            let (a, b) = s.extent();
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.06 * (hi - lo)
    } else {
        1.0_f64.max(0.1 * hi.abs())
    };
    (lo - pad, hi + pad)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    m: &MissionReport,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let n = m.methods.len().max(1);
    let (y0, y1) = y_range(m);
    let x1 = x_of(n - 1, 1) + 0.8;
    let mut chart = ChartBuilder::on(root)
        .caption(&m.mission, (FAMILY, 24))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.8..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc("mean score over the assessment seeds")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()
        .map_err(err)?;
    for (i, r) in m.methods.iter().enumerate() {
        for (model, s) in [&r.design_model, &r.pseudo_reality].into_iter().enumerate() {
            if let Some(s) = s {
                draw_box(&mut chart, x_of(i, model), s, &FILLS[model]).map_err(err)?;
            }
        }
        let (px, py) = chart.backend_coord(&(x_of(i, 0) + 0.5, y0));
        let style = TextStyle::from((FAMILY, 16).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top))
            .color(&BLACK);
        root.draw(&Text::new(r.method.clone(), (px, py + 8), style))
            .map_err(err)?;
    }
    // Legend, top right inside the plot.
    let (lx, ly) = chart.backend_coord(&(x1, y1));
    for (k, label) in MODELS.iter().enumerate() {
        let top = ly + 10 + 22 * k as i32;
        let left = lx - 230;
        root.draw(&Rectangle::new(
            [(left, top), (left + 16, top + 14)],
            FILLS[k].filled(),
        ))
        .map_err(err)?;
        root.draw(&Rectangle::new(
            [(left, top), (left + 16, top + 14)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        let style = TextStyle::from((FAMILY, 14).into_font())
            .pos(Pos::new(HPos::Left, VPos::Top))
            .color(&BLACK);
        root.draw(&Text::new(label.to_string(), (left + 22, top), style))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

pub(super) type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One notched box: the notched outline between the quartiles, the median across the notch,
/// whiskers with caps, and the outliers as circles.
fn draw_box<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x: f64,
    s: &BoxStats,
    fill: &RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let w = HALF_WIDTH;
    let inner = w / 2.0;
    let outline = vec![
        (x - w, s.q1),
        (x - w, s.notch_low),
        (x - inner, s.median),
        (x - w, s.notch_high),
        (x - w, s.q3),
        (x + w, s.q3),
        (x + w, s.notch_high),
        (x + inner, s.median),
        (x + w, s.notch_low),
        (x + w, s.q1),
    ];
    let line = BLACK.stroke_width(1);
    chart.draw_series(std::iter::once(Polygon::new(
        outline.clone(),
        fill.filled(),
    )))?;
    let mut closed = outline;
    closed.push((x - w, s.q1));
    chart.draw_series(std::iter::once(PathElement::new(closed, line)))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x - inner, s.median), (x + inner, s.median)],
        BLACK.stroke_width(3),
    )))?;
    let cap = w / 2.0;
    for (from, to) in [(s.q1, s.whisker_low), (s.q3, s.whisker_high)] {
        chart.draw_series([
            PathElement::new(vec![(x, from), (x, to)], line),
            PathElement::new(vec![(x - cap, to), (x + cap, to)], line),
        ])?;
    }
    chart.draw_series(
        s.outliers
            .iter()
            .map(|y| Circle::new((x, *y), 3, BLACK.stroke_width(1))),
    )?;
    Ok(())
}
