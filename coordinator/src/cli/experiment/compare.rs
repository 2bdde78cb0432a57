//! `arlequin report DIR --compare OTHER`: the cells (mission and method) that two studies share,
//! compared design by design on the same seeds, as when the same study is run with two module
//! sets. Design k of a cell has the same seed in both studies (a study's design seeds depend on its
//! seed, the method, the mission and k alone), hence the same assessment seeds and ensemble
//! members, so the pairs differ only in what the two studies were given differently. Written as
//! `comparison-<OTHER's directory name>.md` in DIR, so that one study can be compared with several.

use super::report::{self, PairedTest, Table, markdown_table, median, num};
use super::results::{DesignRecord, Results, write_atomic};
use crate::cli::CliError;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The comparison of two studies.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The study reported (DIR).
    pub this: Source,
    /// The study it is compared with (OTHER).
    pub other: Source,
    /// The cells both have, in DIR's order (mission, then method).
    pub cells: Vec<CellComparison>,
    /// Cells that only one of them has (`mission:method`).
    pub unshared: Vec<String>,
    /// Ensemble members the two share (the same member parameters in both), from member 0.
    pub shared_members: usize,
}

/// What names a study in the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Source {
    /// Its directory.
    pub dir: String,
    /// Its module set (Arlequin), if its configuration names one.
    pub modules: Option<String>,
    /// Budget per design.
    pub budget: u64,
}

/// One shared cell.
#[derive(Debug, Clone, Serialize)]
pub struct CellComparison {
    /// Mission name.
    pub mission: String,
    /// Method name.
    pub method: String,
    /// Designs present in both (same index, same seed).
    pub pairs: usize,
    /// DIR's side.
    pub this: Side,
    /// OTHER's side.
    pub other: Side,
    /// Paired tests of DIR minus OTHER on the design-model means, the pseudo-reality means and
    /// the drops, in that order.
    pub tests: Vec<PairedTest>,
    /// In how many of the shared members the median drop of DIR's designs is below OTHER's.
    pub members_with_lower_drop: usize,
}

/// One study's designs of a shared cell, over the paired designs.
#[derive(Debug, Clone, Serialize)]
pub struct Side {
    /// Median of the design-model means.
    pub design_model_median: f64,
    /// Median of the pseudo-reality means.
    pub pseudo_reality_median: f64,
    /// Median of the drops.
    pub median_drop: f64,
    /// Per shared member, the median of the drops to that member.
    pub member_median_drops: Vec<f64>,
}

/// The quantities the paired tests compare, in [`CellComparison::tests`] order.
const QUANTITIES: [&str; 3] = ["design-model mean", "pseudo-reality mean", "drop"];

fn side(designs: &[&DesignRecord], members: usize) -> Side {
    let of = |f: &dyn Fn(&DesignRecord) -> f64| {
        median(&designs.iter().map(|d| f(d)).collect::<Vec<_>>())
    };
    Side {
        design_model_median: of(&|d| d.design_model_mean()),
        pseudo_reality_median: of(&|d| d.pseudo_reality_mean()),
        median_drop: of(&|d| d.drop()),
        member_median_drops: (0..members).map(|k| of(&|d| d.member_drop(k))).collect(),
    }
}

fn source(dir: &Path, results: &Results) -> Source {
    Source {
        dir: dir.display().to_string(),
        modules: results
            .config
            .modules
            .as_ref()
            .map(|p| p.display().to_string()),
        budget: results.config.budget,
    }
}

