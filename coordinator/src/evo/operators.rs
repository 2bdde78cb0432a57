//! EvoStick's variation operators: the initial genome and NEAT 1.2.1's weight mutation as
//! IRIDIA's EvoStick configures it (power 1, uniform draws on [-1, 1], clipping to [-5, 5]).

use sim_core::rng::Rng;

/// Weights of the 25-input, 2-output perceptron.
pub const WEIGHTS: usize = 50;
/// Bound of every weight.
pub const WEIGHT_BOUND: f64 = 5.0;
/// Weights always perturbed by a non-severe mutation: the genes up to 0.8 x 50.
const ALWAYS_PERTURBED: usize = 41;

/// A uniform draw on [-1, 1] (NEAT's `randposneg() * randfloat() * power` with power 1).
fn draw(rng: &mut Rng) -> f64 {
    rng.uniform_range(-1.0, 1.0)
}

/// An initial genome: the all-zero start genome with every weight replaced by U(-1, 1).
pub fn initial_genome(rng: &mut Rng) -> [f64; WEIGHTS] {
    std::array::from_fn(|_| draw(rng))
}

/// One offspring of `parent` by weight mutation: "severe" with probability 0.5 (each weight
/// perturbed with probability 0.7, replaced with 0.2, kept with 0.1), else the first 41 weights
/// perturbed and the last 9 perturbed with 0.5, replaced with 0.2, kept with 0.3; then clipped.
pub fn mutate(parent: &[f64; WEIGHTS], rng: &mut Rng) -> [f64; WEIGHTS] {
    let severe = rng.uniform() < 0.5;
    let mut child = *parent;
    for (k, w) in child.iter_mut().enumerate() {
        let (perturb, replace) = if severe {
            (0.7, 0.9)
        } else if k < ALWAYS_PERTURBED {
            (1.0, 1.0)
        } else {
            (0.5, 0.7)
        };
        let u = if perturb < 1.0 { rng.uniform() } else { 0.0 };
        let r = draw(rng);
        if u < perturb {
            *w += r;
        } else if u < replace {
            *w = r;
        }
        *w = w.clamp(-WEIGHT_BOUND, WEIGHT_BOUND);
    }
    child
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim_core::rng::Stream;

    #[test]
    fn initial_weights_are_uniform_on_minus_one_one() {
        let mut rng = Rng::stream(1, Stream::Model, 0);
        let all: Vec<f64> = (0..200).flat_map(|_| initial_genome(&mut rng)).collect();
        assert!(all.iter().all(|w| (-1.0..1.0).contains(w)));
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        let var = all.iter().map(|w| w * w).sum::<f64>() / all.len() as f64;
        assert!((var - 1.0 / 3.0).abs() < 0.02, "{var}");
    }

    #[test]
    fn mutation_stays_in_bounds_and_changes_weights_at_the_documented_rates() {
        let mut rng = Rng::stream(2, Stream::Model, 0);
        let parent = [4.9; WEIGHTS];
        let (mut changed_tail, mut total_tail, mut changed_head) = (0, 0, 0);
        for _ in 0..4000 {
            let c = mutate(&parent, &mut rng);
            assert!(c.iter().all(|w| (-5.0..=5.0).contains(w)));
            changed_head += c[..ALWAYS_PERTURBED].iter().filter(|&&w| w != 4.9).count();
            changed_tail += c[ALWAYS_PERTURBED..].iter().filter(|&&w| w != 4.9).count();
            total_tail += WEIGHTS - ALWAYS_PERTURBED;
        }
        // Tail genes change with probability 0.5 * 0.9 + 0.5 * 0.7 = 0.8 (minus clipped no-ops).
        let tail = changed_tail as f64 / total_tail as f64;
        assert!((0.6..0.85).contains(&tail), "{tail}");
        // Head genes change with probability 0.5 * 0.9 + 0.5 * 1.0 = 0.95 (some clip back to 5).
        let head = changed_head as f64 / (4000.0 * ALWAYS_PERTURBED as f64);
        assert!(head > 0.7, "{head}");
    }
}
