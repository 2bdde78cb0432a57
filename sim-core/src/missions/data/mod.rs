//! Missions as data: the mission file format (`arlequin-mission/1`, strict TOML), its parser and
//! canonical printer, and the built-in missions shipped as such files. A file describes a
//! mission completely: the arena (the dodecagon or a polygon of walls, plus boxes), the floor
//! (ordered patches over a default colour), the light, the robots, the duration, the placement
//! and the score, built from the primitives of [`terms`] combined by weights.
//!
//! The canonical text of a definition is what [`MissionDef::to_text`] prints: every field, with
//! defaults written out and reals in Rust's shortest round-trip form, so `parse(print(d)) == d`
//! and `print(parse(print(d))) == print(d)` (property-tested). Two files that differ only in
//! comments, layout or omitted defaults have the same canonical text.

pub mod area;
mod builtin;
mod check;
mod floor;
pub mod region;
pub mod registry;
mod runtime;
pub mod terms;

pub use builtin::{BUILTIN_FILES, builtin_def, builtin_text};
pub use check::check_geometry;
pub use region::{Boundary, Region};
pub use registry::{FileMission, file_digest, register};
pub use runtime::DataMission;
pub use terms::{Estimate, Sampler, Term};

use super::score_rule::Direction;
use serde::{Deserialize, Serialize};

/// The format line every mission file starts with.
pub const FORMAT: &str = "arlequin-mission/1";

/// A floor colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Colour {
    /// BLACK (grey level 0).
    Black,
    /// GRAY50 (127/255).
    Gray,
    /// WHITE (1).
    White,
}

impl Colour {
    /// The grey level the ground sensors read.
    pub fn grey(self) -> f64 {
        use crate::sensors::ground::grey;
        match self {
            Colour::Black => grey::BLACK,
            Colour::Gray => grey::GRAY50,
            Colour::White => grey::WHITE,
        }
    }
}

/// A whole mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionDef {
    /// Always [`FORMAT`].
    pub format: String,
    /// The mission's name (lower case letters, digits and `-`).
    pub name: String,
    /// One line on what the robots must do and how it is scored.
    pub description: String,
    /// Whether a higher or a lower score is better.
    pub direction: Direction,
    /// Robots, unless a run asks for another number.
    pub robots: u32,
    /// Run length, s, unless a run asks for another.
    pub duration_s: u32,
    /// Walls.
    pub arena: ArenaDef,
    /// The floor's colours.
    pub floor: FloorDef,
    /// The light (absent: no light; the light sensors read nothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<LightDef>,
    /// Where robots start.
    pub placement: PlacementDef,
    /// How a run is scored.
    pub score: ScoreDef,
}

/// The walls of a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaDef {
    /// The enclosing walls.
    pub walls: Walls,
    /// Extra static boxes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boxes: Vec<BoxDef>,
}

/// The enclosing walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Walls {
    /// AutoMoDe's dodecagon (12 walls 0.66 x 0.01 x 0.08 m, centres 1.231 m out), scaled.
    Dodecagon {
        /// Scale of the lengths (1 = the reference arena; thickness and height do not scale).
        scale: f64,
    },
    /// A closed polygon of walls centred on its edges.
    Polygon {
        /// Vertices in order, m (at least three).
        vertices: Vec<[f64; 2]>,
        /// Wall thickness, m.
        thickness: f64,
        /// Wall height, m.
        height: f64,
    },
}

/// A static box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDef {
    /// Centre, m.
    pub centre: [f64; 2],
    /// Size along x and along y before the rotation, m.
    pub size: [f64; 2],
    /// Rotation, degrees counter-clockwise.
    #[serde(default)]
    pub angle_deg: f64,
    /// Height, m.
    pub height: f64,
    /// Whether the box appears only after the robots are placed (SCA's shelter does): placement
    /// ignores it, and a robot may start overlapping it.
    #[serde(default)]
    pub after_placement: bool,
}

/// The floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloorDef {
    /// The colour wherever no patch lies.
    pub default: Colour,
    /// Patches, tested in order: the first that contains a point gives its colour.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub patches: Vec<Patch>,
}

/// A coloured region of the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Patch {
    /// Its colour.
    pub colour: Colour,
    /// Where it is.
    pub region: Region,
}

/// A point light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDef {
    /// Position, m (x and y scale with the arena, z does not).
    pub position: [f64; 3],
    /// Intensity (0: present but off).
    pub intensity: f64,
}

/// Where robots start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PlacementDef {
    /// The origin-centred disc, drawn as the reference's loop functions do (area-uniform).
    Disc {
        /// Radius, m (the reference's `dist_radius`).
        radius: f64,
    },
    /// Uniformly in an axis-aligned rectangle.
    Rectangle {
        /// Lower-left corner, m.
        min: [f64; 2],
        /// Upper-right corner, m.
        max: [f64; 2],
    },
}

/// The score: `offset + sum of weight x term`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScoreDef {
    /// Added to the weighted terms.
    #[serde(default)]
    pub offset: f64,
    /// The terms (at least one).
    pub terms: Vec<Term>,
}

impl MissionDef {
    /// Parses and checks a mission file. The error names the line, the key and what is
    /// allowed (TOML syntax and unknown keys from the parser; values from [`MissionDef::check`]).
    pub fn parse(text: &str) -> Result<MissionDef, String> {
        let def: MissionDef = toml::from_str(text).map_err(|e| e.to_string())?;
        def.check()?;
        Ok(def)
    }

    /// The canonical text (see the module documentation).
    pub fn to_text(&self) -> String {
        // Serialising plain data to TOML cannot fail: no maps with non-string keys, no values
        // TOML cannot hold once checked.
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value that the parser cannot; the error names the key.
    pub fn check(&self) -> Result<(), String> {
        check::check_def(self)
    }
}

#[cfg(test)]
mod format_tests;
#[cfg(test)]
mod tests;
