//! One 600 s run (60 000 steps at 100 Hz) of each algorithm with white noise on all six
//! sensors, in ns per simulated step (`Throughput::Elements(60 000)`), beside the six
//! Gaussian draws per step of the same run as the baseline: the ratio is the cost of a
//! whole simulation step (plant, sensors, algorithm, metrics) in raw draws.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_align::run;
use gyroalign_align::{AlgorithmConfig, Datasheet, Site};
use gyroalign_platform::{Plant, PlantConfig};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

const STEPS: usize = 60_000;

fn noisy_plant() -> PlantConfig {
    let mut pc = PlantConfig::default();
    pc.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
    pc.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-3;
    pc
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("run_600s");
    g.throughput(Throughput::Elements(STEPS as u64));
    g.sample_size(10);
    let pc = noisy_plant();
    let site = Site::from_plant(&pc);
    let sheet = Datasheet::of(&pc, STEPS as f64 * pc.dt_s);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    g.bench_function("gaussian_x6", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for _ in 0..STEPS * 6 {
                s += rng.sample::<f64, _>(StandardNormal);
            }
            black_box(s)
        })
    });
    for cfg in AlgorithmConfig::defaults() {
        g.bench_function(BenchmarkId::new("algorithm", cfg.name()), |b| {
            b.iter(|| {
                let mut plant = Plant::new(&pc, &mut rng).unwrap();
                let mut alg = cfg.build(&site, &sheet).unwrap();
                black_box(run(&mut plant, alg.as_mut(), STEPS, 3.0, &mut rng, None).unwrap())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, runs);
criterion_main!(benches);
