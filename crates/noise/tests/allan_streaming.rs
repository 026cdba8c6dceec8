//! Contract: `StreamingAllan` is the overlapping Allan deviation — the batch `oadev`'s
//! estimator, to rounding, at `m ≤ 32`; above, exactly the batch OADEV of the `2^ℓ`-block
//! averages at `m' = 32` (the stride-`2^ℓ` subset of the OADEV terms), which differs from
//! the full OADEV only by the scatter the statistics predict — and it reports the terms
//! and the edf of its own estimator.

use gyroalign_noise::NoiseModel;
use gyroalign_noise::allan::{
    AllanDeviation, DataType, StreamingAllan, Taus, edf_greenhall, edf_greenhall_stride, oadev,
};
use gyroalign_noise::batch::{self, Method};
use gyroalign_noise::identify::{fit, from_stream};
use rand::SeedableRng;

const FS: f64 = 100.0;

/// 2²⁰ samples (3 h at 100 Hz) of white angle (Q), white rate (N) and rate random walk
/// (K): the curve falls as τ⁻¹, then τ^−½, and rises as τ^½ from τ = √3 N/K ≈ 170 s.
fn series(seed: u64) -> Vec<f64> {
    let m = NoiseModel {
        quantization: 1e-4,
        random_walk: 1e-3,
        rate_random_walk: 1e-5,
        ..NoiseModel::none()
    };
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    batch::model(&m, 1 << 20, FS, Method::Spectral, &mut rng).unwrap()
}

fn stream(y: &[f64]) -> AllanDeviation {
    let mut s = StreamingAllan::new();
    for &v in y {
        s.push(v);
    }
    assert_eq!(s.samples(), y.len() as u64);
    s.deviation(FS).unwrap()
}

/// Relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// The same estimator computed two ways differs by rounding only: the batch integrates
/// the whole record into one phase series (values up to ~√N·σ·τ₀ for the white part, more
/// for the random walk), the stream rebases its phases every 128 points; a second
/// difference of order σ·τ₀ then carries a relative rounding of ~1e-16 × 10⁵ ≈ 1e-11.
/// 1e-9 leaves a factor 100.
const SAME_ESTIMATOR: f64 = 1e-9;

#[test]
fn the_short_taus_are_the_batch_oadev() {
    let y = series(1);
    let (s, b) = (
        stream(&y),
        oadev(&y, FS, DataType::Rate, &Taus::Octave).unwrap(),
    );
    for k in 0..6 {
        assert_eq!(s.taus[k], b.taus[k]);
        assert_eq!(s.ns[k], b.ns[k], "n at m = {}", 1 << k);
        assert!(
            rel(s.devs[k], b.devs[k]) < SAME_ESTIMATOR,
            "m = {}: {} vs {}",
            1 << k,
            s.devs[k],
            b.devs[k]
        );
        // Same estimator, same noise type: the same edf.
        let edf = edf_greenhall(s.alpha[k], 2, 1 << k, true, false, y.len() + 1);
        assert_eq!(s.edf[k], edf);
    }
    // The lag-1 identification runs on the same block averages as the batch's (rate form,
    // mean removed rather than a polynomial: docs/allan.md): the same α at all but at
    // most one tau.
    let differ = s.alpha.iter().zip(&b.alpha).filter(|(a, b)| a != b).count();
    assert!(differ <= 1, "{:?} vs {:?}", s.alpha, b.alpha);
    // The octave taus, but for the longest when the last level is short (module docs).
    assert!(s.taus.len() == b.taus.len() || s.taus.len() + 1 == b.taus.len());
    assert!(s.taus.iter().zip(&b.taus).all(|(a, b)| a == b));
}

/// The rate averaged over blocks of `w` samples (the tail that fills no block dropped).
fn blocks(y: &[f64], w: usize) -> Vec<f64> {
    y.chunks_exact(w)
        .map(|c| c.iter().sum::<f64>() / w as f64)
        .collect()
}

#[test]
fn the_long_taus_are_the_oadev_of_the_block_averages() {
    let y = series(2);
    let s = stream(&y);
    for k in 6..s.taus.len() {
        let w = 1usize << (k - 5);
        let z = blocks(&y, w);
        let b = oadev(
            &z,
            FS / w as f64,
            DataType::Rate,
            &Taus::List(vec![s.taus[k]]),
        )
        .unwrap();
        assert_eq!(b.taus[0], s.taus[k]);
        assert_eq!(b.ns[0], s.ns[k], "n at m = {}", 32 * w);
        assert!(
            rel(s.devs[k], b.devs[0]) < SAME_ESTIMATOR,
            "m = {}: {} vs {}",
            32 * w,
            s.devs[k],
            b.devs[0]
        );
        // Its edf is Greenhall's for the stride w on the full record.
        let edf = edf_greenhall_stride(s.alpha[k], 2, 32 * w, w, false, y.len() + 1);
        assert_eq!(s.edf[k], edf);
        // Against the full OADEV's: for the rate noises (α ≤ 0) the stride τ/32 loses
        // almost no degrees of freedom; what differs is Greenhall's approximations, which
        // the full OADEV needs beyond J_max = 100 summands and the stride mostly not:
        // 0.1 % at most taus, 1.2 % at the longest (65 terms), in either direction — 2 %.
        // White and flicker angle noise (α = 2, 1), whose OADEV terms decorrelate after
        // one sample, lose up to a factor w.
        let full = edf_greenhall(s.alpha[k], 2, 32 * w, true, false, y.len() + 1);
        if s.alpha[k] <= 0 {
            assert!(rel(edf, full) < 0.02, "m = {}: {edf} vs {full}", 32 * w);
        } else {
            assert!(
                edf <= full && edf >= full / w as f64 * 0.9,
                "{edf} vs {full}"
            );
        }
    }
}

