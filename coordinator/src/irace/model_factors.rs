//! Closed-form factors of irace's sampling model: parent weights of the elites, initial σ, σ shrink, categorical update and cap, and the soft-restart factors.

/// Parent-selection weights of `k` elites ranked 1..k (best first):
/// `w_r = (k - r + 1) / (k(k + 1)/2)`; linear, summing to 1.
pub fn parent_weights(k: usize) -> Vec<f64> {
    let total = (k * (k + 1)) as f64 / 2.0;
    (1..=k).map(|r| (k - r + 1) as f64 / total).collect()
}

/// Initial σ of an `i` or `r` parameter on a linear, fixed domain: `(upper - lower)/2`
///.
pub fn initial_sd_numeric(lower: f64, upper: f64) -> f64 {
    (upper - lower) / 2.0
}

/// Initial σ of an ordinal parameter with `m` levels, on the index scale: `(m - 1)/2`
///.
pub fn initial_sd_ordinal(m: usize) -> f64 {
    (m as f64 - 1.0) / 2.0
}

/// Initial σ of a log-scale or dependent-domain parameter, as a fraction of the (normalised
/// or dependent) domain width.
pub const INITIAL_SD_FRACTION: f64 = 0.5;

/// Per-iteration shrink factor of a numerical σ: `(1/N_new)^(1/N_param)` with `N_new` the
/// number of configurations about to be sampled and `N_param` the non-fixed parameter count
///.
pub fn sd_shrink_factor(n_new: u64, n_param: usize) -> f64 {
    (1.0 / n_new as f64).powf(1.0 / n_param as f64)
}

/// `σ := σ (1/N_new)^(1/N_param)`.
pub fn shrink_sd(sd: f64, n_new: u64, n_param: usize) -> f64 {
    sd * sd_shrink_factor(n_new, n_param)
}

/// The weight moved to the elite's own categorical value in iteration `j`: `(j - 1)/N_iter`,
/// with `N_iter` the current planned number of iterations.
pub fn categorical_increment(j: u64, n_iter: u64) -> f64 {
    (j.saturating_sub(1)) as f64 / n_iter as f64
}

/// Elitist cap on each categorical probability: `0.2^(1/N_param)` (irace 3.x/4.x).
pub fn categorical_cap(n_param: usize) -> f64 {
    0.2f64.powf(1.0 / n_param as f64)
}

/// Divides `p` by its sum in place.
fn normalise(p: &mut [f64]) {
    let total: f64 = p.iter().sum();
    p.iter_mut().for_each(|x| *x /= total);
}

/// Categorical update of.3: `p := p (1 - inc)`, `p[value] += inc` with `inc =`
/// [`categorical_increment`]`(j, n_iter)`, normalise; then, when `cap = Some(c)` (elitist
/// irace, `c =` [`categorical_cap`]), cap each entry at `c` and normalise once more.
pub fn update_categorical(p: &mut [f64], value: usize, j: u64, n_iter: u64, cap: Option<f64>) {
    let inc = categorical_increment(j, n_iter);
    p.iter_mut().for_each(|x| *x *= 1.0 - inc);
    p[value] += inc;
    normalise(p);
    if let Some(c) = cap {
        p.iter_mut().for_each(|x| *x = x.min(c));
        normalise(p);
    }
}

/// Soft restart of a numerical σ: `min(σ N_new^(2/N_param), σ0 (1/N_new)^(1/N_param))` with
/// `σ0` the initial σ.
pub fn soft_restart_sd(sd: f64, sd0: f64, n_new: u64, n_param: usize) -> f64 {
    let n = n_new as f64;
    let widened = sd * n.powf(2.0 / n_param as f64);
    widened.min(sd0 * sd_shrink_factor(n_new, n_param))
}

/// Soft restart of categorical probabilities: `p := 0.9 p + 0.1 max(p)`, then normalise
///.
pub fn soft_restart_probabilities(p: &mut [f64]) {
    let max = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    p.iter_mut().for_each(|x| *x = 0.9 * *x + 0.1 * max);
    normalise(p);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn automode_factors() {
        // The Chocolate grammar: about 0.949 with N_new = 1015, about 0.966 with N_new = 100, cap
        // about 0.988.
        assert!(close(sd_shrink_factor(1015, 133), 0.949, 5e-4));
        assert!(close(sd_shrink_factor(100, 133), 0.966, 5e-4));
        assert!(close(categorical_cap(133), 0.988, 5e-4));
        assert!(close(shrink_sd(2.0, 100, 133), 2.0 * 0.96597, 1e-4));
    }

    #[test]
    fn weights() {
        let w = parent_weights(4);
        assert_eq!(w, vec![0.4, 0.3, 0.2, 0.1]);
        let w = parent_weights(9);
        assert!(close(w.iter().sum::<f64>(), 1.0, 1e-15));
        assert!(close(w[0], 9.0 / 45.0, 1e-15));
        assert_eq!(parent_weights(1), vec![1.0]);
    }

    #[test]
    fn initial_sds() {
        assert_eq!(initial_sd_numeric(1.0, 5.0), 2.0);
        assert_eq!(initial_sd_ordinal(5), 2.0);
        assert_eq!(INITIAL_SD_FRACTION, 0.5);
    }

    #[test]
    fn categorical_updates() {
        // j = 3 of 9: inc = 2/9.
        let mut p = vec![0.25; 4];
        update_categorical(&mut p, 2, 3, 9, None);
        let inc = 2.0 / 9.0;
        assert!(close(p[2], 0.25 * (1.0 - inc) + inc, 1e-15));
        assert!(close(p[0], 0.25 * (1.0 - inc), 1e-15));
        assert!(close(p.iter().sum::<f64>(), 1.0, 1e-15));
        // The first iteration moves nothing.
        let mut q = vec![0.5, 0.5];
        update_categorical(&mut q, 0, 1, 9, None);
        assert_eq!(q, vec![0.5, 0.5]);
        // Cap: [0.95, 0.05] with cap 0.9 -> [0.9, 0.05] / 0.95.
        let mut r = vec![0.95, 0.05];
        update_categorical(&mut r, 0, 1, 9, Some(0.9));
        assert!(close(r[0], 0.9 / 0.95, 1e-15) && close(r[1], 0.05 / 0.95, 1e-15));
    }

    #[test]
    fn soft_restart() {
        // σ N^(2/P) versus σ0 (1/N)^(1/P).
        let (sd, sd0, n, p) = (0.1, 2.0, 100, 10);
        let want = (0.1 * 100f64.powf(0.2)).min(2.0 * 0.01f64.powf(0.1));
        assert!(close(soft_restart_sd(sd, sd0, n, p), want, 1e-15));
        assert!(close(
            soft_restart_sd(1.9, sd0, n, p),
            2.0 * 0.01f64.powf(0.1),
            1e-15
        ));
        let mut q = vec![0.7, 0.2, 0.1];
        soft_restart_probabilities(&mut q);
        let raw = [0.63 + 0.07, 0.18 + 0.07, 0.09 + 0.07];
        let total: f64 = raw.iter().sum();
        for (a, b) in q.iter().zip(raw) {
            assert!(close(*a, b / total, 1e-15));
        }
    }
}
