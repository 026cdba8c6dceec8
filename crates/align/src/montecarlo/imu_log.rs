//! From a static log of a user's own IMU to the scenario's noise description: Allan
//! deviation of each axis, the five-term IEEE fit of `gyroalign_noise::identify`, and the
//! triad's noise config — read as a stream, in memory independent of the log's length.
//!
//! **The log.** CSV from any [`Read`], one row per sample: `#` comments, blank lines and
//! header lines (before the first row, any line whose first field is not a number) are
//! skipped; the delimiter (`,`, `;`, else spaces/tabs) is that of the first row; either
//! `t, gx, gy, gz, ax, ay, az` (time in [`TimeUnit`]s, its steps uniform to 1 % of their
//! mean) or the six sensor columns and the rate given. Gyro and accelerometer units are
//! given ([`GyroUnit`], [`AccelUnit`]) and checked against the static means (|f| ≈ g,
//! |ω| ≈ Ω). A static log holds the Earth rate and gravity, constants the Allan deviation
//! ignores; the platform must not have moved. Each axis' Allan deviation is the one-pass
//! [`StreamingAllan`] (state O(log N)), fitted by `identify::from_stream`.
//!
//! **One model per triad.** The simulation gives the three axes of a triad one noise
//! model: each coefficient is the quadratic mean `√(mean c²)` of the axes' (the model whose
//! Allan variance is the axes' mean), its σ propagated through `c²` ([`TriadFit`]); a term
//! whose value is within 2σ of zero is dropped (0 in the config, listed in the report).
//! Every rule and its reason: docs/allan.md, "The IMU-log reader".

use crate::error::{AlignError, Result};
use gyroalign_noise::allan::StreamingAllan;
use gyroalign_noise::identify::{Estimate, Fit, from_stream};
use gyroalign_noise::{NoiseError, NoiseModel};
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use gyroalign_platform::units as u;
use serde::{Deserialize, Serialize};
use std::io::Read;

mod rows;

use rows::{MAX_COLUMNS, Rows};

/// Unit of the gyro columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum GyroUnit {
    /// rad/s.
    #[default]
    RadPerS,
    /// °/s.
    DegPerS,
    /// °/h.
    DegPerH,
}

/// Unit of the accelerometer columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum AccelUnit {
    /// m/s².
    #[default]
    MPerS2,
    /// g (9.80665 m/s²).
    G,
}

/// Unit of the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Seconds.
    #[default]
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnit {
    const ALL: [(TimeUnit, &'static str, f64); 4] = [
        (TimeUnit::S, "s", 1.0),
        (TimeUnit::Ms, "ms", 1e-3),
        (TimeUnit::Us, "us", 1e-6),
        (TimeUnit::Ns, "ns", 1e-9),
    ];

    fn si(self) -> f64 {
        Self::ALL
            .iter()
            .find(|(u, _, _)| *u == self)
            .map_or(1.0, |x| x.2)
    }
}

impl std::str::FromStr for TimeUnit {
    type Err = AlignError;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| *n == s)
            .map(|x| x.0)
            .ok_or_else(|| AlignError::invalid("time_unit", s, "must be s, ms, us or ns"))
    }
}

/// How to read a log: its sample rate when it has no time column, the time column's unit,
/// the gyro and accelerometer columns' units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogUnits {
    /// Sample rate \[Hz\] of a log without a time column (with one: `None`, or the same).
    pub rate_hz: Option<f64>,
    /// Unit of the time column.
    pub time: TimeUnit,
    /// Unit of the gyro columns.
    pub gyro: GyroUnit,
    /// Unit of the accelerometer columns.
    pub accel: AccelUnit,
}

/// Sample rates a log may have \[Hz\]: outside them the time unit is surely wrong.
pub const LOG_RATES_HZ: (f64, f64) = (0.1, 1e5);

impl std::str::FromStr for GyroUnit {
    type Err = AlignError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "rad/s" => Ok(GyroUnit::RadPerS),
            "deg/s" => Ok(GyroUnit::DegPerS),
            "deg/h" => Ok(GyroUnit::DegPerH),
            _ => Err(AlignError::invalid(
                "gyro_unit",
                s,
                "must be rad/s, deg/s or deg/h",
            )),
        }
    }
}

impl std::str::FromStr for AccelUnit {
    type Err = AlignError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "m/s2" => Ok(AccelUnit::MPerS2),
            "g" => Ok(AccelUnit::G),
            _ => Err(AlignError::invalid("accel_unit", s, "must be m/s2 or g")),
        }
    }
}

