//! Contract: bad input to the Allan deviations is an error naming the parameter — data,
//! rate, taus — with the exact limits in the message, and no input makes `deviation`,
//! `noise_id_lag1`, `edf_greenhall` or `confidence_interval` panic.

mod common;

use common::{list, nbs14_1000};
use gyroalign_noise::NoiseError;
use gyroalign_noise::allan::{
    DataType, Statistic, Taus, adev, confidence_interval, deviation, edf_greenhall, hdev, mdev,
    noise_id_lag1, oadev, ohdev,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn bad_input_is_an_error_naming_the_parameter() {
    let y = nbs14_1000();
    let t = &Taus::Octave;
    for stat in Statistic::ALL {
        for data_type in [DataType::Rate, DataType::Phase] {
            assert_data_errors(stat, data_type, &y);
            assert_rate_errors(stat, data_type, &y);
            assert_tau_errors(stat, data_type, &y);
        }
    }
    // The exact limits of the example in the docs.
    let e = oadev(&y, 1.0, DataType::Rate, &list(&[500.0, 0.25])).unwrap_err();
    assert_eq!(
        e.to_string(),
        "taus: none of the 2 listed taus (0.25 s to 500 s) is in range for 1000 data points: \
         each must round to m = round(tau * rate) >= 1 (tau > 0.5 s) and be at most 499 s"
    );
    // One tau in range is enough: the others are dropped, as AllanTools drops them.
    let r = oadev(&y, 1.0, DataType::Rate, &list(&[500.0, 0.25, 499.0])).unwrap();
    assert_eq!(r.taus, vec![499.0]);
    // Minimum lengths: 3 rate samples (4 phase points), 4 (5) for Hadamard.
    assert!(adev(&[1.0, 2.0, 4.0], 1.0, DataType::Rate, t).is_ok());
    assert!(adev(&[1.0, 2.0], 1.0, DataType::Rate, t).is_err());
    assert!(oadev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Phase, t).is_ok());
    assert!(mdev(&[1.0, 2.0, 4.0], 1.0, DataType::Phase, t).is_err());
    assert!(hdev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Rate, t).is_ok());
    let e = ohdev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Phase, t).unwrap_err();
    assert_eq!(
        e.to_string(),
        "data has 4 points: at least 5 phase points needed for ohdev"
    );
}

/// Empty and non-finite data: errors naming `data` (and the index of the bad value).
fn assert_data_errors(stat: Statistic, data_type: DataType, y: &[f64]) {
    let t = &Taus::Octave;
    let e = deviation(stat, &[], 1.0, data_type, t).unwrap_err();
    assert!(
        matches!(
            e,
            NoiseError::TooShort {
                name: "data",
                len: 0,
                ..
            }
        ),
        "{e}"
    );
    let mut bad = y.to_vec();
    bad[17] = f64::NAN;
    let e = deviation(stat, &bad, 1.0, data_type, t).unwrap_err();
    assert!(
        matches!(
            e,
            NoiseError::NonFinite {
                name: "data",
                index: 17,
                ..
            }
        ),
        "{e}"
    );
    bad[17] = f64::NEG_INFINITY;
    assert!(deviation(stat, &bad, 1.0, data_type, t).is_err());
}

/// A non-positive or non-finite sample rate: an error naming `rate`.
fn assert_rate_errors(stat: Statistic, data_type: DataType, y: &[f64]) {
    let t = &Taus::Octave;
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = deviation(stat, y, rate, data_type, t).unwrap_err();
        assert!(
            matches!(e, NoiseError::InvalidParameter { name: "rate", .. }),
            "{e}"
        );
    }
}

/// Bad and empty tau lists, and lists of which no tau is in range: errors naming `taus`.
fn assert_tau_errors(stat: Statistic, data_type: DataType, y: &[f64]) {
    for tau in [-1.0, f64::NAN, f64::NEG_INFINITY] {
        let e = deviation(stat, y, 1.0, data_type, &list(&[1.0, tau])).unwrap_err();
        assert!(
            matches!(e, NoiseError::InvalidParameter { name: "taus", .. }),
            "{e}"
        );
    }
    let e = deviation(stat, y, 1.0, data_type, &list(&[])).unwrap_err();
    assert!(
        matches!(
            e,
            NoiseError::TooShort {
                name: "taus",
                len: 0,
                ..
            }
        ),
        "{e}"
    );
    for taus in [&[0.0, 0.4, 1e6][..], &[1e300, f64::INFINITY]] {
        let e = deviation(stat, y, 1.0, data_type, &list(taus)).unwrap_err();
        assert!(
            matches!(e, NoiseError::NoTauInRange { count, len: 1000, min_tau: 0.5, .. } if count == taus.len()),
            "{e}"
        );
        assert!(e.to_string().starts_with("taus: none of the"), "{e}");
    }
}

proptest! {
    #[test]
    fn nothing_panics(
        len in 0usize..50,
        seed in any::<u64>(),
        rate in prop_oneof![any::<f64>(), 1e-3f64..1e3],
        taus in prop::collection::vec(prop_oneof![any::<f64>(), 0.0f64..60.0], 0..5),
        kind in 0u8..5,
        scale in prop_oneof![Just(1.0), Just(1e300), Just(1e-300), Just(0.0)],
        nan_at in prop::option::of(0usize..50),
        af in 0usize..60,
        dmax in 0u32..6,
    ) {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut data: Vec<f64> =
            (0..len).map(|_| scale * rng.sample::<f64, _>(StandardNormal)).collect();
        if let Some(i) = nan_at.filter(|&i| i < len) {
            data[i] = f64::NAN;
        }
        let taus = match kind {
            0 => Taus::Octave,
            1 => Taus::Decade,
            2 => Taus::All,
            3 => Taus::Log10,
            _ => Taus::List(taus),
        };
        for stat in Statistic::ALL {
            for data_type in [DataType::Rate, DataType::Phase] {
                if let Ok(r) = deviation(stat, &data, rate, data_type, &taus) {
                    let k = r.taus.len();
                    prop_assert!(k >= 1);
                    for v in [&r.devs, &r.errs, &r.edf, &r.dev_low, &r.dev_high] {
                        prop_assert_eq!(v.len(), k);
                    }
                    prop_assert!(r.ns.iter().all(|&n| n >= 2));
                }
            }
        }
        let _ = noise_id_lag1(&data, af, DataType::Phase, 0, dmax);
        let _ = noise_id_lag1(&data, af, DataType::Rate, dmax / 2, dmax);
        let _ = edf_greenhall(dmax as i32 - 4, dmax, af, af % 2 == 0, af % 3 == 0, len * 100);
        let _ = confidence_interval(rate, rate, rate);
    }
}
