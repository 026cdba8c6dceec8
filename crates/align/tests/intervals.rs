//! Contract: every 95 % interval of the summary holds the true value in 95 % of samples —
//! exactly (within the Monte Carlo's own binomial noise) for the t, χ² and order-statistic
//! intervals under their assumptions, and near it for Wilson's — matches known values for
//! small cases, is absent where the sample is too small, and reaches summary.json and
//! summary.csv beside every old field, which keeps its value.
//!
//! Monte Carlo tolerances: the coverage measured over `R = 2000` replications is a
//! binomial(R, c) proportion for true coverage `c`, of standard deviation
//! `σ = √(c(1 − c)/R)` (0.49 % at c = 0.95); each check allows 3σ (1.46 % at 0.95), a
//! 0.27 % false-alarm rate per check for an unlucky seed — and the seed is fixed, so the
//! figures are reproducible.

use gyroalign_align::report::intervals::{
    LEVEL, chi2_quantile, mean_t, order_coverage, quantile_order, quantile_ranks, rms_chi2,
    std_chi2, t_quantile, wilson,
};
use gyroalign_align::{Campaign, Stats, outputs, preset};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Replications per coverage measurement.
const R: usize = 2000;

/// `(μ, σ)` of the normal samples.
const MU: f64 = 1.5;
const SIGMA: f64 = 2.0;

/// Φ⁻¹(0.95): the normal 95th percentile is `μ + 1.645 σ`.
const Z_95: f64 = 1.644_853_626_951_472_2;

/// 3σ of a binomial(R, c) proportion.
fn three_sigma(c: f64) -> f64 {
    3.0 * (c * (1.0 - c) / R as f64).sqrt()
}

/// Whether `ci` holds `v` (no interval holds nothing).
fn holds(ci: Option<[f64; 2]>, v: f64) -> bool {
    ci.is_some_and(|[lo, hi]| lo <= v && v <= hi)
}

/// The shares of `R` normal(`mu`, σ) samples of `n` values whose intervals hold the truth:
/// (mean, std, RMS, median, p95), with the RMS's only meaningful for `mu = 0`.
fn normal_coverage(n: usize, mu: f64, seed: u64) -> [f64; 5] {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let rms_true = (mu * mu + SIGMA * SIGMA).sqrt();
    let mut hits = [0usize; 5];
    for _ in 0..R {
        let x: Vec<f64> = (0..n)
            .map(|_| mu + SIGMA * gyroalign_noise::gauss::gauss(&mut rng))
            .collect();
        let s = Stats::of(&x);
        let truth = [mu, SIGMA, rms_true, mu, mu + Z_95 * SIGMA];
        let cis = [s.mean_ci, s.std_ci, s.rms_ci, s.median_ci, s.p95_ci];
        for ((h, ci), t) in hits.iter_mut().zip(cis).zip(truth) {
            *h += usize::from(holds(ci, t));
        }
    }
    hits.map(|h| h as f64 / R as f64)
}

/// The t (mean) and χ² (std) intervals are exact for normal samples: their coverage is
/// 95 % within 3σ. The RMS's is exact for zero-mean normal samples only.
#[test]
fn t_and_chi2_intervals_cover_95_percent_of_normal_samples() {
    let tol = three_sigma(LEVEL);
    for (n, seed) in [(30, 1), (200, 2)] {
        let [mean, std, ..] = normal_coverage(n, MU, seed);
        let [_, _, rms, ..] = normal_coverage(n, 0.0, seed + 10);
        eprintln!("n = {n}: coverage mean {mean}, std {std}, rms (zero mean) {rms}");
        for (name, c) in [("mean", mean), ("std", std), ("rms", rms)] {
            assert!((c - LEVEL).abs() <= tol, "{name}, n = {n}: {c}");
        }
    }
}

