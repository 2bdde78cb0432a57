//! Writing a [`ParamSpace`] in irace's parameter-file format, aligned in columns.

use crate::space::{Domain, ParamSpace};

/// Writes `space` as a parameter file that [`parse_parameter_file`](super::parse_parameter_file)
/// reads back to an equal space.
///
/// Columns are aligned; categorical and ordinal values are bare when they can be, else quoted;
/// dependent bounds are written bare (`(0, NumStates - 2)`, irace 4.x's form). A `[forbidden]`
/// section follows when there are forbidden expressions, and a `[global]` section always
/// records the digits (irace ≤ 3.x does not read these sections: it takes forbidden
/// expressions from a separate file and the digits from the scenario).
pub fn write_parameter_file(space: &ParamSpace) -> String {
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
    let mut out = String::from("# name  label  type  domain  | condition\n");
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
    if !space.forbidden.is_empty() {
        out.push_str("\n[forbidden]\n");
        for e in &space.forbidden {
            out.push_str(&format!("{e}\n"));
        }
    }
    out.push_str(&format!("\n[global]\ndigits = {}\n", space.digits));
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
