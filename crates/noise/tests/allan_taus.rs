//! Contract: the tau generators (octave, decade, log10, all) give AllanTools' averaging
//! factors, stopped at two terms; listed taus round like numpy, are sorted and merged,
//! those too long or too short are dropped as AllanTools drops them, and a list of which
//! none remains is an error naming the range allowed.

mod common;

use common::{list, nbs14_1000};
use gyroalign_noise::NoiseError;
use gyroalign_noise::allan::{DataType, Statistic, Taus, deviation, oadev};

/// Averaging factors AllanTools 2024.6 returns (`allantools.<stat>(x, rate=2.0,
/// data_type="phase", taus=kind)`, m = 2·tau) on N phase points: octave, decade, and
/// the largest m of "all" (which is always 1, 2, …, max).
/// (N, statistic, octave m, decade m, largest m of "all").
type TauRow = (usize, Statistic, &'static [usize], &'static [usize], usize);

#[rustfmt::skip]
const ALLANTOOLS_TAUS: [TauRow; 30] = [
    (5, Statistic::Adev, &[1], &[1], 1),
    (5, Statistic::Oadev, &[1], &[1], 1),
    (5, Statistic::Mdev, &[1], &[1], 1),
    (5, Statistic::Tdev, &[1], &[1], 1),
    (5, Statistic::Hdev, &[1], &[1], 1),
    (5, Statistic::Ohdev, &[1], &[1], 1),
    (10, Statistic::Adev, &[1, 2], &[1, 2], 3),
    (10, Statistic::Oadev, &[1, 2, 4], &[1, 2, 4], 4),
    (10, Statistic::Mdev, &[1, 2], &[1, 2], 3),
    (10, Statistic::Tdev, &[1, 2], &[1, 2], 3),
    (10, Statistic::Hdev, &[1, 2], &[1, 2], 2),
    (10, Statistic::Ohdev, &[1, 2], &[1, 2], 2),
    (37, Statistic::Adev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
    (37, Statistic::Oadev, &[1, 2, 4, 8, 16], &[1, 2, 4, 10], 17),
    (37, Statistic::Mdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
    (37, Statistic::Tdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
    (37, Statistic::Hdev, &[1, 2, 4, 8], &[1, 2, 4], 9),
    (37, Statistic::Ohdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 11),
    (100, Statistic::Adev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
    (100, Statistic::Oadev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20, 40], 49),
    (100, Statistic::Mdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
    (100, Statistic::Tdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
    (100, Statistic::Hdev, &[1, 2, 4, 8, 16], &[1, 2, 4, 10, 20], 24),
    (100, Statistic::Ohdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 32),
    (1001, Statistic::Adev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
    (1001, Statistic::Oadev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200, 400], 499),
    (1001, Statistic::Mdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
    (1001, Statistic::Tdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
    (1001, Statistic::Hdev, &[1, 2, 4, 8, 16, 32, 64, 128], &[1, 2, 4, 10, 20, 40, 100, 200], 250),
    (1001, Statistic::Ohdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
];

#[test]
fn log10_taus_match_allantools() {
    // allantools 2024.6 `tau_generator(..., taus="log10")` on 1001 phase points, rate
    // 2 Hz, after its removal of the taus with fewer than two terms.
    let x: Vec<f64> = (0..1001).map(|i| ((i * 7919) % 1009) as f64).collect();
    let ms = |stat| -> Vec<usize> {
        let r = deviation(stat, &x, 2.0, DataType::Phase, &Taus::Log10).unwrap();
        r.taus.iter().map(|t| (t * 2.0) as usize).collect()
    };
    let want = [
        1, 2, 3, 4, 5, 7, 9, 11, 14, 17, 22, 28, 36, 45, 57, 73, 92, 117, 149, 189, 240, 304, 386,
        490,
    ];
    assert_eq!(ms(Statistic::Oadev), want);
    assert_eq!(ms(Statistic::Adev), want[..22]);
    assert_eq!(ms(Statistic::Hdev), want[..21]);
}

#[test]
fn tau_generators_match_allantools() {
    let rate = 2.0;
    for (n, stat, octave, decade, all_max) in ALLANTOOLS_TAUS {
        let x: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1009) as f64).collect();
        let ms = |taus: &Taus| -> Vec<usize> {
            let r = deviation(stat, &x, rate, DataType::Phase, taus).unwrap();
            assert!(r.ns.iter().all(|&k| k >= 2));
            r.taus.iter().map(|t| (t * rate) as usize).collect()
        };
        assert_eq!(ms(&Taus::Octave), octave, "{n} {stat} octave");
        assert_eq!(ms(&Taus::Decade), decade, "{n} {stat} decade");
        assert_eq!(
            ms(&Taus::All),
            (1..=all_max).collect::<Vec<_>>(),
            "{n} {stat} all"
        );
        // The reported taus are m / rate.
        let r = deviation(stat, &x, rate, DataType::Phase, &Taus::Octave).unwrap();
        assert_eq!(r.taus[0], 0.5);
        // The longest "all" tau is kept in a list, one sample more is dropped, and a list
        // of only too-long taus is an error giving the range.
        let max_tau = all_max as f64 / rate;
        let r = deviation(
            stat,
            &x,
            rate,
            DataType::Phase,
            &list(&[max_tau + 0.5, max_tau]),
        );
        assert_eq!(r.unwrap().taus, vec![max_tau]);
        let e = deviation(stat, &x, rate, DataType::Phase, &list(&[max_tau + 0.5])).unwrap_err();
        assert_eq!(
            e,
            NoiseError::NoTauInRange {
                count: 1,
                shortest: max_tau + 0.5,
                longest: max_tau + 0.5,
                len: n,
                min_tau: 0.5 / rate,
                max_tau
            }
        );
    }
}

#[test]
fn list_taus_round_like_numpy_sort_and_deduplicate() {
    let y = nbs14_1000();
    // round half to even: 2.5 -> 2, 3.5 -> 4; 0.9, 1.2 -> 1.
    let r = oadev(
        &y,
        1.0,
        DataType::Rate,
        &list(&[3.5, 1.2, 2.5, 0.9, 1.0, 4.0]),
    )
    .unwrap();
    assert_eq!(r.taus, vec![1.0, 2.0, 4.0]);
    // rate scales: tau = 0.25 s at 4 Hz is m = 1.
    let r = oadev(&y, 4.0, DataType::Rate, &list(&[0.25, 0.5])).unwrap();
    assert_eq!(r.taus, vec![0.25, 0.5]);
    assert_eq!(r.ns, vec![999, 997]);
}
