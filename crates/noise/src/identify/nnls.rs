//! Weighted non-negative least squares for [`fit`](super::fit): Lawson & Hanson's
//! active-set NNLS on Householder QR, with the standard errors of the coefficients.

use super::TERMS;

/// A column of the scaled design matrix whose part independent of the columns before it
/// is below this (its own norm is 1) is taken as linearly dependent on them.
const RANK_TOL: f64 = 1e-10;

/// Minimises `Σᵢ ((yᵢ − gᵢ·c)/sdᵢ)²` over `c ≥ 0`; returns `c` and, per coefficient, the
/// standard error `σ_{c_j}` (free ones: with the other free ones; pinned ones: had it been
/// freed too; `∞` when that leaves the problem rank deficient).
pub(super) fn weighted_nnls(
    design: &[[f64; TERMS]],
    y: &[f64],
    sd: &[f64],
) -> ([f64; TERMS], [f64; TERMS]) {
    let mut a: Vec<[f64; TERMS]> = design
        .iter()
        .zip(sd)
        .map(|(g, s)| g.map(|v| v / s))
        .collect();
    let b: Vec<f64> = y.iter().zip(sd).map(|(y, s)| y / s).collect();
    // Unit-norm columns: x_j = scale_j c_j.
    let mut scale = [0.0; TERMS];
    for (j, s) in scale.iter_mut().enumerate() {
        *s = a.iter().map(|row| row[j] * row[j]).sum::<f64>().sqrt();
    }
    for row in &mut a {
        for (v, s) in row.iter_mut().zip(&scale) {
            *v /= s;
        }
    }
    let (x, free) = nnls(&a, &b);
    let free_cols: Vec<usize> = (0..TERMS).filter(|&j| free[j]).collect();
    let mut c = [0.0; TERMS];
    let mut sigma = [f64::INFINITY; TERMS];
    for j in 0..TERMS {
        c[j] = x[j] / scale[j];
        let (cols, at) = if free[j] {
            let at = free_cols.iter().position(|&k| k == j);
            (free_cols.clone(), at)
        } else {
            let mut cols = free_cols.clone();
            cols.push(j);
            (cols, Some(free_cols.len()))
        };
        if let (Some(at), Some((_, var))) = (at, least_squares(&a, &cols, &b)) {
            sigma[j] = var[at].sqrt() / scale[j];
        }
    }
    (c, sigma)
}

/// Lawson & Hanson (1974) ch. 23 algorithm NNLS: minimises `‖A x − b‖` over `x ≥ 0` for
/// the `m × 5` matrix `a` (rows); returns `x` and which components are free (> 0).
fn nnls(a: &[[f64; TERMS]], b: &[f64]) -> ([f64; TERMS], [bool; TERMS]) {
    let mut x = [0.0; TERMS];
    let mut free = [false; TERMS];
    // An index whose entry failed (its sub-problem gave it a value ≤ 0, which only
    // round-off can do) is blocked until x changes, lest it be picked forever.
    let mut blocked = [false; TERMS];
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let tol = 10.0 * f64::EPSILON * (a.len().max(TERMS) as f64) * b_norm;
    // Lawson & Hanson's iteration limit, 3n.
    for _ in 0..3 * TERMS {
        // Gradient of −½‖Ax − b‖²: w = Aᵀ(b − Ax).
        let mut w = [0.0; TERMS];
        for (row, &bi) in a.iter().zip(b) {
            let r = bi - row.iter().zip(&x).map(|(a, x)| a * x).sum::<f64>();
            for (wj, aj) in w.iter_mut().zip(row) {
                *wj += aj * r;
            }
        }
        let Some(t) = (0..TERMS)
            .filter(|&j| !free[j] && !blocked[j] && w[j] > tol)
            .max_by(|&i, &j| w[i].total_cmp(&w[j]))
        else {
            break;
        };
        free[t] = true;
        let mut entering = true;
        loop {
            let cols: Vec<usize> = (0..TERMS).filter(|&j| free[j]).collect();
            // Only round-off lets the entering column fail to improve the fit (its
            // entry ≤ 0) or make the free columns dependent: then leave x as it is.
            let z = least_squares(a, &cols, b)
                .map(|(z, _)| z)
                .filter(|z| !entering || cols.iter().zip(z).all(|(&j, &v)| j != t || v > 0.0));
            let Some(z) = z else {
                free[t] = false;
                blocked[t] = true;
                break;
            };
            entering = false;
            blocked = [false; TERMS];
            // Step from x towards z as far as feasibility allows (z itself when it is
            // feasible); free entries reaching zero are pinned again.
            let step = cols
                .iter()
                .zip(&z)
                .filter(|&(_, &v)| v <= 0.0)
                .map(|(&j, &v)| (x[j] / (x[j] - v), j))
                .min_by(|p, q| p.0.total_cmp(&q.0));
            let Some((alpha, stop)) = step else {
                for (&j, &v) in cols.iter().zip(&z) {
                    x[j] = v;
                }
                break;
            };
            for (&j, &v) in cols.iter().zip(&z) {
                x[j] += alpha * (v - x[j]);
                if j == stop || x[j] <= 0.0 {
                    x[j] = 0.0;
                    free[j] = false;
                }
            }
        }
    }
    (x, free)
}

