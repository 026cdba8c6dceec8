//! Plant step speed against the cost of drawing its six Gaussian numbers.
//!
//! Read the ratios: `plant_step/stabilized_white` over `plant_step/six_gaussians` is one
//! stabilized-mode step (six white-noise sensors, attitude update, gimbal-lock test) in
//! units of the six raw draws it needs (target ≤ 2); `plant_step/stabilized_white_read` is
//! the same step with its gimbal readings read (they are formed when read: three `atan2`,
//! which the algorithms that do not read them in stabilized mode never pay);
//! `plant_step/servo_white` is the same in servo
//! mode with the gimbals moving; `plant_step/stabilized_perfect` and
//! `plant_step/servo_perfect` are the same steps with perfect sensors (nothing to draw),
//! the plant's own arithmetic. `plant_step/six_gaussians` draws through rand_distr's
//! `StandardNormal`, `plant_step/six_gaussians_inline` through the plant's own inlined
//! copy of it (`gyroalign_noise::gauss`, the same numbers). Throughput is one element per iteration, so criterion
//! prints steps/s.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_noise::gauss::gauss;
#[cfg(target_arch = "x86_64")]
use gyroalign_noise::xoshiro4::Avx2;
use gyroalign_noise::xoshiro4::{Words, Xoshiro4};
use gyroalign_platform::lanes::{F4, columns3};
use gyroalign_platform::sensor::{AccelConfig, AccelNoiseConfig, GyroConfig, GyroNoiseConfig};
use gyroalign_platform::{Command, LANES, NoiseLanes, Plant, PlantConfig, PlantLanes, ServoLanes};
use multiversion::multiversion;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

/// The default plant (paper's initial errors, 52° N) with white noise on all six sensors.
fn noisy_config() -> PlantConfig {
    PlantConfig {
        gyro: GyroConfig {
            noise: GyroNoiseConfig {
                arw_deg_per_sqrt_h: 1e-3,
                ..GyroNoiseConfig::default()
            },
            ..GyroConfig::default()
        },
        accel: AccelConfig {
            noise: AccelNoiseConfig {
                vrw_m_per_s_per_sqrt_h: 1e-4,
                ..AccelNoiseConfig::default()
            },
            ..AccelConfig::default()
        },
        ..PlantConfig::default()
    }
}

fn plant_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_step");
    g.throughput(Throughput::Elements(1));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    g.bench_function("six_gaussians", |b| {
        b.iter(|| {
            let v: [f64; 6] = std::array::from_fn(|_| rng.sample(StandardNormal));
            black_box(v)
        })
    });
    // The same six numbers by the plant's own inlined draw (rand_distr's bit for bit).
    g.bench_function("six_gaussians_inline", |b| {
        b.iter(|| {
            let v: [f64; 6] = std::array::from_fn(|_| gauss(&mut rng));
            black_box(v)
        })
    });
    let cfg = noisy_config();
    let mut plant = Plant::new(&cfg, &mut rng).unwrap();
    let hold = Command::Stabilized {
        rate: cfg.site.earth_rate_n(),
    };
    g.bench_function("stabilized_white", |b| {
        b.iter(|| black_box(&plant.step(black_box(&hold), &mut rng)).is_ok())
    });
    g.bench_function("stabilized_white_read", |b| {
        b.iter(|| black_box(plant.step(black_box(&hold), &mut rng).map(|m| m.gimbal())))
    });
    let mut plant = Plant::new(&cfg, &mut rng).unwrap();
    // The inner gimbal follows a ramp (0.1 mrad/s), so the servo never comes to rest.
    let mut k = 0u64;
    g.bench_function("servo_white", |b| {
        b.iter(|| {
            k += 1;
            let turn = Command::Servo {
                gimbal: Vector3::new(0.01, -0.02, k as f64 * 1e-6),
            };
            black_box(&plant.step(black_box(&turn), &mut rng)).is_ok()
        })
    });
    // The same two steps with perfect sensors: no noise to draw, so these are the plant's
    // own arithmetic (attitude, gimbal angles, sensor models) without the Gaussian draws.
    let perfect = PlantConfig::default();
    let mut plant = Plant::new(&perfect, &mut rng).unwrap();
    g.bench_function("stabilized_perfect", |b| {
        b.iter(|| black_box(&plant.step(black_box(&hold), &mut rng)).is_ok())
    });
    let mut plant = Plant::new(&perfect, &mut rng).unwrap();
    let mut k = 0u64;
    g.bench_function("servo_perfect", |b| {
        b.iter(|| {
            k += 1;
            let turn = Command::Servo {
                gimbal: Vector3::new(0.01, -0.02, k as f64 * 1e-6),
            };
            black_box(&plant.step(black_box(&turn), &mut rng)).is_ok()
        })
    });
    g.finish();
}

