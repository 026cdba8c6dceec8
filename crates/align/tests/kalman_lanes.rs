//! Contract: four Kalman filters stepped in columns (`KalmanLanes`) are each lane's filter
//! stepped alone, bit for bit — commands, and the filter handed back (estimate, covariance,
//! update count) — through the interval ends, the restart and the turns of the carousel
//! and the two-position schedule; a lane left out (a failed run, its inputs NaN from then
//! on) changes no other lane; filters that differ in what the lanes share are refused.

use gyroalign_align::algorithms::kalman::KalmanLanes;
use gyroalign_align::{Algorithm, Command, Datasheet, Kalman, KalmanConfig, Site};
use gyroalign_platform::lanes::{F4, lane3};
use gyroalign_platform::{LANES, Plant, PlantConfig};
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

fn rate(c: Command) -> Vector3<f64> {
    match c {
        Command::Stabilized { rate } => rate,
        Command::Servo { .. } => panic!("the Kalman filter commands rates"),
    }
}

fn bits(v: &Vector3<f64>) -> [u64; 3] {
    [v.x, v.y, v.z].map(f64::to_bits)
}

/// Four noisy runs of `cfg` for `steps` steps, each on its own plant and driven by its own
/// filter alone, beside the four filters in columns fed the same accelerometer outputs;
/// lane 2 fails at step `fail_at` (from then on its inputs are NaN and it is not live).
fn compare(cfg: &KalmanConfig, steps: usize, fail_at: usize) {
    let mut pc = PlantConfig::default();
    pc.gyro.noise.arw_deg_per_sqrt_h = 0.01;
    pc.accel.noise.vrw_m_per_s_per_sqrt_h = 0.01;
    pc.gyro.turn_on_bias_sigma_deg_per_h = 0.01;
    pc.accel.turn_on_bias_sigma_ug = 50.0;
    let (site, sheet) = (Site::from_plant(&pc), Datasheet::of(&pc, 600.0));
    let mut rngs: [_; LANES] = std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(l as u64));
    let mut plants: [Plant; LANES] =
        std::array::from_fn(|l| Plant::new(&pc, &mut rngs[l]).unwrap());
    let mut alone: [Kalman; LANES] =
        std::array::from_fn(|_| Kalman::new(&site, cfg, &sheet).unwrap());
    let mut cmd: [Vector3<f64>; LANES] = std::array::from_fn(|l| rate(alone[l].start()));
    let mut lanes = KalmanLanes::new(alone.each_ref()).expect("four filters of one config");
    let mut live = [true; LANES];
    for k in 0..steps {
        live[2] = k < fail_at;
        let mut accel = [F4::splat(f64::NAN); 3];
        let mut t = 0.0;
        for l in (0..LANES).filter(|&l| live[l]) {
            let m = plants[l]
                .step(&Command::Stabilized { rate: cmd[l] }, &mut rngs[l])
                .unwrap();
            for (c, a) in accel.iter_mut().zip(m.accel.iter()) {
                c.0[l] = *a;
            }
            t = m.t;
            assert_eq!(
                alone[l].reference_azimuth().to_bits(),
                lanes.reference_azimuth().to_bits(),
                "step {k}"
            );
            cmd[l] = rate(alone[l].step(&m));
        }
        // The reference rotation as the runner forms it for its error metric, handed over
        // on even steps; on odd ones the filter forms its own.
        let a = lanes.reference_azimuth();
        let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -a);
        let got = lanes.step(t, &accel, live, (k % 2 == 0).then_some((a, r)));
        for l in (0..LANES).filter(|&l| live[l]) {
            assert_eq!(bits(&lane3(&got, l)), bits(&cmd[l]), "step {k}, lane {l}");
        }
    }
    for l in (0..LANES).filter(|&l| live[l]) {
        let back = lanes.lane(l);
        let want = &alone[l];
        assert_eq!(bits(&back.estimate()), bits(&want.estimate()), "lane {l}");
        assert_eq!(
            bits(&back.estimation_sigma()),
            bits(&want.estimation_sigma())
        );
        assert_eq!(
            bits(&back.gyro_bias_estimate()),
            bits(&want.gyro_bias_estimate())
        );
        assert_eq!(back.marker(), want.marker());
        assert_eq!(
            back.reported_sigma().map(|s| bits(&s)),
            want.reported_sigma().map(|s| bits(&s))
        );
    }
}

#[test]
fn the_carousel_in_columns_is_each_filter_alone() {
    // 40 s at 100 Hz: 40 interval ends, the restart at 30 s, the reference turning
    // every step; lane 2 fails at 12.5 s, between two interval ends.
    let cfg = KalmanConfig {
        carousel_rate_deg_per_s: 6.0,
        ..KalmanConfig::default()
    };
    compare(&cfg, 4000, 1250);
}

#[test]
fn the_two_position_filter_in_columns_is_each_filter_alone() {
    // Turned at 20 s by 10 deg/s: through the 18 s turn (its intervals propagated in
    // pieces) and 4 s beyond, at π; lane 2 fails just before the turn.
    let cfg = KalmanConfig {
        two_position: true,
        turn_at_s: 20.0,
        restart_at_s: 10.0,
        ..KalmanConfig::default()
    };
    compare(&cfg, 4200, 1999);
}

#[test]
fn filters_that_differ_do_not_go_in_columns() {
    // Columns share one covariance and one schedule: four filters must agree on config,
    // site, noise model, prior, covariance and schedule.
    let pc = PlantConfig::default();
    let site = Site::from_plant(&pc);
    let sheet = Datasheet::of(&pc, 600.0);
    let cfg = KalmanConfig::default();
    let a = Kalman::new(&site, &cfg, &sheet).unwrap();
    let same = |b: &Kalman| KalmanLanes::new([&a, &a, b, &a]).is_some();
    assert!(same(&a.clone()));
    let slower = KalmanConfig {
        correction_time_s: 20.0,
        ..cfg
    };
    assert!(!same(&Kalman::new(&site, &slower, &sheet).unwrap()));
    let mut noisy = pc.clone();
    noisy.gyro.noise.arw_deg_per_sqrt_h = 0.01;
    let told = Datasheet::of(&noisy, 600.0);
    assert!(!same(&Kalman::new(&site, &cfg, &told).unwrap()));
    let mut stepped = a.clone();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut plant = Plant::new(&pc, &mut rng).unwrap();
    let cmd = stepped.start();
    stepped.step(&plant.step(&cmd, &mut rng).unwrap());
    assert!(!same(&stepped));
}
