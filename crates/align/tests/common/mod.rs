//! Shared helpers of the integration tests.
#![allow(dead_code)]

use gyroalign_align::{Algorithm, AlgorithmConfig, Datasheet, Site};
use gyroalign_align::{RunOutcome, Trace, run};
use gyroalign_platform::{Plant, PlantConfig};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The paper's run length at 100 Hz.
pub const STEPS_600S: usize = 60_000;

/// One run of `alg` on a plant built from `pc` with seed `seed`.
pub fn run_once(
    pc: &PlantConfig,
    alg: &mut dyn Algorithm,
    steps: usize,
    seed: u64,
    trace: Option<&mut Trace>,
) -> RunOutcome {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut plant = Plant::new(pc, &mut rng).unwrap();
    run(&mut plant, alg, steps, 3.0, &mut rng, trace).unwrap()
}

/// One run of the algorithm `cfg` builds.
pub fn run_config(pc: &PlantConfig, cfg: &AlgorithmConfig, steps: usize, seed: u64) -> RunOutcome {
    let sheet = Datasheet::of(pc, steps as f64 * pc.dt_s);
    let mut alg = cfg.build(&Site::from_plant(pc), &sheet).unwrap();
    run_once(pc, alg.as_mut(), steps, seed, None)
}

/// Sample standard deviation.
pub fn std(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// The summary of 300 runs of the default job's Kalman filters alone (`kalman`,
/// `carousel`) on the preset `base` with the TOML lines `extra`.
pub fn kalman_rows(base: &str, extra: &str) -> gyroalign_align::Summary {
    let text = format!("extends = \"{base}\"\nruns = 300\n{extra}");
    let mut s = gyroalign_align::Scenario::from_toml(&text).unwrap();
    s.algorithms
        .retain(|a| ["kalman", "carousel"].contains(&a.label()));
    assert_eq!(s.algorithms.len(), 2, "the default job has both rows");
    let c = gyroalign_align::Campaign::new(s).unwrap();
    gyroalign_align::summarize(&c, &c.run_all())
}
