//! Contract: skipping the steps of an algorithm that holds its command while its plant is
//! quiet (`Algorithm::holds`, `Plant::step_idle`) changes no outcome: the caged algorithms
//! give, run by run and bit for bit, what they give when they never say they hold.

use gyroalign_align::{
    Algorithm, AlgorithmConfig, AnalyticConfig, BoxedAlgorithm, Command, Datasheet, Marker,
    Measurement, Site, run,
};
use gyroalign_platform::{Plant, PlantConfig};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The algorithm, never holding: every step taken in full.
#[derive(Clone)]
struct NeverHolds(BoxedAlgorithm);

impl Algorithm for NeverHolds {
    fn stages(&self) -> &'static [&'static str] {
        self.0.stages()
    }
    fn start(&mut self) -> Command {
        self.0.start()
    }
    fn step(&mut self, m: &Measurement) -> Command {
        self.0.step(m)
    }
    fn marker(&self) -> Marker {
        self.0.marker()
    }
    fn aligned_at(&self) -> Option<f64> {
        self.0.aligned_at()
    }
    fn reference_azimuth(&self) -> f64 {
        self.0.reference_azimuth()
    }
    fn reported_sigma(&self) -> Option<Vector3<f64>> {
        self.0.reported_sigma()
    }
}

fn white() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
    cfg.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
    cfg.gimbal.angle_sensor.noise_arcsec = 1.0;
    cfg
}

/// Eight runs of 150 s of `alg` on `cfg`, both ways; returns how many ended
/// holding.
fn compare(cfg: &PlantConfig, alg: &AlgorithmConfig) -> usize {
    let sheet = Datasheet::of(cfg, 150.0);
    let alg = alg.build(&Site::from_plant(cfg), &sheet).unwrap();
    let mut held = 0;
    for r in 0..8 {
        let outcome = |a: &mut dyn Algorithm| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(100 + r);
            let mut plant = Plant::new(cfg, &mut rng).unwrap();
            format!(
                "{:?}",
                run(&mut plant, a, 15_000, 3.0, &mut rng, None).unwrap()
            )
        };
        let mut holding = alg.clone();
        let mut never = NeverHolds(alg.clone());
        assert_eq!(outcome(holding.as_mut()), outcome(&mut never), "run {r}");
        held += usize::from(holding.holds());
    }
    held
}

#[test]
fn the_optimization_holding_or_not_gives_the_same_runs() {
    let alg = &AlgorithmConfig::defaults()[1];
    // Aligned by eq. 19 in ~45–65 s without noise: every run holds for the last ~90 s.
    assert_eq!(compare(&PlantConfig::default(), alg), 8);
    // With noise eq. 19 is met later or not at all (one of these eight runs holds).
    assert_eq!(compare(&white(), alg), 1);
}

#[test]
fn the_analytic_algorithm_holding_or_not_gives_the_same_runs() {
    // Without tracking it holds once aligned (~60 s); tracking, it never holds.
    let alg = AlgorithmConfig::Analytic(AnalyticConfig {
        track: false,
        ..AnalyticConfig::default()
    });
    assert_eq!(compare(&PlantConfig::default(), &alg), 8);
    assert_eq!(compare(&white(), &alg), 8);
    assert_eq!(compare(&white(), &AlgorithmConfig::defaults()[2]), 0);
}
