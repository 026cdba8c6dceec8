//! Contract: TOTDEV, MTOTDEV, TTOTDEV, HTOTDEV and Theo1 of the NBS14 data sets equal
//! AllanTools 2024.6 (taus, devs, errs, n) to 1e-9 from rate and from phase input, and the
//! published values without bias correction to their digits; the published bias-corrected
//! values are these divided by the square root of Riley's white-FM bias factor.
//!
//! Sources: NIST SP 1065 (W. J. Riley, 2008) pp. 107–108 and Riley's test suite; the
//! uncorrected MTOTDEV, TTOTDEV and Theo1 values are Stable32 v1.60's.

mod common;

use common::{NBS14_10_FREQ, NBS14_10_PHASE, check_published, list, nbs14_1000, rel};
use gyroalign_noise::allan::{DataType, Taus, TotalStatistic, total_deviations};

/// A statistic's AllanTools table: taus, n, devs from frequency, devs from phase.
type AllTausRow = (
    TotalStatistic,
    &'static [f64],
    &'static [usize],
    &'static [f64],
    &'static [f64],
);

/// A statistic's published values: taus, the values as printed, n.
type PublishedRow = (TotalStatistic, [f64; 3], [&'static str; 3], [usize; 3]);

/// Published NBS14 10-point values at tau = 1, 2 without bias correction: TOTDEV (NIST
/// SP 1065 p. 107), MTOTDEV and TTOTDEV (Stable32 v1.60), HTOTDEV at tau = 1 (= OHDEV).
/// HTOTDEV at tau = 2 is published only bias-corrected (see `BIAS_CORRECTED`).
#[rustfmt::skip]
const NBS14_10_PUBLISHED: [(TotalStatistic, &[&str], [usize; 2]); 4] = [
    (TotalStatistic::Totdev, &["91.22945", "93.90379"], [8, 8]),
    (TotalStatistic::Mtotdev, &["64.509", "64.794"], [8, 5]),
    (TotalStatistic::Ttotdev, &["37.244", "74.818"], [8, 5]),
    (TotalStatistic::Htotdev, &["70.80607"], [7, 4]),
];

/// The published bias-corrected NBS14 10-point values at tau = 1, 2 (NIST SP 1065 p. 107)
/// and the white-FM bias factor `b` of each (Riley, "CI2", the table AllanTools cites in
/// its FIXMEs): published = uncorrected / √b. HTOTDEV's tau = 1 is OHDEV, uncorrected.
#[rustfmt::skip]
const BIAS_CORRECTED: [(TotalStatistic, f64, [&str; 2]); 3] = [
    (TotalStatistic::Mtotdev, 0.73, ["75.50203", "75.83606"]),
    (TotalStatistic::Ttotdev, 0.73, ["43.59112", "87.56794"]),
    (TotalStatistic::Htotdev, 0.995, ["70.80607", "91.16396"]),
];

/// AllanTools 2024.6 on the 10-point set, `taus="all"` (obtained by running
/// `allantools.<stat>(data, 1.0, data_type, "all")`): taus, n, devs from frequency input,
/// devs from the published (rounded) phase.
#[rustfmt::skip]
const NBS14_10_ALLANTOOLS: [AllTausRow; 5] = [
    (
        TotalStatistic::Totdev,
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        &[8, 8, 8, 8, 8, 8, 8, 8, 8],
        &[91.22944974074983, 93.90379052519658, 59.79531057421365, 48.88167313779265, 46.82560731053042, 39.51865329604911, 31.89201726617685, 25.961077386397122, 26.153865705819182],
        &[91.22944791842167, 93.90378924063717, 59.79530971363894, 48.881671932714234, 46.825606046264916, 39.51865238007871, 31.892016666257042, 25.961076871052324, 26.153865198375847],
    ),
    (
        TotalStatistic::Mtotdev,
        &[1.0, 2.0, 3.0],
        &[8, 5, 2],
        &[64.50896255560153, 64.79436310930713, 39.81873535822203],
        &[64.50896126702092, 64.79436188036382, 39.818734515748574],
    ),
    (
        TotalStatistic::Ttotdev,
        &[1.0, 2.0, 3.0],
        &[8, 5, 2],
        &[37.24426689662003, 74.81808596625766, 68.96807273357987],
        &[37.24426615265767, 74.81808454719616, 68.96807127437305],
    ),
    (
        TotalStatistic::Htotdev,
        &[1.0, 2.0],
        &[7, 4],
        &[70.80607318585038, 90.93576547801585],
        &[70.80607099677269, 90.93576355697462],
    ),
    (
        TotalStatistic::Theo1,
        &[2.0, 4.0, 6.0, 8.0],
        &[8, 12, 12, 8],
        &[74.48853379324007, 64.48174806356705, 53.50961895760102, 19.90526608853937],
        &[74.48853230531535, 64.48174677551957, 53.5096176104912, 19.905265643288008],
    ),
];

/// AllanTools 2024.6 on the 1000-point set, octave taus (frequency input): devs and n.
/// The taus are 1, 2, 4, … (Theo1: 2, 4, …), one per row value.
#[rustfmt::skip]
const NBS14_1000_OCTAVE: [(TotalStatistic, &[f64], &[usize]); 5] = [
    (
        TotalStatistic::Totdev,
        &[0.29223187810675916, 0.2008850881398229, 0.14443703250836162, 0.10540118877498555, 0.061788201114120804, 0.0485797173422751, 0.03590485890444956, 0.0312589248472017, 0.013369438666320793, 0.00817455732744204],
        &[999, 999, 999, 999, 999, 999, 999, 999, 999, 999],
    ),
    (
        TotalStatistic::Mtotdev,
        &[0.20663914268817002, 0.14337124709598073, 0.09461323118181823, 0.0657213688380369, 0.037135008950816326, 0.0291137526573665, 0.023606398236653444, 0.016668312513796597, 0.0059607431876067],
        &[999, 996, 990, 978, 954, 906, 810, 618, 234],
    ),
    (
        TotalStatistic::Ttotdev,
        &[0.11930316465612846, 0.16555085620983367, 0.2184998979668922, 0.30355399992121035, 0.34303851862580753, 0.5378826538832234, 0.8722662640978799, 1.231802203747491, 0.8810077910873488],
        &[999, 996, 990, 978, 954, 906, 810, 618, 234],
    ),
    (
        TotalStatistic::Htotdev,
        &[0.29438832912413204, 0.20246625949942565, 0.14216462831686905, 0.10795284739233268, 0.06510204584116777, 0.044531930794228146, 0.033492208585093206, 0.02878994047966752, 0.014773396838998717],
        &[998, 995, 989, 977, 953, 905, 809, 617, 233],
    ),
    (
        TotalStatistic::Theo1,
        &[0.23860632931225687, 0.16549589582333266, 0.11999093365421167, 0.08504033366063067, 0.0542582514848987, 0.039798777244554946, 0.02996311607682276, 0.020764288156895124, 0.012455746138602473],
        &[999, 1994, 3972, 7880, 15504, 29984, 55872, 95360, 125184],
    ),
];

/// NBS14 1000-point values at tau = 1, 10, 100 (Theo1: 10, 100, 1000) without bias
/// correction: TOTDEV published (NIST SP 1065 p. 108), MTOTDEV, TTOTDEV and Theo1 from
/// Stable32 v1.60; and the n AllanTools reports.
#[rustfmt::skip]
const NBS14_1000_PUBLISHED: [PublishedRow; 4] = [
    (TotalStatistic::Totdev, [1.0, 10.0, 100.0], ["2.922319e-01", "9.134743e-02", "3.406530e-02"], [999, 999, 999]),
    (TotalStatistic::Mtotdev, [1.0, 10.0, 100.0], ["2.0664e-01", "5.5529e-02", "1.9547e-02"], [999, 972, 702]),
    (TotalStatistic::Ttotdev, [1.0, 10.0, 100.0], ["1.1930e-01", "3.2060e-01", "1.1285e+00"], [999, 972, 702]),
    (TotalStatistic::Theo1, [10.0, 100.0, 1000.0], ["1.0757e-01", "3.1789e-02", "5.0524e-03"], [4955, 45050, 500]),
];

/// The 1000-point values published only bias-corrected (NIST SP 1065 p. 108), at tau =
/// 1, 10, 100, with the white-FM bias factor: published = uncorrected / √b (tau = 1 of
/// HTOTDEV is OHDEV, uncorrected).
#[rustfmt::skip]
const BIAS_CORRECTED_1000: [(TotalStatistic, f64, [&str; 3]); 3] = [
    (TotalStatistic::Mtotdev, 0.73, ["2.418528e-01", "6.499161e-02", "2.287774e-02"]),
    (TotalStatistic::Ttotdev, 0.73, ["1.396338e-01", "3.752293e-01", "1.320847e+00"]),
    (TotalStatistic::Htotdev, 0.995, ["2.943883e-01", "9.614787e-02", "3.058103e-02"]),
];

/// Tolerance: the computed value rounded to the published digits equals the published
/// value (|diff| ≤ 0.5 unit of the last digit), from frequency and from phase input.
#[test]
fn nbs14_10_point_published_uncorrected() {
    for (data, data_type) in [
        (&NBS14_10_FREQ[..], DataType::Rate),
        (&NBS14_10_PHASE[..], DataType::Phase),
    ] {
        for (stat, published, ns) in NBS14_10_PUBLISHED {
            let r = total_deviations(stat, data, 1.0, data_type, &list(&[1.0, 2.0])).unwrap();
            assert_eq!(r.taus, vec![1.0, 2.0]);
            assert_eq!(r.ns, ns, "{stat} {data_type:?}");
            for (k, p) in published.iter().enumerate() {
                check_published(r.devs[k], p, 0.5, &format!("{stat} {data_type:?} {k}"));
            }
        }
    }
}

/// The published corrected values were computed from the published (rounded) phase:
/// from it they agree to 0.5 unit of the last digit; from frequency input two of them
/// (75.83606, 87.56794) are 0.6 unit off, so the frequency check allows 1 unit.
#[test]
fn nbs14_10_point_bias_corrected_is_uncorrected_over_sqrt_b() {
    for (data, data_type, units) in [
        (&NBS14_10_PHASE[..], DataType::Phase, 0.5),
        (&NBS14_10_FREQ[..], DataType::Rate, 1.0),
    ] {
        for (stat, b, published) in BIAS_CORRECTED {
            let r = total_deviations(stat, data, 1.0, data_type, &list(&[1.0, 2.0])).unwrap();
            for (k, p) in published.iter().enumerate() {
                let corrected = if stat == TotalStatistic::Htotdev && k == 0 {
                    r.devs[k]
                } else {
                    r.devs[k] / b.sqrt()
                };
                let what = format!("{stat} {data_type:?} tau={}", k + 1);
                check_published(corrected, p, units, &what);
            }
        }
    }
}

/// Every AllanTools output on the 10-point set with `taus="all"`, from both inputs.
/// Tolerance 1e-9 relative: the sums run in a different order than numpy's (rounding at
/// 1e-15); 1e-9 is far above it and far below any formula or convention difference.
#[test]
fn nbs14_10_point_all_taus_match_allantools() {
    for (stat, taus, ns, from_freq, from_phase) in NBS14_10_ALLANTOOLS {
        for (data, data_type, want) in [
            (&NBS14_10_FREQ[..], DataType::Rate, from_freq),
            (&NBS14_10_PHASE[..], DataType::Phase, from_phase),
        ] {
            let r = total_deviations(stat, data, 1.0, data_type, &Taus::All).unwrap();
            assert_eq!(r.taus, taus, "{stat} {data_type:?}");
            assert_eq!(r.ns, ns, "{stat} {data_type:?}");
            for k in 0..taus.len() {
                assert!(
                    rel(r.devs[k], want[k]) < 1e-9,
                    "{stat} {data_type:?} {k}: {}",
                    r.devs[k]
                );
                // errs: dev/√n, Theo1 dev/√(N − m) (AllanTools), N = 10 phase points.
                let terms = if stat == TotalStatistic::Theo1 {
                    10.0 - taus[k]
                } else {
                    ns[k] as f64
                };
                assert!(
                    rel(r.errs[k], want[k] / terms.sqrt()) < 1e-9,
                    "{stat} errs {k}"
                );
            }
        }
    }
}

/// Tolerance: 0.5 unit of the last published digit, as for the 10-point set; for the
/// bias-corrected values 1 unit: HTOTDEV at tau = 10 corrected is 9.6147875e-02, 0.501
/// unit from the published 9.614787e-02: on the rounding edge, where the publication's
/// own rounding decides.
#[test]
fn nbs14_1000_point_published() {
    let y = nbs14_1000();
    for (stat, taus, published, ns) in NBS14_1000_PUBLISHED {
        let r = total_deviations(stat, &y, 1.0, DataType::Rate, &list(&taus)).unwrap();
        assert_eq!(r.taus, taus);
        assert_eq!(r.ns, ns, "{stat}");
        for (k, p) in published.iter().enumerate() {
            check_published(r.devs[k], p, 0.5, &format!("{stat} tau={}", taus[k]));
        }
    }
    for (stat, b, published) in BIAS_CORRECTED_1000 {
        let r =
            total_deviations(stat, &y, 1.0, DataType::Rate, &list(&[1.0, 10.0, 100.0])).unwrap();
        for (k, p) in published.iter().enumerate() {
            let f = if stat == TotalStatistic::Htotdev && k == 0 {
                1.0
            } else {
                b.sqrt()
            };
            check_published(r.devs[k] / f, p, 1.0, &format!("{stat} corrected {k}"));
        }
    }
}

/// Octave table of the 1000-point set: AllanTools' taus, n and devs to 1e-9 relative
/// (reason as for the 10-point table), TOTDEV up to m = 512 = the largest power of two
/// below N = 1001 phase points.
#[test]
fn nbs14_1000_point_octave_matches_allantools() {
    let y = nbs14_1000();
    for (stat, devs, ns) in NBS14_1000_OCTAVE {
        let r = total_deviations(stat, &y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
        let first = if stat == TotalStatistic::Theo1 { 1 } else { 0 };
        let taus: Vec<f64> = (first..first + devs.len())
            .map(|k| f64::from(1u32 << k))
            .collect();
        assert_eq!(r.taus, taus, "{stat}");
        assert_eq!(r.ns, ns, "{stat}");
        for (k, (&got, &want)) in r.devs.iter().zip(devs).enumerate() {
            assert!(
                rel(got, want) < 1e-9,
                "{stat} m={}: {got} vs {want}",
                taus[k]
            );
        }
    }
}
