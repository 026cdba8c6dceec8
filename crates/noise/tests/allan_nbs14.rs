//! Contract: ADEV, OADEV, MDEV, TDEV, HDEV and OHDEV of the NBS14 data sets equal the
//! values published in NIST SP 1065 to their digits and AllanTools 2024.6 to 1e-9, with
//! AllanTools' n, from rate and from phase input.

mod common;

use common::{
    NBS14_10_FREQ, NBS14_10_PHASE, check_published, list, nbs14_1000, nbs14_1000_ints, rel,
};
use gyroalign_noise::allan::{DataType, Statistic, Taus, deviation, frequency_to_phase, oadev};

/// Published NBS14 10-point values at tau = 1, 2 and AllanTools' n (NIST SP 1065
/// pp. 107–108, Riley's test suite).
#[rustfmt::skip]
const NBS14_10_PUBLISHED: [(Statistic, &str, &str, usize, usize); 6] = [
    (Statistic::Adev, "91.22945", "115.8082", 8, 3),
    (Statistic::Oadev, "91.22945", "85.95287", 8, 6),
    (Statistic::Mdev, "91.22945", "74.78849", 8, 5),
    (Statistic::Tdev, "52.67135", "86.35831", 8, 5),
    (Statistic::Hdev, "70.80608", "116.7980", 7, 2),
    (Statistic::Ohdev, "70.80607", "85.61487", 7, 4),
];

/// Full-precision AllanTools 2024.6 values (obtained by running
/// `allantools.<stat>(data, 1.0, data_type, [1, 2])`): devs at tau = 1, 2 from
/// frequency input, then from the rounded phase input.
#[rustfmt::skip]
const NBS14_10_ALLANTOOLS: [(Statistic, [f64; 2], [f64; 2]); 6] = [
    (Statistic::Adev, [91.22944974074983, 115.80821070488338], [91.22944791842167, 115.80820790931304]),
    (Statistic::Oadev, [91.22944974074983, 85.952869837681], [91.22944791842167, 85.95286796650053]),
    (Statistic::Mdev, [91.22944974074983, 74.78849343314786], [91.22944791842167, 74.7884917509038]),
    (Statistic::Tdev, [52.67134736584335, 86.35831363182896], [52.6713463137217, 86.35831168934084]),
    (Statistic::Hdev, [70.80607318585038, 116.79799156378218], [70.80607099677269, 116.79798838878465]),
    (Statistic::Ohdev, [70.80607318585038, 85.61487166374776], [70.80607099677269, 85.61486977909664]),
];

/// Published 1000-point values at tau = 1, 10, 100 (NIST SP 1065 p. 108) with
/// AllanTools' n.
#[rustfmt::skip]
const NBS14_1000_PUBLISHED: [(Statistic, [&str; 3], [usize; 3]); 6] = [
    (Statistic::Adev, ["2.922319e-01", "9.965736e-02", "3.897804e-02"], [999, 99, 9]),
    (Statistic::Oadev, ["2.922319e-01", "9.159953e-02", "3.241343e-02"], [999, 981, 801]),
    (Statistic::Mdev, ["2.922319e-01", "6.172376e-02", "2.170921e-02"], [999, 972, 702]),
    (Statistic::Tdev, ["1.687202e-01", "3.563623e-01", "1.253382e+00"], [999, 972, 702]),
    (Statistic::Hdev, ["2.943883e-01", "1.052754e-01", "3.910860e-02"], [998, 98, 8]),
    (Statistic::Ohdev, ["2.943883e-01", "9.581083e-02", "3.237638e-02"], [998, 971, 701]),
];