impl GyroUnit {
    fn si(self) -> f64 {
        match self {
            GyroUnit::RadPerS => 1.0,
            GyroUnit::DegPerS => std::f64::consts::PI / 180.0,
            GyroUnit::DegPerH => gyroalign_platform::units::DEG_PER_H,
        }
    }
}

impl AccelUnit {
    fn si(self) -> f64 {
        match self {
            AccelUnit::MPerS2 => 1.0,
            AccelUnit::G => gyroalign_platform::units::STANDARD_GRAVITY,
        }
    }
}

/// One IEEE coefficient of a triad, SI, with the unit it is shown in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficient {
    /// Its symbol: `Q`, `N`, `B`, `K` or `R` (IEEE Std 952).
    pub symbol: &'static str,
    /// The triad's value and 1-σ uncertainty, SI (the [`NoiseModel`] field's unit).
    pub estimate: Estimate,
    /// The unit it is shown in (that of the scenario's config key).
    pub unit: &'static str,
    /// The SI value of one `unit`.
    pub unit_si: f64,
    /// Whether it is within 2σ of zero (`value < 2σ`), and so 0 in the triad's config.
    pub dropped: bool,
}

impl Coefficient {
    /// The value in [`unit`](Self::unit)s.
    pub fn value(&self) -> f64 {
        self.estimate.value / self.unit_si
    }

    /// The 1-σ uncertainty in [`unit`](Self::unit)s.
    pub fn sigma(&self) -> f64 {
        self.estimate.sigma / self.unit_si
    }
}

impl std::fmt::Display for Coefficient {
    /// `B = 1.20e-4 ± 3.0e-4 °/h`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {:.2e} ± {:.1e} {}",
            self.symbol,
            self.value(),
            self.sigma(),
            self.unit
        )
    }
}

/// The five coefficients of one triad, combined from its three axes' fits.
///
/// **Value:** `c = √(mean_i c_i²)`. **σ:** the fit estimates `c²` linearly, so the axes'
/// uncertainties are combined there, as independent: `σ(c_i²) = 2 c_i σ_i` for a fitted
/// coefficient and `σ_i²` for one pinned at zero (whose `σ_i` is the 1-σ bound `√σ(c_i²)`,
/// see `identify::fit`); `σ(c²) = √(Σ σ(c_i²)²)/3`; back to `c` as `fit` does:
/// `σ = σ(c²)/(2c)` if `c > 0`, else the bound `√σ(c²)`; then scaled for the correlation
/// of neighbouring taus, which `fit`'s σ ignore (3× for Q, 2× for N, B, K, 1× for R: the
/// inflation measured in `gyroalign_noise::identify`'s tests).
#[derive(Debug, Clone, PartialEq)]
pub struct TriadFit {
    /// `"gyro"` or `"accel"`.
    pub triad: &'static str,
    /// Q, N, B, K, R.
    pub coefficients: [Coefficient; 5],
}

impl TriadFit {
    /// The coefficients dropped (within 2σ of zero).
    pub fn dropped(&self) -> impl Iterator<Item = &Coefficient> {
        self.coefficients.iter().filter(|c| c.dropped)
    }

    /// The triad's noise model: the five coefficients, the dropped ones at 0.
    pub fn model(&self) -> NoiseModel {
        let v = self
            .coefficients
            .map(|c| if c.dropped { 0.0 } else { c.estimate.value });
        NoiseModel {
            quantization: v[0],
            random_walk: v[1],
            bias_instability: v[2],
            rate_random_walk: v[3],
            rate_ramp: v[4],
            ..NoiseModel::none()
        }
    }

    /// Combines three axes' fits (type docs).
    fn combine(
        triad: &'static str,
        fits: &[Fit],
        units: [(&'static str, &'static str, f64); 5],
    ) -> Self {
        let coefficients = std::array::from_fn(|j| {
            let est = |f: &Fit| [f.q, f.n, f.b, f.k, f.r][j];
            let c2 = fits.iter().map(|f| est(f).value.powi(2)).sum::<f64>() / 3.0;
            let var_c2 = fits
                .iter()
                .map(|f| {
                    let e = est(f);
                    let s = if e.value > 0.0 {
                        2.0 * e.value * e.sigma
                    } else {
                        e.sigma * e.sigma
                    };
                    s * s
                })
                .sum::<f64>()
                / 9.0;
            let value = c2.sqrt();
            let sigma = TAU_CORRELATION[j]
                * if value > 0.0 {
                    var_c2.sqrt() / (2.0 * value)
                } else {
                    var_c2.sqrt().sqrt()
                };
            let (symbol, unit, unit_si) = units[j];
            Coefficient {
                symbol,
                estimate: Estimate { value, sigma },
                unit,
                unit_si,
                // A NaN or infinite σ: not significant either.
                dropped: value.is_nan() || sigma.is_nan() || value < 2.0 * sigma,
            }
        });
        TriadFit {
            triad,
            coefficients,
        }
    }
}

