//! From a static log of a user's own IMU to the scenario's noise description: Allan
//! deviation of each axis, the five-term IEEE fit of `gyroalign_noise::identify`, and the
//! triad's noise config.
//!
//! **The log.** CSV, one row per sample, `#` comments and a header line allowed (any line
//! whose first field is not a number is skipped): either `t, gx, gy, gz, ax, ay, az` with
//! the time in seconds (the sample rate is taken from its median step, which must be
//! uniform to 1 %), or the six sensor columns alone and the rate given. Gyro and
//! accelerometer units are given ([`GyroUnit`], [`AccelUnit`]). A static log contains the
//! Earth rate and gravity; the Allan deviation ignores constants (the mean is removed), so
//! they do not matter, but the platform must not have moved.
//!
//! **One model per triad.** The simulation gives the three axes of a triad the same noise
//! model, so the three axes' fitted coefficients are combined by their quadratic mean
//! (`√(mean c²)`: the model whose Allan variance is the axes' mean), and the per-axis fits
//! are kept in the [`LogNoise`] report.

use crate::error::{AlignError, Result};
use gyroalign_noise::identify::{Fit, from_rate_data};
use gyroalign_noise::{NoiseError, NoiseModel};
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use serde::{Deserialize, Serialize};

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

/// The noise identified from a log.
#[derive(Debug, Clone)]
pub struct LogNoise {
    /// Sample rate of the log \[Hz\].
    pub rate_hz: f64,
    /// Samples per axis.
    pub samples: usize,
    /// Per-axis fits, gyro x, y, z then accelerometer x, y, z (SI).
    pub fits: Vec<Fit>,
    /// The gyro triad's noise config (quadratic mean of the axes).
    pub gyro: GyroNoiseConfig,
    /// The accelerometer triad's noise config.
    pub accel: AccelNoiseConfig,
}

fn noise_err(field: &str, e: NoiseError) -> AlignError {
    AlignError::invalid(field, "log", e.to_string())
}

