//! NEAT 1.2 genome files for EvoStick/Arlequin perceptrons: [`write_neat_genome`] prints a
//! [`Network`] in the layout of the reference genomes, [`read_neat_genome`] reads any NEAT 1.2
//! genome that is a 25-input/2-output perceptron back into a [`Network`].
//!
//! # Layout (one record per line, fields separated by spaces)
//! ```text
//! genomestart <id>
//! trait 1 0.1 0 0 0 0 0 0 0               (trait id and its 8 parameters)
//! node <id> <trait> <type> <place>        (type 1 sensor / 0 neuron; place 1 input, 3 bias, 2 output, 0 hidden)
//! gene <trait> <in> <out> <weight> <recur> <innov> <mutnum> <enabled>
//! genomeend <id>
//! ```
//! Nodes 1-24 are the sensors (network input `i` is node `i + 1`), node 25 the bias, nodes 26-27
//! the left and right outputs. `/* ... */` comments (whitespace-separated markers, possibly over
//! several lines, as in the `/* Organism #3 Fitness: ... */` header of evolved genomes) are
//! ignored. The writer emits the 50 genes input-major (in 1..25, then out 26..27) with innovation
//! numbers 1..50 in that order, `recur 0`, `enabled 1`, trait 1 on every node and gene, and the
//! weight again as the mutation number (what NEAT's weight mutation leaves on a gene that started
//! at 0).

use super::network::{N_INPUTS, N_OUTPUTS, N_WEIGHTS, Network, WEIGHT_LIMIT};
use std::collections::BTreeMap;

/// Number of nodes of a perceptron genome: 24 sensors, the bias, 2 outputs.
pub const N_NODES: usize = N_INPUTS + N_OUTPUTS;
/// NEAT number of the bias node.
pub const BIAS_NODE: usize = N_INPUTS;
/// NEAT number of the first (left wheel) output node.
pub const FIRST_OUTPUT_NODE: usize = N_INPUTS + 1;

const NODES_ALLOWED: &str = "sensors 1-24, bias 25, outputs 26-27, no hidden nodes";

/// Why a text is not a NEAT 1.2 genome of a 25-input/2-output perceptron.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {kind}")]
pub struct NeatError {
    /// The line of the offending record, counted from 1.
    pub line: usize,
    /// What is wrong.
    pub kind: NeatErrorKind,
}

/// What is wrong with a genome; each message says what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NeatErrorKind {
    /// A malformed record: unknown keyword, wrong field count, a field that is not a number,
    /// misplaced or missing `genomestart`/`genomeend`, an unterminated comment.
    #[error("{0}")]
    Syntax(String),
    /// A hidden node (place 0): its number.
    #[error("node {0} is a hidden node (place 0); a perceptron has {NODES_ALLOWED}")]
    HiddenNode(u64),
    /// Node `.0` found where node `.1` was due: duplicated, skipped or out of order.
    #[error("found node {0} where node {1} was due; list nodes 1-27 once each, in order")]
    NodeOrder(u64, usize),
    /// Node `.0` has type `.1` and place `.2`, but must be `.3`.
    #[error("node {0} has type {1} and place {2}; node {0} must be {3}")]
    NodeRole(usize, u64, u64, &'static str),
    /// A node after the 27th: its number.
    #[error("node {0} is one too many; a perceptron has exactly 27 nodes ({NODES_ALLOWED})")]
    TooManyNodes(u64),
    /// The genome ends after `.0` < 27 nodes.
    #[error("{}; a perceptron has exactly 27 nodes ({NODES_ALLOWED})", missing(*.0))]
    MissingNodes(usize),
    /// A gene links node `.0`, which is not declared above it.
    #[error("gene links node {0}, not declared above; genes link nodes 1-27 declared before them")]
    UnknownNode(u64),
    /// The gene `.0 -> .1` is flagged recurrent.
    #[error("gene {0} -> {1} is recurrent (recur 1); a perceptron allows only recur 0")]
    RecurrentLink(usize, usize),
    /// The gene `.0 -> .1` does not link an input to an output.
    #[error(
        "gene {0} -> {1} is not allowed; genes link a sensor or bias (1-25) to an output (26-27)"
    )]
    BadLink(usize, usize),
    /// The gene `.0 -> .1` repeats the gene of line `.2`.
    #[error("gene {0} -> {1} duplicates the gene of line {2}; each link may appear once")]
    DuplicateLink(usize, usize, usize),
    /// A weight that is not finite or lies outside [-5, 5].
    #[error("weight {0} is not allowed; weights must be finite and in [-5, 5]")]
    Weight(f64),
    /// A node or gene refers to trait `.0`, which is not declared above it.
    #[error("trait {0} is not declared above; allowed: 0 (none) or a trait declared earlier")]
    UnknownTrait(u64),
}

