//! Tests of the NEAT genome reader and writer: the reference layout, hand-written genomes, every
//! rejection with its line, and random networks round-tripping exactly.

use super::NeatErrorKind as K;
use super::*;
use crate::rng::{Rng, Stream};

/// A network with distinct weights, bounds and awkward decimals included.
fn sample() -> Network {
    let mut w: [f64; N_WEIGHTS] = std::array::from_fn(|k| (k as f64 - 24.5) / 4.9);
    (w[0], w[1], w[2], w[3], w[4]) = (-5.0, 5.0, 0.1 + 0.2, 1e-300, -0.0);
    w[49] = -4.999_999_999_999_999;
    Network::new(w).unwrap()
}

/// `write_neat_genome(sample(), 7)` as lines: node n is line n + 2, gene k (0-based, input
/// k / 2 to output k % 2) is line 30 + k, `genomeend` is line 80.
fn lines() -> Vec<String> {
    let text = write_neat_genome(&sample(), 7);
    text.lines().map(str::to_owned).collect()
}

#[test]
fn writes_the_reference_layout_and_round_trips() {
    let l = lines();
    assert_eq!(l.len(), 80);
    assert_eq!(
        l[..3],
        ["genomestart 7", "trait 1 0.1 0 0 0 0 0 0 0", "node 1 1 1 1"]
    );
    assert_eq!(
        l[26..29],
        ["node 25 1 1 3", "node 26 1 0 2", "node 27 1 0 2"]
    );
    assert_eq!(l[29], "gene 1 1 26 -5 0 1 -5 1");
    let right0 = sample().weights()[25]; // input 0 -> right wheel
    assert_eq!(l[30], format!("gene 1 1 27 {right0} 0 2 {right0} 1"));
    let last = "gene 1 25 27 -4.999999999999999 0 50 -4.999999999999999 1";
    assert_eq!(l[78], last);
    assert_eq!(l[79], "genomeend 7");
    let weights = l[29..79].iter().map(|g| g.split(' ').nth(4).unwrap());
    assert!(
        weights.clone().all(|w| !w.contains(['e', 'E'])),
        "no exponents"
    );
    assert!(weights.clone().any(|w| w.len() > 300), "1e-300 in full");
    assert_eq!(read_neat_genome(&l.join("\n")), Ok(sample()));
}

#[test]
fn reads_a_hand_written_genome_in_the_reference_layout() {
    let mut text =
        String::from("/* Organism #3 Fitness: -10235.498240 Time: 0 */\ngenomestart 3\n");
    text += "trait 1 0.100000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 \n";
    for n in 1..=24 {
        text += &format!("node {n} 0 1 1\n");
    }
    text += "node 25 0 1 3\nnode 26 0 0 2\nnode 27 0 0 2\n";
    text += "gene 1 25 27 0.73724 0 50 0.73724 1\n"; // bias -> right
    text += "gene 1 1 26 0.545072 0 1 0.545072 1\n"; // input 0 -> left
    text += "gene 1 2 26 3.07061 0 3 3.07061 0\n"; // disabled: 0
    text += "gene 1 19 27 -0.0774712 0 37 -0.0774712 1\n"; // input 18 -> right
    text += "gene 1 24 26 -5 0 47 -5 1\ngenomeend 3\n\n\n"; // input 23 -> left
    let mut w = [0.0; N_WEIGHTS];
    (w[25 + 24], w[0], w[25 + 18], w[23]) = (0.73724, 0.545072, -0.0774712, -5.0);
    assert_eq!(read_neat_genome(&text), Ok(Network::new(w).unwrap()));
}

/// Checks that `lines()` edited by `edit` fails on `line` with `kind`, and the message
/// names the line and contains `words`.
fn rejects(edit: impl FnOnce(&mut Vec<String>), line: usize, kind: K, words: &str) {
    let mut l = lines();
    edit(&mut l);
    let e = read_neat_genome(&l.join("\n")).unwrap_err();
    let m = e.to_string();
    let at = format!("line {line}: ");
    assert!(m.starts_with(&at) && m.contains(words), "{m}");
    match kind {
        K::Syntax(_) => assert!(matches!(e.kind, K::Syntax(_)) && e.line == line, "{e:?}"),
        K::Weight(w) if w.is_nan() => assert!(matches!(e.kind, K::Weight(v) if v.is_nan())),
        kind => assert_eq!(e, err(line, kind)),
    }
}

fn gene(l: &mut [String], k: usize, text: &str) {
    l[29 + k] = text.into();
}