/// One step of four stabilized plants in lockstep, their noise drawn in columns from the
/// generators in columns `g`, compiled as the engine is (AVX2 where the CPU has it).
#[multiversion(targets("x86_64+avx2"))]
fn stabilized_lanes<W: Words>(
    noise: &mut NoiseLanes,
    g: &mut Xoshiro4<W>,
    lanes: &mut PlantLanes,
    rate: &[F4; 3],
) {
    let d = noise.draw(g);
    black_box(&lanes.step(black_box(rate), &d));
}

/// One servo step of four caged plants in lockstep, compiled as the engine is.
#[multiversion(targets("x86_64+avx2"))]
fn servo_lanes<W: Words>(
    noise: &mut NoiseLanes,
    g: &mut Xoshiro4<W>,
    lanes: &mut ServoLanes,
    cmd: &[F4; 3],
) {
    let d = noise.draw(g);
    black_box(&lanes.step(black_box(cmd), &d));
}

/// Four runs' stabilized steps with white noise: four plants stepped one after the other
/// (`scalar`) against the same four in lockstep (`lockstep`, the campaign's engine for the
/// two-stage loops, the noise drawn in columns), four elements per iteration, so that the
/// time per element is one run step, draws included, and compares with
/// `plant_step/six_gaussians` (target ≤ 1.2×); then the same in servo mode with the
/// gimbals moving (`servo_scalar`, `servo_lockstep`; target ≤ 2×).
fn plant_lanes(c: &mut Criterion) {
    // The generators' words as the engine holds them: in an AVX2 register where the CPU
    // has it.
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx2") {
        return plant_lanes_with(c, |r| Xoshiro4::<Avx2>::detect(r).expect("detected"));
    }
    plant_lanes_with(c, Xoshiro4::new);
}

/// [`plant_lanes`], the generators in columns made by `make_columns`.
fn plant_lanes_with<W: Words>(
    c: &mut Criterion,
    make_columns: fn(&[Xoshiro256PlusPlus; LANES]) -> Xoshiro4<W>,
) {
    let mut g = c.benchmark_group("plant_lanes");
    g.throughput(Throughput::Elements(LANES as u64));
    let cfg = noisy_config();
    let mut rngs: [Xoshiro256PlusPlus; LANES] =
        std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(l as u64));
    let plants: [Plant; LANES] = std::array::from_fn(|l| Plant::new(&cfg, &mut rngs[l]).unwrap());
    let hold = [Command::Stabilized {
        rate: cfg.site.earth_rate_n(),
    }; LANES];
    let mut scalar = plants.clone();
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for (p, r) in scalar.iter_mut().zip(rngs.iter_mut()) {
                black_box(&p.step(black_box(&hold[0]), r));
            }
        })
    });
    // The draws as the engine makes them: the four runs' noise in columns, from their
    // generators in columns.
    let mut columns = make_columns(&rngs);
    let mut noise = NoiseLanes::new(&plants).expect("a static base");
    let mut lanes = PlantLanes::new(plants).expect("the kernel covers this config");
    let rate = columns3(|_| cfg.site.earth_rate_n());
    g.bench_function("lockstep", |b| {
        b.iter(|| stabilized_lanes(&mut noise, &mut columns, &mut lanes, &rate))
    });
    // The same in servo mode, the gimbals moving as in `plant_step/servo_white`: four
    // caged plants one after the other (`servo_scalar`) and in lockstep (`servo_lockstep`,
    // `ServoLanes`; target ≤ 2× `plant_step/six_gaussians`).
    let mut caged = scalar.clone();
    for (p, r) in caged.iter_mut().zip(rngs.iter_mut()) {
        let gimbal = p.truth().gimbal;
        p.step(&Command::Servo { gimbal }, r).unwrap();
    }
    let turn = |k: u64| Vector3::new(0.01, -0.02, k as f64 * 1e-6);
    let mut scalar = caged.clone();
    let mut k = 0u64;
    g.bench_function("servo_scalar", |b| {
        b.iter(|| {
            k += 1;
            let cmd = Command::Servo { gimbal: turn(k) };
            for (p, r) in scalar.iter_mut().zip(rngs.iter_mut()) {
                black_box(&p.step(black_box(&cmd), r));
            }
        })
    });
    let mut columns = make_columns(&rngs);
    let mut noise = NoiseLanes::new(&caged).expect("a static base");
    let mut lanes = ServoLanes::new(caged).expect("the kernel covers this config");
    let mut k = 0u64;
    g.bench_function("servo_lockstep", |b| {
        b.iter(|| {
            k += 1;
            let cmd = columns3(|_| turn(k));
            servo_lanes(&mut noise, &mut columns, &mut lanes, &cmd);
        })
    });
    g.finish();
}

criterion_group!(benches, plant_step, plant_lanes);
criterion_main!(benches);