/// Which nodes are missing after `found` of them.
fn missing(found: usize) -> String {
    match found + 1 {
        N_NODES => format!("node {N_NODES} is missing"),
        first => format!("nodes {first}-{N_NODES} are missing"),
    }
}

fn err(line: usize, kind: NeatErrorKind) -> NeatError {
    NeatError { line, kind }
}

fn syntax(line: usize, message: impl Into<String>) -> NeatError {
    err(line, NeatErrorKind::Syntax(message.into()))
}

/// Returns a syntax error on `line` with a formatted message.
macro_rules! bail {
    ($line:expr, $($message:tt)*) => {
        return Err(syntax($line, format!($($message)*)))
    };
}

/// The NEAT 1.2 genome `id` of `network`, in the layout of the module docs (ends with a newline).
/// Weights use Rust's shortest round-trip decimal form, never an exponent, so
/// `read_neat_genome(&write_neat_genome(n, id)) == Ok(n)`.
pub fn write_neat_genome(network: &Network, id: u32) -> String {
    let mut s = format!("genomestart {id}\ntrait 1 0.1 0 0 0 0 0 0 0\n");
    for node in 1..=N_NODES {
        let (node_type, place, _) = role(node);
        s += &format!("node {node} 1 {node_type} {place}\n");
    }
    for i in 0..N_INPUTS {
        for o in 0..N_OUTPUTS {
            let (w, innov) = (network.weight(o, i), 2 * i + o + 1);
            s += &format!(
                "gene 1 {} {} {w} 0 {innov} {w} 1\n",
                i + 1,
                FIRST_OUTPUT_NODE + o
            );
        }
    }
    s + &format!("genomeend {id}\n")
}

/// The (type, place) that node `node` (1..=27) must have, and its description.
fn role(node: usize) -> (u64, u64, &'static str) {
    match node {
        BIAS_NODE => (1, 3, "the bias: type 1 place 3"),
        n if n < BIAS_NODE => (1, 1, "a sensor: type 1 place 1"),
        _ => (0, 2, "an output: type 0 place 2"),
    }
}

/// One record: a line's tokens outside comments.
struct Record<'a> {
    line: usize,
    tokens: Vec<&'a str>,
}

impl Record<'_> {
    fn expect_len(&self, layout: &str) -> Result<(), NeatError> {
        let n = layout.split_whitespace().count();
        if self.tokens.len() == n {
            return Ok(());
        }
        let (kind, found) = (self.tokens[0], self.tokens.len());
        bail!(
            self.line,
            "a `{kind}` line has {n} fields (`{layout}`), found {found}"
        )
    }

    /// Field `k` (named `field`) parsed as a `T`, described as `what` in the error.
    fn get<T: std::str::FromStr>(&self, k: usize, field: &str, what: &str) -> Result<T, NeatError> {
        let (kind, token) = (self.tokens[0], self.tokens[k]);
        token.parse().map_err(|_| {
            syntax(
                self.line,
                format!("field `{field}` of a `{kind}` line must be {what}, found `{token}`"),
            )
        })
    }

    fn int(&self, k: usize, field: &str) -> Result<u64, NeatError> {
        self.get(k, field, "a non-negative integer")
    }

    fn num(&self, k: usize, field: &str) -> Result<f64, NeatError> {
        self.get(k, field, "a number")
    }

    fn flag(&self, k: usize, field: &str) -> Result<bool, NeatError> {
        match self.int(k, field)? {
            v @ (0 | 1) => Ok(v == 1),
            v => bail!(self.line, "field `{field}` must be 0 or 1, found {v}"),
        }
    }
}

/// Splits `text` into records, dropping blank lines and `/* ... */` comments.
fn records(text: &str) -> Result<Vec<Record<'_>>, NeatError> {
    let (mut out, mut comment_from) = (Vec::new(), None);
    for (k, content) in text.lines().enumerate() {
        let mut tokens = Vec::new();
        for token in content.split_whitespace() {
            match (comment_from, token) {
                (Some(_), "*/") => comment_from = None,
                (Some(_), _) => {}
                (None, "/*") => comment_from = Some(k + 1),
                (None, _) => tokens.push(token),
            }
        }
        if !tokens.is_empty() {
            out.push(Record {
                line: k + 1,
                tokens,
            });
        }
    }
    match comment_from {
        Some(line) => Err(syntax(line, "comment `/*` is never closed by `*/`")),
        None => Ok(out),
    }
}

