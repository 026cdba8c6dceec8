//! Equivalent degrees of freedom of the finite-difference variances by Greenhall's
//! algorithm (C. A. Greenhall and W. J. Riley, Proc. 35th PTTI, 2003), with its tables.

/// Greenhall's `J_max`, the longest exact sum before the table approximations.
const J_MAX: f64 = 100.0;

/// The α range Greenhall's EDF supports for difference order `d`: `α + 2d > 1`,
/// `−4 ≤ α ≤ 2`.
pub(super) fn edf_alpha_range(d: u32) -> (i32, i32) {
    ((2 - 2 * d as i32).max(-4), 2)
}

/// Equivalent degrees of freedom of a finite-difference variance estimator, by Greenhall's
/// algorithm (C. A. Greenhall and W. J. Riley, "Uncertainty of stability variances based
/// on finite differences", Proc. 35th PTTI, 2003, §3), as AllanTools' `edf_greenhall`.
///
/// * `alpha`: power-law exponent of `S_y(f) ∝ f^α`, `−4…2`, with `α + 2d > 1`;
/// * `d`: difference order, 1 (first difference), 2 (Allan: ADEV…TDEV), 3 (Hadamard);
/// * `m`: averaging factor (`τ = m τ₀`);
/// * `overlapping`: stride factor `S = m` (OADEV, MDEV, TDEV, OHDEV) instead of 1;
/// * `modified`: filter factor `F = 1` (MDEV, TDEV) instead of `m`;
/// * `n_phase`: number of phase points `N`.
///
/// With `L = m/F + m d` and `M = 1 + ⌊S (N − L)/m⌋` summands, `1/edf` is Greenhall's
/// `BasicSum(J, M, S, F)/(M s_z(0)²)` (his eq. 10, `J = min(M, (d+1)S) ≤ J_max = 100`), or
/// the Table 1–3 approximations for larger `J`, in his four cases (modified; unmodified
/// α ≤ 0; α = 1; α = 2). Unlike AllanTools, case 4 with `⌈M/S⌉ ≤ d` is implemented
/// (`1/edf = [1 + 2 Σ_{k=1}^{K−1} (1 − k/r) C(2d, d−k)² / C(2d, d)²]/M`, `r = M/S`).
/// Returns NaN for arguments outside these ranges or too few points (`M < 1`).
pub fn edf_greenhall(
    alpha: i32,
    d: u32,
    m: usize,
    overlapping: bool,
    modified: bool,
    n_phase: usize,
) -> f64 {
    let stride = if overlapping { 1 } else { m };
    edf_greenhall_stride(alpha, d, m, stride, modified, n_phase)
}

/// [`edf_greenhall`] for an estimator whose terms are `stride` samples apart, between the
/// overlapping (`stride = 1`) and the non-overlapping (`stride = m`) ones: Greenhall's
/// stride factor is `S = m/stride` (his §2, "S a divisor of m"). The partially
/// overlapping taus of [`StreamingAllan`](super::StreamingAllan) have `stride = m/32`.
/// NaN unless `stride ≥ 1` divides `m`, and as [`edf_greenhall`] otherwise.
pub fn edf_greenhall_stride(
    alpha: i32,
    d: u32,
    m: usize,
    stride: usize,
    modified: bool,
    n_phase: usize,
) -> f64 {
    if !(1..=3).contains(&d)
        || !(-4..=2).contains(&alpha)
        || alpha + 2 * d as i32 <= 1
        || m == 0
        || stride == 0
        || !m.is_multiple_of(stride)
    {
        return f64::NAN;
    }
    let mf = m as f64;
    let df = f64::from(d);
    let f = if modified { 1.0 } else { mf };
    let s = (m / stride) as f64;
    let l = mf / f + mf * df;
    let big_m = 1.0 + (s * (n_phase as f64 - l) / mf).floor();
    if big_m < 1.0 {
        return f64::NAN;
    }
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let inv_edf = if modified {
        // Case 1: modified variances, all alpha.
        if j <= J_MAX {
            (1.0 / (sz(0.0, 1.0, alpha, d).powi(2) * big_m)) * basic_sum(j, big_m, s, 1.0, alpha, d)
        } else if r > df + 1.0 {
            let (a0, a1) = greenhall_table1(alpha, d);
            (1.0 / r) * (a0 - a1 / r)
        } else {
            let m_prime = J_MAX / r;
            (1.0 / (sz(0.0, 1.0, alpha, d).powi(2) * J_MAX))
                * basic_sum(J_MAX, J_MAX, m_prime, 1.0, alpha, d)
        }
    } else if alpha <= 0 {
        // Case 2: unmodified variances, alpha <= 0.
        if j <= J_MAX {
            let m_prime = if mf * (df + 1.0) <= J_MAX {
                mf
            } else {
                f64::INFINITY
            };
            (1.0 / (sz(0.0, m_prime, alpha, d).powi(2) * big_m))
                * basic_sum(j, big_m, s, m_prime, alpha, d)
        } else if r > df + 1.0 {
            let (a0, a1) = greenhall_table2(alpha, d);
            (1.0 / r) * (a0 - a1 / r)
        } else {
            let m_prime = J_MAX / r;
            (1.0 / (sz(0.0, f64::INFINITY, alpha, d).powi(2) * J_MAX))
                * basic_sum(J_MAX, J_MAX, m_prime, f64::INFINITY, alpha, d)
        }
    } else if alpha == 1 {
        // Case 3: unmodified variances, flicker phase noise.
        if j <= J_MAX {
            (1.0 / (sz(0.0, mf, 1, d).powi(2) * big_m)) * basic_sum(j, big_m, s, mf, 1, d)
        } else {
            let (b0, b1) = greenhall_table3(d);
            let b = b0 + b1 * mf.ln();
            if r > df + 1.0 {
                let (a0, a1) = greenhall_table2(alpha, d);
                (1.0 / (b.powi(2) * r)) * (a0 - a1 / r)
            } else {
                let m_prime = J_MAX / r;
                (1.0 / (b.powi(2) * J_MAX)) * basic_sum(J_MAX, J_MAX, m_prime, m_prime, 1, d)
            }
        }
    } else {
        // Case 4: unmodified variances, white phase noise (alpha = 2).
        let k = r.ceil();
        let c2d = binomial(2 * d, d);
        if k <= df {
            let mut sum = 0.0;
            let mut kk = 1u32;
            while f64::from(kk) < k {
                sum += (1.0 - f64::from(kk) / r) * binomial(2 * d, d - kk).powi(2);
                kk += 1;
            }
            (1.0 + 2.0 * sum / (c2d * c2d)) / big_m
        } else {
            let a0 = binomial(4 * d, 2 * d) / c2d.powi(2);
            let a1 = df / 2.0;
            (1.0 / big_m) * (a0 - a1 / r)
        }
    };
    1.0 / inv_edf
}