/// For a continuous distribution the order-statistic interval `[x_(l), x_(u)]` covers the
/// quantile with probability exactly `order_coverage(n, p, l, u)`, which is at least 95 %
/// by construction (the ranks are discrete, so it is conservative: e.g. 95.7 % for the
/// median of 30). The measured coverage must match that exact figure within 3σ — a
/// sharper check than "≥ 95 % − 3σ" — and the p95 of 30 values has no interval at all.
#[test]
fn order_statistic_intervals_cover_at_least_95_percent() {
    for (n, seed) in [(30, 3), (60, 4), (200, 5)] {
        let [.., median, p95] = normal_coverage(n, MU, seed);
        for (name, p, c) in [("median", 0.5, median), ("p95", 0.95, p95)] {
            match quantile_ranks(n, p) {
                Some((l, u)) => {
                    let exact = order_coverage(n, p, l, u);
                    eprintln!("n = {n} {name}: ranks {l}, {u}: exact {exact}, measured {c}");
                    assert!(exact >= LEVEL, "{name}, n = {n}: {exact}");
                    assert!(
                        (c - exact).abs() <= three_sigma(exact),
                        "{name}, n = {n}: {c}"
                    );
                }
                None => {
                    assert_eq!((name, n), ("p95", 30));
                    assert_eq!(c, 0.0);
                }
            }
        }
    }
}

/// The ranks of the order-statistic intervals: known values (binomial tables: the median
/// of 30 is held by `[x_(10), x_(21)]`), coverage ≥ 95 % for every `n` up to 400, and no
/// interval exactly where none reaches 95 %: below 6 values for the median (`2·0.5⁵ > 0.05`),
/// below 59 for the p95 (`0.95⁵⁸ = 0.051`). From 72 values each tail of the p95's gets at
/// most 2.5 % (`0.95⁷² = 0.025`); from 59 to 71 its upper end is the largest value.
#[test]
fn order_statistic_ranks_are_the_binomial_ones() {
    assert_eq!(quantile_ranks(30, 0.5), Some((10, 21)));
    assert_eq!(quantile_ranks(200, 0.5), Some((86, 115)));
    assert_eq!(quantile_ranks(200, 0.95), Some((184, 197)));
    assert_eq!(quantile_ranks(72, 0.95), Some((64, 72)));
    assert_eq!(quantile_ranks(60, 0.95), Some((52, 60)));
    for n in 1..=400 {
        for (p, min_n) in [(0.5, 6), (0.95, 59)] {
            match quantile_ranks(n, p) {
                Some((l, u)) => {
                    assert!(n >= min_n && 1 <= l && l <= u && u <= n, "{n} {p}: {l} {u}");
                    assert!(order_coverage(n, p, l, u) >= LEVEL, "{n} {p}: {l} {u}");
                }
                None => assert!(n < min_n, "{n} {p}"),
            }
        }
    }
    assert_eq!(quantile_order(&[3.0, 1.0, 2.0], 0.5), None);
}

/// The exact coverage `Σ_k P(K = k)·[p ∈ wilson(k, n)]` of the Wilson interval.
fn wilson_exact_coverage(n: usize, p: f64) -> f64 {
    use statrs::distribution::{Binomial, Discrete};
    let b = Binomial::new(p, n as u64).unwrap();
    (0..=n)
        .filter(|&k| {
            let [lo, hi] = wilson(k, n);
            lo <= p && p <= hi
        })
        .map(|k| b.pmf(k as u64))
        .sum()
}

/// Wilson's interval is approximate: its exact coverage oscillates with `n` and `p` around
/// 95 % — 93.9 % for p = 0.14 or 0.95 at n = 30, 94.8 % and 96.7 % at n = 200 — and Brown,
/// Cai & DasGupta (2001) show it stays above ~93 % in this range, which is asserted. The
/// measured coverage of Bernoulli samples must match the exact figure within 3σ (so the
/// brief's "≥ 95 % − 3σ" would be a coin toss at n = 30, where the truth is 93.9 %).
#[test]
fn wilson_interval_covers_bernoulli_shares_as_its_exact_coverage_says() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
    for p in [0.14, 0.95] {
        for n in [30, 200] {
            let exact = wilson_exact_coverage(n, p);
            let hits = (0..R)
                .filter(|_| {
                    let k = (0..n).filter(|_| rng.random::<f64>() < p).count();
                    let [lo, hi] = wilson(k, n);
                    lo <= p && p <= hi
                })
                .count();
            let c = hits as f64 / R as f64;
            eprintln!("p = {p}, n = {n}: Wilson exact {exact}, measured {c}");
            assert!(exact >= 0.93, "p = {p}, n = {n}: {exact}");
            assert!(
                (c - exact).abs() <= three_sigma(exact),
                "p = {p}, n = {n}: {c}"
            );
        }
    }
}

