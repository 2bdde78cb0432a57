//! The report across the pseudo-reality ensemble (when `results.json` holds ensemble scores):
//! per mission and method the drop in each member, as the report defines it for the single
//! pseudo-reality (the median over the designs of design-model mean minus member mean, and the
//! relative drop of the medians), summarised over the members; and for each finding the report
//! draws from the single pseudo-reality (which method drops least, which drops most, the rank
//! inversion between EvoStick and Chocolate) the number of members in which it holds.

use super::report::{Table, escape, html_table, markdown_table, num};
use super::results::{DesignRecord, Results, minimised};
use coordinator::stats::Summary;
use serde::Serialize;
use std::fmt::Write as _;

/// The ensemble part of a report.
#[derive(Debug, Clone, Serialize)]
pub struct EnsembleReport {
    /// Members of the ensemble.
    pub members: usize,
    /// One entry per mission, in configuration order.
    pub missions: Vec<MissionEnsemble>,
}

/// The ensemble statistics of one mission.
#[derive(Debug, Clone, Serialize)]
pub struct MissionEnsemble {
    /// Mission name.
    pub mission: String,
    /// One entry per method, in configuration order.
    pub methods: Vec<MethodEnsemble>,
    /// The findings, each in the single pseudo-reality and counted over the members.
    pub findings: Vec<Finding>,
}

/// The drops of one method on one mission.
#[derive(Debug, Clone, Serialize)]
pub struct MethodEnsemble {
    /// Method name.
    pub method: String,
    /// Median over the designs of the drop to the single pseudo-reality (the report's
    /// `median_drop`).
    pub pseudo_reality_drop: f64,
    /// Relative drop of the medians to the single pseudo-reality.
    pub pseudo_reality_relative_drop: f64,
    /// Median over the designs of the drop to each member, member by member.
    pub member_drops: Vec<f64>,
    /// Relative drop of the medians to each member, member by member.
    pub member_relative_drops: Vec<f64>,
    /// `member_drops` summarised over the members.
    pub drop: Option<Summary>,
    /// `member_relative_drops` summarised over the members.
    pub relative_drop: Option<Summary>,
}

/// One finding: whether it holds in the single pseudo-reality, and in how many members.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// What is found, e.g. `chocolate drops least`.
    pub finding: String,
    /// Whether it holds in the single pseudo-reality.
    pub in_pseudo_reality: bool,
    /// Members in which it holds.
    pub members_holding: usize,
    /// Members in all.
    pub members: usize,
}

/// The finite values of `v`.
fn finite(v: &[f64]) -> Vec<f64> {
    v.iter().copied().filter(|x| x.is_finite()).collect()
}

/// The median of the finite values (R's type 7), NaN for none.
fn median(v: &[f64]) -> f64 {
    Summary::of(&finite(v)).map_or(f64::NAN, |s| s.median)
}

/// The assessment of one cell in one model: medians over the designs.
struct Cell {
    design_model: f64,
    other: f64,
    drop: f64,
}

impl Cell {
    fn of(designs: &[&DesignRecord], other: impl Fn(&DesignRecord) -> f64, drop: f64) -> Cell {
        let dm: Vec<f64> = designs.iter().map(|d| d.design_model_mean()).collect();
        let o: Vec<f64> = designs.iter().map(|d| other(d)).collect();
        Cell {
            design_model: median(&dm),
            other: median(&o),
            drop,
        }
    }

    /// The relative drop of the medians, (design model - other) / |design model|, in the
    /// mission's direction (NaN when the design-model median is 0).
    fn relative(&self, minimise: bool) -> f64 {
        let d = (self.design_model - self.other) / self.design_model.abs();
        let d = if minimise { -d } else { d };
        if d.is_finite() { d } else { f64::NAN }
    }
}