/// Octave table of the 1000-point set at full precision (AllanTools 2024.6; agrees
/// with every Stable32 value to its 5 digits), m = 1, 2, 4, …, 256, and n.
#[rustfmt::skip]
const NBS14_1000_OCTAVE: [(Statistic, &[f64], &[usize]); 6] = [
    (
        Statistic::Adev,
        &[
            2.922318781e-01, 2.051016156e-01, 1.494271424e-01, 1.101348033e-01, 6.238133981e-02,
            5.623294473e-02, 3.254990544e-02, 3.385519512e-02, 1.079927226e-02,
        ],
        &[999, 499, 249, 124, 61, 30, 14, 6, 2],
    ),
    (
        Statistic::Oadev,
        &[
            2.922318781e-01, 2.010160422e-01, 1.447913072e-01, 1.057038501e-01, 6.191477842e-02,
            4.808214262e-02, 3.623721299e-02, 2.767385582e-02, 1.028221764e-02,
        ],
        &[999, 997, 993, 985, 969, 937, 873, 745, 489],
    ),
    (
        Statistic::Mdev,
        &[
            2.922318781e-01, 1.582071983e-01, 1.077973745e-01, 7.419220013e-02, 4.137594628e-02,
            3.425498087e-02, 2.787105115e-02, 1.866932874e-02, 4.254511495e-03,
        ],
        &[999, 996, 990, 978, 954, 906, 810, 618, 234],
    ),
    (
        Statistic::Tdev,
        &[
            1.687201535e-01, 1.826819370e-01, 2.489473728e-01, 3.426790937e-01, 3.822146195e-01,
            6.328679176e-01, 1.029846969e+00, 1.379678973e+00, 6.288238994e-01,
        ],
        &[999, 996, 990, 978, 954, 906, 810, 618, 234],
    ),
    (
        Statistic::Hdev,
        &[
            2.943883291e-01, 2.071573833e-01, 1.488979675e-01, 1.164908142e-01, 5.958868770e-02,
            5.469689616e-02, 3.056864017e-02, 3.805990930e-02,
        ],
        &[998, 498, 248, 123, 60, 29, 13, 5],
    ),
    (
        Statistic::Ohdev,
        &[
            2.943883291e-01, 2.012483296e-01, 1.436803306e-01, 1.098722637e-01, 6.063762921e-02,
            4.509503283e-02, 3.382370898e-02, 2.914663224e-02, 1.013781915e-02,
        ],
        &[998, 995, 989, 977, 953, 905, 809, 617, 233],
    ),
];

#[test]
fn frequency_to_phase_follows_allantools() {
    let x = frequency_to_phase(&NBS14_10_FREQ, 1.0);
    assert_eq!(x.len(), 10);
    assert_eq!(x[0], 0.0);
    // The published phase is rounded to 5 decimals (48.55555 truncated).
    for (a, b) in x.iter().zip(NBS14_10_PHASE) {
        assert!((a - b).abs() <= 1.0e-5, "{a} vs {b}");
    }
    assert!(x[9].abs() < 1e-10);
    // dt = 1/rate scales the phase.
    let x2 = frequency_to_phase(&NBS14_10_FREQ, 4.0);
    for (a, b) in x.iter().zip(&x2) {
        assert!((a / 4.0 - b).abs() <= 1e-12 * a.abs().max(1.0));
    }
    assert_eq!(frequency_to_phase(&[], 1.0), vec![0.0]);
}

/// NBS14 10-point: the published digits, from frequency and from phase input.
///
/// Tolerance: the computed value rounded to the published digits must equal the
/// published value (|diff| ≤ 0.5 unit of the last digit), except HDEV at tau = 1,
/// allowed 1 unit: the published 70.80608 disagrees with the published OHDEV 70.80607
/// for what is at m = 1 the very same estimator (exact value 70.806073; AllanTools'
/// own test uses 70.80607).
#[test]
fn nbs14_10_point_published_values() {
    for (data, data_type) in [
        (&NBS14_10_FREQ[..], DataType::Rate),
        (&NBS14_10_PHASE[..], DataType::Phase),
    ] {
        for (stat, p1, p2, n1, n2) in NBS14_10_PUBLISHED {
            let r = deviation(stat, data, 1.0, data_type, &list(&[1.0, 2.0])).unwrap();
            assert_eq!(r.taus, vec![1.0, 2.0]);
            assert_eq!(r.ns, vec![n1, n2], "{stat} {data_type:?}");
            let units1 = if stat == Statistic::Hdev { 1.0 } else { 0.5 };
            check_published(
                r.devs[0],
                p1,
                units1,
                &format!("{stat} {data_type:?} tau=1"),
            );
            check_published(r.devs[1], p2, 0.5, &format!("{stat} {data_type:?} tau=2"));
            // The same with the default octave taus (m = 1, 2 for all but OADEV,
            // which also has m = 4 with n = 2).
            let o = deviation(stat, data, 1.0, data_type, &Taus::Octave).unwrap();
            assert_eq!(o.devs[..2], r.devs[..]);
        }
    }
}