/// Least squares `min ‖A_S z − b‖` on the columns `cols` of `a` (rows of 5, columns of
/// unit norm) by Householder QR (Golub & Van Loan, *Matrix Computations*, §5.3). Returns
/// `z` (in the order of `cols`) and the diagonal of `(A_Sᵀ A_S)⁻¹ = R⁻¹R⁻ᵀ`, or `None`
/// when the columns are linearly dependent (to [`RANK_TOL`]) or outnumber the rows.
fn least_squares(a: &[[f64; TERMS]], cols: &[usize], b: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = a.len();
    let p = cols.len();
    // Column-major copy of A_S, and b; both overwritten by Qᵀ·.
    let mut q: Vec<Vec<f64>> = cols
        .iter()
        .map(|&j| a.iter().map(|r| r[j]).collect())
        .collect();
    let mut rhs = b.to_vec();
    for k in 0..p {
        if k >= m {
            return None;
        }
        let norm = q[k][k..].iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= RANK_TOL {
            return None;
        }
        let alpha = if q[k][k] > 0.0 { -norm } else { norm };
        let mut v = q[k][k..].to_vec();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let reflect = |col: &mut [f64]| {
            let dot: f64 = v.iter().zip(&col[k..]).map(|(a, b)| a * b).sum();
            let f = 2.0 * dot / vv;
            for (c, vi) in col[k..].iter_mut().zip(&v) {
                *c -= f * vi;
            }
        };
        for col in q.iter_mut().skip(k) {
            reflect(col);
        }
        reflect(&mut rhs);
    }
    // R is q[j][i] for i ≤ j; back substitution solves R u = v.
    let solve = |v: &[f64]| {
        let mut u = vec![0.0; p];
        for i in (0..p).rev() {
            let s: f64 = (i + 1..p).map(|j| q[j][i] * u[j]).sum();
            u[i] = (v[i] - s) / q[i][i];
        }
        u
    };
    let z = solve(&rhs[..p]);
    // diag(R⁻¹R⁻ᵀ)_i = Σ_c (R⁻¹)_ic², column c of R⁻¹ solving R u = e_c.
    let mut var = vec![0.0; p];
    for c in 0..p {
        let mut e = vec![0.0; p];
        e[c] = 1.0;
        for (v, u) in var.iter_mut().zip(solve(&e)) {
            *v += u * u;
        }
    }
    Some((z, var))
}

#[cfg(test)]
mod tests {
    use super::super::{basis, fit};
    use super::*;
    use crate::allan::{AllanDeviation, ONE_SIGMA_CI, Statistic};
    use crate::model::NoiseModel;
    use rand::RngExt;
    use rand::SeedableRng;
    use rand_distr::StandardNormal;
    use rand_xoshiro::Xoshiro256PlusPlus;

    const FS: f64 = 100.0;

    /// An exact (noise-free) curve of `model` at `taus`, with the given edf.
    fn exact_curve(
        model: &NoiseModel,
        taus: &[f64],
        fs: f64,
        edf: impl Fn(f64) -> f64,
    ) -> AllanDeviation {
        let devs: Vec<f64> = taus
            .iter()
            .map(|&t| model.allan_variance(t, fs).sqrt())
            .collect();
        let k = taus.len();
        AllanDeviation {
            statistic: Statistic::Oadev,
            taus: taus.to_vec(),
            errs: devs.clone(),
            ci: ONE_SIGMA_CI,
            dev_low: devs.clone(),
            dev_high: devs.clone(),
            devs,
            ns: vec![100; k],
            edf: taus.iter().map(|&t| edf(t)).collect(),
            alpha: vec![0; k],
        }
    }

    fn octaves(from: f64, count: usize) -> Vec<f64> {
        (0..count).map(|i| from * 2f64.powi(i as i32)).collect()
    }

