//! Contract: four caged plants stepped in lockstep (`ServoLanes`) give, lane by lane and
//! bit for bit, the measurements, failures, idle steps and final states of the same
//! plants stepped alone under the same servo commands — moves that reach the servo's
//! limits, slow ramps, rests, gimbal steps too large for the series, half-angle anchors,
//! a non-finite command and gimbal lock included; plants the kernel does not cover are
//! refused; `exp_rotation_vector_lanes` is `exp_rotation_vector` lane by lane, bit for bit.

mod common;

use common::{lanes_config, rng};
use gyroalign_platform::frames::{exp_rotation_vector, exp_rotation_vector_lanes, same_bits};
use gyroalign_platform::lanes::{F4, M4, columns3, lane3};
use gyroalign_platform::{
    Command, DrawLanes, Draws, LANES, Plant, PlantConfig, Result, ServoLanes,
};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;

/// A servo fast enough (300 °/s, 3000 °/s²) that a step can turn a gimbal by more than
/// the half-angle series' 0.02 rad and the gimbal increment's 0.2 rad series.
fn fast() -> PlantConfig {
    let mut cfg = lanes_config();
    cfg.gimbal.servo.natural_frequency_hz = 15.0;
    cfg.gimbal.servo.rate_limit_deg_per_s = 3000.0;
    cfg.gimbal.servo.accel_limit_deg_per_s2 = 300_000.0;
    cfg
}

/// Lane `l`'s command at step `k` from its caged angles `g0`: a new random set-point
/// within ±`reach` rad every 300 steps (lane 2 every 1500: long rests), all lanes at rest
/// from step 2000 to 2600 (idle steps), a slow ramp after, a NaN on lane 1 at step 1000,
/// and a steady drift of `(l − 1.5) drift` rad per step of the middle gimbal.
fn command(g0: &Vector3<f64>, (l, k): (usize, usize), reach: f64, drift: f64) -> Vector3<f64> {
    if l == 1 && k == 1000 {
        return Vector3::new(0.0, f64::NAN, 0.0);
    }
    let period = if l == 2 { 1500 } else { 300 };
    let segment = if (2000..2600).contains(&k) {
        2000
    } else {
        k / period
    };
    let mut r = rng((segment * 4 + l) as u64);
    let offset = Vector3::from_fn(|_, _| reach * (2.0 * r.random::<f64>() - 1.0));
    let ramp = if k >= 2600 {
        (k - 2600) as f64 * 1e-5
    } else {
        0.0
    };
    let middle = (l as f64 - 1.5) * drift * k as f64;
    g0 + offset + Vector3::new(ramp, ramp + middle, -ramp)
}

/// Counts of what a comparison met.
#[derive(Debug, Default)]
struct Seen {
    failed: usize,
    idle: usize,
    full: usize,
}