#[test]
fn rejects_genomes_that_are_not_perceptrons() {
    let dup = |l: &mut Vec<String>| l.insert(79, l[41].clone());
    rejects(dup, 80, K::DuplicateLink(7, 26, 42), "line 42");
    let unknown = |l: &mut Vec<String>| gene(l, 2, "gene 1 30 26 0.5 0 3 0.5 1");
    rejects(unknown, 32, K::UnknownNode(30), "1-27");
    let hidden = |l: &mut Vec<String>| l.insert(29, "node 28 1 0 0".into());
    rejects(hidden, 30, K::HiddenNode(28), "outputs 26-27");
    let recurrent = |l: &mut Vec<String>| gene(l, 6, "gene 1 4 26 0.5 1 7 0.5 1");
    rejects(recurrent, 36, K::RecurrentLink(4, 26), "recur 0");
    let out_out = |l: &mut Vec<String>| l.insert(79, "gene 1 26 27 1 0 51 1 1".into());
    rejects(out_out, 80, K::BadLink(26, 27), "(1-25)");
    let self_loop = |l: &mut Vec<String>| gene(l, 6, "gene 1 3 3 0.5 0 6 0.5 1");
    rejects(self_loop, 36, K::BadLink(3, 3), "(26-27)");
    // Node 27 gone: its first gene links an unknown node; with its genes gone too, the
    // node is missing.
    rejects(|l| drop(l.remove(28)), 30, K::UnknownNode(27), "declared");
    let to_27 = |s: &String| s == "node 27 1 0 2" || s.split(' ').nth(3) == Some("27");
    let no_27 = |l: &mut Vec<String>| l.retain(|s| !to_27(s));
    rejects(no_27, 54, K::MissingNodes(26), "node 27 is missing");
    let inputs = |l: &mut Vec<String>| l.retain(|s| !s.starts_with("gene") && !s.ends_with(" 2"));
    rejects(inputs, 28, K::MissingNodes(25), "nodes 26-27 are missing");
    let extra = |l: &mut Vec<String>| l.insert(29, "node 28 1 1 1".into());
    rejects(extra, 30, K::TooManyNodes(28), "exactly 27");
    rejects(|l| l.swap(5, 6), 6, K::NodeOrder(5, 4), "in order");
    rejects(
        |l| l[7] = "node 5 1 1 1".into(),
        8,
        K::NodeOrder(5, 6),
        "once",
    );
    let bias = K::NodeRole(25, 1, 1, "the bias: type 1 place 3");
    rejects(
        |l| l[26] = "node 25 1 1 1".into(),
        27,
        bias,
        "must be the bias",
    );
    let output = K::NodeRole(26, 1, 2, "an output: type 0 place 2");
    rejects(|l| l[27] = "node 26 1 1 2".into(), 28, output, "type 0");
    let trait_4 = |l: &mut Vec<String>| l[3] = "node 2 4 1 1".into();
    rejects(trait_4, 4, K::UnknownTrait(4), "trait declared");
}

#[test]
fn rejects_bad_weights() {
    for (bad, w) in [("5.000001", 5.000001), ("-7", -7.0), ("NaN", f64::NAN)] {
        let edit = |l: &mut Vec<String>| gene(l, 17, &format!("gene 1 9 27 {bad} 0 18 0 1"));
        rejects(edit, 47, K::Weight(w), "[-5, 5]");
    }
    let infinite = [
        ("inf", f64::INFINITY),
        ("-inf", -f64::INFINITY),
        ("1e300", 1e300),
    ];
    for (bad, w) in infinite {
        let edit = |l: &mut Vec<String>| gene(l, 17, &format!("gene 1 9 27 {bad} 0 18 0 1"));
        rejects(edit, 47, K::Weight(w), "finite");
    }
    // Disabled genes are checked too.
    let disabled = |l: &mut Vec<String>| gene(l, 17, "gene 1 9 27 6 0 18 6 0");
    rejects(disabled, 47, K::Weight(6.0), "line 47");
}

#[test]
fn rejects_malformed_records() {
    let syntax = |edit: fn(&mut Vec<String>), line, words| {
        rejects(edit, line, K::Syntax(String::new()), words)
    };
    syntax(|l| gene(l, 11, "gene 1 6 27 0.5 0 12 0.5"), 41, "9 fields");
    syntax(|l| gene(l, 11, "gene 1 6 27 x 0 12 0.5 1"), 41, "`weight`");
    syntax(
        |l| gene(l, 11, "gene 1 6 27 x 0 12 0.5 1"),
        41,
        "number, found `x`",
    );
    syntax(|l| gene(l, 11, "gene 1 6 27 1 0 12 0.5 2"), 41, "be 0 or 1");
    syntax(|l| l[10] = "neuron 9 1 1 1".into(), 11, "`neuron`; allowed");
    syntax(|l| drop(l.pop()), 79, "no `genomeend 7`");
    syntax(|l| l[79] = "genomeend 8".into(), 80, "ids must agree");
    syntax(|l| l.push("genomestart 8".into()), 81, "only comments");
    syntax(|l| l.insert(0, "/* header".into()), 1, "never closed");
    syntax(|l| drop(l.remove(0)), 1, "expected `genomestart <id>`");
    syntax(|l| l[1] = "trait 1 0.1 0 0".into(), 2, "10 fields");
    assert_eq!(read_neat_genome(" \n").unwrap_err().line, 1);
    // Comments anywhere (also over lines) and blank lines are fine.
    let mut l = lines();
    l.insert(50, String::new());
    l.insert(10, "/* a comment".into());
    l.insert(11, "over two lines */".into());
    l.push("/* trailer */".into());
    assert_eq!(read_neat_genome(&l.join("\n")), Ok(sample()));
}

#[test]
fn random_networks_round_trip_exactly() {
    for seed in 0..500 {
        let mut rng = Rng::stream(seed, Stream::Model, 0);
        let mut draw = || match (rng.uniform() * 20.0) as u32 {
            0 => 0.0,
            1 => rng.uniform() * 1e-9,
            _ => 10.0 * rng.uniform() - 5.0,
        };
        let w: [f64; N_WEIGHTS] = std::array::from_fn(|_| draw());
        let n = Network::new(w).unwrap();
        let back = read_neat_genome(&write_neat_genome(&n, seed as u32)).unwrap();
        let bits = |n: &Network| n.weights().map(f64::to_bits);
        assert_eq!(bits(&back), bits(&n), "seed {seed}");
    }
}
