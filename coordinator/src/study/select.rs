//! Which designs of a study one run covers: a range of design indices (`--design-range A..B`)
//! of some cells (`--cells MISSION:METHOD,...`), checked against the configuration. A study in
//! parts runs one selection per part; the whole study is the selection of every design of every
//! cell.

use super::config::Plan;
use crate::failure::Failure;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// A cell of a study: one method on one mission, written `MISSION:METHOD`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// The mission's name.
    pub mission: String,
    /// The method's name.
    pub method: String,
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.mission, self.method)
    }
}

/// Parses `MISSION:METHOD` (names are checked against a configuration by [`Selection::new`]).
pub fn parse_cell(text: &str) -> Result<Cell, String> {
    let error = || format!("\"{text}\": expected MISSION:METHOD, such as foraging:chocolate");
    let (mission, method) = text.split_once(':').ok_or_else(error)?;
    if mission.is_empty() || method.is_empty() || method.contains(':') {
        return Err(error());
    }
    Ok(Cell {
        mission: mission.to_owned(),
        method: method.to_owned(),
    })
}

/// The designs a run covers: designs `designs` of each cell of `cells`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    /// Design indices, from 0, end excluded.
    pub designs: Range<u32>,
    /// The cells as (mission, method) indices into the plan's lists, in plan order (missions,
    /// then methods), each once.
    pub cells: Vec<(usize, usize)>,
}

/// Every cell of `plan`, in plan order.
fn every_cell(plan: &Plan) -> Vec<(usize, usize)> {
    let methods = plan.methods.len();
    (0..plan.missions.len())
        .flat_map(|k| (0..methods).map(move |m| (k, m)))
        .collect()
}

/// The names of every cell of `plan`, in plan order.
pub fn cell_names(plan: &Plan) -> Vec<String> {
    every_cell(plan)
        .into_iter()
        .map(|(k, m)| format!("{}:{}", plan.missions[k].name, plan.methods[m].name))
        .collect()
}

impl Selection {
    /// Every design of every cell.
    pub fn whole(plan: &Plan) -> Selection {
        Selection {
            designs: 0..plan.config.designs,
            cells: every_cell(plan),
        }
    }

    /// Designs `designs` (default: all) of `cells` (default: all), checked against `plan`: the
    /// range must lie within the configuration's `designs`, each cell must be one of the
    /// configuration's and given once; the errors (exit 2) say what is allowed.
    pub fn new(
        plan: &Plan,
        designs: Option<Range<u32>>,
        cells: &[Cell],
    ) -> Result<Selection, Failure> {
        let count = plan.config.designs;
        let designs = designs.unwrap_or(0..count);
        crate::design_range::check_within(
            &designs,
            count,
            "the configuration",
            &format!("designs = {count}"),
        )
        .map_err(Failure::usage)?;
        if cells.is_empty() {
            return Ok(Selection {
                designs,
                cells: every_cell(plan),
            });
        }
        let mut chosen = Vec::new();
        for cell in cells {
            let k = plan.missions.iter().position(|m| m.name == cell.mission);
            let m = plan.methods.iter().position(|m| m.name == cell.method);
            let (Some(k), Some(m)) = (k, m) else {
                return Err(Failure::usage(format!(
                    "--cells: {cell} is not a cell of the configuration; allowed: {}",
                    cell_names(plan).join(", ")
                )));
            };
            if chosen.contains(&(k, m)) {
                return Err(Failure::usage(format!("--cells: {cell} is given twice")));
            }
            chosen.push((k, m));
        }
        chosen.sort_unstable();
        Ok(Selection {
            designs,
            cells: chosen,
        })
    }

    /// Whether this is every design of every cell of `plan`.
    pub fn is_whole(&self, plan: &Plan) -> bool {
        *self == Selection::whole(plan)
    }

    /// Whether design `design` of mission `mission` and method `method` (indices into the
    /// plan's lists) is selected.
    pub fn contains(&self, mission: usize, method: usize, design: u32) -> bool {
        self.designs.contains(&design) && self.cells.contains(&(mission, method))
    }

    /// The number of designs selected.
    pub fn len(&self) -> usize {
        self.cells.len() * (self.designs.end - self.designs.start) as usize
    }

    /// Whether nothing is selected (never, for a checked selection).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The selected cells by name, in plan order.
    pub fn cell_list(&self, plan: &Plan) -> Vec<Cell> {
        self.cells
            .iter()
            .map(|&(k, m)| Cell {
                mission: plan.missions[k].name.to_owned(),
                method: plan.methods[m].name.to_owned(),
            })
            .collect()
    }
}
