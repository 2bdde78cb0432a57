"""Generate coordinator/src/irace/testdata/mod.rs: reference vectors for the irace statistics.

Run once, from this folder, with numpy and scipy installed (generated with scipy 1.17.1, numpy 2.4.6):
    python3 gen_scipy_reference.py > mod.rs && cargo fmt -p coordinator
The Rust tests only read the generated constants and never need Python.

Conventions (where scipy differs from irace / R):
* Friedman: scipy.stats.friedmanchisquare applies the same tie correction as irace
  (1 - sum(t^3 - t) / (n k (k^2 - 1)) is the same denominator); it has no post-hoc, so Conover's
  critical difference is computed here from its formula with scipy.stats.t.ppf.
* Wilcoxon: scipy's two-sided statistic is min(W+, W-); irace/R report V = W+ (computed here).
  scipy's default is correction=False, R's (and irace's) is correct=TRUE, so the normal cases use
  correction=True, zero_method="wilcox" (drop zeros, as R). R goes exact only for n < 50 with no
  ties and no zeros; scipy's "auto" goes exact up to n = 50, so methods are given explicitly.
* t-test: scipy.stats.ttest_rel is the two-sided paired t-test irace uses.
"""
import numpy as np
from scipy import stats

rng = np.random.default_rng(20240611)


def f(x):
    x = float(x)
    if np.isnan(x):
        return "f64::NAN"
    if np.isinf(x):
        return "f64::INFINITY" if x > 0 else "f64::NEG_INFINITY"
    r = repr(x)
    return r if ("." in r or "e" in r) else r + ".0"


def arr(xs):
    return "&[" + ", ".join(f(x) for x in xs) + "]"


def friedman_case(costs, confidence):
    n, k = costs.shape
    stat, p = stats.friedmanchisquare(*[costs[:, c] for c in range(k)])
    ranks = np.vstack([stats.rankdata(row) for row in costs])
    R = ranks.sum(axis=0)
    alpha = 1 - confidence
    best = int(np.argmin(R))
    alive = [True] * k
    cd = None
    if p < alpha:
        A = (ranks ** 2).sum()
        df = (n - 1) * (k - 1)
        cd = stats.t.ppf(1 - alpha / 2, df) * np.sqrt(2 * (n * A - (R ** 2).sum()) / df)
        alive = [False] * k
        alive[best] = True
        for c in sorted(range(k), key=lambda c: (R[c], c)):
            if c == best:
                continue
            if abs(R[c] - R[best]) > cd:
                break
            alive[c] = True
    rows = ", ".join(arr(row) for row in costs)
    return (
        "    FriedmanCase {\n"
        f"        costs: &[{rows}],\n"
        f"        confidence: {f(confidence)},\n"
        f"        statistic: {f(stat)},\n"
        f"        p_value: {f(p)},\n"
        f"        rank_sums: {arr(R)},\n"
        f"        critical_difference: {'None' if cd is None else 'Some(' + f(cd) + ')'},\n"
        f"        alive: &[{', '.join('true' if a else 'false' for a in alive)}],\n"
        "    },\n"
    )


def wilcoxon_case(x, y, method):
    d = x - y
    nz = d[d != 0]
    r = stats.rankdata(np.abs(nz))
    v = r[nz > 0].sum()
    if method == "exact":
        res = stats.wilcoxon(x, y, zero_method="wilcox", method="exact")
    else:
        res = stats.wilcoxon(x, y, zero_method="wilcox", correction=True, method="approx")
    walsh = [(nz[i] + nz[j]) / 2 for i in range(len(nz)) for j in range(i, len(nz))]
    return (
        "    WilcoxonCase {\n"
        f"        first: {arr(x)},\n"
        f"        second: {arr(y)},\n"
        f"        exact: {'true' if method == 'exact' else 'false'},\n"
        f"        n: {len(nz)},\n"
        f"        statistic: {f(v)},\n"
        f"        p_value: {f(res.pvalue)},\n"
        f"        pseudo_median: {f(np.median(walsh))},\n"
        f"        median: {f(np.median(d))},\n"
        "    },\n"
    )


def ttest_case(a, b):
    res = stats.ttest_rel(a, b)
    return (
        "    TTestCase {\n"
        f"        first: {arr(a)},\n"
        f"        second: {arr(b)},\n"
        f"        statistic: {f(res.statistic)},\n"
        f"        p_value: {f(res.pvalue)},\n"
        "    },\n"
    )


def tnorm_case(mean, sd, lower, upper, points):
    a, b = (lower - mean) / sd, (upper - mean) / sd
    law = stats.truncnorm(a, b, loc=mean, scale=sd)
    return (
        "    TnormCase {\n"
        f"        mean: {f(mean)},\n"
        f"        sd: {f(sd)},\n"
        f"        lower: {f(lower)},\n"
        f"        upper: {f(upper)},\n"
        f"        law_mean: {f(law.mean())},\n"
        f"        law_variance: {f(law.var())},\n"
        f"        cdf_at: {arr(points)},\n"
        f"        cdf: {arr([law.cdf(p) for p in points])},\n"
        "    },\n"
    )