/// Computes the ensemble report; `None` when the results hold no ensemble scores.
pub fn of(results: &Results) -> Option<EnsembleReport> {
    let k = results.ensemble.len();
    if k == 0 || results.designs.iter().all(|d| d.ensemble_scores.is_empty()) {
        return None;
    }
    let missions = results
        .missions
        .iter()
        .map(|mission| {
            let minimise = minimised(mission);
            // cells[method][0] is the single pseudo-reality, cells[method][1 + j] member j.
            let cells: Vec<(String, Vec<Cell>)> = results
                .methods
                .iter()
                .map(|m| {
                    let designs = results.cell(mission, m);
                    let drops = |f: &dyn Fn(&DesignRecord) -> f64| {
                        median(&designs.iter().map(|d| f(d)).collect::<Vec<f64>>())
                    };
                    let mut v = vec![Cell::of(
                        &designs,
                        DesignRecord::pseudo_reality_mean,
                        drops(&DesignRecord::drop),
                    )];
                    for j in 0..k {
                        let drop = drops(&|d: &DesignRecord| d.member_drop(j));
                        v.push(Cell::of(&designs, |d| d.member_mean(j), drop));
                    }
                    (m.clone(), v)
                })
                .collect();
            let methods = cells
                .iter()
                .map(|(method, v)| {
                    let drops: Vec<f64> = v[1..].iter().map(|c| c.drop).collect();
                    let relative: Vec<f64> = v[1..].iter().map(|c| c.relative(minimise)).collect();
                    MethodEnsemble {
                        method: method.clone(),
                        pseudo_reality_drop: v[0].drop,
                        pseudo_reality_relative_drop: v[0].relative(minimise),
                        drop: Summary::of(&finite(&drops)),
                        relative_drop: Summary::of(&finite(&relative)),
                        member_drops: drops,
                        member_relative_drops: relative,
                    }
                })
                .collect();
            MissionEnsemble {
                mission: mission.clone(),
                methods,
                findings: findings(&cells, k, minimise),
            }
        })
        .collect();
    Some(EnsembleReport {
        members: k,
        missions,
    })
}

/// The findings of one mission; `cells[method][model]` with model 0 the single pseudo-reality.
fn findings(cells: &[(String, Vec<Cell>)], k: usize, minimise: bool) -> Vec<Finding> {
    let mut out = Vec::new();
    let count = |holds: &dyn Fn(usize) -> bool| Finding {
        finding: String::new(),
        in_pseudo_reality: holds(0),
        members_holding: (1..=k).filter(|m| holds(*m)).count(),
        members: k,
    };
    if cells.len() >= 2 {
        for (i, (method, _)) in cells.iter().enumerate() {
            // Least (most): no other method has a smaller (larger) median drop.
            let least = |m: usize| {
                let own = cells[i].1[m].drop;
                own.is_finite()
                    && cells
                        .iter()
                        .all(|(_, c)| c[m].drop.is_nan() || c[m].drop >= own)
            };
            let most = |m: usize| {
                let own = cells[i].1[m].drop;
                own.is_finite()
                    && cells
                        .iter()
                        .all(|(_, c)| c[m].drop.is_nan() || c[m].drop <= own)
            };
            out.push(Finding {
                finding: format!("{method} drops least"),
                ..count(&least)
            });
            out.push(Finding {
                finding: format!("{method} drops most"),
                ..count(&most)
            });
        }
    }
    let find = |name: &str| cells.iter().find(|(m, _)| m == name).map(|(_, c)| c);
    if let (Some(evo), Some(choc)) = (find("evostick"), find("chocolate")) {
        // Better means higher, lower on a minimised mission.
        let sign = if minimise { -1.0 } else { 1.0 };
        let inversion = |m: usize| {
            sign * (evo[m].design_model - choc[m].design_model) >= 0.0
                && sign * (evo[m].other - choc[m].other) < 0.0
        };
        out.push(Finding {
            finding: "rank inversion: evostick at least as good as chocolate in the design \
                      model, worse in pseudo-reality"
                .to_owned(),
            ..count(&inversion)
        });
    }
    out
}

fn cell(x: f64, percent: bool) -> String {
    if percent && x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        num(x)
    }
}