/// How much the fit's σ understate the scatter of Q, N, B, K, R: it treats the octave
/// taus as independent, but neighbouring overlapping-ADEV values share data; measured in
/// `gyroalign_noise::identify`'s tests (its `fit` docs): up to 2× for N, B and K, about
/// 3× for Q; R's σ is pessimistic already (1×). The triads' σ are scaled by these, so that
/// "± σ" and the 2σ drop rule mean what they say.
const TAU_CORRELATION: [f64; 5] = [3.0, 2.0, 2.0, 2.0, 1.0];

/// Symbols and display units of the gyro coefficients (those of [`GyroNoiseConfig`]).
const GYRO_UNITS: [(&str, &str, f64); 5] = [
    ("Q", "arcsec", u::ARCSEC),
    ("N", "°/√h", u::DEG_PER_SQRT_H),
    ("B", "°/h", u::DEG_PER_H),
    ("K", "°/h/√h", u::DEG_PER_H_PER_SQRT_H),
    ("R", "°/h²", u::DEG_PER_H2),
];

/// Symbols and display units of the accelerometer coefficients ([`AccelNoiseConfig`]).
const ACCEL_UNITS: [(&str, &str, f64); 5] = [
    ("Q", "m/s", 1.0),
    ("N", "m/s/√h", u::M_PER_S_PER_SQRT_H),
    ("B", "µg", u::UG),
    ("K", "µg/√h", u::UG_PER_SQRT_H),
    ("R", "µg/h", u::UG_PER_H),
];

/// The noise identified from a log.
#[derive(Debug, Clone)]
pub struct LogNoise {
    /// Sample rate of the log \[Hz\].
    pub rate_hz: f64,
    /// Samples per axis.
    pub samples: usize,
    /// Per-axis fits, gyro x, y, z then accelerometer x, y, z (SI).
    pub fits: Vec<Fit>,
    /// The gyro triad's coefficients with their σ, and which were dropped.
    pub gyro_fit: TriadFit,
    /// The accelerometer triad's.
    pub accel_fit: TriadFit,
    /// The gyro triad's noise config (quadratic mean of the axes, dropped terms at 0).
    pub gyro: GyroNoiseConfig,
    /// The accelerometer triad's noise config.
    pub accel: AccelNoiseConfig,
}

fn noise_err(field: &str, e: NoiseError) -> AlignError {
    AlignError::invalid(field, "log", e.to_string())
}

/// Fewest samples a log may have.
const MIN_SAMPLES: u64 = 64;

/// Mean and variance of one column in one pass: sums shifted by its first value, so that
/// a large static mean (gravity) does not cancel the small noise.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    shift: f64,
    n: u64,
    s1: f64,
    s2: f64,
}

impl Moments {
    fn push(&mut self, v: f64) {
        if self.n == 0 {
            self.shift = v;
        }
        let d = v - self.shift;
        self.n += 1;
        self.s1 += d;
        self.s2 += d * d;
    }

    fn mean(&self) -> f64 {
        self.shift + self.s1 / self.n as f64
    }

    /// Population variance.
    fn var(&self) -> f64 {
        let n = self.n as f64;
        (self.s2 / n - (self.s1 / n).powi(2)).max(0.0)
    }
}

/// The time column's steps, streamed: the first and last stamps, the smallest and
/// largest step with their lines.
#[derive(Debug, Clone, Copy)]
struct Steps {
    first: f64,
    last: f64,
    min: (f64, u64),
    max: (f64, u64),
}

