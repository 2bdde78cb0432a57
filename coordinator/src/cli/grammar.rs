//! `arlequin grammar`: print a built-in grammar (Chocolate or Arlequin) in irace's
//! parameter-file format (irace 3.x's by default, or irace 4.x's), or as JSON.

use super::CliError;
use coordinator::space::{
    Domain, Expr, IraceVersion, ParamSpace, arlequin, chocolate, write_parameter_file_for,
};
use serde_json::{Value, json};

/// The irace that reads the printed file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IraceVersionArg {
    /// irace 3.x (3.5 is Debian's r-cran-irace): parameter lines only; the digits go into the
    /// scenario (`digits = 2`), as a comment at the top says.
    #[value(name = "3")]
    Three,
    /// irace 4.x: with the `[global]` section (digits) and `[forbidden]` when there are any.
    #[value(name = "4")]
    Four,
}

impl IraceVersionArg {
    fn version(self) -> IraceVersion {
        match self {
            IraceVersionArg::Three => IraceVersion::Irace3,
            IraceVersionArg::Four => IraceVersion::Irace4,
        }
    }
}

/// Arguments of `arlequin grammar`.
#[derive(Debug, clap::Args)]
pub struct GrammarArgs {
    /// The grammar: chocolate or arlequin.
    pub name: String,
    /// Print JSON (`grammar`, `digits`, `forbidden`, and per parameter `name`, `label`,
    /// `type`, `domain`, `condition`) instead of a parameter file.
    #[arg(long, conflicts_with = "irace_version")]
    pub json: bool,
    /// The irace major version whose parameter-file syntax to print: 3 (read by irace 3.x and
    /// 4.x; the scenario sets the digits) or 4 (irace 4.x only: `[global]` holds the digits).
    #[arg(long, value_enum, default_value_t = IraceVersionArg::Three)]
    pub irace_version: IraceVersionArg,
}

/// Runs the command.
pub fn run(args: GrammarArgs) -> Result<(), CliError> {
    let space = match args.name.as_str() {
        "chocolate" => chocolate(),
        "arlequin" => arlequin(),
        other => {
            return Err(CliError::usage(format!(
                "unknown grammar `{other}`; allowed: chocolate, arlequin"
            )));
        }
    };
    if args.json {
        println!("{}", to_json(&args.name, &space));
    } else {
        print!(
            "{}",
            write_parameter_file_for(&space, args.irace_version.version())
        );
    }
    Ok(())
}

/// A bound as JSON: a number when constant (an integer when integral), else its R expression.
fn bound(e: &Expr) -> Value {
    match e {
        Expr::Num(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => json!(*x as i64),
        Expr::Num(x) => json!(x),
        other => json!(other.to_string()),
    }
}

/// The space as JSON. Domains are the list of values (`c`, `o`) or `[lower, upper]` (`i`,
/// `r`); conditions are R expressions or `null`.
fn to_json(name: &str, space: &ParamSpace) -> Value {
    let params: Vec<Value> = space
        .params
        .iter()
        .map(|p| {
            let domain = match &p.domain {
                Domain::Values(v) => json!(v),
                Domain::Range { lower, upper } => json!([bound(lower), bound(upper)]),
            };
            json!({
                "name": p.name,
                "label": p.label,
                "type": p.type_code(),
                "domain": domain,
                "condition": p.condition.as_ref().map(|c| c.to_string()),
            })
        })
        .collect();
    let forbidden: Vec<String> = space.forbidden.iter().map(|e| e.to_string()).collect();
    json!({
        "grammar": name,
        "digits": space.digits,
        "forbidden": forbidden,
        "parameters": params,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_lists_every_parameter() {
        let v = to_json("chocolate", &chocolate());
        let params = v["parameters"].as_array().unwrap();
        assert_eq!(params.len(), 133);
        assert_eq!(v["digits"], 2);
        let n = params.iter().find(|p| p["name"] == "N0x0").unwrap();
        assert_eq!(n["type"], "i");
        assert_eq!(n["domain"], json!([0, "NumStates - 2"]));
        assert_eq!(n["condition"], "as.numeric(NumConnections0) > 0");
        assert_eq!(params[0]["condition"], Value::Null);
        assert_eq!(params[1]["domain"], json!(["0", "1", "2", "3", "4", "5"]));
    }

    #[test]
    fn arguments_parse_with_clap() {
        use clap::{CommandFactory, Parser};
        #[derive(Debug, Parser)]
        struct Wrapper {
            #[command(flatten)]
            args: GrammarArgs,
        }
        Wrapper::command().debug_assert();
        let w = Wrapper::try_parse_from(["grammar", "arlequin", "--json"]).unwrap();
        assert_eq!((w.args.name.as_str(), w.args.json), ("arlequin", true));
        assert_eq!(w.args.irace_version, IraceVersionArg::Three);
        let w = Wrapper::try_parse_from(["grammar", "chocolate", "--irace-version", "4"]).unwrap();
        assert_eq!(w.args.irace_version.version(), IraceVersion::Irace4);
        assert!(Wrapper::try_parse_from(["grammar", "chocolate", "--irace-version", "5"]).is_err());
        assert!(Wrapper::try_parse_from(["grammar"]).is_err());
    }

    #[test]
    fn unknown_grammars_are_usage_errors() {
        let e = run(GrammarArgs {
            name: "vanilla".into(),
            json: false,
            irace_version: IraceVersionArg::Three,
        })
        .unwrap_err();
        assert_eq!(e.code, 2);
        assert_eq!(
            e.message,
            "unknown grammar `vanilla`; allowed: chocolate, arlequin"
        );
    }
}