    #[test]
    fn data_can_force_a_coefficient_to_zero() {
        // σ² = N²/τ + K²τ/3 − c: the unconstrained fit is exact with B² = −c/(2 ln 2/π)
        // < 0. NNLS pins B at 0, and the result satisfies the Kuhn–Tucker conditions:
        // zero gradient on the free coefficients, a non-positive one on the pinned.
        let (n, k) = (1e-3, 1e-4);
        let m = NoiseModel {
            random_walk: n,
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let taus = octaves(0.1, 14);
        let mut c = exact_curve(&m, &taus, FS, |t| 1e3 / t);
        let dip = 0.3 * c.devs.iter().map(|d| d * d).fold(f64::INFINITY, f64::min);
        for d in &mut c.devs {
            *d = (*d * *d - dip).sqrt();
        }
        let f = fit(&c).unwrap();
        assert_eq!(f.b.value, 0.0);
        assert!(f.b.sigma > 0.0 && f.b.sigma.is_finite());
        assert!(f.n.value > 0.0 && f.k.value > 0.0);

        let design: Vec<[f64; TERMS]> = taus.iter().map(|&t| basis(t)).collect();
        let y: Vec<f64> = c.devs.iter().map(|d| d * d).collect();
        let a: Vec<[f64; TERMS]> = design
            .iter()
            .zip(&y)
            .map(|(g, y)| g.map(|v| v / y))
            .collect();
        let b = vec![1.0; taus.len()];
        let (x, free) = nnls(&a, &b);
        assert!(!free[2] && x[2] == 0.0);
        let gradient = kkt_gradient(&a, &b, &x);
        for j in 0..TERMS {
            if free[j] {
                assert!(gradient[j].abs() < 1e-9, "free {j}: {}", gradient[j]);
            } else {
                assert!(gradient[j] < 1e-9, "pinned {j}: {}", gradient[j]);
            }
        }
    }

    /// `Aᵀ(b − Ax)`, normalised by `‖A_j‖ ‖b‖`.
    fn kkt_gradient(a: &[[f64; TERMS]], b: &[f64], x: &[f64; TERMS]) -> [f64; TERMS] {
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut w = [0.0; TERMS];
        for (row, &bi) in a.iter().zip(b) {
            let r = bi - row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
            for j in 0..TERMS {
                w[j] += row[j] * r;
            }
        }
        for (j, wj) in w.iter_mut().enumerate() {
            let col = a.iter().map(|r| r[j] * r[j]).sum::<f64>().sqrt();
            *wj /= col * b_norm;
        }
        w
    }

    #[test]
    fn nnls_matches_brute_force_on_random_problems() {
        // The NNLS solution is the best of the unconstrained least-squares solutions on
        // each of the 2⁵ column subsets that come out all positive. Random 8 × 5
        // problems, columns normalised as in the fit.
        let mut r = Xoshiro256PlusPlus::seed_from_u64(9);
        for trial in 0..300 {
            let mut a: Vec<[f64; TERMS]> = (0..8)
                .map(|_| std::array::from_fn(|_| r.sample::<f64, _>(StandardNormal)))
                .collect();
            for j in 0..TERMS {
                let norm = a.iter().map(|row| row[j] * row[j]).sum::<f64>().sqrt();
                a.iter_mut().for_each(|row| row[j] /= norm);
            }
            let b: Vec<f64> = (0..8).map(|_| r.sample(StandardNormal)).collect();
            let residual = |x: &[f64; TERMS]| -> f64 {
                a.iter()
                    .zip(&b)
                    .map(|(row, bi)| {
                        (bi - row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()).powi(2)
                    })
                    .sum()
            };
            let mut best = ([0.0; TERMS], residual(&[0.0; TERMS]));
            for mask in 1u32..32 {
                let cols: Vec<usize> = (0..TERMS).filter(|&j| mask & (1 << j) != 0).collect();
                if let Some((z, _)) = least_squares(&a, &cols, &b)
                    && z.iter().all(|&v| v > 0.0)
                {
                    let mut x = [0.0; TERMS];
                    for (&j, &v) in cols.iter().zip(&z) {
                        x[j] = v;
                    }
                    let res = residual(&x);
                    if res < best.1 {
                        best = (x, res);
                    }
                }
            }
            let (x, _) = nnls(&a, &b);
            for j in 0..TERMS {
                assert!(
                    (x[j] - best.0[j]).abs() < 1e-9,
                    "trial {trial}: {x:?} vs {:?}",
                    best.0
                );
            }
        }
    }
}
