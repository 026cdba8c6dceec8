//! The error sources of a budget ([`SOURCES`]) and the budget itself ([`budget`]).
//!
//! A budget's points are the scenario with every source (`all`), with none (`none`: what
//! is left is the deterministic transient), and with each source that the scenario has
//! alone; a source is off at [`OFF`] of its level, so every point draws the same numbers. A source's contribution to a channel is the RMS over runs of its final error less
//! the `none` point's (the same for every run), its share the square of that over the sum
//! of the squares, and their root-sum-square is set beside the `all` point's RMS (less
//! `none` too): in a linear regime, with independent sources, the two agree to the sampling
//! error.

use super::result::BudgetRow;
use crate::{CHANNELS, RunRecord, Scenario};
use gyroalign_platform::sensor::{AccelGaussMarkov, GyroGaussMarkov, NonOrthogonality};

/// One error source: its name, how to copy it from one scenario to another and to turn it
/// off (the noise case is the scenario's only one, index 0).
pub struct Source {
    /// As in the tables, e.g. `gyro.arw`.
    pub name: &'static str,
    copy: fn(&Scenario, &mut Scenario),
    clear: fn(&mut Scenario),
    active: fn(&Scenario) -> bool,
}

/// Whether `v` is its type's zero (no such error).
fn is_zero<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// What a source that is off is scaled by: not removed, so that it still draws its random
/// numbers (a silent source draws none, which would shift every later draw of the run):
/// every point then sees the same numbers for the same source (exact common random
/// numbers), and a source off contributes 10⁻⁹ of itself.
pub const OFF: f64 = 1e-9;

/// An error level that can be scaled.
trait Level {
    fn times(&self, k: f64) -> Self;
}

impl Level for f64 {
    fn times(&self, k: f64) -> Self {
        self * k
    }
}

impl Level for [f64; 3] {
    fn times(&self, k: f64) -> Self {
        self.map(|v| v * k)
    }
}

impl Level for NonOrthogonality {
    fn times(&self, k: f64) -> Self {
        self.scaled(k)
    }
}

impl Level for Vec<GyroGaussMarkov> {
    fn times(&self, k: f64) -> Self {
        self.iter()
            .map(|g| GyroGaussMarkov {
                sigma_deg_per_h: g.sigma_deg_per_h * k,
                ..*g
            })
            .collect()
    }
}

impl Level for Vec<AccelGaussMarkov> {
    fn times(&self, k: f64) -> Self {
        self.iter()
            .map(|g| AccelGaussMarkov {
                sigma_ug: g.sigma_ug * k,
                ..*g
            })
            .collect()
    }
}

macro_rules! source {
    ($name:literal, |$s:ident| $field:expr) => {
        Source {
            name: $name,
            copy: |from, to| {
                let v = {
                    let $s = from;
                    $field.clone()
                };
                let $s = to;
                $field = v;
            },
            clear: |$s| $field = $field.times(OFF),
            active: |$s| !is_zero(&$field),
        }
    };
}

/// Every error source a scenario can have: each noise term of each sensor (of the noise
/// case), the sensors' fixed and turn-on biases, scale factors and their spread,
/// misalignments, output quantization, the angle sensors, the base's sway.
pub const SOURCES: [Source; 32] = [
    source!("gyro.angle_quantization", |s| s.noise_cases[0]
        .gyro
        .angle_quantization_arcsec),
    source!("gyro.arw", |s| s.noise_cases[0].gyro.arw_deg_per_sqrt_h),
    source!("gyro.bias_instability", |s| s.noise_cases[0]
        .gyro
        .bias_instability_deg_per_h),
    source!("gyro.rrw", |s| s.noise_cases[0]
        .gyro
        .rrw_deg_per_h_per_sqrt_h),
    source!("gyro.rate_ramp", |s| s.noise_cases[0]
        .gyro
        .rate_ramp_deg_per_h2),
    source!("gyro.flicker_angle", |s| s.noise_cases[0]
        .gyro
        .flicker_angle_deg_per_h_per_hz),
    source!("gyro.gauss_markov", |s| s.noise_cases[0].gyro.gauss_markov),
    source!("gyro.bias", |s| s.plant.gyro.bias_deg_per_h),
    source!("gyro.turn_on_bias", |s| s
        .plant
        .gyro
        .turn_on_bias_sigma_deg_per_h),
    source!("gyro.scale_factor", |s| s.plant.gyro.scale_factor_ppm),
    source!("gyro.scale_factor_sigma", |s| s
        .plant
        .gyro
        .scale_factor_sigma_ppm),
    source!("gyro.misalignment", |s| s.plant.gyro.misalignment_arcsec),
    source!("gyro.lsb", |s| s.plant.gyro.lsb_deg_per_h),
    source!("accel.velocity_quantization", |s| s.noise_cases[0]
        .accel
        .velocity_quantization_m_per_s),
    source!("accel.vrw", |s| s.noise_cases[0]
        .accel
        .vrw_m_per_s_per_sqrt_h),
    source!("accel.bias_instability", |s| s.noise_cases[0]
        .accel
        .bias_instability_ug),
    source!("accel.random_walk", |s| s.noise_cases[0]
        .accel
        .accel_random_walk_ug_per_sqrt_h),
    source!("accel.ramp", |s| s.noise_cases[0].accel.ramp_ug_per_h),
    source!("accel.flicker_velocity", |s| s.noise_cases[0]
        .accel
        .flicker_velocity_ug_per_hz),
    source!("accel.gauss_markov", |s| s.noise_cases[0]
        .accel
        .gauss_markov),
    source!("accel.bias", |s| s.plant.accel.bias_ug),
    source!("accel.turn_on_bias", |s| s
        .plant
        .accel
        .turn_on_bias_sigma_ug),
    source!("accel.scale_factor", |s| s.plant.accel.scale_factor_ppm),
    source!("accel.scale_factor_sigma", |s| s
        .plant
        .accel
        .scale_factor_sigma_ppm),
    source!("accel.misalignment", |s| s.plant.accel.misalignment_arcsec),
    source!("accel.lsb", |s| s.plant.accel.lsb_ug),
    source!("angle_sensor.bias", |s| s
        .plant
        .gimbal
        .angle_sensor
        .bias_arcsec),
    source!("angle_sensor.noise", |s| s
        .plant
        .gimbal
        .angle_sensor
        .noise_arcsec),
    source!("angle_sensor.lsb", |s| s
        .plant
        .gimbal
        .angle_sensor
        .lsb_arcsec),
    source!("sway.sinusoidal", |s| s.plant.base.sway.amplitude_deg),
    source!("sway.random", |s| s.plant.base.sway.random_sigma_deg),
    source!("stabilization_lag", |s| s.plant.stabilization_lag_s),
];

