//! Noise generation and Allan deviation speed, each group against the raw Gaussian draw.
//!
//! Read the ratios, not the absolute times: `stream/<colour>` over `stream/gaussian`
//! is the cost of one streaming sample in raw draws (target ≤ 3 for pink and blue);
//! `batch/<colour>` over `batch/gaussian` the same for the FFT generators; `oadev/octave`
//! over `oadev/gaussian_1e6` the Allan deviation of 10⁶ samples in units of drawing them
//! (with and without the noise identification and edf of the error bars);
//! `stream_lanes/<colour>/columns` over `stream_lanes/<colour>/one_by_one` four runs'
//! streams advanced together in columns (the lockstep engine's) against the same four
//! streams one after the other (throughput: the four samples); `normals4/xoshiro4` over
//! `normals4/four_rngs` one step's six normals of four runs from the generators in
//! columns against the four generators each drawing in turn (`normals4/xoshiro4_avx2`:
//! their words in an AVX2 register, as the engine holds them where the CPU has it).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_noise::allan::{DataType, Statistic, Taus, deviations, oadev};
use gyroalign_noise::batch::{self, Method};
use gyroalign_noise::gauss::Normals4;
use gyroalign_noise::lanes::F4;
use gyroalign_noise::stream::{NoiseStream, StreamLanes, Term};
#[cfg(target_arch = "x86_64")]
use gyroalign_noise::xoshiro4::Avx2;
use gyroalign_noise::xoshiro4::Xoshiro4;
use gyroalign_noise::{Color, GaussMarkov, NoiseModel, PowerLaw};
use multiversion::multiversion;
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

/// Four streams one after the other, compiled as the engine is (AVX2 where the CPU has it).
#[multiversion(targets("x86_64+avx2"))]
fn one_by_one(alone: &mut [NoiseStream], rngs: &mut [Xoshiro256PlusPlus; 4]) -> [f64; 4] {
    let [a, b, c, d] = rngs.each_mut();
    [
        alone[0].next(a),
        alone[1].next(b),
        alone[2].next(c),
        alone[3].next(d),
    ]
}

/// Four streams in columns, compiled as the engine is.
#[multiversion(targets("x86_64+avx2"))]
fn columns(lanes: &mut StreamLanes, rngs: &mut [Xoshiro256PlusPlus; 4]) -> F4 {
    lanes.next(rngs)
}

/// Six normals of four runs (a step's sensor draws), compiled as the engine is.
#[multiversion(targets("x86_64+avx2"))]
fn six_normals<G: Normals4>(g: &mut G) -> [F4; 6] {
    [
        g.gauss4(),
        g.gauss4(),
        g.gauss4(),
        g.gauss4(),
        g.gauss4(),
        g.gauss4(),
    ]
}

fn normals4(c: &mut Criterion) {
    let mut g = c.benchmark_group("normals4");
    g.throughput(Throughput::Elements(24));
    let mut rngs: [Xoshiro256PlusPlus; 4] =
        std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(l as u64));
    let mut columns = Xoshiro4::new(&rngs);
    g.bench_function("four_rngs", |b| {
        b.iter(|| black_box(six_normals(&mut rngs)))
    });
    g.bench_function("xoshiro4", |b| {
        b.iter(|| black_box(six_normals(&mut columns)))
    });
    #[cfg(target_arch = "x86_64")]
    if let Some(mut columns) = Xoshiro4::<Avx2>::detect(&rngs) {
        g.bench_function("xoshiro4_avx2", |b| {
            b.iter(|| black_box(six_normals(&mut columns)))
        });
    }
    g.finish();
}

fn stream_lanes(c: &mut Criterion) {
    let models = [
        (
            "white",
            NoiseModel {
                random_walk: 1e-4,
                ..NoiseModel::none()
            },
        ),
        (
            "pink",
            NoiseModel {
                bias_instability: 1e-5,
                ..NoiseModel::none()
            },
        ),
        (
            "red",
            NoiseModel {
                rate_random_walk: 1e-6,
                ..NoiseModel::none()
            },
        ),
    ];
    for (name, model) in models {
        let mut g = c.benchmark_group(format!("stream_lanes/{name}"));
        g.throughput(Throughput::Elements(4));
        let mut rngs: [Xoshiro256PlusPlus; 4] =
            std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(l as u64));
        let mut alone: Vec<NoiseStream> = rngs
            .iter_mut()
            .map(|r| NoiseStream::new(&model, FS, r).unwrap())
            .collect();
        let mut lanes = StreamLanes::new([&alone[0], &alone[1], &alone[2], &alone[3]]).unwrap();
        g.bench_function("one_by_one", |b| {
            b.iter(|| black_box(one_by_one(&mut alone, &mut rngs)))
        });
        g.bench_function("columns", |b| {
            b.iter(|| black_box(columns(&mut lanes, &mut rngs)))
        });
        g.finish();
    }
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

criterion_group!(
    benches,
    stream,
    normals4,
    stream_lanes,
    batch_generators,
    allan
);
criterion_main!(benches);
