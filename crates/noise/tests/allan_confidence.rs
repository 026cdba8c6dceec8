//! Contract: the 68.27 % chi-squared intervals of every point are AllanTools' (1e-9) and
//! Stable32's (5e-4), `with_confidence` gives `confidence_interval` at any level, and
//! `confidence_interval` validates its arguments and stays continuous and fast at huge edf.

mod common;

use common::{check_published, nbs14_1000, rel};
use gyroalign_noise::NoiseError;
use gyroalign_noise::allan::{
    DataType, ONE_SIGMA_CI, Statistic, Taus, adev, confidence_interval, oadev,
};

/// Confidence intervals on the 1000-point set against Stable32 1.60's min/max sigma
/// (PHASE.DAT octave runs, noise type set to white FM, confidence factor 0.683;
/// NBS14 notes, and AllanTools' `tests/phasedat/phase_dat_{adev,oadev}_octave.txt`
/// for the other rows).
///
/// Our intervals are AllanTools': Greenhall's EDF with α = 0 and the exact chi-squared
/// quantiles for 68.27 %; they match AllanTools to 1e-9. They do **not** reproduce
/// Stable32 to its 5 digits everywhere: solving Stable32's bounds for the EDF gives
/// ≈ 790 for OADEV/ADEV at m = 1 where Greenhall's algorithm gives 782.03, and about
/// 1 % more than Greenhall up to m = 4 (ADEV) or 8 (OADEV); beyond, the implied EDF
/// agrees with Greenhall's to the 4–5 digits Stable32 prints (86.4 vs 86.37 for OADEV
/// at m = 16; 4.24 vs 4.235 for ADEV at m = 128, where our lower bound 2.6481e-02
/// matches to all digits) and the bounds agree to ≤ 1.5e-4. So Stable32 1.60 uses a
/// slightly different EDF at small m and, apparently, a coarser chi-squared inverse;
/// its confidence factor 0.683 instead of 0.6827 accounts for only ~1e-5. What is
/// defensible, and asserted: agreement with AllanTools to 1e-9, and with Stable32 to
/// 5e-4 relative (AllanTools' own test allows 1e-3); the largest difference is 3.3e-4
/// (OADEV m = 8).
#[test]
fn confidence_intervals_against_allantools_and_stable32() {
    let y = nbs14_1000();
    // (statistic, m, Stable32 min sigma, Stable32 max sigma)
    #[rustfmt::skip]
    let stable32: [(Statistic, usize, f64, f64); 16] = [
        (Statistic::Oadev, 1, 2.8515e-01, 2.9987e-01),
        (Statistic::Oadev, 2, 1.9520e-01, 2.0738e-01),
        (Statistic::Oadev, 4, 1.3931e-01, 1.5098e-01),
        (Statistic::Oadev, 8, 1.0038e-01, 1.1198e-01),
        (Statistic::Oadev, 16, 5.7696e-02, 6.7217e-02),
        (Statistic::Oadev, 32, 4.3654e-02, 5.4202e-02),
        (Statistic::Oadev, 64, 3.1755e-02, 4.3377e-02),
        (Statistic::Oadev, 128, 2.3045e-02, 3.7027e-02),
        (Statistic::Adev, 1, 2.8515e-01, 2.9987e-01),
        (Statistic::Adev, 2, 1.9787e-01, 2.1319e-01),
        (Statistic::Adev, 4, 1.4201e-01, 1.5815e-01),
        (Statistic::Adev, 8, 1.0254e-01, 1.1971e-01),
        (Statistic::Adev, 16, 5.6510e-02, 7.0567e-02),
        (Statistic::Adev, 32, 4.9153e-02, 6.7635e-02),
        (Statistic::Adev, 64, 2.7109e-02, 4.3537e-02),
        (Statistic::Adev, 128, 2.6481e-02, 5.5744e-02),
    ];
    let oa = oadev(&y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
    let ad = adev(&y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
    for (stat, m, lo, hi) in stable32 {
        let r = if stat == Statistic::Oadev { &oa } else { &ad };
        let k = m.trailing_zeros() as usize;
        assert_eq!(r.taus[k], m as f64);
        assert_eq!(r.alpha[k], 0);
        assert!(
            rel(r.dev_low[k], lo) < 5e-4,
            "{stat} m={m} low {:.5e} vs {lo:.4e}",
            r.dev_low[k]
        );
        assert!(
            rel(r.dev_high[k], hi) < 5e-4,
            "{stat} m={m} high {:.5e} vs {hi:.4e}",
            r.dev_high[k]
        );
    }
    // AllanTools 2024.6: ci.edf_greenhall(0, 2, m, 1001, overlapping, False) and
    // ci.confidence_interval(dev, edf) (ci = erf(1/sqrt 2)).
    assert!(rel(oa.edf[0], 782.0302990727438) < 1e-12);
    assert!(rel(oa.dev_low[0], 0.2851144907726304) < 1e-9);
    assert!(rel(oa.dev_high[0], 0.29991034449598813) < 1e-9);
    assert!(rel(ad.edf[7], 4.235294117647059) < 1e-12);
    assert!(rel(ad.dev_low[7], 0.026480904887977098) < 1e-9);
    assert!(rel(ad.dev_high[7], 0.05573712775404141) < 1e-9);
    // ADEV m=128 lower bound matches Stable32 to all its digits.
    check_published(ad.dev_low[7], "2.6481e-02", 0.5, "ADEV m=128 min sigma");
    // The public helper agrees with the per-point values.
    let (lo, hi) = confidence_interval(oa.devs[0], oa.edf[0], ONE_SIGMA_CI).unwrap();
    assert_eq!((lo, hi), (oa.dev_low[0], oa.dev_high[0]));
}

#[test]
fn confidence_interval_validates() {
    assert!(matches!(
        confidence_interval(1.0, 0.0, 0.5).unwrap_err(),
        NoiseError::InvalidParameter { name: "edf", .. }
    ));
    assert!(matches!(
        confidence_interval(-1.0, 10.0, 0.5).unwrap_err(),
        NoiseError::InvalidParameter { name: "dev", .. }
    ));
    for ci in [0.0, 1.0, f64::NAN, 1.5] {
        assert!(matches!(
            confidence_interval(1.0, 10.0, ci).unwrap_err(),
            NoiseError::InvalidParameter { name: "ci", .. }
        ));
    }
    // Large edf switches to Wilson–Hilferty: continuous across the switch.
    let (a, b) = confidence_interval(1.0, 1e6, ONE_SIGMA_CI).unwrap();
    let (c, d) = confidence_interval(1.0, 1e6 * (1.0 + 1e-12), ONE_SIGMA_CI).unwrap();
    assert!(rel(a, c) < 1e-9 && rel(b, d) < 1e-9);
    // Half-width ≈ 1/sqrt(2 edf) for large edf.
    assert!(rel((d - c) / 2.0, 1.0 / (2e6f64).sqrt()) < 1e-3);
    // Huge edf does not hang.
    let (e, f) = confidence_interval(1.0, 1e300, ONE_SIGMA_CI).unwrap();
    assert!(e <= 1.0 && f >= 1.0);
}

#[test]
fn with_confidence_is_confidence_interval_at_that_level() {
    let y = nbs14_1000();
    let base = oadev(&y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
    assert_eq!(base.ci, ONE_SIGMA_CI);
    for ci in [0.1, 0.5, 0.9, 0.95, 0.999] {
        let r = base.clone().with_confidence(ci).unwrap();
        assert_eq!(r.ci, ci);
        // Only the interval changes.
        assert_eq!(
            (&r.devs, &r.edf, &r.alpha),
            (&base.devs, &base.edf, &base.alpha)
        );
        for k in 0..r.devs.len() {
            let (lo, hi) = confidence_interval(r.devs[k], r.edf[k], ci).unwrap();
            assert_eq!((r.dev_low[k], r.dev_high[k]), (lo, hi), "ci {ci} k {k}");
        }
    }
    // The 68.27 % level is the default's, bit for bit.
    let same = base.clone().with_confidence(ONE_SIGMA_CI).unwrap();
    assert_eq!(same, base);
    for ci in [0.0, 1.0, -0.5, f64::NAN] {
        let e = base.clone().with_confidence(ci).unwrap_err();
        assert!(
            matches!(e, NoiseError::InvalidParameter { name: "ci", .. }),
            "{e}"
        );
    }
}