/// `steps` steps of four caged runs of `cfg`, in lanes and alone: every result must agree.
/// With `idle`, a step is taken idle whenever it can be (as by runs whose algorithms
/// hold); otherwise never (the rests are then full steps at rest).
fn compare(cfg: &PlantConfig, steps: usize, (reach, drift): (f64, f64), idle: bool) -> Seen {
    let mut rngs: [_; LANES] = std::array::from_fn(|l| rng(40 + l as u64));
    let mut plants: [Plant; LANES] =
        std::array::from_fn(|l| Plant::new(cfg, &mut rngs[l]).unwrap());
    let mut sources = plants.clone();
    // Caged by a first step alone, at the angles the plant starts at.
    let g0: [Vector3<f64>; LANES] = std::array::from_fn(|l| plants[l].truth().gimbal);
    for l in 0..LANES {
        let d = sources[l].draw(&mut rngs[l]);
        plants[l]
            .step_with(&Command::Servo { gimbal: g0[l] }, &d)
            .unwrap();
    }
    let mut alone = plants.clone();
    let mut lanes = ServoLanes::new(plants).expect("the kernel covers this config");
    let mut live = [true; LANES];
    let mut seen = Seen::default();
    let bits = |v: Vector3<f64>| v.map(f64::to_bits);
    for k in 1..steps {
        let draws: [Draws; LANES] = std::array::from_fn(|l| sources[l].draw(&mut rngs[l]));
        let cmds: [Vector3<f64>; LANES] =
            std::array::from_fn(|l| command(&g0[l], (l, k), reach, drift));
        let cmd = columns3(|l| cmds[l]);
        let dead = live.map(|b| !b);
        if idle && lanes.step_idle(&cmd, dead) {
            seen.idle += 1;
            for l in (0..LANES).filter(|&l| live[l]) {
                let t = alone[l].step_idle(&Command::Servo { gimbal: cmds[l] });
                assert_eq!(
                    t.map(f64::to_bits),
                    Some(lanes.time().to_bits()),
                    "step {k} lane {l}"
                );
            }
            continue;
        }
        seen.full += 1;
        let got = lanes.step(&cmd, &DrawLanes::of(&draws));
        let q = *lanes.attitude();
        let stepped = live;
        for l in (0..LANES).filter(|&l| stepped[l]) {
            let c = Command::Servo { gimbal: cmds[l] };
            let want: Result<_> = alone[l].step_with(&c, &draws[l]);
            match want {
                Ok(m) => {
                    assert!(got.ok[l], "step {k} lane {l}: {:?}", lanes.failure(l));
                    let g = lanes.measurement(&got, l, &draws[l]);
                    assert_eq!(g.t.to_bits(), m.t.to_bits(), "step {k} lane {l}");
                    assert_eq!(bits(g.gyro), bits(m.gyro), "step {k} lane {l}");
                    assert_eq!(bits(g.accel), bits(m.accel), "step {k} lane {l}");
                    assert_eq!(bits(g.gimbal()), bits(m.gimbal()), "step {k} lane {l}");
                    assert!(
                        same_bits(&q.lane(l), &alone[l].attitude()),
                        "step {k} lane {l}"
                    );
                }
                Err(e) => {
                    assert!(!got.ok[l], "step {k} lane {l}");
                    assert_eq!(lanes.failure(l).unwrap().to_string(), e.to_string());
                    live[l] = false;
                    seen.failed += 1;
                }
            }
        }
    }
    // Written back, the plants go on alone as the plants that never left.
    let back = lanes.into_plants();
    let go_on = |l: usize, k: usize| Command::Servo {
        gimbal: command(&g0[l], (l, k), reach, drift),
    };
    same_from_here(back, alone, (sources, rngs), live, steps, go_on);
    seen
}

/// 300 more steps of the plants `back` and `alone` (the `live` lanes) under `cmd(l, k)`
/// from step `from`, drawn from `sources` and `rngs`: the same measurements and truths.
fn same_from_here(
    mut back: [Plant; LANES],
    mut alone: [Plant; LANES],
    (mut sources, mut rngs): ([Plant; LANES], [Xoshiro256PlusPlus; LANES]),
    live: [bool; LANES],
    from: usize,
    cmd: impl Fn(usize, usize) -> Command,
) {
    for k in from..from + 300 {
        for l in (0..LANES).filter(|&l| live[l]) {
            let d = sources[l].draw(&mut rngs[l]);
            let c = cmd(l, k);
            let (a, b) = (back[l].step_with(&c, &d), alone[l].step_with(&c, &d));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "step {k} lane {l}");
        }
    }
    for l in (0..LANES).filter(|&l| live[l]) {
        assert_eq!(
            format!("{:?}", back[l].truth()),
            format!("{:?}", alone[l].truth())
        );
    }
}

#[test]
fn lanes_are_the_plants_alone_bit_for_bit() {
    // 2° moves (the servo's rate and acceleration limits), rests and ramps over 32 s;
    // lane 1's NaN command is the one failure, and the common rest idles.
    let seen = compare(&lanes_config(), 3200, (2f64.to_radians(), 0.0), true);
    assert_eq!(seen.failed, 1, "{seen:?}");
    assert!(seen.idle > 100, "{seen:?}");
    let seen = compare(&lanes_config(), 3200, (2f64.to_radians(), 0.0), false);
    assert_eq!((seen.failed, seen.idle), (1, 0), "{seen:?}");
}

