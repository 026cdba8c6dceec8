//! Contract: a total deviation or Theo1 does not depend on how it is computed — the
//! number of threads (windows and `δ` run in parallel within one tau), slice or `Vec`
//! input give the same bits.

use gyroalign_noise::allan::{DataType, Deviations, Taus, TotalStatistic, total_deviations};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn parallel_is_bit_identical_to_sequential() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(16);
    // 8000 points: several parallel blocks of windows at every octave m (4096/m windows
    // each), up to m = 2048 for MTOTDEV/HTOTDEV and 2048 `δ` for Theo1; "all" on 300.
    let y: Vec<f64> = (0..8000)
        .map(|_| rng.sample::<f64, _>(StandardNormal))
        .collect();
    let run = |threads: usize| -> Vec<Deviations<TotalStatistic>> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut out = Vec::new();
            for s in TotalStatistic::ALL {
                out.push(total_deviations(s, &y, 10.0, DataType::Rate, &Taus::Octave).unwrap());
                out.push(
                    total_deviations(s, &y[..300], 10.0, DataType::Phase, &Taus::All).unwrap(),
                );
            }
            out
        })
    };
    let (one, four) = (run(1), run(4));
    for (a, b) in one.iter().zip(&four) {
        assert!(a.taus.len() >= 12, "{}", a.statistic);
        assert_eq!(bits(&a.taus), bits(&b.taus));
        assert_eq!(bits(&a.devs), bits(&b.devs), "{}", a.statistic);
        assert_eq!(bits(&a.errs), bits(&b.errs));
        assert_eq!(a.ns, b.ns);
    }
}

#[test]
fn owned_and_borrowed_data_give_the_same_result() {
    let y: Vec<f64> = (0..2001)
        .map(|i| ((i * 7919) % 1009) as f64 - 500.0)
        .collect();
    for s in TotalStatistic::ALL {
        for data_type in [DataType::Rate, DataType::Phase] {
            let borrowed = total_deviations(s, &y, 3.0, data_type, &Taus::Octave).unwrap();
            let owned = total_deviations(s, y.clone(), 3.0, data_type, &Taus::Octave).unwrap();
            assert_eq!(owned, borrowed, "{s} {data_type:?}");
        }
    }
}