impl Steps {
    /// Adds the stamp `t` of `line`; a stamp not after the last is an error at once.
    fn push(&mut self, t: f64, line: u64, n: u64) -> Result<()> {
        if n == 0 {
            *self = Steps {
                first: t,
                last: t,
                min: (f64::INFINITY, line),
                max: (0.0, line),
            };
            return Ok(());
        }
        let step = t - self.last;
        if step.is_nan() || step <= 0.0 {
            return Err(AlignError::invalid(
                format!("imu_log line {line}"),
                format!("t = {t} after {}", self.last),
                "the time column must increase (in uniform steps)",
            ));
        }
        if step < self.min.0 {
            self.min = (step, line);
        }
        if step > self.max.0 {
            self.max = (step, line);
        }
        self.last = t;
        Ok(())
    }

    /// The mean step in seconds, if every step is within 1 % of it.
    fn mean_step(&self, n: u64, unit: TimeUnit) -> Result<f64> {
        let si = unit.si();
        let dt = (self.last - self.first) / (n - 1) as f64 * si;
        let (lo, hi) = (self.min.0 * si, self.max.0 * si);
        if lo < 0.99 * dt || hi > 1.01 * dt {
            return Err(AlignError::invalid(
                "imu_log time column",
                format!(
                    "steps {lo:e}..{hi:e} s (lines {} and {}) about a mean of {dt:e} s",
                    self.min.1, self.max.1
                ),
                "must be uniform: every step within 1 % of the mean step",
            ));
        }
        Ok(dt)
    }
}

/// Everything a log's rows are reduced to, in memory independent of their number.
struct Accumulator {
    /// 6 or 7 (time first).
    columns: usize,
    samples: u64,
    steps: Steps,
    moments: [Moments; 6],
    allan: [StreamingAllan; 6],
    /// SI value of one unit of each sensor column.
    scale: [f64; 6],
}

impl Accumulator {
    /// An accumulator for rows of `columns` columns (the first row's), read in `units`.
    fn new(columns: usize, line: u64, units: &LogUnits) -> Result<Self> {
        match (columns, units.rate_hz) {
            (7, _) => {}
            (6, Some(r)) => {
                gyroalign_platform::check::positive("rate_hz", r)?;
            }
            (6, None) => {
                return Err(AlignError::invalid(
                    "rate_hz",
                    "none",
                    "must be given for a log without a time column",
                ));
            }
            (n, _) => {
                return Err(AlignError::invalid(
                    format!("imu_log line {line}"),
                    format!("{n} columns"),
                    "must have 6 (gx gy gz ax ay az) or 7 (t first)",
                ));
            }
        }
        let (g, a) = (units.gyro.si(), units.accel.si());
        Ok(Accumulator {
            columns,
            samples: 0,
            steps: Steps {
                first: 0.0,
                last: 0.0,
                min: (0.0, 0),
                max: (0.0, 0),
            },
            moments: [Moments::default(); 6],
            allan: std::array::from_fn(|_| StreamingAllan::new()),
            scale: [g, g, g, a, a, a],
        })
    }

    /// Adds one row of `n` values read at `line`.
    fn push(&mut self, row: &[f64; MAX_COLUMNS], n: usize, line: u64) -> Result<()> {
        if n != self.columns {
            return Err(AlignError::invalid(
                format!("imu_log line {line}"),
                format!("{n} columns"),
                format!("must have {} columns like the first row", self.columns),
            ));
        }
        let first = self.columns - 6;
        if first == 1 {
            self.steps.push(row[0], line, self.samples)?;
        }
        for c in 0..6 {
            let v = row[first + c];
            self.moments[c].push(v);
            self.allan[c].push(v * self.scale[c]);
        }
        self.samples += 1;
        Ok(())
    }

    /// The log's sample rate: from the time column (which must give 0.1 Hz..100 kHz, and
    /// agree with `units.rate_hz` if given) or `units.rate_hz`.
    fn rate(&self, units: &LogUnits) -> Result<f64> {
        let Some(r) = units.rate_hz.filter(|_| self.columns == 6) else {
            let dt = self.steps.mean_step(self.samples, units.time)?;
            check_rate(1.0 / dt, units.time)?;
            if let Some(r) = units.rate_hz
                && (r * dt - 1.0).abs() > 0.01
            {
                return Err(AlignError::invalid(
                    "rate_hz",
                    r,
                    format!("must agree with the time column's {} Hz", 1.0 / dt),
                ));
            }
            return Ok(1.0 / dt);
        };
        Ok(r)
    }
}

