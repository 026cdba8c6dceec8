//! Contract: Greenhall's EDF equals AllanTools' `edf_greenhall` in every branch of the
//! algorithm, is right by hand in the case 4 AllanTools leaves out, and is NaN (never a
//! panic) for invalid arguments.

mod common;

use common::rel;
use gyroalign_noise::allan::edf_greenhall;

/// AllanTools 2024.6 `ci.edf_greenhall(alpha, d, m, N, overlapping, modified)`, with
/// the case it reports (verbose=True): every branch of Greenhall's algorithm.
#[rustfmt::skip]
const ALLANTOOLS_EDF: [(i32, u32, usize, usize, bool, bool, f64); 31] = [
    (0, 2, 1, 1001, true, false, 782.0302990727438), // case 2.1a
    (0, 2, 128, 1001, false, false, 4.235294117647059), // case 2.1b
    (-2, 2, 1, 50, true, true, 36.79992959915519), // case 1.1
    (2, 2, 64, 250, true, true, 2.7076322459528237), // case 1.1
    (-1, 3, 40, 250, true, true, 2.7624816250916995), // case 1.1
    (0, 2, 34, 1001, true, true, 26.20671572650128), // case 1.2
    (-4, 3, 33, 5000, true, true, 99.40794035815672), // case 1.2
    (2, 1, 1000, 100000, true, true, 147.75534611439883), // case 1.2
    (0, 2, 200, 1001, true, true, 2.7468011587168784), // case 1.3
    (-4, 3, 34, 250, true, true, 2.6384431701639546), // case 1.3
    (0, 2, 1, 1001, false, false, 782.0302990727438), // case 2.1a
    (0, 2, 33, 100000, true, false, 4411.548860384212), // case 2.1a
    (-1, 3, 16, 100000, true, false, 6236.191848024566), // case 2.1a
    (0, 2, 40, 101, true, false, 1.7261751862316983), // case 2.1b
    (0, 3, 33, 250, false, false, 2.8662420382165608), // case 2.1b
    (-2, 2, 34, 1001, true, false, 25.752108637700672), // case 2.2
    (0, 3, 1000, 100000, true, false, 125.54633061527056), // case 2.2
    (-3, 3, 33, 250, true, false, 4.908843755341902), // case 2.2
    (0, 2, 64, 250, true, false, 3.874569471509157), // case 2.3
    (-4, 3, 200, 1001, true, false, 1.9368495998066366), // case 2.3
    (1, 2, 1, 101, false, false, 63.18407149965469), // case 3.1
    (1, 3, 64, 250, true, false, 10.049550269681617), // case 3.1
    (1, 1, 64, 1001, true, false, 97.5741239508825), // case 3.2
    (1, 2, 34, 250, true, false, 24.84794973729164), // case 3.2
    (1, 2, 64, 250, true, false, 14.276338586822888), // case 3.3
    (1, 3, 200, 1001, true, false, 20.45274424046735), // case 3.3
    (2, 2, 1, 101, false, false, 51.180156657963444), // case 4.2
    (2, 2, 1000, 100000, true, false, 50665.88511137163), // case 4.2
    (2, 3, 1, 50, false, false, 20.631362659942095), // case 4.2
    (0, 2, 256, 1001, true, false, 3.879630664270347), // case 2.3
    (1, 2, 128, 1001, false, false, 3.482671192300299), // case 3.1
];

#[test]
fn edf_greenhall_matches_allantools_in_every_case() {
    for (alpha, d, m, n, overlapping, modified, want) in ALLANTOOLS_EDF {
        let got = edf_greenhall(alpha, d, m, overlapping, modified, n);
        assert!(
            rel(got, want) < 1e-9,
            "alpha={alpha} d={d} m={m} N={n}: {got} vs {want}"
        );
    }
}

/// Case 4 with ⌈r⌉ ≤ d (AllanTools: NotImplementedError), checked by hand, and its
/// continuity with the ⌈r⌉ > d formula at r = d, where the extra term vanishes.
#[test]
fn edf_greenhall_case_4_short() {
    // d = 2, m = 10, overlapping: L = 21, M = N − 20, r = M/10.
    // N = 35: M = 15, r = 1.5, K = 2: 1/edf = (1 + 2 (1 − 1/1.5) 4² / 6²) / 15.
    assert!(rel(edf_greenhall(2, 2, 10, true, false, 35), 81.0 / 7.0) < 1e-14);
    // N = 30: M = 10, r = 1, K = 1: edf = M.
    assert!(rel(edf_greenhall(2, 2, 10, true, false, 30), 10.0) < 1e-14);
    // N = 40: M = 20, r = 2 = d: equals (a0 − a1/r)/M with a0 = 35/18, a1 = 1.
    let table = 1.0 / ((35.0 / 18.0 - 1.0 / 2.0) / 20.0);
    assert!(rel(edf_greenhall(2, 2, 10, true, false, 40), table) < 1e-14);
}

#[test]
fn edf_greenhall_invalid_arguments_give_nan() {
    assert!(edf_greenhall(-3, 2, 1, true, false, 1000).is_nan()); // alpha + 2d = 1
    assert!(edf_greenhall(3, 2, 1, true, false, 1000).is_nan());
    assert!(edf_greenhall(0, 0, 1, true, false, 1000).is_nan());
    assert!(edf_greenhall(0, 4, 1, true, false, 1000).is_nan());
    assert!(edf_greenhall(0, 2, 0, true, false, 1000).is_nan());
    assert!(edf_greenhall(0, 2, 40, true, false, 50).is_nan()); // M < 1
    assert!(edf_greenhall(0, 2, usize::MAX, false, false, usize::MAX).is_nan());
    assert!(edf_greenhall(0, 2, 1, false, false, usize::MAX).is_finite());
}
