//! Writing a [`ParamSpace`] in irace's parameter-file format, aligned in columns, for irace 3.x
//! or irace 4.x.

use crate::space::{Domain, ParamSpace};

/// The irace whose parameter-file syntax to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IraceVersion {
    /// irace 3.x (Debian's `r-cran-irace` is 3.5): parameter lines only. irace 3.x refuses the
    /// `[forbidden]` and `[global]` sections, so the digits and any forbidden expressions are
    /// written as comments saying where they go (the scenario's `digits`, a `forbiddenFile`).
    #[default]
    Irace3,
    /// irace 4.x: a `[forbidden]` section when there are forbidden expressions and a `[global]`
    /// section with the digits, so that the file describes the whole space.
    Irace4,
}

/// Writes `space` as an irace 4.x parameter file, which
/// [`parse_parameter_file`](super::parse_parameter_file) reads back to an equal space: the same
/// as [`write_parameter_file_for`] with [`IraceVersion::Irace4`].
pub fn write_parameter_file(space: &ParamSpace) -> String {
    write_parameter_file_for(space, IraceVersion::Irace4)
}

/// Writes `space` as a parameter file for `version` of irace.
///
/// Columns are aligned; categorical and ordinal values are bare when they can be, else quoted;
/// dependent bounds are written bare (`(0, NumStates - 2)`), which irace 3.5 and 4.x both read.
///
/// With [`IraceVersion::Irace4`] a `[forbidden]` section follows when there are forbidden
/// expressions, and a `[global]` section always records the digits: the file reads back to an
/// equal space. With [`IraceVersion::Irace3`] there are no sections (irace 3.x stops at the first
/// with `parameter name must be alphanumeric`): a comment at the top says which `digits` the
/// scenario must set, and forbidden expressions are listed in comments, to be copied into the
/// scenario's `forbiddenFile`. Read back, such a file has the default digits (4) and no
/// forbidden expressions. (irace 3.x cuts every line at its first `#`, even inside quotes, and
/// reads only double-quoted values: a space whose values hold `#` or `"` does not survive it.)
pub fn write_parameter_file_for(space: &ParamSpace, version: IraceVersion) -> String {
    let rows: Vec<[String; 5]> = space
        .params
        .iter()
        .map(|p| {
            let domain = match &p.domain {
                Domain::Values(values) => {
                    let v: Vec<String> = values.iter().map(|v| quote_value(v)).collect();
                    format!("({})", v.join(", "))
                }
                Domain::Range { lower, upper } => format!("({lower}, {upper})"),
            };
            let condition = p
                .condition
                .as_ref()
                .map_or_else(String::new, |c| format!("| {c}"));
            [
                p.name.clone(),
                format!("\"{}\"", p.label),
                p.type_code().to_owned(),
                domain,
                condition,
            ]
        })
        .collect();
    let mut widths = [0usize; 4];
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    if version == IraceVersion::Irace3 {
        out.push_str(&format!(
            "# irace 3.x parameter file. irace 3.x takes the digits from the scenario: set\n\
             # `digits = {}` in the scenario file.\n",
            space.digits
        ));
    }
    out.push_str("# name  label  type  domain  | condition\n");
    for row in &rows {
        let mut line = String::new();
        for (k, cell) in row.iter().enumerate() {
            if k > 0 {
                line.push(' ');
            }
            line.push_str(cell);
            if k < 4 {
                let pad = widths[k] - cell.chars().count();
                line.extend(std::iter::repeat_n(' ', pad));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    match version {
        IraceVersion::Irace3 => {
            if !space.forbidden.is_empty() {
                out.push_str(
                    "\n# Forbidden configurations: irace 3.x reads them from a separate file (the\n\
                     # scenario's `forbiddenFile`), one expression a line:\n",
                );
                for e in &space.forbidden {
                    out.push_str(&format!("#   {e}\n"));
                }
            }
        }
        IraceVersion::Irace4 => {
            if !space.forbidden.is_empty() {
                out.push_str("\n[forbidden]\n");
                for e in &space.forbidden {
                    out.push_str(&format!("{e}\n"));
                }
            }
            out.push_str(&format!("\n[global]\ndigits = {}\n", space.digits));
        }
    }
    out
}

/// A categorical value, bare when the reader would take it back as is.
fn quote_value(v: &str) -> String {
    let bare = !v.is_empty()
        && !v
            .chars()
            .any(|c| c.is_whitespace() || "\"'()`,#|".contains(c));
    if bare {
        v.to_owned()
    } else if v.contains('"') {
        format!("'{v}'")
    } else {
        format!("\"{v}\"")
    }
}
