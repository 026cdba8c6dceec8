//! Contract: four plants stepped in lockstep (`PlantLanes`) give, lane by lane and bit for
//! bit, the measurements, failures and final states of the same plants stepped alone
//! under the same stabilized commands — a rotation too large for the short series, a
//! non-finite command and gimbal lock included; configs the kernel does not cover are
//! refused; `rotation_vector_lanes` is `rotation_vector` lane by lane, bit for bit.

mod common;

use common::{lanes_config, rng};
use gyroalign_platform::frames::{rotation_vector, rotation_vector_lanes, same_bits};
use gyroalign_platform::lanes::{Q4, columns3, lane3};
use gyroalign_platform::{
    Command, DrawLanes, Draws, LANES, Plant, PlantConfig, PlantLanes, Result,
};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use rand::RngExt;

/// Lane `l`'s torquing rate at step `k`: a different rate per lane and step, a turn too
/// fast for the short series now and then, one non-finite rate on lane 1, and a steady
/// turn of `(l − 1.5) drift` about x and y [rad/s].
fn rate(
    cfg: &PlantConfig,
    (l, k): (usize, usize),
    r: &mut impl RngExt,
    drift: f64,
) -> Vector3<f64> {
    if l == 1 && k == 500 {
        return Vector3::new(0.0, f64::NAN, 0.0);
    }
    let scale = if k % 97 == 13 { 0.2 } else { 1e-3 };
    let jitter = Vector3::from_fn(|_, _| scale * (r.random::<f64>() - 0.5));
    let turn = (l as f64 - 1.5) * drift;
    cfg.site.earth_rate_n() + jitter + Vector3::new(turn, turn, 0.0)
}

/// `steps` steps of four runs of `cfg`, in lanes and alone: every result must agree.
/// Returns how many lanes failed (the same in both).
fn compare(cfg: &PlantConfig, steps: usize, drift: f64) -> usize {
    let mut rngs: [_; LANES] = std::array::from_fn(|l| rng(40 + l as u64));
    let plants: [Plant; LANES] = std::array::from_fn(|l| Plant::new(cfg, &mut rngs[l]).unwrap());
    let mut alone = plants.clone();
    let mut lanes = PlantLanes::new(plants).expect("the kernel covers this config");
    let mut sources = alone.clone();
    let mut commands = rng(7);
    let mut live = [true; LANES];
    let bits = |v: Vector3<f64>| v.map(f64::to_bits);
    for k in 0..steps {
        let draws: [Draws; LANES] = std::array::from_fn(|l| sources[l].draw(&mut rngs[l]));
        let rates: [Vector3<f64>; LANES] =
            std::array::from_fn(|l| rate(cfg, (l, k), &mut commands, drift));
        let got = lanes.step(&columns3(|l| rates[l]), &DrawLanes::of(&draws));
        let q = *lanes.attitude();
        let stepped = live;
        for l in (0..LANES).filter(|&l| stepped[l]) {
            let cmd = Command::Stabilized { rate: rates[l] };
            let want: Result<_> = alone[l].step_with(&cmd, &draws[l]);
            match want {
                Ok(m) => {
                    assert!(got.ok[l], "step {k} lane {l}: {:?}", lanes.failure(l));
                    // The measurement a scalar algorithm reads, gimbal readings included
                    // (its outputs are the step's, `got.accel` and `got.gyro`).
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
                }
            }
        }
    }
    for (l, (got, want)) in lanes.into_plants().iter().zip(&alone).enumerate() {
        if live[l] {
            assert_eq!(format!("{:?}", got.truth()), format!("{:?}", want.truth()));
        }
    }
    live.iter().filter(|&&b| !b).count()
}

#[test]
fn lanes_are_the_plants_alone_bit_for_bit() {
    // Lane 1's NaN rate is the one failure.
    assert_eq!(compare(&lanes_config(), 1200, 0.0), 1);
}

#[test]
fn a_lane_in_gimbal_lock_fails_as_alone() {
    // The base rolled 84.5°: the platform's middle gimbal starts at −84.5°, 0.5° from the
    // 5° lock margin; the lanes turning one way (at 0.9° and 0.3°/s) reach it within the
    // 12 s while the others turn away.
    let mut cfg = lanes_config();
    cfg.base.roll_deg = 84.5;
    cfg.initial_misalignment_deg = Default::default();
    assert!(compare(&cfg, 1200, 0.01) >= 2);
}

#[test]
fn configs_the_kernel_does_not_cover_are_refused() {
    let build = |cfg: &PlantConfig| {
        let plants: [Plant; LANES] =
            std::array::from_fn(|l| Plant::new(cfg, &mut rng(l as u64)).unwrap());
        PlantLanes::new(plants)
    };
    assert!(build(&lanes_config()).is_some());
    let mut lag = lanes_config();
    lag.stabilization_lag_s = 0.05;
    let mut lsb = lanes_config();
    lsb.accel.lsb_ug = 1.0;
    let mut skew = lanes_config();
    skew.gyro.misalignment_arcsec.xy = 5.0;
    let mut sway = lanes_config();
    sway.base.sway.random_sigma_deg = [0.01, 0.0, 0.0];
    for cfg in [lag, lsb, skew, sway] {
        assert!(build(&cfg).is_none(), "{cfg:?}");
    }
    // Plants that have been stepped (or caged) are not taken either.
    let mut r = rng(1);
    let mut caged = Plant::new(&lanes_config(), &mut r).unwrap();
    let gimbal = caged.truth().gimbal;
    caged.step(&Command::Servo { gimbal }, &mut r).unwrap();
    let fresh = Plant::new(&lanes_config(), &mut r).unwrap();
    assert!(PlantLanes::new([caged, fresh.clone(), fresh.clone(), fresh]).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn rotation_vector_lanes_is_rotation_vector_bit_for_bit(
        raw in prop::array::uniform4(prop::array::uniform4(-1.0..1.0f64)),
        small in prop::array::uniform4(any::<bool>()),
    ) {
        // Small rotations (the series, either sign of w) and any (the atan2 branch).
        let q: [UnitQuaternion<f64>; 4] = std::array::from_fn(|l| {
            let [w, x, y, z] = raw[l];
            let k = if small[l] { 1e-3 } else { 1.0 };
            let w = if small[l] { w.signum() } else { w };
            UnitQuaternion::from_quaternion(Quaternion::new(w, k * x, k * y, k * z))
        });
        let got = rotation_vector_lanes(&Q4::gather(q.each_ref()));
        for (l, q) in q.iter().enumerate() {
            let want = rotation_vector(q);
            prop_assert_eq!(lane3(&got, l).map(f64::to_bits), want.map(f64::to_bits));
        }
    }
}