/// The points of a budget of `base` (one noise case, index 0): `all`, `none`, then each
/// source `base` has, alone — names and scenarios.
pub fn points(base: &Scenario) -> Vec<(String, Scenario)> {
    let mut none = base.clone();
    for s in &SOURCES {
        (s.clear)(&mut none);
    }
    let mut out = vec![
        ("all".to_string(), base.clone()),
        ("none".to_string(), none.clone()),
    ];
    for s in SOURCES.iter().filter(|s| (s.active)(base)) {
        let mut alone = none.clone();
        (s.copy)(base, &mut alone);
        out.push((s.name.to_string(), alone));
    }
    out
}

/// Final errors per run of one group and channel (`None`: the run failed).
fn finals(recs: &[&RunRecord], ch: usize) -> Vec<Option<f64>> {
    recs.iter()
        .map(|r| r.metrics.map(|m| m.channels[ch].final_error))
        .collect()
}

/// RMS over runs of `e − e0`, over the runs where both are known; with their count.
fn rms_less(e: &[Option<f64>], e0: &[Option<f64>]) -> (f64, usize) {
    let d: Vec<f64> = e
        .iter()
        .zip(e0)
        .filter_map(|(a, b)| Some(a.as_ref()? - b.as_ref()?))
        .collect();
    let n = d.len();
    (
        (d.iter().map(|x| x * x).sum::<f64>() / n.max(1) as f64).sqrt(),
        n,
    )
}

/// The budget rows (per algorithm and channel) from the records of each point of
/// [`points`], in that order; `labels` the algorithms.
pub fn budget(
    names: &[String],
    records: &[Vec<RunRecord>],
    labels: &[String],
    case: &str,
) -> Vec<BudgetRow> {
    let mut rows = Vec::new();
    for (a, label) in labels.iter().enumerate() {
        let of = |p: usize| -> Vec<&RunRecord> {
            records[p].iter().filter(|r| r.algorithm == a).collect()
        };
        for (ch, channel) in CHANNELS.iter().enumerate() {
            let none = finals(&of(1), ch);
            let deterministic = none.iter().flatten().next().copied();
            let (all_rms, runs) = rms_less(&finals(&of(0), ch), &none);
            let mut parts: Vec<(String, f64)> = (2..names.len())
                .map(|p| (names[p].clone(), rms_less(&finals(&of(p), ch), &none).0))
                .collect();
            let sum2: f64 = parts.iter().map(|(_, r)| r * r).sum();
            parts.sort_by(|x, y| y.1.total_cmp(&x.1).then_with(|| x.0.cmp(&y.0)));
            let rss = sum2.sqrt();
            rows.push(BudgetRow {
                case: case.to_string(),
                algorithm: label.clone(),
                channel: channel.to_string(),
                runs,
                all_rms,
                rss,
                rss_over_all: (all_rms > 0.0).then(|| rss / all_rms),
                deterministic,
                parts: parts
                    .into_iter()
                    .map(|(source, rms)| super::result::BudgetPart {
                        source,
                        rms,
                        share: if sum2 > 0.0 { rms * rms / sum2 } else { 0.0 },
                    })
                    .collect(),
            });
        }
    }
    rows
}