/// Compares `this` (the study in `this_dir`) with `other`. Refused when a design of a shared cell
/// has another seed in `other` (the studies are then not on the same seeds) or when the studies
/// share no cell.
pub fn of(
    this_dir: &Path,
    this: &Results,
    other_dir: &Path,
    other: &Results,
) -> Result<Comparison, CliError> {
    let shared_members = this
        .ensemble
        .iter()
        .zip(&other.ensemble)
        .take_while(|(a, b)| a == b)
        .count();
    let mut cells = Vec::new();
    let mut unshared = Vec::new();
    for mission in &this.missions {
        for method in &this.methods {
            let (a, b) = (this.cell(mission, method), other.cell(mission, method));
            if b.is_empty() {
                unshared.push(format!("{mission}:{method}"));
                continue;
            }
            let mut pairs: Vec<(&DesignRecord, &DesignRecord)> = Vec::new();
            for x in &a {
                let Some(y) = b.iter().find(|y| y.design == x.design) else {
                    continue;
                };
                if x.seed != y.seed {
                    return Err(CliError::usage(format!(
                        "design {} of {mission}:{method} has seed {} in {} and {} in {}: the \
                         studies are not on the same seeds (their configurations must have the \
                         same `seed`)",
                        x.design,
                        x.seed,
                        this_dir.display(),
                        y.seed,
                        other_dir.display()
                    )));
                }
                pairs.push((x, y));
            }
            let (da, db): (Vec<_>, Vec<_>) = pairs.iter().copied().unzip();
            let quantity: [fn(&DesignRecord) -> f64; 3] = [
                DesignRecord::design_model_mean,
                DesignRecord::pseudo_reality_mean,
                DesignRecord::drop,
            ];
            let tests = quantity
                .iter()
                .zip(QUANTITIES)
                .map(|(f, name)| {
                    let diffs: Vec<f64> = pairs.iter().map(|(x, y)| f(x) - f(y)).collect();
                    report::signed_rank(name, "this minus other", &diffs)
                })
                .collect();
            let (this_side, other_side) = (side(&da, shared_members), side(&db, shared_members));
            let members_with_lower_drop = this_side
                .member_median_drops
                .iter()
                .zip(&other_side.member_median_drops)
                .filter(|(x, y)| x < y)
                .count();
            cells.push(CellComparison {
                mission: mission.clone(),
                method: method.clone(),
                pairs: pairs.len(),
                this: this_side,
                other: other_side,
                tests,
                members_with_lower_drop,
            });
        }
    }
    for mission in &other.missions {
        for method in &other.methods {
            if this.cell(mission, method).is_empty() && !other.cell(mission, method).is_empty() {
                unshared.push(format!("{mission}:{method}"));
            }
        }
    }
    if cells.is_empty() {
        return Err(CliError::usage(format!(
            "{} and {} share no cell (mission and method): nothing to compare",
            this_dir.display(),
            other_dir.display()
        )));
    }
    Ok(Comparison {
        this: source(this_dir, this),
        other: source(other_dir, other),
        cells,
        unshared,
        shared_members,
    })
}

fn cell_table(c: &CellComparison) -> Table {
    let medians = [
        (c.this.design_model_median, c.other.design_model_median),
        (c.this.pseudo_reality_median, c.other.pseudo_reality_median),
        (c.this.median_drop, c.other.median_drop),
    ];
    Table {
        header: [
            "quantity",
            "median, this",
            "median, other",
            "pairs",
            "V",
            "p-value",
            "pseudo-median of this - other",
            "at 95 %",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows: c
            .tests
            .iter()
            .zip(medians)
            .map(|(t, (x, y))| {
                vec![
                    t.first.clone(),
                    num(x),
                    num(y),
                    t.pairs.to_string(),
                    format!("{}", t.statistic),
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

fn describe(s: &Source) -> String {
    let modules = s.modules.as_deref().unwrap_or("no module set named");
    format!(
        "`{}` (budget {} runs per design; modules: {modules})",
        s.dir, s.budget
    )
}

/// The file name of the comparison with the study in `other`: `comparison-<its directory
/// name>.md` (`comparison.md` when `other` has no name, such as `..`).
pub fn file_name(other: &Path) -> String {
    let name = other
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()));
    match name {
        Some(n) if !n.is_empty() => format!("comparison-{n}.md"),
        _ => "comparison.md".to_owned(),
    }
}

/// Writes the comparison into `dir` under [`file_name`]; returns its path.
pub fn write(c: &Comparison, dir: &Path) -> Result<PathBuf, CliError> {
    let mut md = String::from("# Comparison of two studies on the same seeds\n\n");
    let _ = writeln!(
        md,
        "This study: {}. Other study: {}. Design k of a cell has the same seed, hence the same \
         assessment seeds, in both; each row tests this study's design k minus the other's \
         (two-sided paired Wilcoxon signed-rank tests at the 95 % level). A positive drop is a \
         loss in both models' direction.\n",
        describe(&c.this),
        describe(&c.other)
    );
    if !c.unshared.is_empty() {
        let _ = writeln!(
            md,
            "Cells in only one of the studies (not compared): {}.\n",
            c.unshared.join(", ")
        );
    }
    for cell in &c.cells {
        let _ = writeln!(md, "## {} x {}\n", cell.mission, cell.method);
        markdown_table(&mut md, &cell_table(cell));
        if c.shared_members > 0 {
            let drops = |s: &Side| {
                s.member_median_drops
                    .iter()
                    .map(|&x| num(x))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(
                md,
                "Over the {} ensemble members both studies share, the median drop is lower in \
                 this study in {} of them (medians per member, this: {}; other: {}).\n",
                c.shared_members,
                cell.members_with_lower_drop,
                drops(&cell.this),
                drops(&cell.other)
            );
        }
    }
    let path = dir.join(file_name(Path::new(&c.other.dir)));
    write_atomic(&path, &md)?;
    Ok(path)
}
