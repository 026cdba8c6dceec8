//! Contract: a deviation does not depend on how it is computed — the number of threads,
//! slice or `Vec` input, `deviation` or `deviations` give the same bits.

use gyroalign_noise::allan::{AllanDeviation, DataType, Statistic, Taus, deviation, deviations};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn owned_and_borrowed_data_give_the_same_result() {
    let y: Vec<f64> = (0..5001)
        .map(|i| ((i * 7919) % 1009) as f64 - 500.0)
        .collect();
    for stat in Statistic::ALL {
        let borrowed = deviation(stat, &y, 3.0, DataType::Rate, &Taus::Octave).unwrap();
        let owned = deviation(stat, y.clone(), 3.0, DataType::Rate, &Taus::Octave).unwrap();
        assert_eq!(owned, borrowed, "{stat}");
        let fast = deviations(stat, y.clone(), 3.0, DataType::Rate, &Taus::Octave).unwrap();
        assert_eq!(fast.devs, borrowed.devs, "{stat}");
    }
}

#[test]
fn parallel_is_bit_identical_to_sequential() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let y: Vec<f64> = (0..3000)
        .map(|_| rng.sample::<f64, _>(StandardNormal))
        .collect();
    let run = |threads: usize| -> Vec<AllanDeviation> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            Statistic::ALL
                .iter()
                .map(|&s| deviation(s, &y, 10.0, DataType::Rate, &Taus::All).unwrap())
                .collect()
        })
    };
    let (one, four) = (run(1), run(4));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (a, b) in one.iter().zip(&four) {
        assert!(a.taus.len() > 700);
        assert_eq!(bits(&a.taus), bits(&b.taus));
        assert_eq!(bits(&a.devs), bits(&b.devs));
        assert_eq!(bits(&a.errs), bits(&b.errs));
        assert_eq!(bits(&a.edf), bits(&b.edf));
        assert_eq!(bits(&a.dev_low), bits(&b.dev_low));
        assert_eq!(bits(&a.dev_high), bits(&b.dev_high));
        assert_eq!(a.ns, b.ns);
        assert_eq!(a.alpha, b.alpha);
    }
}
