//! Noise generation and Allan deviation speed, each group against the raw Gaussian draw.
//!
//! Read the ratios, not the absolute times: `stream/<colour>` over `stream/gaussian`
//! is the cost of one streaming sample in raw draws (target ≤ 3 for pink and blue);
//! `batch/<colour>` over `batch/gaussian` the same for the FFT generators; `oadev/octave`
//! over `oadev/gaussian_1e6` the Allan deviation of 10⁶ samples in units of drawing them
//! (with and without the noise identification and edf of the error bars).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_noise::allan::{DataType, Statistic, Taus, deviations, oadev};
use gyroalign_noise::batch::{self, Method};
use gyroalign_noise::stream::Term;
use gyroalign_noise::{Color, GaussMarkov, PowerLaw};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

const FS: f64 = 100.0;

fn stream(c: &mut Criterion) {
    let mut g = c.benchmark_group("stream");
    g.throughput(Throughput::Elements(1));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    g.bench_function("gaussian", |b| {
        b.iter(|| black_box(rng.sample::<f64, _>(StandardNormal)))
    });
    for color in Color::ALL {
        let pl = PowerLaw::new(color, 1.0).unwrap();
        let mut t = Term::power_law(&pl, FS, 1e-4, &mut rng).unwrap();
        g.bench_function(BenchmarkId::new("color", color), |b| {
            b.iter(|| black_box(t.next(&mut rng)))
        });
    }
    let gm = GaussMarkov {
        sigma: 1.0,
        correlation_time: 10.0,
    };
    let mut t = Term::gauss_markov(&gm, FS, &mut rng).unwrap();
    g.bench_function("gauss_markov", |b| b.iter(|| black_box(t.next(&mut rng))));
    g.finish();
}

fn batch_generators(c: &mut Criterion) {
    const N: usize = 1 << 16;
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(N as u64));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    g.bench_function("gaussian", |b| {
        b.iter(|| {
            let v: Vec<f64> = (0..N).map(|_| rng.sample(StandardNormal)).collect();
            black_box(v)
        })
    });
    for color in Color::ALL {
        let pl = PowerLaw::new(color, 1.0).unwrap();
        for (method, name) in [
            (Method::Spectral, "spectral"),
            (Method::FractionalDifference, "fracdiff"),
        ] {
            g.bench_function(BenchmarkId::new(name, color), |b| {
                b.iter(|| black_box(batch::power_law(&pl, N, FS, method, &mut rng).unwrap()))
            });
        }
    }
    g.finish();
}

fn allan(c: &mut Criterion) {
    const N: usize = 1_000_000;
    let mut g = c.benchmark_group("oadev");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(10);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let x: Vec<f64> = (0..N).map(|_| rng.sample(StandardNormal)).collect();
    g.bench_function("gaussian_1e6", |b| {
        b.iter(|| {
            let v: Vec<f64> = (0..N).map(|_| rng.sample(StandardNormal)).collect();
            black_box(v)
        })
    });
    g.bench_function("octave_1e6", |b| {
        b.iter(|| black_box(oadev(&x, FS, DataType::Rate, &Taus::Octave).unwrap()))
    });
    g.bench_function("octave_1e6_without_edf", |b| {
        b.iter(|| {
            black_box(deviations(Statistic::Oadev, &x, FS, DataType::Rate, &Taus::Octave).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, stream, batch_generators, allan);
criterion_main!(benches);