/// Reads a NEAT 1.2 genome that is a 25-input/2-output perceptron: nodes 1-27 listed in order
/// (1-24 sensors `type 1 place 1`, 25 the bias `type 1 place 3`, 26-27 outputs `type 0 place 2`),
/// genes in any order, each linking a sensor or the bias to an output at most once, not
/// recurrent, weight finite in [-5, 5]. Missing and disabled genes give weight 0. Nodes must be in
/// order because NEAT feeds its inputs and reads its outputs in node-list order. Traits have 8
/// parameters; nodes and genes name trait 0 or a trait declared above. Only comments may come
/// before `genomestart` and after `genomeend`; the two ids must agree.
pub fn read_neat_genome(text: &str) -> Result<Network, NeatError> {
    use NeatErrorKind as K;
    let records = records(text)?;
    let last_line = text.lines().count().max(1);
    let mut iter = records.iter();
    let start = iter
        .next()
        .ok_or_else(|| syntax(last_line, "no `genomestart <id>` line"))?;
    if start.tokens[0] != "genomestart" {
        bail!(
            start.line,
            "expected `genomestart <id>`, found `{}`",
            start.tokens[0]
        );
    }
    start.expect_len("genomestart id")?;
    let id = start.int(1, "id")?;
    let (mut traits, mut nodes) = (Vec::new(), 0usize);
    let mut links: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut weights = [0.0; N_WEIGHTS];
    let check_trait = |line: usize, t: u64, traits: &[u64]| match t == 0 || traits.contains(&t) {
        true => Ok(()),
        false => Err(err(line, K::UnknownTrait(t))),
    };
    for r in iter.by_ref() {
        let line = r.line;
        match r.tokens[0] {
            "trait" => {
                r.expect_len("trait id p1 p2 p3 p4 p5 p6 p7 p8")?;
                let t = r.int(1, "id")?;
                if t == 0 || traits.contains(&t) {
                    bail!(line, "trait {t}: trait ids must be positive and unique");
                }
                for k in 2..10 {
                    r.num(k, &format!("p{}", k - 1))?;
                }
                traits.push(t);
            }
            "node" => {
                r.expect_len("node id trait type place")?;
                let (node, t) = (r.int(1, "id")?, r.int(2, "trait")?);
                let (node_type, place) = (r.int(3, "type")?, r.int(4, "place")?);
                check_trait(line, t, &traits)?;
                if node_type > 1 || place > 3 {
                    let found = format!("found type {node_type} place {place}");
                    bail!(
                        line,
                        "node {node}: type must be 0 or 1 and place 0-3, {found}"
                    );
                }
                let expected = nodes + 1;
                let (want_type, want_place, allowed) = role(expected);
                let kind = match () {
                    _ if place == 0 => K::HiddenNode(node),
                    _ if nodes == N_NODES => K::TooManyNodes(node),
                    _ if node != expected as u64 => K::NodeOrder(node, expected),
                    _ if (node_type, place) != (want_type, want_place) => {
                        K::NodeRole(expected, node_type, place, allowed)
                    }
                    _ => {
                        nodes = expected;
                        continue;
                    }
                };
                return Err(err(line, kind));
            }
            "gene" => {
                r.expect_len("gene trait in out weight recur innov mutnum enabled")?;
                check_trait(line, r.int(1, "trait")?, &traits)?;
                let ends = [r.int(2, "in")?, r.int(3, "out")?];
                let weight = r.num(4, "weight")?;
                let recur = r.flag(5, "recur")?;
                r.num(6, "innov")?;
                r.num(7, "mutnum")?;
                let enabled = r.flag(8, "enabled")?;
                if let Some(&node) = ends.iter().find(|&&n| n == 0 || n > nodes as u64) {
                    return Err(err(line, K::UnknownNode(node)));
                }
                let (from, to) = (ends[0] as usize, ends[1] as usize);
                let kind = match links.insert((from, to), line) {
                    _ if recur => K::RecurrentLink(from, to),
                    _ if from > BIAS_NODE || to < FIRST_OUTPUT_NODE => K::BadLink(from, to),
                    _ if !weight.is_finite() || weight.abs() > WEIGHT_LIMIT => K::Weight(weight),
                    Some(first_line) => K::DuplicateLink(from, to, first_line),
                    None => {
                        if enabled {
                            weights[(to - FIRST_OUTPUT_NODE) * N_INPUTS + from - 1] = weight;
                        }
                        continue;
                    }
                };
                return Err(err(line, kind));
            }
            "genomeend" => {
                r.expect_len("genomeend id")?;
                let end = r.int(1, "id")?;
                if end != id {
                    bail!(
                        line,
                        "`genomeend {end}` closes `genomestart {id}`; the ids must agree"
                    );
                }
                if nodes < N_NODES {
                    return Err(err(line, K::MissingNodes(nodes)));
                }
                if let Some(extra) = iter.next() {
                    bail!(
                        extra.line,
                        "only comments may follow `genomeend`: one genome a file"
                    );
                }
                // Every weight was checked above, so this cannot fail.
                return Network::new(weights).map_err(|e| syntax(line, e.to_string()));
            }
            other => {
                bail!(
                    line,
                    "unknown record `{other}`; allowed: trait, node, gene, genomeend"
                );
            }
        }
    }
    bail!(last_line, "genome {id} has no `genomeend {id}` line")
}

#[cfg(test)]
mod tests;
