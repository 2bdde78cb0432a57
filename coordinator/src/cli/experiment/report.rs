//! The report of an experiment: per mission and method the boxplot statistics of the designs'
//! mean assessment scores in both models, paired Wilcoxon signed-rank tests between methods on
//! the drops (design-model mean minus pseudo-reality mean, paired by design index), and every
//! design; written as `report.md` and `report.html`.

use super::results::{DesignRecord, Results, write_atomic};
use crate::cli::CliError;
use coordinator::irace::wilcoxon::{SignedRankMethod, pseudo_median, signed_rank_test};
use coordinator::stats::BoxStats;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Significance level of the paired tests.
pub const ALPHA: f64 = 0.05;

/// The statistics of a whole experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// One entry per mission, in configuration order.
    pub missions: Vec<MissionReport>,
    /// The drops across the pseudo-reality ensemble (when the study has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<super::ensemble::EnsembleReport>,
}

/// The statistics of one mission.
#[derive(Debug, Clone, Serialize)]
pub struct MissionReport {
    /// Mission name.
    pub mission: String,
    /// One entry per method, in configuration order.
    pub methods: Vec<MethodReport>,
    /// The paired tests on the drops, one per pair of methods.
    pub tests: Vec<PairedTest>,
}

/// The statistics of one method on one mission, over its designs' mean assessment scores.
#[derive(Debug, Clone, Serialize)]
pub struct MethodReport {
    /// Method name.
    pub method: String,
    /// Number of designs.
    pub designs: usize,
    /// In the design model (`None` without designs).
    pub design_model: Option<BoxStats>,
    /// In pseudo-reality.
    pub pseudo_reality: Option<BoxStats>,
    /// Median of the drops.
    pub median_drop: f64,
}

/// A two-sided paired Wilcoxon signed-rank test of `drop(first) - drop(second)`.
#[derive(Debug, Clone, Serialize)]
pub struct PairedTest {
    /// First method.
    pub first: String,
    /// Second method.
    pub second: String,
    /// Pairs (designs present for both).
    pub pairs: usize,
    /// Non-zero differences.
    pub n: usize,
    /// V, the sum of the ranks of the positive differences.
    pub statistic: f64,
    /// `exact` or `normal`.
    pub method: String,
    /// Two-sided p-value (NaN with no non-zero difference).
    pub p_value: f64,
    /// Hodges–Lehmann pseudo-median of the differences.
    pub pseudo_median: f64,
    /// Whether p < [`ALPHA`].
    pub significant: bool,
}

/// The median of `v` (R's type 7), NaN for none.
pub(super) fn median(v: &[f64]) -> f64 {
    BoxStats::of(v).map_or(f64::NAN, |s| s.median)
}

impl Report {
    /// Computes the report of `results`.
    pub fn of(results: &Results) -> Report {
        let missions = results
            .missions
            .iter()
            .map(|mission| {
                let cells: Vec<(String, Vec<&DesignRecord>)> = results
                    .methods
                    .iter()
                    .map(|m| (m.clone(), results.cell(mission, m)))
                    .collect();
                let methods = cells
                    .iter()
                    .map(|(method, designs)| {
                        let dm: Vec<f64> = designs.iter().map(|d| d.design_model_mean()).collect();
                        let pr: Vec<f64> =
                            designs.iter().map(|d| d.pseudo_reality_mean()).collect();
                        let drops: Vec<f64> = designs.iter().map(|d| d.drop()).collect();
                        MethodReport {
                            method: method.clone(),
                            designs: designs.len(),
                            design_model: BoxStats::of(&dm),
                            pseudo_reality: BoxStats::of(&pr),
                            median_drop: median(&drops),
                        }
                    })
                    .collect();
                let mut tests = Vec::new();
                for (i, (a, da)) in cells.iter().enumerate() {
                    for (b, db) in &cells[i + 1..] {
                        tests.push(paired(a, da, b, db));
                    }
                }
                MissionReport {
                    mission: mission.clone(),
                    methods,
                    tests,
                }
            })
            .collect();
        Report {
            missions,
            ensemble: super::ensemble::of(results),
        }
    }
}