#[test]
fn fast_gimbal_steps_take_the_scalar_exponential_and_anchors() {
    // 40° moves at up to 3000 °/s: steps of up to 0.5 rad per gimbal.
    let seen = compare(&fast(), 2400, (40f64.to_radians(), 0.0), true);
    assert_eq!(seen.failed, 1, "{seen:?}");
}

#[test]
fn a_lane_in_gimbal_lock_fails_as_alone() {
    // The base rolled 84°: the middle gimbal starts at −84°, 1° from the 5° lock margin;
    // the lanes drifting one way (2.6° and 0.9° over 30 s) reach it, the others turn away.
    let mut cfg = lanes_config();
    cfg.base.roll_deg = 84.0;
    cfg.initial_misalignment_deg = Default::default();
    let seen = compare(&cfg, 3000, (0.0, 1.5e-5), true);
    assert!(seen.failed >= 2, "{seen:?}");
}

#[test]
fn plants_the_kernel_does_not_cover_are_refused() {
    let caged = |cfg: &PlantConfig, seed: u64| {
        let mut r = rng(seed);
        let mut p = Plant::new(cfg, &mut r).unwrap();
        let gimbal = p.truth().gimbal;
        p.step(&Command::Servo { gimbal }, &mut r).unwrap();
        p
    };
    let build = |cfg: &PlantConfig| ServoLanes::new(std::array::from_fn(|l| caged(cfg, l as u64)));
    assert!(build(&lanes_config()).is_some());
    let mut lsb = lanes_config();
    lsb.gyro.lsb_deg_per_h = 0.01;
    let mut skew = lanes_config();
    skew.accel.misalignment_arcsec.xy = 5.0;
    let mut sway = lanes_config();
    sway.base.sway.random_sigma_deg = [0.01, 0.0, 0.0];
    for cfg in [lsb, skew, sway] {
        assert!(build(&cfg).is_none(), "{cfg:?}");
    }
    // A plant not caged, one stepped once more, one of another servo: not taken.
    let c = lanes_config();
    let fresh = Plant::new(&c, &mut rng(9)).unwrap();
    let mut ahead = caged(&c, 8);
    let gimbal = ahead.truth().gimbal;
    ahead.step(&Command::Servo { gimbal }, &mut rng(8)).unwrap();
    assert!(ServoLanes::new([fresh, caged(&c, 1), caged(&c, 2), caged(&c, 3)]).is_none());
    assert!(ServoLanes::new([ahead, caged(&c, 1), caged(&c, 2), caged(&c, 3)]).is_none());
    let other = caged(&fast(), 4);
    assert!(ServoLanes::new([caged(&c, 0), caged(&c, 1), other, caged(&c, 3)]).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn exp_rotation_vector_lanes_is_exp_rotation_vector_bit_for_bit(
        raw in prop::array::uniform4(prop::array::uniform3(-1.0..1.0f64)),
        scale in prop::array::uniform4(prop::sample::select(vec![0.0, 1e-4, 1e-3, 0.1, 1.0])),
    ) {
        // Each lane in the short series, the long one or beyond (sin_cos).
        let r: [Vector3<f64>; 4] = std::array::from_fn(|l| Vector3::from(raw[l]) * scale[l]);
        let got = exp_rotation_vector_lanes(&columns3(|l| r[l]), M4::NONE);
        for (l, r) in r.iter().enumerate() {
            prop_assert!(same_bits(&got.lane(l), &exp_rotation_vector(r)), "lane {}", l);
        }
        // A skipped lane does not send the others to the scalar function.
        let mut wild = columns3(|l| r[l]);
        wild[0] = F4::from_fn(|l| if l == 3 { f64::NAN } else { wild[0].0[l] });
        let got = exp_rotation_vector_lanes(&wild, M4::of([false, false, false, true]));
        for l in 0..3 {
            prop_assert!(same_bits(&got.lane(l), &exp_rotation_vector(&lane3(&wild, l))));
        }
    }
}
