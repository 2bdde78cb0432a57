//! The equivalence test of two samples (the old model's and the new model's) of the same
//! control software on independent run seeds.
//!
//! Per cell (one control software on one mission, n runs on each side), with means `a`, `b`,
//! sample variances `va`, `vb` and standard error `se = sqrt(va / n + vb / n)`:
//! 1. the cell **fails** if `|b - a| > 3 se + floor`, the floor being 0.02 on AGGREGATION-XOR and
//!    1.0 on FORAGING (a score granule: one robot of twenty, one object);
//! 2. its standardised difference `(b - a) / se` gets the p-value of a two-sided permutation test
//!    of the difference of means ([`PERMUTATIONS`] random relabellings of the 2n scores), ties
//!    broken at random (the randomised p-value), so that it is uniform on (0, 1) when the two
//!    models are the same, however discrete the scores. (Welch's t is not: a cell whose runs
//!    score 0 but once gives t = +-1 exactly, and such cells are common.)
//!
//! Cells whose runs all score the same on both sides have no standardised difference; they pass
//! when the two constants are within the floor, and are counted apart.
//!
//! The distribution of the p-values is then tested two ways, each at level 0.01:
//! Kolmogorov-Smirnov against U(0, 1) (asymptotic p-value with Stephens' correction), and the
//! number of cells with p < 0.05 against Binomial(cells, 0.05) (exact, two-sided). The models are
//! equivalent when no cell fails and neither test rejects. Every cell has its own run seeds, so
//! the cells are independent.

use super::Sample;
use serde::Serialize;
use sim_core::rng::Rng;
use statrs::distribution::{Binomial, Discrete};

/// Level of the two distribution tests.
pub const LEVEL: f64 = 0.01;
/// Random relabellings per cell of the permutation test.
pub const PERMUTATIONS: u32 = 9999;

/// The floor of a mission's cells: the score's granule.
pub fn floor(mission: &str) -> Option<f64> {
    match mission {
        "aggregation-xor" => Some(0.02),
        "foraging" => Some(1.0),
        _ => None,
    }
}

/// One cell's comparison.
#[derive(Debug, Clone, Serialize)]
pub struct CellCheck {
    /// Control software index.
    pub controller: u32,
    /// Mission name.
    pub mission: String,
    /// Mean of the first (old) sample.
    pub mean_old: f64,
    /// Mean of the second (new) sample.
    pub mean_new: f64,
    /// Standard error of the difference.
    pub se: f64,
    /// `(new - old) / se` (`None` for a constant cell).
    pub z: Option<f64>,
    /// The randomised two-sided permutation p-value (`None` for a constant cell).
    pub p: Option<f64>,
    /// Whether `|new - old| > 3 se + floor`.
    pub fails: bool,
}

/// The whole comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Model versions of the two samples.
    pub model_versions: (u32, u32),
    /// Every cell.
    pub cells: Vec<CellCheck>,
    /// Cells beyond `3 se + floor`.
    pub failing: usize,
    /// Cells constant on both sides.
    pub constant: usize,
    /// Largest `|new - old| / (3 se + floor)` (at most 1 when no cell fails).
    pub worst_ratio: f64,
    /// Kolmogorov-Smirnov statistic of the cells' p-values against U(0, 1).
    pub ks_d: f64,
    /// Its p-value.
    pub ks_p: f64,
    /// Cells with p < 0.05.
    pub beyond_5_percent: usize,
    /// Exact two-sided binomial p-value of that count.
    pub binomial_p: f64,
    /// No cell fails and neither test rejects at [`LEVEL`].
    pub equivalent: bool,
}

