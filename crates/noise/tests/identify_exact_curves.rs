//! Contract: on exact (noise-free) Allan curves the fit returns every coefficient to
//! 1e-9, its sigmas are those the edf imply, and a coefficient it cannot free gets an
//! infinite upper bound.

mod common;

use common::{FS, exact_curve, octaves, rel};
use gyroalign_noise::NoiseModel;
use gyroalign_noise::identify::fit;
use std::f64::consts::{LN_2, PI};

#[test]
fn exact_curve_gives_all_five_coefficients() {
    // Each term dominates somewhere: crossovers at 0.1 s (Q|N), 10 s (N|B),
    // 100 s (B|K), 1000 s (K|R); taus 0.01 s … 10⁴ s; the basis is checked against
    // NoiseModel::allan_variance at the same time.
    let nn: f64 = 1e-3;
    let q = (nn * nn * 0.1 / 3.0).sqrt();
    let b = nn / (10.0 * 2.0 * LN_2 / PI).sqrt();
    let k = (3.0 * 2.0 * LN_2 / PI * b * b / 100.0).sqrt();
    let r = (2.0 * k * k / (3.0 * 1000.0)).sqrt();
    let m = NoiseModel {
        quantization: q,
        random_walk: nn,
        bias_instability: b,
        rate_random_walk: k,
        rate_ramp: r,
        ..NoiseModel::none()
    };
    let c = exact_curve(&m, &octaves(0.01, 21), FS, |t| 1e4 / t + 2.0);
    let f = fit(&c).unwrap();
    for (name, est, truth) in [
        ("Q", f.q, q),
        ("N", f.n, nn),
        ("B", f.b, b),
        ("K", f.k, k),
        ("R", f.r, r),
    ] {
        assert!(
            rel(est.value, truth) < 1e-9,
            "{name}: {} vs {truth}",
            est.value
        );
        assert!(
            est.sigma > 0.0 && est.sigma.is_finite(),
            "{name}: {:?}",
            est
        );
    }
    assert!(f.chi2 < 1e-12, "{}", f.chi2);
    assert_eq!(f.iterations, 2);
}

#[test]
fn sigma_of_a_lone_term_is_one_over_sqrt_two_total_edf() {
    // Exact white curve: only N is free, and with weights ν_i/(2σ⁴) the standard
    // error of N² is N² √(2/Σν_i), so σ_N/N = 1/√(2 Σν_i) (delta method).
    let n = 2e-3;
    let taus = octaves(0.01, 12);
    let c = exact_curve(&NoiseModel::white(n), &taus, FS, |t| 50.0 / t);
    let f = fit(&c).unwrap();
    let total: f64 = c.edf.iter().sum();
    assert!(rel(f.n.value, n) < 1e-12);
    assert!(rel(f.n.sigma / n, 1.0 / (2.0 * total).sqrt()) < 1e-9);
    for pinned in [f.q, f.b, f.k, f.r] {
        assert_eq!(pinned.value, 0.0);
        assert!(pinned.sigma > 0.0 && pinned.sigma.is_finite());
    }
    // One tau: any one term reproduces it; the others cannot be freed beside it, so
    // they have no upper bound.
    let c = exact_curve(&NoiseModel::white(n), &[1.0], FS, |_| 10.0);
    let f = fit(&c).unwrap();
    let est = [f.q, f.n, f.b, f.k, f.r];
    assert_eq!(est.iter().filter(|e| e.value > 0.0).count(), 1);
    assert!(rel(f.model.allan_variance(1.0, FS), n * n) < 1e-12);
    for e in est.iter().filter(|e| e.value == 0.0) {
        assert_eq!(e.sigma, f64::INFINITY);
    }
}