/// Known values: Wilson's for 14 of 100 ([0.0852, 0.2213], e.g. Newcombe 1998's worked
/// form; here to 1e-12 against scipy's normal quantile), t and χ² quantiles for n = 10
/// (NIST e-Handbook tables: t_{0.975,9} = 2.262, χ²_{0.025,9} = 2.700, χ²_{0.975,9} =
/// 19.023; digits from scipy), and the intervals built from them.
#[test]
fn known_values_for_small_cases() {
    let [lo, hi] = wilson(14, 100);
    assert!(
        (lo - 0.0852).abs() < 1e-4 && (hi - 0.2213).abs() < 1e-4,
        "{lo} {hi}"
    );
    assert!((lo - 0.085_263_436_599_391_34).abs() < 1e-12, "{lo}");
    assert!((hi - 0.221_371_882_109_638_37).abs() < 1e-12, "{hi}");
    assert_eq!(wilson(0, 10)[0], 0.0);
    assert_eq!(wilson(10, 10)[1], 1.0);
    // statrs' quantiles: relative accuracy ~1e-12 or better.
    let t9 = t_quantile(9.0, 0.975);
    assert!((t9 - 2.262_157_162_798_205).abs() < 1e-10, "{t9}");
    assert!((chi2_quantile(9.0, 0.025) - 2.700_389_499_980_358_4).abs() < 1e-9);
    assert!((chi2_quantile(9.0, 0.975) - 19.022_767_798_641_63).abs() < 1e-8);
    // Ten values 1..=10: mean 5.5, s = √(55/6).
    let x: Vec<f64> = (1..=10).map(f64::from).collect();
    let s = Stats::of(&x);
    let sd = (55.0f64 / 6.0).sqrt();
    let [mlo, mhi] = s.mean_ci.unwrap();
    assert!((mlo - (5.5 - t9 * sd / 10f64.sqrt())).abs() < 1e-12);
    assert!((mhi - (5.5 + t9 * sd / 10f64.sqrt())).abs() < 1e-12);
    let [slo, shi] = s.std_ci.unwrap();
    assert!((slo - sd * (9.0 / 19.022_767_798_641_63f64).sqrt()).abs() < 1e-9);
    assert!((shi - sd * (9.0 / 2.700_389_499_980_358_4f64).sqrt()).abs() < 1e-9);
    // The median of ten values: ranks 2 and 9 (coverage 97.9 %); the p95: none.
    assert_eq!(s.median_ci, Some([2.0, 9.0]));
    assert_eq!(s.p95_ci, None);
    // The large-sample branches join statrs' values smoothly.
    let (a, b) = (chi2_quantile(1e6, 0.975), chi2_quantile(1e6 + 1.0, 0.975));
    assert!(b > a && b - a < 1.01, "{a} {b}");
    // t: statrs up to 100 degrees of freedom, Cornish–Fisher above (statrs is 1e-4 off at
    // 10⁶); scipy's values.
    for (dof, t) in [
        (29.0, 2.045_229_642_132_703),
        (99.0, 1.984_216_951_586_417_4),
        (100.0, 1.983_971_518_523_551_8),
        (101.0, 1.983_731_002_955_606),
        (999.0, 1.962_341_461_133_449_3),
        (1e4, 1.960_201_239_890_626),
        (1e6, 1.959_966_356_814_107),
    ] {
        let got = t_quantile(dof, 0.975);
        assert!((got - t).abs() < 1e-9, "dof {dof}: {got} against {t}");
    }
}

