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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GyroUnit {
    /// rad/s.
    RadPerS,
    /// °/s.
    DegPerS,
    /// °/h.
    DegPerH,
}

/// Unit of the accelerometer columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AccelUnit {
    /// m/s².
    MPerS2,
    /// g (9.80665 m/s²).
    G,
}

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

/// Identifies the noise of a static IMU log (module docs). `rate_hz`: the sample rate
/// when the log has no time column (6 columns); with a time column (7) it must be `None`
/// or agree with the time stamps to 1 %.
pub fn identify_log(
    text: &str,
    rate_hz: Option<f64>,
    gyro: GyroUnit,
    accel: AccelUnit,
) -> Result<LogNoise> {
    let rows = parse(text)?;
    let cols = rows.first().map_or(0, Vec::len);
    if rows.len() < 64 {
        return Err(AlignError::invalid(
            "imu_log",
            format!("{} samples", rows.len()),
            "needs at least 64 samples (hours for the long-term terms)",
        ));
    }
    let (rate, first_sensor) = match (cols, rate_hz) {
        (7, r) => {
            let mut dts: Vec<f64> = rows.windows(2).map(|w| w[1][0] - w[0][0]).collect();
            dts.sort_by(f64::total_cmp);
            let dt = dts[dts.len() / 2];
            if dt.is_nan() || dt <= 0.0 || dts[0] < 0.99 * dt || dts[dts.len() - 1] > 1.01 * dt {
                return Err(AlignError::invalid(
                    "imu_log time column",
                    format!("steps {}..{} s", dts[0], dts[dts.len() - 1]),
                    "must increase in uniform steps (to 1 %)",
                ));
            }
            if let Some(r) = r
                && (r * dt - 1.0).abs() > 0.01
            {
                return Err(AlignError::invalid(
                    "rate_hz",
                    r,
                    format!("must agree with the time column's {} Hz", 1.0 / dt),
                ));
            }
            (1.0 / dt, 1)
        }
        (6, Some(r)) => (gyroalign_platform::check::positive("rate_hz", r)?, 0),
        (6, None) => {
            return Err(AlignError::invalid(
                "rate_hz",
                "none",
                "must be given for a log without a time column",
            ));
        }
        (n, _) => {
            return Err(AlignError::invalid(
                "imu_log",
                format!("{n} columns"),
                "must have 6 (gx gy gz ax ay az) or 7 (t first)",
            ));
        }
    };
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
        let id = identify_log(&text, None, GyroUnit::DegPerH, AccelUnit::MPerS2).unwrap();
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

    #[test]
    fn bad_logs_are_named() {
        // Separators alone: an error naming the line, not a panic.
        let seps: String = (0..100).map(|i| format!("{i},0,0,0,0,0\n")).collect();
        let e = identify_log(
            &format!("{seps},,,,,,\n"),
            Some(10.0),
            GyroUnit::RadPerS,
            AccelUnit::G,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("imu_log line 101 = ,,,,,,: must be numbers"),
            "{e}"
        );
        let e = identify_log("1,2,3\n4,5,6\n", None, GyroUnit::RadPerS, AccelUnit::G)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("imu_log = 2 samples"), "{e}");
        let six: String = (0..100).map(|i| format!("{i},0,0,0,0,0\n")).collect();
        let e = identify_log(&six, None, GyroUnit::RadPerS, AccelUnit::G)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("rate_hz = none"), "{e}");
        let bad = format!("{six}1,2,x,4,5,6\n");
        let e = identify_log(&bad, Some(10.0), GyroUnit::RadPerS, AccelUnit::G)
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