/// Parses the log's numeric rows: 6 or 7 columns.
fn parse(text: &str) -> Result<Vec<Vec<f64>>> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split([',', ';', '\t', ' '])
            .filter(|f| !f.is_empty())
            .collect();
        // A line of separators alone has no first field: not a number either.
        let Some(Ok(first)) = fields.first().map(|f| f.parse::<f64>()) else {
            if rows.is_empty() {
                continue; // a header
            }
            return Err(AlignError::invalid(
                format!("imu_log line {}", i + 1),
                line,
                "must be numbers",
            ));
        };
        let mut row = vec![first];
        for f in &fields[1..] {
            row.push(f.parse::<f64>().map_err(|_| {
                AlignError::invalid(format!("imu_log line {}", i + 1), f, "must be a number")
            })?);
        }
        if row.iter().any(|v| !v.is_finite()) {
            return Err(AlignError::invalid(
                format!("imu_log line {}", i + 1),
                line,
                "must be finite",
            ));
        }
        if let Some(prev) = rows.first().map(|r: &Vec<f64>| r.len())
            && prev != row.len()
        {
            return Err(AlignError::invalid(
                format!("imu_log line {}", i + 1),
                format!("{} columns", row.len()),
                format!("must have {prev} columns like the first row"),
            ));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// The sample rate of a log and the column of its first sensor.
fn rate_of(rows: &[Vec<f64>], units: &LogUnits) -> Result<(f64, usize)> {
    match (rows[0].len(), units.rate_hz) {
        (7, r) => {
            let mut dts: Vec<f64> = rows
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]) * units.time.si())
                .collect();
            dts.sort_by(f64::total_cmp);
            let dt = dts[dts.len() / 2];
            if dt.is_nan() || dt <= 0.0 || dts[0] < 0.99 * dt || dts[dts.len() - 1] > 1.01 * dt {
                return Err(AlignError::invalid(
                    "imu_log time column",
                    format!("steps {}..{} s", dts[0], dts[dts.len() - 1]),
                    "must increase in uniform steps (to 1 %)",
                ));
            }
            check_rate(1.0 / dt, units.time)?;
            if let Some(r) = r
                && (r * dt - 1.0).abs() > 0.01
            {
                return Err(AlignError::invalid(
                    "rate_hz",
                    r,
                    format!("must agree with the time column's {} Hz", 1.0 / dt),
                ));
            }
            Ok((1.0 / dt, 1))
        }
        (6, Some(r)) => Ok((gyroalign_platform::check::positive("rate_hz", r)?, 0)),
        (6, None) => Err(AlignError::invalid(
            "rate_hz",
            "none",
            "must be given for a log without a time column",
        )),
        (n, _) => Err(AlignError::invalid(
            "imu_log",
            format!("{n} columns"),
            "must have 6 (gx gy gz ax ay az) or 7 (t first)",
        )),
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
fn check_units(rows: &[Vec<f64>], first: usize, units: &LogUnits) -> Result<()> {
    let n = rows.len() as f64;
    let mean = |c: usize| rows.iter().map(|r| r[first + c]).sum::<f64>() / n;
    let var = |c: usize, m: f64| rows.iter().map(|r| (r[first + c] - m).powi(2)).sum::<f64>() / n;
    // The norm of a triad's mean, or NaN when it is not significant (five standard errors):
    // a log of noise alone (no Earth rate, gravity removed) says nothing of its units.
    let norm = |c0: usize| {
        let m: Vec<f64> = (c0..c0 + 3).map(mean).collect();
        let se = ((c0..c0 + 3).zip(&m).map(|(c, &m)| var(c, m)).sum::<f64>() / n).sqrt();
        let norm = m.iter().map(|v| v * v).sum::<f64>().sqrt();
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

/// Identifies the noise of a static IMU log (module docs) read with `units`: its rate from
/// the time column (which must give 0.1 Hz..100 kHz) or `units.rate_hz`, the units checked
/// against the static means (|f| ≈ g, |ω| ≈ Ω).
pub fn identify_log(text: &str, units: &LogUnits) -> Result<LogNoise> {
    let rows = parse(text)?;
    if rows.len() < 64 {
        return Err(AlignError::invalid(
            "imu_log",
            format!("{} samples", rows.len()),
            "needs at least 64 samples (hours for the long-term terms)",
        ));
    }
    let (rate, first_sensor) = rate_of(&rows, units)?;
    check_units(&rows, first_sensor, units)?;
    let (gyro, accel) = (units.gyro, units.accel);
    let mut fits = Vec::with_capacity(6);
    for c in 0..6 {
        let scale = if c < 3 { gyro.si() } else { accel.si() };
        let x: Vec<f64> = rows.iter().map(|r| r[first_sensor + c] * scale).collect();
        let name = ["gx", "gy", "gz", "ax", "ay", "az"][c];
        fits.push(
            from_rate_data(&x, rate)
                .map_err(|e| noise_err(&format!("imu_log column {name}"), e))?,
        );
    }
    let combine = |f: &[Fit]| {
        let qm = |g: &dyn Fn(&NoiseModel) -> f64| {
            (f.iter().map(|x| g(&x.model).powi(2)).sum::<f64>() / 3.0).sqrt()
        };
        NoiseModel {
            quantization: qm(&|m| m.quantization),
            random_walk: qm(&|m| m.random_walk),
            bias_instability: qm(&|m| m.bias_instability),
            rate_random_walk: qm(&|m| m.rate_random_walk),
            rate_ramp: qm(&|m| m.rate_ramp),
            ..NoiseModel::none()
        }
    };
    Ok(LogNoise {
        rate_hz: rate,
        samples: rows.len(),
        gyro: GyroNoiseConfig::from_model(&combine(&fits[..3])),
        accel: AccelNoiseConfig::from_model(&combine(&fits[3..])),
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
            &text,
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
            identify_log(&static_log(1.0, 1.0, 1.0), &si)
                .unwrap()
                .rate_hz
                .round(),
            100.0
        );
        // Nanosecond stamps read as seconds: 1e-7 Hz, and the unit that gives 100 Hz.
        let e = identify_log(&static_log(1e9, 1.0, 1.0), &si)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("time_unit = S (a rate of 1e-7 Hz)"), "{e}");
        assert!(e.contains("with --time-unit ns it is 100"), "{e}");
        let ns = LogUnits {
            time: TimeUnit::Ns,
            ..si
        };
        assert!(identify_log(&static_log(1e9, 1.0, 1.0), &ns).is_ok());
        // A gyro log in deg/s read as rad/s; an accelerometer log in g read as m/s².
        let deg_s = 180.0 / std::f64::consts::PI;
        let e = identify_log(&static_log(1.0, deg_s, 1.0), &si)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("gyro_unit = RadPerS") && e.contains("looks like DegPerS"),
            "{e}"
        );
        let e = identify_log(&static_log(1.0, 1.0, 1.0 / 9.80665), &si)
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
            &format!("{seps},,,,,,\n"),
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
        let e = identify_log("1,2,3\n4,5,6\n", &G_UNITS)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("imu_log = 2 samples"), "{e}");
        let six: String = (0..100).map(|i| format!("{i},0,0,0,0,0\n")).collect();
        let e = identify_log(&six, &G_UNITS).unwrap_err().to_string();
        assert!(e.starts_with("rate_hz = none"), "{e}");
        let bad = format!("{six}1,2,x,4,5,6\n");
        let e = identify_log(
            &bad,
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
}