/// A rate from the time column in `unit` must lie in [`LOG_RATES_HZ`]; otherwise the
/// error names the time unit that would give a plausible one.
fn check_rate(rate: f64, unit: TimeUnit) -> Result<()> {
    let (lo, hi) = LOG_RATES_HZ;
    if (lo..=hi).contains(&rate) {
        return Ok(());
    }
    let hint = TimeUnit::ALL
        .iter()
        .map(|&(u, name, _)| (name, rate * unit.si() / u.si()))
        .find(|(_, r)| (1.0..=1e4).contains(r))
        .map_or(String::new(), |(name, r)| {
            // Six significant digits: the stamps' rounding is not the rate's.
            let r = format!("{r:.6e}").parse::<f64>().unwrap_or(r);
            format!("; with --time-unit {name} it is {r} Hz")
        });
    Err(AlignError::invalid(
        "time_unit",
        format!("{:?} (a rate of {rate:e} Hz)", unit),
        format!("must make the log's rate {lo} Hz..{hi} Hz{hint}"),
    ))
}

/// A static log's mean specific force must be ≈ g and its mean rate ≈ Ω in the units it
/// is read in, wherever another unit would make them so: that unit is named.
fn check_units(moments: &[Moments; 6], units: &LogUnits) -> Result<()> {
    // The norm of a triad's mean, or NaN when it is not significant (five standard errors):
    // a log of noise alone (no Earth rate, gravity removed) says nothing of its units.
    let norm = |c0: usize| {
        let m = &moments[c0..c0 + 3];
        let n = m[0].n as f64;
        let se = (m.iter().map(Moments::var).sum::<f64>() / n).sqrt();
        let norm = m.iter().map(|v| v.mean().powi(2)).sum::<f64>().sqrt();
        if norm > 5.0 * se { norm } else { f64::NAN }
    };
    let g = gyroalign_platform::units::STANDARD_GRAVITY;
    let omega = gyroalign_platform::earth::EARTH_RATE;
    // Plausible: within a factor 2 of g (any accelerometer), 30 of Ω (gyro biases up to
    // ~450 °/h); likely: within 1.25 of g, 3 of Ω, in another unit.
    let accel = [AccelUnit::MPerS2, AccelUnit::G].map(|u| (format!("{u:?}"), u.si()));
    let given = (format!("{:?}", units.accel), units.accel.si());
    let reference = (g, "g", 2.0, 1.25);
    unit_check("accel_unit", norm(3), &given, &accel, reference)?;
    let gyro = [GyroUnit::RadPerS, GyroUnit::DegPerS, GyroUnit::DegPerH]
        .map(|u| (format!("{u:?}"), u.si()));
    let given = (format!("{:?}", units.gyro), units.gyro.si());
    unit_check(
        "gyro_unit",
        norm(0),
        &given,
        &gyro,
        (omega, "the Earth rate", 30.0, 3.0),
    )
}

/// The check of one triad: its significant static mean `raw` read in the `given` unit
/// (name, SI factor) must be within a factor `plausible` of `reference` (SI value, name),
/// unless no other of `units` puts it within `likely` either; the error names the one
/// that does.
fn unit_check(
    field: &str,
    raw: f64,
    given: &(String, f64),
    units: &[(String, f64)],
    (reference, what, plausible, likely): (f64, &str, f64, f64),
) -> Result<()> {
    let near = |v: f64, k: f64| v >= reference / k && v <= reference * k;
    if !raw.is_finite() || near(raw * given.1, plausible) {
        return Ok(());
    }
    match units.iter().find(|(_, si)| near(raw * si, likely)) {
        Some((name, _)) => Err(AlignError::invalid(
            field,
            format!("{} (a static mean of {:.4e} SI)", given.0, raw * given.1),
            format!(
                "must make the static mean ≈ {what} = {reference:.4e} SI: the log looks like {name} (--{})",
                field.replace('_', "-")
            ),
        )),
        None => Ok(()),
    }
}

/// Reads every row of `log` into an [`Accumulator`].
fn accumulate(log: impl Read, units: &LogUnits) -> Result<Accumulator> {
    let too_few = |n: u64| {
        AlignError::invalid(
            "imu_log",
            format!("{n} samples"),
            format!("needs at least {MIN_SAMPLES} samples (hours for the long-term terms)"),
        )
    };
    let Some(mut rows) = Rows::new(log)? else {
        return Err(too_few(0));
    };
    let mut row = [0.0; MAX_COLUMNS];
    let Some((n, line)) = rows.next(&mut row)? else {
        return Err(too_few(0));
    };
    let mut acc = Accumulator::new(n, line, units)?;
    acc.push(&row, n, line)?;
    while let Some((n, line)) = rows.next(&mut row)? {
        acc.push(&row, n, line)?;
    }
    if acc.samples < MIN_SAMPLES {
        return Err(too_few(acc.samples));
    }
    Ok(acc)
}

