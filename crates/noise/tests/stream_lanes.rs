//! Contract: four noise streams of one model in columns (`StreamLanes`) give each lane,
//! drawing from its own RNG (the four RNGs in columns, `Xoshiro4`, as the engine draws),
//! what that stream gives alone, bit for bit, and leave each RNG where the stream alone
//! leaves it; streams of different terms are refused.

use gyroalign_noise::stream::{NoiseStream, StreamLanes};
use gyroalign_noise::xoshiro4::Xoshiro4;
use gyroalign_noise::{GaussMarkov, NoiseModel};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const FS: f64 = 100.0;

fn rngs(seed: u64) -> [Xoshiro256PlusPlus; 4] {
    std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(seed + l as u64))
}

/// Four streams of `model`, each built from its lane's RNG; the lanes and the streams
/// alone step `n` samples from copies of the RNGs, sample by sample alike.
fn check(model: &NoiseModel, seed: u64, n: usize) -> Result<(), TestCaseError> {
    let mut r = rngs(seed);
    let mut alone: Vec<NoiseStream> = r
        .iter_mut()
        .map(|rng| NoiseStream::new(model, FS, rng).unwrap())
        .collect();
    let mut lanes = StreamLanes::new([&alone[0], &alone[1], &alone[2], &alone[3]])
        .expect("streams of one model go in columns");
    let mut r_alone = r.clone();
    let mut columns = Xoshiro4::new(&r);
    for k in 0..n {
        let x = lanes.next(&mut columns);
        for l in 0..4 {
            let y = alone[l].next(&mut r_alone[l]);
            prop_assert_eq!(x.0[l].to_bits(), y.to_bits(), "sample {} lane {}", k, l);
        }
    }
    let mut r = columns.lanes();
    for l in 0..4 {
        prop_assert_eq!(r[l].next_u64(), r_alone[l].next_u64(), "RNG of lane {}", l);
    }
    Ok(())
}

fn level(on: bool, v: f64) -> f64 {
    if on { v } else { 0.0 }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Any mix of the terms (each power law, the ramp, up to two Gauss–Markov terms), at
    /// either flicker edge: every term variant alone and in sums.
    #[test]
    fn every_mix_of_terms_is_each_stream_alone(
        on in proptest::collection::vec(any::<bool>(), 7),
        gm in 0usize..3,
        low_edge in any::<bool>(),
        seed in 0u64..1000,
    ) {
        let model = NoiseModel {
            quantization: level(on[0], 1e-6),
            random_walk: level(on[1], 1e-4),
            bias_instability: level(on[2], 1e-5),
            rate_random_walk: level(on[3], 1e-6),
            rate_ramp: level(on[4], 1e-8),
            flicker_angle: level(on[5], 1e-9),
            gauss_markov: (0..gm)
                .map(|i| GaussMarkov { sigma: level(on[6] || i > 0, 1e-5), correlation_time: 10.0 * (i + 1) as f64 })
                .collect(),
            flicker_low_hz: if low_edge { 1e-4 } else { 1e-2 },
        };
        check(&model, seed, 300)?;
    }
}

#[test]
fn silent_streams_give_zeros_and_draw_nothing() {
    check(&NoiseModel::none(), 1, 50).unwrap();
    let mut r = rngs(1);
    let s = NoiseStream::new(&NoiseModel::none(), FS, &mut r[0]).unwrap();
    let mut lanes = StreamLanes::new([&s, &s, &s, &s]).unwrap();
    assert!(lanes.next(&mut r).0.iter().all(|v| v.to_bits() == 0));
}

#[test]
fn streams_of_different_terms_are_refused() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let white = NoiseModel {
        random_walk: 1e-4,
        ..NoiseModel::none()
    };
    let pink = NoiseModel {
        bias_instability: 1e-5,
        ..NoiseModel::none()
    };
    let both = NoiseModel {
        random_walk: 1e-4,
        bias_instability: 1e-5,
        ..NoiseModel::none()
    };
    let edge = NoiseModel {
        flicker_low_hz: 1e-2,
        ..pink.clone()
    };
    let [w, p, b, e] =
        [white, pink, both, edge].map(|m| NoiseStream::new(&m, FS, &mut rng).unwrap());
    // Another variant, another number of terms, flicker generators of other lengths.
    assert!(StreamLanes::new([&w, &w, &w, &p]).is_none());
    assert!(StreamLanes::new([&b, &w, &w, &w]).is_none());
    assert!(StreamLanes::new([&p, &p, &e, &p]).is_none());
    assert!(StreamLanes::new([&p, &p, &p, &p]).is_some());
}