#[test]
fn the_long_taus_agree_with_the_full_oadev_within_their_statistics() {
    // The stream's estimate at a long tau is the stride-w estimator on offset class 0 of
    // the OADEV terms, the full OADEV about the mean of the w classes. Were the classes
    // exchangeable, cov(class, full) = var(full) and var(σ̂²_s − σ̂²_f) = var(σ̂²_s) −
    // var(σ̂²_f) = 2σ⁴(1/ν_s − 1/ν_f) (NIST SP 1065 §5.3: var σ̂² = 2σ⁴/ν), both edf
    // Greenhall's at the batch's α. Two floors: Greenhall's approximations resolve 1/ν to
    // ~2 % (the ν_s/ν_f > 1 of the previous test), and class 0 holds up to one term more than
    // the others (the record's last offset), which moves its mean of n_s terms by a
    // χ²₁ draw, sd √2 σ²/n_s. Tolerance: 4 such sigmas (a normal false alarm ~6e-5 per
    // tau, ~1e-3 over the 2 × 13 taus here).
    for seed in 3..5 {
        let y = series(seed);
        let (s, b) = (
            stream(&y),
            oadev(&y, FS, DataType::Rate, &Taus::Octave).unwrap(),
        );
        for k in 6..s.taus.len() {
            let (m, w) = (32usize << (k - 5), 1usize << (k - 5));
            let a = b.alpha[k];
            let nu_s = edf_greenhall_stride(a, 2, m, w, false, y.len() + 1);
            let nu_f = edf_greenhall(a, 2, m, true, false, y.len() + 1);
            let n_s = s.ns[k] as f64;
            let var = 2.0 * ((1.0 / nu_s - 1.0 / nu_f).max(0.0) + 0.02 / nu_f + 1.0 / (n_s * n_s));
            let got = (s.devs[k] / b.devs[k]).powi(2) - 1.0;
            assert!(
                got.abs() <= 4.0 * var.sqrt(),
                "seed {seed}, m = {m}: σ²_s/σ²_f − 1 = {got:.2e}, sd {:.2e}",
                var.sqrt()
            );
        }
    }
}

#[test]
fn the_fit_of_the_stream_matches_the_fit_of_the_batch() {
    // Same data, nearly the same curve and weights: the fitted N and K agree to well
    // within their sigmas (the differences are the long taus' subset scatter above).
    let y = series(8);
    let mut st = StreamingAllan::new();
    y.iter().for_each(|&v| st.push(v));
    let (fs, fb) = (
        from_stream(&st, FS).unwrap(),
        fit(&oadev(&y, FS, DataType::Rate, &Taus::Octave).unwrap()).unwrap(),
    );
    for (what, a, b) in [("N", fs.n, fb.n), ("K", fs.k, fb.k)] {
        assert!(
            (a.value - b.value).abs() < b.sigma,
            "{what}: stream {a:?}, batch {b:?}"
        );
        // The stream's sigma is its own (slightly fewer degrees of freedom), not smaller.
        assert!(a.sigma > 0.9 * b.sigma, "{what}: stream {a:?}, batch {b:?}");
    }
}

#[test]
fn bad_input_is_named() {
    let mut s = StreamingAllan::new();
    s.push(1.0);
    s.push(2.0);
    let e = s.deviation(FS).unwrap_err().to_string();
    assert!(e.starts_with("data has 2 points"), "{e}");
    s.push(f64::NAN);
    s.push(3.0);
    let e = s.deviation(FS).unwrap_err().to_string();
    assert!(e.starts_with("data[2] = NaN"), "{e}");
    let mut s = StreamingAllan::new();
    (0..10).for_each(|i| s.push(f64::from(i)));
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = s.deviation(rate).unwrap_err().to_string();
        assert!(e.starts_with("rate = "), "{e}");
    }
    assert!(
        from_stream(&s, 0.0)
            .unwrap_err()
            .to_string()
            .starts_with("fs = ")
    );
    // Constant data: a curve of zeros, which the fit rejects by name.
    let mut s = StreamingAllan::new();
    (0..1000).for_each(|_| s.push(7.0));
    let e = from_stream(&s, FS).unwrap_err().to_string();
    assert!(e.starts_with("adev.devs"), "{e}");
}