/// Identifies the noise of a static IMU log (module docs; docs/allan.md) read from `log`
/// with `units`, in one pass and memory independent of its length: its rate from the time
/// column (which must give 0.1 Hz..100 kHz) or `units.rate_hz`, the units checked against
/// the static means (|f| ≈ g, |ω| ≈ Ω), each axis' streaming Allan deviation fitted, the
/// axes combined per triad and the terms within 2σ of zero dropped ([`TriadFit`]).
///
/// Errors (never a panic, whatever the bytes) name the line (`imu_log line N`), the column
/// or the option (`rate_hz`, `time_unit`, `gyro_unit`, `accel_unit`) and what is allowed.
pub fn identify_log(log: impl Read, units: &LogUnits) -> Result<LogNoise> {
    let acc = accumulate(log, units)?;
    let rate = acc.rate(units)?;
    check_units(&acc.moments, units)?;
    let names = ["gx", "gy", "gz", "ax", "ay", "az"];
    let fits = acc
        .allan
        .iter()
        .zip(names)
        .map(|(a, name)| {
            from_stream(a, rate).map_err(|e| noise_err(&format!("imu_log column {name}"), e))
        })
        .collect::<Result<Vec<Fit>>>()?;
    let gyro_fit = TriadFit::combine("gyro", &fits[..3], GYRO_UNITS);
    let accel_fit = TriadFit::combine("accel", &fits[3..], ACCEL_UNITS);
    Ok(LogNoise {
        rate_hz: rate,
        samples: usize::try_from(acc.samples).unwrap_or(usize::MAX),
        gyro: GyroNoiseConfig::from_model(&gyro_fit.model()),
        accel: AccelNoiseConfig::from_model(&accel_fit.model()),
        gyro_fit,
        accel_fit,
        fits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use gyroalign_noise::batch::{self, Method};
    use rand::SeedableRng;

    /// A synthetic 2-hour log at 50 Hz with known noise on every axis.
    fn log() -> (String, NoiseModel, NoiseModel) {
        let fs = 50.0;
        let n = 360_000;
        let g = NoiseModel {
            random_walk: 2e-3f64.to_radians() / 60.0,
            bias_instability: 0.05f64.to_radians() / 3600.0,
            ..NoiseModel::none()
        };
        let a = NoiseModel {
            random_walk: 1e-3 / 60.0,
            ..NoiseModel::none()
        };
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let cols: Vec<Vec<f64>> = (0..6)
            .map(|c| {
                let m = if c < 3 { &g } else { &a };
                batch::model(m, n, fs, Method::Spectral, &mut rng).unwrap()
            })
            .collect();
        let mut text = String::from("# static log\nt,gx,gy,gz,ax,ay,az\n");
        let deg_h = gyroalign_platform::units::DEG_PER_H;
        // Time, the gyros in deg/h, the accelerometers with gravity on z.
        text.extend((0..n).map(|i| {
            format!(
                "{},{},{},{},{},{},{}\n",
                i as f64 / fs,
                cols[0][i] / deg_h,
                cols[1][i] / deg_h,
                cols[2][i] / deg_h,
                cols[3][i],
                cols[4][i],
                9.81 + cols[5][i]
            )
        }));
        (text, g, a)
    }

    #[test]
    fn a_synthetic_log_gives_back_its_noise() {
        let (text, g, a) = log();
        let id = identify_log(
            text.as_bytes(),
            &LogUnits {
                gyro: GyroUnit::DegPerH,
                ..LogUnits::default()
            },
        )
        .unwrap();
        assert!((id.rate_hz - 50.0).abs() < 1e-9);
        // Each axis within 5 of its fit's sigmas, doubled for the correlation of
        // neighbouring octave taus (the inflation measured in `identify`'s tests).
        for f in &id.fits[..3] {
            assert!(
                (f.n.value - g.random_walk).abs() < 10.0 * f.n.sigma,
                "gyro N {:?}",
                f.n
            );
            assert!(
                (f.b.value - g.bias_instability).abs() < 10.0 * f.b.sigma,
                "gyro B {:?}",
                f.b
            );
        }
        for f in &id.fits[3..] {
            assert!(
                (f.n.value - a.random_walk).abs() < 10.0 * f.n.sigma,
                "accel N {:?}",
                f.n
            );
        }
        // The triad's model is the quadratic mean of its axes.
        let gm = id.gyro.to_model();
        let qm = (id.fits[..3].iter().map(|f| f.n.value.powi(2)).sum::<f64>() / 3.0).sqrt();
        assert!((gm.random_walk / qm - 1.0).abs() < 1e-12);
        assert!((id.accel.to_model().random_walk / a.random_walk - 1.0).abs() < 0.03);
    }

    const G_UNITS: LogUnits = LogUnits {
        rate_hz: None,
        time: TimeUnit::S,
        gyro: GyroUnit::RadPerS,
        accel: AccelUnit::G,
    };

    /// A static 100 Hz log (t in `t_scale` units, Earth rate in rad/s × `w_scale`, gravity
    /// in m/s² × `f_scale`) with a little white noise on every column.
    fn static_log(t_scale: f64, w_scale: f64, f_scale: f64) -> String {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let w = gyroalign_platform::earth::EARTH_RATE * w_scale;
        let mut noise = || -> f64 { rand::RngExt::random_range(&mut rng, -1.0..1.0) };
        (0..20_000)
            .map(|i| {
                let t = i as f64 / 100.0 * t_scale;
                format!(
                    "{t},{},{},{},{},{},{}\n",
                    1e-3 * w * noise(),
                    w * 0.6 + 1e-3 * w * noise(),
                    w * 0.8 + 1e-3 * w * noise(),
                    1e-3 * noise(),
                    1e-3 * noise(),
                    9.81 * f_scale + 1e-3 * noise()
                )
            })
            .collect()
    }

    #[test]
    fn time_and_sensor_units_are_checked() {
        let si = LogUnits::default();
        assert_eq!(
            identify_log(static_log(1.0, 1.0, 1.0).as_bytes(), &si)
                .unwrap()
                .rate_hz
                .round(),
            100.0
        );
        // Nanosecond stamps read as seconds: 1e-7 Hz, and the unit that gives 100 Hz.
        let e = identify_log(static_log(1e9, 1.0, 1.0).as_bytes(), &si)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("time_unit = S (a rate of 1e-7 Hz)"), "{e}");
        assert!(e.contains("with --time-unit ns it is 100"), "{e}");
        let ns = LogUnits {
            time: TimeUnit::Ns,
            ..si
        };
        assert!(identify_log(static_log(1e9, 1.0, 1.0).as_bytes(), &ns).is_ok());
        // A gyro log in deg/s read as rad/s; an accelerometer log in g read as m/s².
        let deg_s = 180.0 / std::f64::consts::PI;
        let e = identify_log(static_log(1.0, deg_s, 1.0).as_bytes(), &si)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("gyro_unit = RadPerS") && e.contains("looks like DegPerS"),
            "{e}"
        );
        let e = identify_log(static_log(1.0, 1.0, 1.0 / 9.80665).as_bytes(), &si)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("accel_unit = MPerS2") && e.contains("looks like G"),
            "{e}"
        );
        assert!("fortnights".parse::<TimeUnit>().is_err());
    }

    #[test]
    fn bad_logs_are_named() {
        // Separators alone: an error naming the line, not a panic.
        let seps: String = (0..100).map(|i| format!("{i},0,0,0,0,0\n")).collect();
        let e = identify_log(
            format!("{seps},,,,,,\n").as_bytes(),
            &LogUnits {
                rate_hz: Some(10.0),
                ..G_UNITS
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("imu_log line 101 = ,,,,,,: must be numbers"),
            "{e}"
        );
        // Too few samples; a column count that is neither 6 nor 7, named at its line.
        let rate = LogUnits {
            rate_hz: Some(10.0),
            ..G_UNITS
        };
        let e = identify_log(&b"1,2,3,4,5,6\n4,5,6,7,8,9\n"[..], &rate)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("imu_log = 2 samples"), "{e}");
        let e = identify_log(&b"# a log\n1,2,3\n4,5,6\n"[..], &G_UNITS)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("imu_log line 2 = 3 columns"), "{e}");
        let six: String = (0..100).map(|i| format!("{i},0,0,0,0,0\n")).collect();
        let e = identify_log(six.as_bytes(), &G_UNITS)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("rate_hz = none"), "{e}");
        let bad = format!("{six}1,2,x,4,5,6\n");
        let e = identify_log(
            bad.as_bytes(),
            &LogUnits {
                rate_hz: Some(10.0),
                ..G_UNITS
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("imu_log line 101 = x: must be a number"),
            "{e}"
        );
        assert!(
            "furlong/s"
                .parse::<GyroUnit>()
                .unwrap_err()
                .to_string()
                .starts_with("gyro_unit = furlong/s")
        );
    }

    #[test]
    fn every_delimiter_and_line_end_reads_alike() {
        let base = static_log(1.0, 1.0, 1.0);
        let si = LogUnits::default();
        let reference = identify_log(base.as_bytes(), &si).unwrap();
        assert_eq!(reference.samples, 20_000);
        for (sep, end) in [
            (";", "\n"),
            ("\t", "\n"),
            (" ", "\n"),
            ("   ", "\r\n"),
            (", ", "\r\n"),
            (" \t ", "\n"),
            ("; ", "\n"),
        ] {
            // Comments (indented too), blank lines and a header around and among the rows.
            let body = base.replacen('\n', "\n# a comment\n\n   # indented\n", 1);
            let text = format!("# log\n\nt gx gy gz ax ay az\n{body}")
                .replace(',', sep)
                .replace('\n', end);
            let id = identify_log(text.as_bytes(), &si).unwrap();
            assert_eq!(id.samples, reference.samples, "{sep:?}");
            assert_eq!(id.rate_hz, reference.rate_hz, "{sep:?}");
            assert_eq!(id.fits, reference.fits, "{sep:?}");
        }
    }

    /// 100 rows of a 10 Hz log after a comment line: rows on lines 2..=101.
    fn rows() -> String {
        let mut s = String::from("# c\n");
        s.extend(
            (0..100).map(|i| format!("{},{},0.{},0,0,0,9.8\n", f64::from(i) / 10.0, i % 7, i % 3)),
        );
        s
    }

    #[test]
    fn every_bad_row_is_named_by_its_line() {
        let cases: [(&[u8], &str); 9] = [
            (
                b"10,1,,0,0,0,9.8",
                "imu_log line 102 = (blank): must be a number (column 3 of 7)",
            ),
            (
                b"10,1,NaN,0,0,0,9.8",
                "imu_log line 102 = 10,1,NaN,0,0,0,9.8: must be finite",
            ),
            (
                b"10,1,-inf,0,0,0,9.8",
                "imu_log line 102 = 10,1,-inf,0,0,0,9.8: must be finite",
            ),
            (
                b"10,1,2",
                "imu_log line 102 = 3 columns: must have 7 columns like the first row",
            ),
            (
                b"10,1,\xff,0,0,0,9.8",
                "imu_log line 102 = bytes that are not UTF-8 in field 3: must be numbers",
            ),
            (
                b"\xff,1,1,0,0,0,9.8",
                "imu_log line 102 = bytes that are not UTF-8 in field 1: must be numbers",
            ),
            (
                b"t,gx,gy,gz,ax,ay,az",
                "imu_log line 102 = t,gx,gy,gz,ax,ay,az: must be numbers",
            ),
            (
                b"9.9,1,1,0,0,0,9.8",
                "imu_log line 102 = t = 9.9 after 9.9: the time column",
            ),
            (
                b"10,1,1,0,0,0,9.8,1",
                "imu_log line 102 = 8 columns: must have 7",
            ),
        ];
        for (line, want) in cases {
            let mut text = rows().into_bytes();
            text.extend_from_slice(line);
            text.extend_from_slice(b"\n10.1,1,1,0,0,0,9.8\n");
            let e = identify_log(&text[..], &LogUnits::default())
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(want), "{e}");
        }
        // A line longer than any row is refused, not buffered.
        let mut text = rows().into_bytes();
        text.extend(std::iter::repeat_n(b'1', 100_000));
        let e = identify_log(&text[..], &LogUnits::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("imu_log line 102 = a line of more than 65536 bytes"),
            "{e}"
        );
        // A step off the mean by more than 1 %: both extreme steps named by line.
        let text = rows().replace("\n5,", "\n5.05,");
        let e = identify_log(text.as_bytes(), &LogUnits::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("imu_log time column = steps "), "{e}");
        // The smallest step (5.05 → 5.1) ends on line 53, the largest (4.9 → 5.05) on 52.
        assert!(e.contains("(lines 53 and 52)"), "{e}");
        // No data line at all.
        for empty in ["", "# only\n\n", "a,b,c\n"] {
            let e = identify_log(empty.as_bytes(), &LogUnits::default())
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("imu_log = 0 samples"), "{e}");
        }
    }
}
