//! The built-in missions that are mission files: the files are in `sim-core/missions/`,
//! embedded in the binary and parsed once, the first time a run needs one.

use super::MissionDef;
use crate::missions::MissionId;
use std::sync::OnceLock;

/// Each built-in file mission and its file, as shipped.
pub const BUILTIN_FILES: &[(MissionId, &str)] = &[
    (
        MissionId::AggregationXor,
        include_str!("../../../missions/aggregation-xor.toml"),
    ),
    (
        MissionId::Foraging,
        include_str!("../../../missions/foraging.toml"),
    ),
    (MissionId::Aac, include_str!("../../../missions/aac.toml")),
    (MissionId::Cfa, include_str!("../../../missions/cfa.toml")),
    (
        MissionId::CfaFixed,
        include_str!("../../../missions/cfa-fixed.toml"),
    ),
    (MissionId::Lcn, include_str!("../../../missions/lcn.toml")),
    (MissionId::Sca, include_str!("../../../missions/sca.toml")),
    (MissionId::Spc, include_str!("../../../missions/spc.toml")),
];

/// The parsed files, in [`BUILTIN_FILES`] order (a file that does not parse keeps its error).
fn defs() -> &'static [Result<MissionDef, String>] {
    static DEFS: OnceLock<Vec<Result<MissionDef, String>>> = OnceLock::new();
    DEFS.get_or_init(|| {
        BUILTIN_FILES
            .iter()
            .map(|(id, text)| {
                MissionDef::parse(text).map_err(|e| {
                    format!(
                        "the built-in mission file `{}` does not parse: {e}",
                        id.name()
                    )
                })
            })
            .collect()
    })
}

/// The definition of a built-in file mission (`Ok(None)` for the missions written in Rust).
pub fn builtin_def(id: MissionId) -> Result<Option<&'static MissionDef>, String> {
    match BUILTIN_FILES.iter().position(|(m, _)| *m == id) {
        None => Ok(None),
        Some(k) => defs()[k].as_ref().map(Some).map_err(Clone::clone),
    }
}

/// The file of a built-in file mission, as shipped (with its comments).
pub fn builtin_text(id: MissionId) -> Option<&'static str> {
    BUILTIN_FILES
        .iter()
        .find(|(m, _)| *m == id)
        .map(|(_, text)| *text)
}