/// Compares two samples; the error says why they cannot be compared.
pub fn compare(old: &Sample, new: &Sample) -> Result<Comparison, String> {
    let (a, b) = (&old.spec, &new.spec);
    if (
        a.pfsms,
        a.networks,
        a.seeds,
        &a.missions,
        a.duration_s,
        a.controllers_seed,
    ) != (
        b.pfsms,
        b.networks,
        b.seeds,
        &b.missions,
        b.duration_s,
        b.controllers_seed,
    ) || old.controllers != new.controllers
    {
        return Err(
            "the samples do not run the same control software on the same missions with \
             the same number of seeds: make both with the same options except --runs-seed"
                .to_owned(),
        );
    }
    if a.runs_seed == b.runs_seed {
        return Err(format!(
            "both samples use runs seed {}: the test needs independent runs; make the second with \
             another --runs-seed",
            a.runs_seed
        ));
    }
    for m in &a.missions {
        if floor(m).is_none() {
            return Err(format!(
                "mission {m} has no floor: the test is defined on aggregation-xor and foraging"
            ));
        }
    }
    let n = f64::from(a.seeds);
    let mut cells = Vec::with_capacity(old.cells.len());
    let mut ps = Vec::new();
    let mut worst: f64 = 0.0;
    for (k, (x, y)) in old.cells.iter().zip(&new.cells).enumerate() {
        let (ma, va) = moments(&x.scores);
        let (mb, vb) = moments(&y.scores);
        let se = (va / n + vb / n).sqrt();
        let d = mb - ma;
        let allowed = 3.0 * se + floor(&x.mission).unwrap_or(0.0);
        worst = worst.max(d.abs() / allowed);
        let p = (se > 0.0).then(|| {
            let mut rng = crate::seeds::equivalence_permutation_rng(k as u64);
            permutation_p(&x.scores, &y.scores, &mut rng)
        });
        ps.extend(p);
        cells.push(CellCheck {
            controller: x.controller,
            mission: x.mission.clone(),
            mean_old: ma,
            mean_new: mb,
            se,
            z: (se > 0.0).then(|| d / se),
            p,
            fails: d.abs() > allowed,
        });
    }
    let beyond = ps.iter().filter(|&&p| p < 0.05).count();
    let failing = cells.iter().filter(|c| c.fails).count();
    let tested = ps.len();
    let (ks_d, ks_p) = ks_uniform(&mut ps);
    let binomial_p = binomial_two_sided(beyond as u64, tested as u64, 0.05)?;
    Ok(Comparison {
        model_versions: (old.model_version, new.model_version),
        constant: cells.len() - tested,
        cells,
        failing,
        worst_ratio: worst,
        ks_d,
        ks_p,
        beyond_5_percent: beyond,
        binomial_p,
        equivalent: failing == 0 && ks_p >= LEVEL && binomial_p >= LEVEL,
    })
}

/// Mean and sample variance (n - 1).
fn moments(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var)
}

/// The randomised two-sided permutation p-value of the difference of means of `a` and `b`:
/// `(G + U (E + 1)) / (P + 1)` for `G` relabellings whose |difference| exceeds the observed one,
/// `E` that equal it (to rounding) and U ~ U(0, 1), the observed labelling counting as one tie.
fn permutation_p(a: &[f64], b: &[f64], rng: &mut Rng) -> f64 {
    let mut pool: Vec<f64> = a.iter().chain(b).copied().collect();
    let (na, nb, total) = (a.len(), b.len(), pool.iter().sum::<f64>());
    let diff = |first: f64| ((total - first) / nb as f64 - first / na as f64).abs();
    let observed = diff(a.iter().sum());
    let tol = 1e-9 * (1.0 + observed);
    let (mut greater, mut equal) = (0u32, 0u32);
    for _ in 0..PERMUTATIONS {
        // A partial Fisher-Yates shuffle: the first `na` places are a uniform random subset.
        for i in 0..na {
            let j = i + rng.uniform_int(0, (pool.len() - i) as u32) as usize;
            pool.swap(i, j);
        }
        let d = diff(pool[..na].iter().sum());
        if d > observed + tol {
            greater += 1;
        } else if d >= observed - tol {
            equal += 1;
        }
    }
    (f64::from(greater) + rng.uniform() * f64::from(equal + 1)) / f64::from(PERMUTATIONS + 1)
}