fn spread(s: &Option<Summary>, percent: bool) -> Vec<String> {
    match s {
        Some(s) => [s.min, s.q1, s.median, s.q3, s.max]
            .map(|x| cell(x, percent))
            .to_vec(),
        None => vec!["-".to_owned(); 5],
    }
}

fn drops_table(m: &MissionEnsemble) -> Table {
    let mut rows = Vec::new();
    for r in &m.methods {
        for (what, single, s, percent) in [
            ("drop", r.pseudo_reality_drop, &r.drop, false),
            (
                "relative drop",
                r.pseudo_reality_relative_drop,
                &r.relative_drop,
                true,
            ),
        ] {
            let mut row = vec![r.method.clone(), what.to_owned(), cell(single, percent)];
            row.extend(spread(s, percent));
            rows.push(row);
        }
    }
    let header = [
        "method",
        "median over designs of",
        "pseudo-reality",
        "members: min",
        "q1",
        "median",
        "q3",
        "max",
    ];
    Table {
        header: header.map(str::to_owned).to_vec(),
        rows,
    }
}

fn findings_table(m: &MissionEnsemble) -> Table {
    let rows = m
        .findings
        .iter()
        .map(|f| {
            vec![
                f.finding.clone(),
                if f.in_pseudo_reality { "yes" } else { "no" }.to_owned(),
                format!("{} of {}", f.members_holding, f.members),
            ]
        })
        .collect();
    Table {
        header: ["finding", "in pseudo-reality", "members where it holds"]
            .map(str::to_owned)
            .to_vec(),
        rows,
    }
}

/// Writes one mission's ensemble section (figure, drops, findings) into both documents.
pub fn write_mission(md: &mut String, html: &mut String, m: &MissionEnsemble, members: usize) {
    let title = format!("Across the pseudo-reality ensemble ({members} members)");
    let _ = writeln!(md, "### {title}\n");
    let _ = writeln!(md, "![{0} ensemble]({0}-ensemble.svg)\n", m.mission);
    let _ = writeln!(html, "<h3>{}</h3>", escape(&title));
    let _ = writeln!(
        html,
        "<img src=\"{0}-ensemble.svg\" alt=\"{0} ensemble\">",
        escape(&m.mission)
    );
    let text = "Each member's drop is the median over the designs of design-model mean minus \
                member mean (as the median drop above); the relative drop is that of the \
                medians, (design-model median - member median) / |design-model median|. A \
                method drops least (most) in a member when no other method's drop is smaller \
                (larger) there.";
    let _ = writeln!(md, "{text}\n");
    let _ = writeln!(html, "<p>{}</p>", escape(text));
    markdown_table(md, &drops_table(m));
    html_table(html, &drops_table(m));
    markdown_table(md, &findings_table(m));
    html_table(html, &findings_table(m));
}

/// Writes the members' definitions into both documents.
pub fn write_members(md: &mut String, html: &mut String, results: &Results) {
    let title = "The pseudo-reality ensemble";
    let text = "Each member is a simulation model whose parameters are drawn uniformly from \
                ranges around the design model that hold the single pseudo-reality's values \
                (docs/study/README.md gives the ranges and why); every best design is assessed \
                on the same seeds in each member.";
    let _ = writeln!(md, "## {title}\n\n{text}\n");
    let _ = writeln!(html, "<h2>{title}</h2>\n<p>{}</p>", escape(text));
    let mut header = vec!["member".to_owned(), "seed".to_owned()];
    header.extend(
        coordinator::study::ensemble::RANGES
            .iter()
            .map(|r| r.field.to_owned()),
    );
    let rows = results
        .ensemble
        .iter()
        .map(|m| {
            let mut row = vec![m.member.to_string(), m.seed.to_string()];
            row.extend(
                coordinator::study::ensemble::values(&m.model)
                    .iter()
                    .map(|v| format!("{v}")),
            );
            row
        })
        .collect();
    let table = Table { header, rows };
    markdown_table(md, &table);
    html_table(html, &table);
}