#[test]
fn nbs14_10_point_matches_allantools_to_1e_9() {
    for (stat, from_freq, from_phase) in NBS14_10_ALLANTOOLS {
        let f = deviation(
            stat,
            &NBS14_10_FREQ,
            1.0,
            DataType::Rate,
            &list(&[1.0, 2.0]),
        )
        .unwrap();
        let p = deviation(
            stat,
            &NBS14_10_PHASE,
            1.0,
            DataType::Phase,
            &list(&[1.0, 2.0]),
        )
        .unwrap();
        for k in 0..2 {
            assert!(
                rel(f.devs[k], from_freq[k]) < 1e-9,
                "{stat} freq {k}: {}",
                f.devs[k]
            );
            assert!(
                rel(p.devs[k], from_phase[k]) < 1e-9,
                "{stat} phase {k}: {}",
                p.devs[k]
            );
            let n = f.ns[k] as f64;
            assert!(rel(f.errs[k], from_freq[k] / n.sqrt()) < 1e-9);
        }
        // Too few points for the lag-1 noise identification: alpha falls back to 0.
        assert_eq!(f.alpha, vec![0, 0]);
    }
    assert_eq!(
        oadev(&NBS14_10_FREQ, 1.0, DataType::Rate, &Taus::Octave)
            .unwrap()
            .ns,
        vec![8, 6, 2]
    );
}

#[test]
fn nbs14_1000_point_generator() {
    let n = nbs14_1000_ints();
    assert_eq!(
        n[1..5],
        [395_529_916, 1_209_410_747, 633_705_974, 1_324_899_545]
    );
    assert_eq!(n.iter().sum::<u64>(), 1_051_782_649_709);
    let y = nbs14_1000();
    let head = [
        0.574890473,
        0.184182970,
        0.563175766,
        0.295092340,
        0.616954428,
        0.153070815,
        0.661187349,
        0.575777924,
        0.099567935,
        0.438289978,
    ];
    for (a, b) in y.iter().zip(head) {
        assert!((a - b).abs() < 5e-10);
    }
    assert!((y.iter().sum::<f64>() - 489.774462859507).abs() < 1e-9);
}

/// 1000-point published values at tau = 1, 10, 100, to the published digits
/// (0.5 unit of the last digit), except HDEV at tau = 100, allowed 1 unit: the exact
/// value is 3.9108606e-02 (AllanTools prints 3.910861e-02), published 3.910860e-02.
#[test]
fn nbs14_1000_point_published_values() {
    let y = nbs14_1000();
    let x = frequency_to_phase(&y, 1.0);
    for (stat, published, ns) in NBS14_1000_PUBLISHED {
        for (data, data_type) in [(&y, DataType::Rate), (&x, DataType::Phase)] {
            let r = deviation(stat, data, 1.0, data_type, &list(&[1.0, 10.0, 100.0])).unwrap();
            assert_eq!(r.taus, vec![1.0, 10.0, 100.0]);
            assert_eq!(r.ns, ns.to_vec(), "{stat}");
            for (k, (&dev, value)) in r.devs.iter().zip(published).enumerate() {
                let units = if stat == Statistic::Hdev && k == 2 {
                    1.0
                } else {
                    0.5
                };
                check_published(dev, value, units, &format!("{stat} tau={}", r.taus[k]));
            }
        }
    }
}

/// The full-precision octave table (m = 1 … 256) to 1e-9 relative, with n, from
/// frequency and from phase input.
#[test]
fn nbs14_1000_point_octave_table() {
    let y = nbs14_1000();
    let x = frequency_to_phase(&y, 1.0);
    for (stat, devs, ns) in NBS14_1000_OCTAVE {
        for (data, data_type) in [(&y, DataType::Rate), (&x, DataType::Phase)] {
            let r = deviation(stat, data, 1.0, data_type, &Taus::Octave).unwrap();
            let taus: Vec<f64> = (0..devs.len()).map(|k| (1u32 << k) as f64).collect();
            assert_eq!(r.taus, taus, "{stat}");
            assert_eq!(r.ns, ns.to_vec(), "{stat}");
            for (k, (&got, &want)) in r.devs.iter().zip(devs.iter()).enumerate() {
                assert!(
                    rel(got, want) < 1e-9,
                    "{stat} m={}: {got:.10e} vs {want:.10e}",
                    1 << k
                );
            }
            // Rate and the equivalent phase give the same noise types; the data are
            // white rate noise, and AllanTools identifies alpha = 0 up to m = 32 (it
            // cannot beyond, where we carry 0 forward).
            assert!(r.alpha.iter().all(|&a| a == 0), "{stat}: {:?}", r.alpha);
        }
    }
}