/// Binomial coefficient for the small arguments of case 4.
fn binomial(n: u32, k: u32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1))
}

/// Greenhall's eq. (10).
fn basic_sum(j: f64, big_m: f64, s: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let first = sz(0.0, f, alpha, d).powi(2);
    let second = (1.0 - j / big_m) * sz(j / s, f, alpha, d).powi(2);
    let mut third = 0.0;
    let mut jj = 1.0;
    while jj < j.trunc() {
        third += 2.0 * (1.0 - jj / big_m) * sz(jj / s, f, alpha, d).powi(2);
        jj += 1.0;
    }
    first + second + third
}

/// Greenhall's eq. (9): autocovariance of the `d`-th difference.
fn sz(t: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let x = |u: f64| sx(u, f, alpha);
    match d {
        1 => 2.0 * x(t) - x(t - 1.0) - x(t + 1.0),
        2 => 6.0 * x(t) - 4.0 * x(t - 1.0) - 4.0 * x(t + 1.0) + x(t - 2.0) + x(t + 2.0),
        _ => {
            20.0 * x(t) - 15.0 * x(t - 1.0) - 15.0 * x(t + 1.0)
                + 6.0 * x(t - 2.0)
                + 6.0 * x(t + 2.0)
                - x(t - 3.0)
                - x(t + 3.0)
        }
    }
}

/// Greenhall's eq. (8).
fn sx(t: f64, f: f64, alpha: i32) -> f64 {
    if f.is_infinite() {
        return sw(t, alpha + 2);
    }
    let a = 2.0 * sw(t, alpha);
    let b = sw(t - 1.0 / f, alpha);
    let c = sw(t + 1.0 / f, alpha);
    f.powf(2.0) * (a - b - c)
}

/// Greenhall's eq. (7): generalized autocovariance of the pure power law (up to a sign per
/// α, which cancels in the EDF), as AllanTools writes it.
fn sw(t: f64, alpha: i32) -> f64 {
    let log_term = |p: f64| {
        if t == 0.0 {
            0.0
        } else {
            t.powf(p) * t.abs().ln()
        }
    };
    match alpha {
        2 => -t.abs(),
        1 => log_term(2.0),
        0 => t.powf(3.0).abs(),
        -1 => log_term(4.0),
        -2 => t.powf(5.0).abs(),
        -3 => log_term(6.0),
        _ => t.powf(7.0).abs(),
    }
}

/// Greenhall's Table 1 (modified variances), `(a0, a1)` by α (rows +2…−4) and `d`.
fn greenhall_table1(alpha: i32, d: u32) -> (f64, f64) {
    const T: [[(f64, f64); 3]; 7] = [
        [
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
            (22.0 / 25.0, 2.0 / 3.0),
        ],
        [(0.840, 0.345), (0.997, 0.616), (1.141, 0.843)],
        [(1.079, 0.368), (1.033, 0.607), (1.184, 0.848)],
        [(-1.0, -1.0), (1.048, 0.534), (1.180, 0.816)],
        [(-1.0, -1.0), (1.302, 0.535), (1.175, 0.777)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.194, 0.703)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.489, 0.702)],
    ];
    T[(2 - alpha) as usize][(d - 1) as usize]
}

/// Greenhall's Table 2 (unmodified variances), `(a0, a1)` by α (rows +2…−4) and `d`.
fn greenhall_table2(alpha: i32, d: u32) -> (f64, f64) {
    const T: [[(f64, f64); 3]; 7] = [
        [
            (3.0 / 2.0, 1.0 / 2.0),
            (35.0 / 18.0, 1.0),
            (231.0 / 100.0, 3.0 / 2.0),
        ],
        [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
        [
            (2.0 / 3.0, 1.0 / 6.0),
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
        ],
        [(-1.0, -1.0), (0.852, 0.375), (0.997, 0.617)],
        [(-1.0, -1.0), (1.079, 0.368), (1.033, 0.607)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.053, 0.553)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.302, 0.535)],
    ];
    T[(2 - alpha) as usize][(d - 1) as usize]
}

/// Greenhall's Table 3 (α = 1, unmodified), `(b0, b1)` by `d`.
fn greenhall_table3(d: u32) -> (f64, f64) {
    const T: [(f64, f64); 3] = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)];
    T[(d - 1) as usize]
}