/// The Kolmogorov-Smirnov statistic of `u` against U(0, 1) and its asymptotic p-value with
/// Stephens' small-sample correction (1, D = 0 for no value).
pub fn ks_uniform(u: &mut [f64]) -> (f64, f64) {
    if u.is_empty() {
        return (0.0, 1.0);
    }
    u.sort_by(f64::total_cmp);
    let n = u.len() as f64;
    let d = u
        .iter()
        .enumerate()
        .map(|(i, &x)| (x - i as f64 / n).max((i as f64 + 1.0) / n - x))
        .fold(0.0, f64::max);
    let lambda = (n.sqrt() + 0.12 + 0.11 / n.sqrt()) * d;
    (d, kolmogorov_q(lambda))
}

/// `Q(lambda) = 2 sum_k (-1)^(k-1) exp(-2 k^2 lambda^2)`, the Kolmogorov distribution's tail.
fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let k = f64::from(k);
        let term = (-2.0 * k * k * lambda * lambda).exp();
        sum += if k as u32 % 2 == 1 { term } else { -term };
        if term < 1e-12 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

/// Exact two-sided binomial p-value of `k` successes in `n` trials of probability `p`: the
/// probability of every count no more likely than `k`.
pub fn binomial_two_sided(k: u64, n: u64, p: f64) -> Result<f64, String> {
    if n == 0 {
        return Ok(1.0);
    }
    let dist = Binomial::new(p, n).map_err(|e| e.to_string())?;
    let pk = dist.pmf(k);
    let total: f64 = (0..=n)
        .map(|i| dist.pmf(i))
        .filter(|&q| q <= pk * (1.0 + 1e-7))
        .sum();
    Ok(total.min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ks_of_an_even_grid_is_small_and_of_a_point_mass_large() {
        let mut grid: Vec<f64> = (0..440).map(|i| (f64::from(i) + 0.5) / 440.0).collect();
        let (d, p) = ks_uniform(&mut grid);
        assert!(d < 0.002 && p > 0.99, "{d} {p}");
        let mut point = vec![0.5; 440];
        let (d, p) = ks_uniform(&mut point);
        assert!((d - 0.5).abs() < 1e-9 && p < 1e-12, "{d} {p}");
    }

    #[test]
    fn kolmogorov_tail_matches_known_quantiles() {
        // The 5 % and 1 % critical values of the Kolmogorov distribution.
        assert!((kolmogorov_q(1.3581) - 0.05).abs() < 1e-3);
        assert!((kolmogorov_q(1.6276) - 0.01).abs() < 1e-3);
    }

    #[test]
    fn binomial_p_is_one_at_the_mode_and_small_far_away() {
        let p = binomial_two_sided(22, 440, 0.05).unwrap();
        assert!(p > 0.9, "{p}");
        let p = binomial_two_sided(60, 440, 0.05).unwrap();
        assert!(p < 1e-6, "{p}");
        let p = binomial_two_sided(0, 440, 0.05).unwrap();
        assert!(p < 1e-6, "{p}");
    }

    #[test]
    fn permutation_p_values_are_uniform_for_discrete_scores_of_one_law() {
        // Scores that are 0 but now and then 1 (as FORAGING's random controllers score): the
        // randomised p-values stay uniform, which Welch's t would not.
        let mut draw = sim_core::rng::Rng::stream(3, sim_core::rng::Stream::Model, 0);
        let mut ps: Vec<f64> = (0..400)
            .map(|_| {
                let mut s = || -> Vec<f64> {
                    (0..30)
                        .map(|_| f64::from(u8::from(draw.uniform() < 0.05)))
                        .collect()
                };
                let (a, b) = (s(), s());
                permutation_p(&a, &b, &mut draw)
            })
            .collect();
        let (_, p) = ks_uniform(&mut ps);
        assert!(p > 0.01, "KS p = {p}");
    }

    #[test]
    fn permutation_p_is_small_for_a_shift() {
        let a: Vec<f64> = (0..30).map(f64::from).collect();
        let b: Vec<f64> = (0..30).map(|x| f64::from(x) + 15.0).collect();
        let mut rng = sim_core::rng::Rng::stream(1, sim_core::rng::Stream::Model, 0);
        assert!(permutation_p(&a, &b, &mut rng) < 0.01);
    }
}
