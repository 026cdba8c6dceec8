//! Contract: the OADEV of generated white rate noise follows N/√τ within 4 σ of its edf,
//! its intervals bracket it, the lag-1 identification finds white rate noise, and the
//! integrated (angle) input gives the same curve.

mod common;

use common::rel;
use gyroalign_noise::allan::{DataType, Taus, frequency_to_phase, oadev};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

/// OADEV of white rate noise with two-sided PSD N² is N/√τ (IEEE Std 952: the angle
/// random walk; discrete samples of variance N²·fs). Each tau must lie within
/// 4/√(2·edf) relative (4 σ of a deviation with edf degrees of freedom), and the lag-1
/// identification must find white rate noise (α = 0) at most taus.
#[test]
fn white_rate_noise_follows_n_over_sqrt_tau() {
    let (n_arw, fs, len): (f64, f64, usize) = (0.01, 100.0, 1 << 16);
    let sigma = n_arw * fs.sqrt();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(20240601);
    let y: Vec<f64> = (0..len)
        .map(|_| sigma * rng.sample::<f64, _>(StandardNormal))
        .collect();
    let r = oadev(&y, fs, DataType::Rate, &Taus::Octave).unwrap();
    assert_eq!(r.taus.len(), 15);
    for k in 0..r.taus.len() {
        let want = n_arw / r.taus[k].sqrt();
        let tol = 4.0 / (2.0 * r.edf[k]).sqrt();
        assert!(
            rel(r.devs[k], want) < tol,
            "tau={}: {} vs {want} (tol {tol})",
            r.taus[k],
            r.devs[k]
        );
        assert!(r.dev_low[k] < r.devs[k] && r.devs[k] < r.dev_high[k]);
    }
    let white = r.alpha.iter().filter(|&&a| a == 0).count();
    assert!(white * 5 >= r.alpha.len() * 4, "alphas {:?}", r.alpha);
    // Same curve from the integrated (angle) input.
    let x = frequency_to_phase(&y, fs);
    let p = oadev(&x, fs, DataType::Phase, &Taus::Octave).unwrap();
    assert_eq!(p, r);
}
