//! The O(N) sums behind each statistic: squared second and third phase differences
//! (ADEV/OADEV, HDEV/OHDEV) and MDEV's running sum, in a fixed order (deterministic).

use super::Statistic;

/// The deviation at one averaging factor `m` with `n ≥ 2` terms (checked by the caller).
pub(super) fn deviation_at(stat: Statistic, x: &[f64], rate: f64, m: usize, n: usize) -> f64 {
    let mf = m as f64;
    let nf = n as f64;
    match stat {
        Statistic::Adev | Statistic::Oadev => {
            let stride = if stat == Statistic::Adev { m } else { 1 };
            let s = sum_sq_second_differences(x, m, stride, n);
            // AllanTools: sqrt(s / (2 n)) / m * rate
            (s / (2.0 * nf)).sqrt() / mf * rate
        }
        Statistic::Mdev | Statistic::Tdev => {
            let tau = mf / rate;
            let s = mdev_sum(x, m, n);
            let md = (s / (2.0 * mf * mf * tau * tau * nf)).sqrt();
            if stat == Statistic::Tdev {
                tau * md / 3f64.sqrt()
            } else {
                md
            }
        }
        Statistic::Hdev | Statistic::Ohdev => {
            let stride = if stat == Statistic::Hdev { m } else { 1 };
            let s = sum_sq_third_differences(x, m, stride, n);
            let tau0 = 1.0 / rate;
            (s / 6.0 / nf).sqrt() / (tau0 * mf)
        }
    }
}

/// `Σ_{k<n} f(k)²`, with four interleaved partial sums (speed; the order is fixed, so the
/// result is deterministic).
#[inline(always)]
pub(super) fn sum_sq(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
    let mut k = 0;
    while k + 4 <= n {
        let (a, b, c, d) = (f(k), f(k + 1), f(k + 2), f(k + 3));
        s0 += a * a;
        s1 += b * b;
        s2 += c * c;
        s3 += d * d;
        k += 4;
    }
    while k < n {
        let a = f(k);
        s0 += a * a;
        k += 1;
    }
    (s0 + s1) + (s2 + s3)
}

/// `Σ_k (x_{i+2m} − 2x_{i+m} + x_i)²` over `i = k·stride`, `k < n`.
pub(super) fn sum_sq_second_differences(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    if stride == 1 {
        // The same four partial sums as `sum_sq`, over exact chunks: no bounds checks,
        // so the loop vectorises.
        let (x0, x1, x2) = (&x[..n], &x[m..m + n], &x[2 * m..2 * m + n]);
        let mut acc = [0.0f64; 4];
        let (c0, c1, c2) = (x0.chunks_exact(4), x1.chunks_exact(4), x2.chunks_exact(4));
        let tail = c0.remainder().len();
        for ((a, b), c) in c0.zip(c1).zip(c2) {
            for j in 0..4 {
                let d = c[j] - 2.0 * b[j] + a[j];
                acc[j] += d * d;
            }
        }
        for i in n - tail..n {
            let d = x2[i] - 2.0 * x1[i] + x0[i];
            acc[0] += d * d;
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    } else {
        let (x0, x1, x2) = (x, &x[m..], &x[2 * m..]);
        sum_sq(n, |k| {
            let i = k * stride;
            x2[i] - 2.0 * x1[i] + x0[i]
        })
    }
}

/// `Σ_k (x_{i+3m} − 3x_{i+2m} + 3x_{i+m} − x_i)²` over `i = k·stride`, `k < n`.
fn sum_sq_third_differences(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    if stride == 1 {
        let (x0, x1, x2, x3) = (
            &x[..n],
            &x[m..m + n],
            &x[2 * m..2 * m + n],
            &x[3 * m..3 * m + n],
        );
        sum_sq(n, |i| x3[i] - 3.0 * x2[i] + 3.0 * x1[i] - x0[i])
    } else {
        let (x0, x1, x2, x3) = (x, &x[m..], &x[2 * m..], &x[3 * m..]);
        sum_sq(n, |k| {
            let i = k * stride;
            x3[i] - 3.0 * x2[i] + 3.0 * x1[i] - x0[i]
        })
    }
}

/// MDEV's `Σ_j v_j²`, `v_j = Σ_{i=j}^{j+m−1} (x_{i+2m} − 2x_{i+m} + x_i)`, for `n` values of
/// `j`: `v_0` directly, then `v_j = v_0 + Σ_{k<j} (x_{k+3m} − 3x_{k+2m} + 3x_{k+m} − x_k)`,
/// AllanTools' (and `adev_lib.c`'s) running form.
fn mdev_sum(x: &[f64], m: usize, n: usize) -> f64 {
    let v: f64 = x[..m]
        .iter()
        .zip(&x[m..2 * m])
        .zip(&x[2 * m..3 * m])
        .map(|((&a, &b), &c)| c - 2.0 * b + a)
        .sum();
    let e = n - 1;
    let mut s = v * v;
    let mut c = 0.0;
    for (((&a, &b), &cc), &dd) in x[..e]
        .iter()
        .zip(&x[m..m + e])
        .zip(&x[2 * m..2 * m + e])
        .zip(&x[3 * m..3 * m + e])
    {
        c += dd - 3.0 * cc + 3.0 * b - a;
        let w = v + c;
        s += w * w;
    }
    s
}