fn paired(a: &str, da: &[&DesignRecord], b: &str, db: &[&DesignRecord]) -> PairedTest {
    let diffs: Vec<f64> = da
        .iter()
        .filter_map(|x| {
            db.iter()
                .find(|y| y.design == x.design)
                .map(|y| x.drop() - y.drop())
        })
        .collect();
    signed_rank(a, b, &diffs)
}

/// The two-sided signed-rank test of the paired differences `diffs` of `first` minus `second`.
pub(super) fn signed_rank(first: &str, second: &str, diffs: &[f64]) -> PairedTest {
    let t = signed_rank_test(diffs, true);
    PairedTest {
        first: first.to_owned(),
        second: second.to_owned(),
        pairs: diffs.len(),
        n: t.n,
        // + 0.0 turns a negative zero into 0 (a sum of no ranks prints as "-0" otherwise).
        statistic: t.statistic + 0.0,
        method: match t.method {
            SignedRankMethod::Exact => "exact",
            SignedRankMethod::NormalApproximation => "normal",
        }
        .to_owned(),
        p_value: t.p_value,
        pseudo_median: pseudo_median(diffs),
        significant: t.p_value < ALPHA,
    }
}

pub(super) fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        "-".to_owned()
    }
}

/// A table: header and rows of cells.
pub(super) struct Table {
    pub(super) header: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

fn stats_table(m: &MissionReport) -> Table {
    let mut rows = Vec::new();
    for r in &m.methods {
        for (model, s) in [
            ("design model", &r.design_model),
            ("pseudo-reality", &r.pseudo_reality),
        ] {
            let cells = match s {
                Some(s) => vec![
                    num(s.median),
                    num(s.q1),
                    num(s.q3),
                    format!("[{}, {}]", num(s.notch_low), num(s.notch_high)),
                    format!("[{}, {}]", num(s.whisker_low), num(s.whisker_high)),
                ],
                None => vec!["-".to_owned(); 5],
            };
            let mut row = vec![r.method.clone(), model.to_owned(), r.designs.to_string()];
            row.extend(cells);
            row.push(num(r.median_drop));
            rows.push(row);
        }
    }
    Table {
        header: [
            "method",
            "model",
            "designs",
            "median",
            "q1",
            "q3",
            "notch",
            "whiskers",
            "median drop",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows,
    }
}

fn tests_table(m: &MissionReport) -> Table {
    Table {
        header: [
            "drop of",
            "vs",
            "pairs",
            "V",
            "test",
            "p-value",
            "pseudo-median",
            "at 95 %",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows: m
            .tests
            .iter()
            .map(|t| {
                vec![
                    t.first.clone(),
                    t.second.clone(),
                    t.pairs.to_string(),
                    format!("{}", t.statistic),
                    t.method.clone(),
                    num(t.p_value),
                    num(t.pseudo_median),
                    if t.significant {
                        "different"
                    } else {
                        "not different"
                    }
                    .to_owned(),
                ]
            })
            .collect(),
    }
}

fn designs_table(results: &Results, mission: &str) -> Table {
    let mut rows = Vec::new();
    for method in &results.methods {
        for d in results.cell(mission, method) {
            let best = match &d.best_weights {
                Some(w) => format!("network ({} weights in results.json)", w.len()),
                None => d.best.clone(),
            };
            rows.push(vec![
                d.method.clone(),
                d.design.to_string(),
                d.seed.to_string(),
                num(d.final_mean),
                num(d.design_model_mean()),
                num(d.pseudo_reality_mean()),
                num(d.drop()),
                best,
            ]);
        }
    }
    Table {
        header: [
            "method",
            "design",
            "seed",
            "final mean",
            "design model",
            "pseudo-reality",
            "drop",
            "best",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows,
    }
}

/// What stands for a table without rows: only the tables that compare methods can have none.
const NO_ROWS: &str =
    "None: the study has a single method, so there is no pair of methods to compare.";

pub(super) fn markdown_table(out: &mut String, t: &Table) {
    if t.rows.is_empty() {
        let _ = writeln!(out, "{NO_ROWS}\n");
        return;
    }
    let line = |cells: &[String]| {
        let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
        format!("| {} |\n", cells.join(" | ").replace('\n', " "))
    };
    out.push_str(&line(&t.header));
    out.push_str(&line(&vec!["---".to_owned(); t.header.len()]));
    for r in &t.rows {
        out.push_str(&line(r));
    }
    out.push('\n');
}

pub(super) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(super) fn html_table(out: &mut String, t: &Table) {
    if t.rows.is_empty() {
        let _ = writeln!(out, "<p>{NO_ROWS}</p>");
        return;
    }
    out.push_str("<table>\n<tr>");
    for h in &t.header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr>\n");
    for r in &t.rows {
        out.push_str("<tr>");
        for c in r {
            let _ = write!(out, "<td>{}</td>", escape(c));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

fn preamble(results: &Results) -> String {
    let c = &results.config;
    format!(
        "Methods {}; {} designs per method and mission, budget {} runs each, {} robots; each best \
         design assessed on {} fresh seeds in the design model and in pseudo-reality (the same \
         seeds in both); experiment seed {}. Boxes summarise the designs' mean assessment scores \
         (quartiles of R's type 7, notches median ± 1.58 IQR/√n, whiskers to the most extreme \
         design within 1.5 IQR). The drop of a design is its design-model mean minus its \
         pseudo-reality mean (the reverse on a minimised mission such as spc: a positive drop \
         is always a loss); methods are compared by two-sided paired Wilcoxon signed-rank tests \
         on the drops, paired by design index, at the 95 % level.",
        results.methods.join(", "),
        c.designs,
        c.budget,
        results.robots,
        c.assessment_seeds,
        c.seed
    )
}

/// Writes `report.md` and `report.html` into `dir`; returns their paths.
pub fn write(report: &Report, results: &Results, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut md = String::from("# Experiment report\n\n");
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>Experiment report</title>\n<style>body{font-family:sans-serif;max-width:75em;\
         margin:auto}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #999;\
         padding:2px 6px;text-align:right}td:last-child{text-align:left;font-family:monospace;\
         font-size:85%}</style>\n</head>\n<body>\n<h1>Experiment report</h1>\n",
    );
    let intro = preamble(results);
    let _ = writeln!(md, "{intro}\n");
    let _ = writeln!(html, "<p>{}</p>", escape(&intro));
    for (i, m) in report.missions.iter().enumerate() {
        let duration = results.durations_s.get(i).copied().unwrap_or(f64::NAN);
        let _ = writeln!(md, "## {} ({duration} s)\n", m.mission);
        let _ = writeln!(md, "![{0}]({0}.svg)\n", m.mission);
        let _ = writeln!(
            html,
            "<h2>{0} ({duration} s)</h2>\n<img src=\"{0}.svg\" alt=\"{0}\">",
            escape(&m.mission)
        );
        let sections = [
            ("Assessment scores", stats_table(m)),
            ("Paired tests on the drops", tests_table(m)),
            ("Designs", designs_table(results, &m.mission)),
        ];
        for (title, table) in &sections {
            let _ = writeln!(md, "### {title}\n");
            markdown_table(&mut md, table);
            let _ = writeln!(html, "<h3>{title}</h3>");
            html_table(&mut html, table);
        }
        if let Some(ensemble) = &report.ensemble
            && let Some(e) = ensemble.missions.get(i)
        {
            super::ensemble::write_mission(&mut md, &mut html, e, ensemble.members);
        }
    }
    if report.ensemble.is_some() {
        super::ensemble::write_members(&mut md, &mut html, results);
    }
    html.push_str("</body>\n</html>\n");
    let md_path = dir.join("report.md");
    let html_path = dir.join("report.html");
    write_atomic(&md_path, &md)?;
    write_atomic(&html_path, &html)?;
    Ok(vec![md_path, html_path])
}