/// No panic and no interval without the values for one: 0, 1, 2 values, all equal
/// values, non-finite values.
#[test]
fn degenerate_samples_give_no_or_zero_width_intervals() {
    let e = Stats::of(&[]);
    assert_eq!(
        (e.mean_ci, e.std_ci, e.rms_ci, e.median_ci, e.p95_ci),
        (None, None, None, None, None)
    );
    let one = Stats::of(&[2.0]);
    assert_eq!((one.mean_ci, one.std_ci), (None, None));
    assert!(one.rms_ci.is_some_and(|[lo, hi]| lo < 2.0 && 2.0 < hi));
    let two = Stats::of(&[1.0, 3.0]);
    assert!(two.mean_ci.is_some() && two.std_ci.is_some() && two.median_ci.is_none());
    let same = Stats::of(&[4.0; 100]);
    assert_eq!(same.mean_ci, Some([4.0, 4.0]));
    assert_eq!(same.std_ci, Some([0.0, 0.0]));
    assert_eq!(
        (same.median_ci, same.p95_ci),
        (Some([4.0, 4.0]), Some([4.0, 4.0]))
    );
    let bad = Stats::of(&[1.0, f64::INFINITY, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!((bad.mean_ci, bad.std_ci, bad.rms_ci), (None, None, None));
    assert_eq!(mean_t(0.0, f64::NAN, 5), None);
    assert_eq!((std_chi2(-1.0, 5), rms_chi2(f64::NAN, 5)), (None, None));
}

/// The 20 columns summary.csv had before the intervals, in their places.
const OLD_COLUMNS: [&str; 20] = [
    "case",
    "algorithm",
    "channel",
    "runs",
    "failed",
    "settled",
    "settle_mean_s",
    "settle_std_s",
    "settle_median_s",
    "settle_p95_s",
    "settle_increase_pct",
    "steady_std_arcmin",
    "steady_mean_arcmin",
    "final_mean_arcmin",
    "final_std_arcmin",
    "final_rms_arcmin",
    "within_tolerance",
    "bound_arcmin",
    "rms_over_bound",
    "reported_sigma_arcmin",
];

/// summary.json and summary.csv of a small default-preset campaign: the new fields are
/// there (null / empty where the 12 runs are too few), the old columns keep their places,
/// and the values agree between the two files and with the runs.
#[test]
fn summary_files_carry_the_intervals() {
    let mut s = preset("paper").unwrap();
    s.runs = 12;
    s.duration_s = 60.0;
    s.noise_cases.truncate(2);
    let c = Campaign::new(s).unwrap();
    let records = c.run_all();
    let files = outputs(&c, &records, true);
    let file = |name: &str| &files.iter().find(|(n, _)| n == name).unwrap().1;
    let json: serde_json::Value = serde_json::from_str(file("summary.json")).unwrap();
    let ch = &json["groups"][0]["channels"][0];
    let fe = &ch["final_error"];
    for k in ["mean_ci", "std_ci", "rms_ci", "median_ci"] {
        assert_eq!(fe[k].as_array().map(Vec::len), Some(2), "{k}: {fe}");
    }
    // 12 runs: no p95 interval (needs 59).
    assert!(fe["p95_ci"].is_null() && ch["p95_abs_ci"].is_null(), "{ch}");
    assert!(ch["p95_abs"].as_f64().unwrap() >= 0.0);
    let w = ch["within_tolerance_ci"].as_array().unwrap();
    let share = ch["within_tolerance"].as_f64().unwrap();
    assert!(w[0].as_f64().unwrap() <= share && share <= w[1].as_f64().unwrap());
    let rms = fe["rms"].as_f64().unwrap();
    let rms_ci = fe["rms_ci"].as_array().unwrap();
    assert!(rms_ci[0].as_f64().unwrap() <= rms && rms <= rms_ci[1].as_f64().unwrap());

    let mut rows = csv::Reader::from_reader(file("summary.csv").as_bytes());
    let header: Vec<String> = rows.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header.len(),
        gyroalign_align::report::summary::SUMMARY_COLUMNS.len()
    );
    assert_eq!(&header[..20], OLD_COLUMNS);
    let first = rows.records().next().unwrap().unwrap();
    let col = |name: &str| &first[header.iter().position(|h| h == name).unwrap()];
    let num = |name: &str| col(name).parse::<f64>().unwrap();
    assert_eq!(num("final_rms_arcmin"), rms);
    assert_eq!(num("final_rms_lo_arcmin"), rms_ci[0].as_f64().unwrap());
    assert_eq!(num("within_tolerance_hi"), w[1].as_f64().unwrap());
    assert_eq!(num("final_p95_abs_arcmin"), ch["p95_abs"].as_f64().unwrap());
    assert_eq!(col("final_p95_lo_arcmin"), "");
    // The tables print the share's interval beside it.
    let tables = gyroalign_align::summarize(&c, &records).paper_tables(c.scenario());
    assert!(tables.contains(" % ["), "{tables}");
}
