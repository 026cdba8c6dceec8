//! Reading an IMU log: `identify_log` on a generated ~50 MB CSV (7 columns, 100 Hz), in
//! MB/s of CSV — the parse, the six streaming Allan deviations and the fits — and the
//! streaming Allan deviation alone, in samples/s (`imu_log/streaming_allan_push` × 6 is
//! its share of a row).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_align::{LogUnits, identify_log};
use gyroalign_noise::allan::StreamingAllan;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::fmt::Write;
use std::hint::black_box;

/// A static log of white noise (gravity on z), about `bytes` long.
fn log(bytes: usize) -> Vec<u8> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut s = String::with_capacity(bytes + 200);
    s.push_str("t,gx,gy,gz,ax,ay,az\n");
    let mut i = 0u64;
    while s.len() < bytes {
        let mut v = [0.0f64; 6];
        for x in &mut v {
            *x = rng.sample(StandardNormal);
        }
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            i as f64 / 100.0,
            1e-5 * v[0],
            1e-5 * v[1],
            1e-5 * v[2],
            1e-3 * v[3],
            1e-3 * v[4],
            9.81 + 1e-3 * v[5]
        );
        i += 1;
    }
    s.into_bytes()
}

fn read(c: &mut Criterion) {
    let bytes = log(50_000_000);
    let units = LogUnits::default();
    let mut g = c.benchmark_group("imu_log");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("identify_log_50MB", |b| {
        b.iter(|| black_box(identify_log(black_box(&bytes[..]), &units).unwrap()))
    });
    const N: usize = 1 << 20;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let y: Vec<f64> = (0..N).map(|_| rng.sample(StandardNormal)).collect();
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("streaming_allan_push", |b| {
        b.iter(|| {
            let mut s = StreamingAllan::new();
            for &v in &y {
                s.push(v);
            }
            black_box(s.samples())
        })
    });
    g.finish();
}

criterion_group!(benches, read);
criterion_main!(benches);