out = []
out.append("//! Reference vectors computed once with scipy by `gen_scipy_reference.py`, then formatted by rustfmt (do not edit by hand).\n")
out.append("//!\n//! See the script's docstring for where scipy's conventions differ from irace's.\n\n")
out.append("""/// One Friedman case: scipy statistic and p-value, rank sums, Conover CD and survivors.
pub(crate) struct FriedmanCase {
    pub costs: &'static [&'static [f64]],
    pub confidence: f64,
    pub statistic: f64,
    pub p_value: f64,
    pub rank_sums: &'static [f64],
    pub critical_difference: Option<f64>,
    pub alive: &'static [bool],
}

/// One Wilcoxon signed-rank case (V = W+, R's convention; p from scipy).
pub(crate) struct WilcoxonCase {
    pub first: &'static [f64],
    pub second: &'static [f64],
    pub exact: bool,
    pub n: usize,
    pub statistic: f64,
    pub p_value: f64,
    pub pseudo_median: f64,
    pub median: f64,
}

/// One paired t-test case (scipy.stats.ttest_rel).
pub(crate) struct TTestCase {
    pub first: &'static [f64],
    pub second: &'static [f64],
    pub statistic: f64,
    pub p_value: f64,
}

/// One truncated-normal law (scipy.stats.truncnorm).
pub(crate) struct TnormCase {
    pub mean: f64,
    pub sd: f64,
    pub lower: f64,
    pub upper: f64,
    pub law_mean: f64,
    pub law_variance: f64,
    pub cdf_at: &'static [f64],
    pub cdf: &'static [f64],
}

""")

out.append("pub(crate) const FRIEDMAN_CASES: &[FriedmanCase] = &[\n")
shapes = [(6, 3, 0.0, False), (10, 4, 0.4, False), (8, 5, 0.0, True), (12, 6, 0.3, True),
          (5, 8, 0.8, False), (20, 3, 0.25, True), (15, 10, 0.2, False)]
for n, k, shift, integer in shapes:
    base = rng.normal(size=(n, 1)) * 2
    costs = base + rng.normal(size=(n, k)) + shift * np.arange(k)
    if integer:
        costs = np.round(costs * 2) / 2
    out.append(friedman_case(costs, 0.95))
costs = rng.normal(size=(9, 4)) + np.array([0, 0.9, 1.1, 0.2])
out.append(friedman_case(costs, 0.9))
out.append("];\n\n")

out.append("pub(crate) const WILCOXON_CASES: &[WilcoxonCase] = &[\n")
for n, shift in [(6, 0.8), (12, 0.5), (20, 0.1), (30, 0.6), (49, 0.3)]:
    x = np.round(rng.normal(size=n), 6)
    y = np.round(x + rng.normal(size=n) + shift, 6)
    out.append(wilcoxon_case(x, y, "exact"))
for n, shift, integer in [(9, 0.7, True), (15, 0.4, True), (25, 0.2, True), (60, 0.3, False),
                          (40, -0.5, True)]:
    x = rng.normal(size=n) * 3
    y = x + rng.normal(size=n) * 3 + shift * 3
    if integer:
        x, y = np.round(x), np.round(y)
    out.append(wilcoxon_case(x, y, "approx"))
out.append("];\n\n")

out.append("pub(crate) const TTEST_CASES: &[TTestCase] = &[\n")
for n, shift in [(5, 0.5), (8, 0.1), (15, 1.0), (30, -0.2)]:
    a = rng.normal(size=n)
    b = a + rng.normal(size=n) * 0.8 + shift
    out.append(ttest_case(a, b))
out.append("];\n\n")

out.append("pub(crate) const TNORM_CASES: &[TnormCase] = &[\n")
for mean, sd, lo, hi in [(0.0, 1.0, -1.0, 1.0), (2.0, 0.5, 0.0, 4.0), (0.0, 1.0, 0.5, 6.0),
                         (0.0, 1.0, 2.0, np.inf), (1.0, 2.0, -np.inf, -3.0),
                         (0.0, 1.0, 0.2, 0.9), (5.0, 10.0, 0.0, 8.0), (0.3, 0.05, 0.0, 1.0)]:
    finite_lo = lo if np.isfinite(lo) else mean - 5 * sd
    finite_hi = hi if np.isfinite(hi) else mean + 5 * sd
    pts = np.linspace(max(finite_lo, -1e9), finite_hi, 5)[1:-1]
    out.append(tnorm_case(mean, sd, lo, hi, pts))
out.append("];\n")

print("".join(out), end="")
