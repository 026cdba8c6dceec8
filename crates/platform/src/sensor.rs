//! Inertial-sensor error model of paper eqs. 1–4, for a gyro triad and an accelerometer
//! triad.
//!
//! Each triad measures a vector `x` in its own axes 1, 2, 3 — the platform axes x_p, y_p,
//! z_p (E, N, U when aligned; see [`crate::frames`]) — as
//!
//! `m = diag(1 + ΔS + δS) · M · x + Δ + δ_on + δ(t)`   (paper eqs. 1–2),
//!
//! optionally rounded to the output LSB. Outputs are SI (gyro rad/s, accelerometer m/s²;
//! nominal scale factor 1). ΔS, Δ are systematic; δS and the turn-on bias δ_on are drawn
//! once per run; δ(t) (paper eq. 3) is one [`NoiseStream`] per axis, all three with the
//! same [`NoiseModel`]. M holds the six mounting angles, **signs as printed** (eq. 2):
//!
//! ```text
//! M = ⎡  1     Δ_xz  −Δ_xy ⎤
//!     ⎢ −Δ_yz   1     Δ_yx ⎥
//!     ⎣  Δ_zy  Δ_zx    1   ⎦
//! ```
//!
//! After calibration (paper eq. 4) only δS and δ remain: set ΔS, M and Δ to zero.
//! Per-run draws when a triad is built ([`GyroConfig::build`], [`AccelConfig::build`]):
//! δS x, y, z, turn-on bias x, y, z (both drawn even at σ = 0), then the noise streams'
//! initial states x, y, z ([`NoiseStream::new`]'s order); nothing is kept between runs.
//!
//! The model term by term, and the draw order: `docs/sensors.md`.

use crate::error::{PlatformError, Result, finite3, non_negative, positive, within};
use crate::gimbal::round;
use crate::units::{
    ARCSEC, DEG_PER_H, DEG_PER_H_PER_HZ, DEG_PER_H_PER_SQRT_H, DEG_PER_H2, DEG_PER_SQRT_H,
    M_PER_S_PER_SQRT_H, PPM, UG, UG_PER_H, UG_PER_HZ, UG_PER_SQRT_H,
};
use gyroalign_noise::gauss::gauss;
use gyroalign_noise::stream::{NoiseStream, Term};
use gyroalign_noise::{Color, GaussMarkov, NoiseModel};
use nalgebra::{Matrix3, Vector3};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The six non-orthogonality / mounting angles Δ of paper eq. 2, in the unit of the key
/// that holds them (`misalignment_arcsec`). `xy` is Δ_xy, and so on.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NonOrthogonality {
    /// Δ_xy.
    pub xy: f64,
    /// Δ_xz.
    pub xz: f64,
    /// Δ_yx.
    pub yx: f64,
    /// Δ_yz.
    pub yz: f64,
    /// Δ_zy.
    pub zy: f64,
    /// Δ_zx.
    pub zx: f64,
}

impl NonOrthogonality {
    /// Paper eq. 2's matrix M for angles in rad, signs as printed (module doc).
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            1.0, self.xz, -self.xy, //
            -self.yz, 1.0, self.yx, //
            self.zy, self.zx, 1.0,
        )
    }

    fn fields(&self) -> [(&'static str, f64); 6] {
        [
            ("xy", self.xy),
            ("xz", self.xz),
            ("yx", self.yx),
            ("yz", self.yz),
            ("zy", self.zy),
            ("zx", self.zx),
        ]
    }

    /// Every angle times `k` (e.g. a unit conversion).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            xy: self.xy * k,
            xz: self.xz * k,
            yx: self.yx * k,
            yz: self.yz * k,
            zy: self.zy * k,
            zx: self.zx * k,
        }
    }
}

/// The largest noise coefficient accepted, in its key's unit (°/√h, °/h, µg, …): far
/// beyond any inertial sensor (an ARW of 10⁶ °/√h), and small enough that no power of it
/// the noise models form overflows (near 10¹⁶⁰ the squares did, and the noise vanished).
pub const MAX_NOISE_COEFFICIENT: f64 = 1e6;

/// A noise coefficient: within `[0, MAX_NOISE_COEFFICIENT]`.
fn coefficient(name: impl Into<String>, v: f64) -> Result<f64> {
    within(
        name,
        v,
        0.0,
        MAX_NOISE_COEFFICIENT,
        "must be finite and >= 0, and <= 1e6 in its unit (no inertial sensor comes near; larger values overflow the noise models)",
    )
}

/// One exponentially correlated gyro noise term (paper eq. 10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroGaussMarkov {
    /// Stationary standard deviation [°/h].
    pub sigma_deg_per_h: f64,
    /// Correlation time T_c = 1/μ \[s\].
    pub correlation_time_s: f64,
}

/// One exponentially correlated accelerometer noise term (paper eq. 10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelGaussMarkov {
    /// Stationary standard deviation \[µg\].
    pub sigma_ug: f64,
    /// Correlation time T_c = 1/μ \[s\].
    pub correlation_time_s: f64,
}

/// The random part δ(t) of one gyro axis (the same model on each axis), IEEE Std 952
/// coefficients in human units; 0 switches a term off. See [`NoiseModel`] for each term's
/// definition (two-sided PSD) and colour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GyroNoiseConfig {
    /// Angle quantization Q \[arcsec\] (violet).
    pub angle_quantization_arcsec: f64,
    /// Angle random walk N [°/√h] (white rate noise).
    pub arw_deg_per_sqrt_h: f64,
    /// Bias instability B [°/h] (pink).
    pub bias_instability_deg_per_h: f64,
    /// Rate random walk K [°/h/√h] (red).
    pub rrw_deg_per_h_per_sqrt_h: f64,
    /// Rate ramp R [°/h²].
    pub rate_ramp_deg_per_h2: f64,
    /// Blue (flicker angle) noise √h₁ [(°/h)/Hz], one-sided `S₁(f) = h₁ f`.
    pub flicker_angle_deg_per_h_per_hz: f64,
    /// Exponentially correlated terms.
    pub gauss_markov: Vec<GyroGaussMarkov>,
    /// Lower edge of the flicker power laws \[Hz\] (> 0, ≤ 1/(20 dt)).
    pub flicker_low_hz: f64,
}

impl Default for GyroNoiseConfig {
    fn default() -> Self {
        Self::from_model(&NoiseModel::none())
    }
}

impl GyroNoiseConfig {
    /// Every level (each term's amplitude, the Gauss–Markov σ) times `k`: the same noise
    /// `k` times as strong; the shapes (`flicker_low_hz`, correlation times) kept.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            angle_quantization_arcsec: self.angle_quantization_arcsec * k,
            arw_deg_per_sqrt_h: self.arw_deg_per_sqrt_h * k,
            bias_instability_deg_per_h: self.bias_instability_deg_per_h * k,
            rrw_deg_per_h_per_sqrt_h: self.rrw_deg_per_h_per_sqrt_h * k,
            rate_ramp_deg_per_h2: self.rate_ramp_deg_per_h2 * k,
            flicker_angle_deg_per_h_per_hz: self.flicker_angle_deg_per_h_per_hz * k,
            gauss_markov: (self.gauss_markov.iter())
                .map(|g| GyroGaussMarkov {
                    sigma_deg_per_h: g.sigma_deg_per_h * k,
                    ..*g
                })
                .collect(),
            flicker_low_hz: self.flicker_low_hz,
        }
    }

    /// The SI noise model [rad/s] of this config.
    pub fn to_model(&self) -> NoiseModel {
        NoiseModel {
            quantization: self.angle_quantization_arcsec * ARCSEC,
            random_walk: self.arw_deg_per_sqrt_h * DEG_PER_SQRT_H,
            bias_instability: self.bias_instability_deg_per_h * DEG_PER_H,
            rate_random_walk: self.rrw_deg_per_h_per_sqrt_h * DEG_PER_H_PER_SQRT_H,
            rate_ramp: self.rate_ramp_deg_per_h2 * DEG_PER_H2,
            flicker_angle: (self.flicker_angle_deg_per_h_per_hz * DEG_PER_H_PER_HZ).powi(2),
            gauss_markov: self
                .gauss_markov
                .iter()
                .map(|g| GaussMarkov {
                    sigma: g.sigma_deg_per_h * DEG_PER_H,
                    correlation_time: g.correlation_time_s,
                })
                .collect(),
            flicker_low_hz: self.flicker_low_hz,
        }
    }

    /// The config of an SI noise model [rad/s] (e.g. the output of noise identification).
    pub fn from_model(m: &NoiseModel) -> Self {
        Self {
            angle_quantization_arcsec: m.quantization / ARCSEC,
            arw_deg_per_sqrt_h: m.random_walk / DEG_PER_SQRT_H,
            bias_instability_deg_per_h: m.bias_instability / DEG_PER_H,
            rrw_deg_per_h_per_sqrt_h: m.rate_random_walk / DEG_PER_H_PER_SQRT_H,
            rate_ramp_deg_per_h2: m.rate_ramp / DEG_PER_H2,
            flicker_angle_deg_per_h_per_hz: m.flicker_angle.sqrt() / DEG_PER_H_PER_HZ,
            gauss_markov: m
                .gauss_markov
                .iter()
                .map(|g| GyroGaussMarkov {
                    sigma_deg_per_h: g.sigma / DEG_PER_H,
                    correlation_time_s: g.correlation_time,
                })
                .collect(),
            flicker_low_hz: m.flicker_low_hz,
        }
    }

    /// Checks every field; errors name it by its key (`arw_deg_per_sqrt_h`), to be put
    /// under the path of the config holding it ([`PlatformError::at`]).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("angle_quantization_arcsec", self.angle_quantization_arcsec),
            ("arw_deg_per_sqrt_h", self.arw_deg_per_sqrt_h),
            (
                "bias_instability_deg_per_h",
                self.bias_instability_deg_per_h,
            ),
            ("rrw_deg_per_h_per_sqrt_h", self.rrw_deg_per_h_per_sqrt_h),
            ("rate_ramp_deg_per_h2", self.rate_ramp_deg_per_h2),
            (
                "flicker_angle_deg_per_h_per_hz",
                self.flicker_angle_deg_per_h_per_hz,
            ),
        ] {
            coefficient(name, v)?;
        }
        for (i, g) in self.gauss_markov.iter().enumerate() {
            coefficient(
                format!("gauss_markov[{i}].sigma_deg_per_h"),
                g.sigma_deg_per_h,
            )?;
            positive(
                format!("gauss_markov[{i}].correlation_time_s"),
                g.correlation_time_s,
            )?;
        }
        positive("flicker_low_hz", self.flicker_low_hz)?;
        Ok(())
    }
}

/// The random part δ(t) of one accelerometer axis (the same model on each axis), IEEE Std
/// 952 coefficients in human units; 0 switches a term off (see [`NoiseModel`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AccelNoiseConfig {
    /// Velocity quantization Q [m/s] (violet).
    pub velocity_quantization_m_per_s: f64,
    /// Velocity random walk N [m/s/√h] (white).
    pub vrw_m_per_s_per_sqrt_h: f64,
    /// Bias instability B \[µg\] (pink).
    pub bias_instability_ug: f64,
    /// Acceleration random walk K [µg/√h] (red).
    pub accel_random_walk_ug_per_sqrt_h: f64,
    /// Ramp R [µg/h].
    pub ramp_ug_per_h: f64,
    /// Blue (flicker velocity) noise √h₁ [µg/Hz], one-sided `S₁(f) = h₁ f`.
    pub flicker_velocity_ug_per_hz: f64,
    /// Exponentially correlated terms.
    pub gauss_markov: Vec<AccelGaussMarkov>,
    /// Lower edge of the flicker power laws \[Hz\] (> 0, ≤ 1/(20 dt)).
    pub flicker_low_hz: f64,
}

impl Default for AccelNoiseConfig {
    fn default() -> Self {
        Self::from_model(&NoiseModel::none())
    }
}

impl AccelNoiseConfig {
    /// Every level times `k`, the shapes kept (as [`GyroNoiseConfig::scaled`]).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            velocity_quantization_m_per_s: self.velocity_quantization_m_per_s * k,
            vrw_m_per_s_per_sqrt_h: self.vrw_m_per_s_per_sqrt_h * k,
            bias_instability_ug: self.bias_instability_ug * k,
            accel_random_walk_ug_per_sqrt_h: self.accel_random_walk_ug_per_sqrt_h * k,
            ramp_ug_per_h: self.ramp_ug_per_h * k,
            flicker_velocity_ug_per_hz: self.flicker_velocity_ug_per_hz * k,
            gauss_markov: (self.gauss_markov.iter())
                .map(|g| AccelGaussMarkov {
                    sigma_ug: g.sigma_ug * k,
                    ..*g
                })
                .collect(),
            flicker_low_hz: self.flicker_low_hz,
        }
    }

    /// The SI noise model [m/s²] of this config.
    pub fn to_model(&self) -> NoiseModel {
        NoiseModel {
            quantization: self.velocity_quantization_m_per_s,
            random_walk: self.vrw_m_per_s_per_sqrt_h * M_PER_S_PER_SQRT_H,
            bias_instability: self.bias_instability_ug * UG,
            rate_random_walk: self.accel_random_walk_ug_per_sqrt_h * UG_PER_SQRT_H,
            rate_ramp: self.ramp_ug_per_h * UG_PER_H,
            flicker_angle: (self.flicker_velocity_ug_per_hz * UG_PER_HZ).powi(2),
            gauss_markov: self
                .gauss_markov
                .iter()
                .map(|g| GaussMarkov {
                    sigma: g.sigma_ug * UG,
                    correlation_time: g.correlation_time_s,
                })
                .collect(),
            flicker_low_hz: self.flicker_low_hz,
        }
    }

    /// The config of an SI noise model [m/s²] (e.g. the output of noise identification).
    pub fn from_model(m: &NoiseModel) -> Self {
        Self {
            velocity_quantization_m_per_s: m.quantization,
            vrw_m_per_s_per_sqrt_h: m.random_walk / M_PER_S_PER_SQRT_H,
            bias_instability_ug: m.bias_instability / UG,
            accel_random_walk_ug_per_sqrt_h: m.rate_random_walk / UG_PER_SQRT_H,
            ramp_ug_per_h: m.rate_ramp / UG_PER_H,
            flicker_velocity_ug_per_hz: m.flicker_angle.sqrt() / UG_PER_HZ,
            gauss_markov: m
                .gauss_markov
                .iter()
                .map(|g| AccelGaussMarkov {
                    sigma_ug: g.sigma / UG,
                    correlation_time_s: g.correlation_time,
                })
                .collect(),
            flicker_low_hz: m.flicker_low_hz,
        }
    }

    /// Checks every field; errors name it by its key (`vrw_m_per_s_per_sqrt_h`), to be
    /// put under the path of the config holding it ([`PlatformError::at`]).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            (
                "velocity_quantization_m_per_s",
                self.velocity_quantization_m_per_s,
            ),
            ("vrw_m_per_s_per_sqrt_h", self.vrw_m_per_s_per_sqrt_h),
            ("bias_instability_ug", self.bias_instability_ug),
            (
                "accel_random_walk_ug_per_sqrt_h",
                self.accel_random_walk_ug_per_sqrt_h,
            ),
            ("ramp_ug_per_h", self.ramp_ug_per_h),
            (
                "flicker_velocity_ug_per_hz",
                self.flicker_velocity_ug_per_hz,
            ),
        ] {
            coefficient(name, v)?;
        }
        for (i, g) in self.gauss_markov.iter().enumerate() {
            coefficient(format!("gauss_markov[{i}].sigma_ug"), g.sigma_ug)?;
            positive(
                format!("gauss_markov[{i}].correlation_time_s"),
                g.correlation_time_s,
            )?;
        }
        positive("flicker_low_hz", self.flicker_low_hz)?;
        Ok(())
    }
}

/// Gyro triad errors (paper eqs. 1–2) in human units. All zero by default: a perfect
/// gyro triad.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GyroConfig {
    /// Systematic scale-factor errors ΔS per axis \[ppm\], within ±100 000.
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub scale_factor_ppm: [f64; 3],
    /// 1σ of the per-run random scale-factor error δS \[ppm\], within [0, 10 000].
    pub scale_factor_sigma_ppm: f64,
    /// Non-orthogonality / mounting angles of paper eq. 2 \[arcsec\], each within ±3600.
    pub misalignment_arcsec: NonOrthogonality,
    /// Systematic bias Δ per axis [°/h].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub bias_deg_per_h: [f64; 3],
    /// 1σ of the per-run turn-on bias [°/h].
    pub turn_on_bias_sigma_deg_per_h: f64,
    /// Random part δ(t).
    pub noise: GyroNoiseConfig,
    /// Output quantisation step [°/h]; 0 = none.
    pub lsb_deg_per_h: f64,
}

/// Accelerometer triad errors (paper eqs. 1–2) in human units. All zero by default: a
/// perfect accelerometer triad.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AccelConfig {
    /// Systematic scale-factor errors ΔS per axis \[ppm\], within ±100 000.
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub scale_factor_ppm: [f64; 3],
    /// 1σ of the per-run random scale-factor error δS \[ppm\], within [0, 10 000].
    pub scale_factor_sigma_ppm: f64,
    /// Non-orthogonality / mounting angles of paper eq. 2 \[arcsec\], each within ±3600.
    pub misalignment_arcsec: NonOrthogonality,
    /// Systematic bias Δ per axis \[µg\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub bias_ug: [f64; 3],
    /// 1σ of the per-run turn-on bias \[µg\].
    pub turn_on_bias_sigma_ug: f64,
    /// Random part δ(t).
    pub noise: AccelNoiseConfig,
    /// Output quantisation step \[µg\]; 0 = none.
    pub lsb_ug: f64,
}

/// A triad's errors in SI, the common form of [`GyroConfig`] and [`AccelConfig`].
struct TriadErrors {
    scale_factor: [f64; 3],
    scale_factor_sigma: f64,
    non_orthogonality: NonOrthogonality,
    bias: [f64; 3],
    turn_on_bias_sigma: f64,
    noise: NoiseModel,
    lsb: f64,
}

/// Checks the fields the two triad configs share (scale factors, angles), named under `p`.
fn validate_common(
    p: &str,
    scale_factor_ppm: &[f64; 3],
    sigma_ppm: f64,
    angles: &NonOrthogonality,
) -> Result<()> {
    for (i, &v) in scale_factor_ppm.iter().enumerate() {
        within(
            format!("{p}.scale_factor_ppm[{i}]"),
            v,
            -1e5,
            1e5,
            "must be within [-100000, 100000] ppm",
        )?;
    }
    within(
        format!("{p}.scale_factor_sigma_ppm"),
        sigma_ppm,
        0.0,
        1e4,
        "must be within [0, 10000] ppm",
    )?;
    for (name, v) in angles.fields() {
        within(
            format!("{p}.misalignment_arcsec.{name}"),
            v,
            -3600.0,
            3600.0,
            "must be within [-3600, 3600] arcsec (a first-order small-angle model)",
        )?;
    }
    Ok(())
}

impl GyroConfig {
    /// Checks every field; errors name it as `gyro.<field>`.
    pub fn validate(&self) -> Result<()> {
        validate_common(
            "gyro",
            &self.scale_factor_ppm,
            self.scale_factor_sigma_ppm,
            &self.misalignment_arcsec,
        )?;
        finite3("gyro.bias_deg_per_h", &self.bias_deg_per_h)?;
        coefficient(
            "gyro.turn_on_bias_sigma_deg_per_h",
            self.turn_on_bias_sigma_deg_per_h,
        )?;
        self.noise.validate().map_err(|e| e.at("gyro.noise"))?;
        non_negative("gyro.lsb_deg_per_h", self.lsb_deg_per_h)?;
        Ok(())
    }

    /// Builds one run's gyro triad sampled at `fs` \[Hz\], drawing its per-run quantities
    /// from `rng` (module doc for the order). Outputs in rad/s.
    pub fn build<R: Rng + ?Sized>(&self, fs: f64, rng: &mut R) -> Result<Triad> {
        self.validate()?;
        self.triad(fs, rng)
    }

    /// [`Self::build`] of a validated config.
    pub(crate) fn triad<R: Rng + ?Sized>(&self, fs: f64, rng: &mut R) -> Result<Triad> {
        let errors = TriadErrors {
            scale_factor: self.scale_factor_ppm.map(|v| v * PPM),
            scale_factor_sigma: self.scale_factor_sigma_ppm * PPM,
            non_orthogonality: self.misalignment_arcsec.scaled(ARCSEC),
            bias: self.bias_deg_per_h.map(|v| v * DEG_PER_H),
            turn_on_bias_sigma: self.turn_on_bias_sigma_deg_per_h * DEG_PER_H,
            noise: self.noise.to_model(),
            lsb: self.lsb_deg_per_h * DEG_PER_H,
        };
        Triad::new(&errors, "gyro", fs, rng)
    }
}

impl AccelConfig {
    /// Checks every field; errors name it as `accel.<field>`.
    pub fn validate(&self) -> Result<()> {
        validate_common(
            "accel",
            &self.scale_factor_ppm,
            self.scale_factor_sigma_ppm,
            &self.misalignment_arcsec,
        )?;
        finite3("accel.bias_ug", &self.bias_ug)?;
        coefficient("accel.turn_on_bias_sigma_ug", self.turn_on_bias_sigma_ug)?;
        self.noise.validate().map_err(|e| e.at("accel.noise"))?;
        non_negative("accel.lsb_ug", self.lsb_ug)?;
        Ok(())
    }

    /// Builds one run's accelerometer triad sampled at `fs` \[Hz\], drawing its per-run
    /// quantities from `rng` (module doc for the order). Outputs in m/s².
    pub fn build<R: Rng + ?Sized>(&self, fs: f64, rng: &mut R) -> Result<Triad> {
        self.validate()?;
        self.triad(fs, rng)
    }

    /// [`Self::build`] of a validated config.
    pub(crate) fn triad<R: Rng + ?Sized>(&self, fs: f64, rng: &mut R) -> Result<Triad> {
        let errors = TriadErrors {
            scale_factor: self.scale_factor_ppm.map(|v| v * PPM),
            scale_factor_sigma: self.scale_factor_sigma_ppm * PPM,
            non_orthogonality: self.misalignment_arcsec.scaled(ARCSEC),
            bias: self.bias_ug.map(|v| v * UG),
            turn_on_bias_sigma: self.turn_on_bias_sigma_ug * UG,
            noise: self.noise.to_model(),
            lsb: self.lsb_ug * UG,
        };
        Triad::new(&errors, "accel", fs, rng)
    }
}

/// One run's sensor triad: the model of paper eqs. 1–2 with its per-run draws made.
///
/// ```
/// use gyroalign_platform::sensor::GyroConfig;
/// use nalgebra::Vector3;
/// use rand::SeedableRng;
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let cfg = GyroConfig { bias_deg_per_h: [0.0, 0.0, 1.0], ..GyroConfig::default() };
/// let mut gyro = cfg.build(100.0, &mut rng).unwrap();
/// let m = gyro.measure(&Vector3::zeros(), &mut rng);
/// assert!((m.z - 1.0_f64.to_radians() / 3600.0).abs() < 1e-18);
/// ```
#[derive(Debug, Clone)]
pub struct Triad {
    /// `K = diag(1 + ΔS + δS) · M`.
    k: Matrix3<f64>,
    k_inv: Matrix3<f64>,
    /// `K` is diagonal (no non-orthogonality): the products are element-wise.
    diagonal: bool,
    /// `Δ + δ_on`.
    bias: Vector3<f64>,
    noise: [NoiseStream; 3],
    noisy: bool,
    /// Its per-run draws or its noise matter (a sigma or a noise term is not zero).
    random: bool,
    /// `Some(c)` when each stream is the single white term `c w_k` (the usual case), drawn
    /// inline by [`Self::draw_noise`].
    white: Option<f64>,
    lsb: f64,
    inv_lsb: f64,
}

/// What a triad's noise is drawn from ([`Triad::draw_noise`]).
pub(crate) enum NoiseSource<'a> {
    /// Nothing: the noise is zero.
    Silent,
    /// Three standard normals times this scale.
    White(f64),
    /// The three streams.
    Streams(&'a [NoiseStream; 3]),
}

/// The scale `c` of the streams [`NoiseStream::new`] builds for `model` at `fs` when they
/// are one white term `c w_k` (stateless: drawing `c` times a standard normal is the
/// stream), else `None`. The term is built by the noise crate itself, so `c` is its.
fn single_white_scale<R: Rng + ?Sized>(model: &NoiseModel, fs: f64, rng: &mut R) -> Option<f64> {
    if model.rate_ramp > 0.0 || model.gauss_markov.iter().any(|g| g.sigma > 0.0) {
        return None;
    }
    match model.power_laws(fs).as_slice() {
        // A white term draws nothing when built.
        [pl] if pl.color() == Color::White => {
            match Term::power_law(pl, fs, model.flicker_low_hz, rng) {
                Ok(Term::White { c }) => Some(c),
                _ => None,
            }
        }
        _ => None,
    }
}

impl Triad {
    fn new<R: Rng + ?Sized>(e: &TriadErrors, name: &str, fs: f64, rng: &mut R) -> Result<Self> {
        let fs = positive("fs", fs)?;
        if e.noise.flicker_low_hz > fs / 20.0 {
            return Err(PlatformError::invalid(
                format!("{name}.noise.flicker_low_hz"),
                e.noise.flicker_low_hz,
                "must be <= 1/(20 dt) (at least a decade and a half of power law)",
            ));
        }
        let d_s: [f64; 3] = std::array::from_fn(|_| gauss(rng));
        let d_on: [f64; 3] = std::array::from_fn(|_| gauss(rng));
        let scale =
            Vector3::from_fn(|i, _| 1.0 + e.scale_factor[i] + e.scale_factor_sigma * d_s[i]);
        let k = Matrix3::from_diagonal(&scale) * e.non_orthogonality.matrix();
        let k_inv = k.try_inverse().ok_or_else(|| {
            PlatformError::invalid(
                format!("{name}.scale_factor_ppm"),
                format!("{scale:?} (drawn)"),
                "the scale-factor and misalignment matrix must be invertible",
            )
        })?;
        let bias = Vector3::from_fn(|i, _| e.bias[i] + e.turn_on_bias_sigma * d_on[i]);
        let mut stream = || {
            NoiseStream::new(&e.noise, fs, rng).map_err(|source| PlatformError::Noise {
                field: format!("{name}.noise"),
                source,
            })
        };
        let noise = [stream()?, stream()?, stream()?];
        let noisy = noise.iter().any(|s| !s.is_silent());
        let white = single_white_scale(&e.noise, fs, rng);
        Ok(Self {
            k,
            k_inv,
            diagonal: k == Matrix3::from_diagonal(&k.diagonal()),
            bias,
            noise,
            noisy,
            random: noisy || e.scale_factor_sigma > 0.0 || e.turn_on_bias_sigma > 0.0,
            white,
            lsb: e.lsb,
            inv_lsb: if e.lsb > 0.0 { 1.0 / e.lsb } else { 0.0 },
        })
    }

    /// `K = diag(1 + ΔS + δS) · M` of this run \[dimensionless\].
    pub fn scale_and_misalignment(&self) -> &Matrix3<f64> {
        &self.k
    }

    /// `Δ + δ_on` of this run [rad/s or m/s²].
    pub fn bias(&self) -> &Vector3<f64> {
        &self.bias
    }

    /// Whether the triad depends on its random draws: a per-run sigma or a noise term is
    /// not zero. When it does not, every RNG builds the same triad, with zero noise.
    pub fn is_random(&self) -> bool {
        self.random
    }

    /// Draws this step's random part δ(t) for x, y, z [rad/s or m/s²]; draws nothing when
    /// the noise model is empty.
    #[inline(always)]
    pub fn draw_noise<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Vector3<f64> {
        if let Some(c) = self.white {
            let w: Vector3<f64> = Vector3::new(gauss(rng), gauss(rng), gauss(rng));
            return w * c;
        }
        if !self.noisy {
            return Vector3::zeros();
        }
        let [x, y, z] = &mut self.noise;
        Vector3::new(x.next(rng), y.next(rng), z.next(rng))
    }

    /// What [`Self::draw_noise`] draws from (for the lockstep engine's draws).
    pub(crate) fn noise_source(&self) -> NoiseSource<'_> {
        match (self.white, self.noisy) {
            (Some(c), _) => NoiseSource::White(c),
            (None, false) => NoiseSource::Silent,
            (None, true) => NoiseSource::Streams(&self.noise),
        }
    }

    /// The output `m = K x + Δ + δ_on + noise`, quantised to the LSB when one is set.
    #[inline]
    pub fn output(&self, x: &Vector3<f64>, noise: &Vector3<f64>) -> Vector3<f64> {
        let kx = if self.diagonal {
            self.k.diagonal().component_mul(x)
        } else {
            self.k * x
        };
        self.quantize(&(kx + self.bias + noise))
    }

    /// `m` rounded to a multiple of the LSB (unchanged when there is none).
    #[inline]
    pub(crate) fn quantize(&self, m: &Vector3<f64>) -> Vector3<f64> {
        if self.lsb > 0.0 {
            m.map(|v| round(v * self.inv_lsb) * self.lsb)
        } else {
            *m
        }
    }

    /// The true input `x` whose unquantised output is `m`: `K⁻¹(m − Δ − δ_on − noise)` —
    /// what a loop that nulls this sensor's output against `m` makes the input.
    #[inline]
    pub fn input(&self, m: &Vector3<f64>, noise: &Vector3<f64>) -> Vector3<f64> {
        let v = m - self.bias - noise;
        if self.diagonal {
            self.k_inv.diagonal().component_mul(&v)
        } else {
            self.k_inv * v
        }
    }

    /// `(K_ii, (K⁻¹)_ii, Δ + δ_on)` when `K` is diagonal and the output is not quantised:
    /// then [`Self::output`] and [`Self::input`] are element-wise, as the lockstep kernel
    /// computes them ([`crate::plant::PlantLanes`]).
    pub(crate) fn elementwise(&self) -> Option<([f64; 3], [f64; 3], [f64; 3])> {
        (self.diagonal && self.lsb == 0.0).then(|| {
            let (k, k_inv) = (self.k.diagonal(), self.k_inv.diagonal());
            (
                [k.x, k.y, k.z],
                [k_inv.x, k_inv.y, k_inv.z],
                [self.bias.x, self.bias.y, self.bias.z],
            )
        })
    }

    /// Draws the noise and returns the output for the true input `x`.
    #[inline]
    pub fn measure<R: Rng + ?Sized>(&mut self, x: &Vector3<f64>, rng: &mut R) -> Vector3<f64> {
        let n = self.draw_noise(rng);
        self.output(x, &n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn si_round_trip_of_the_noise_configs() {
        let g = GyroNoiseConfig {
            angle_quantization_arcsec: 0.1,
            arw_deg_per_sqrt_h: 1e-3,
            bias_instability_deg_per_h: 2e-3,
            rrw_deg_per_h_per_sqrt_h: 3e-3,
            rate_ramp_deg_per_h2: 4e-3,
            flicker_angle_deg_per_h_per_hz: 5e-3,
            gauss_markov: vec![GyroGaussMarkov {
                sigma_deg_per_h: 6e-3,
                correlation_time_s: 7.0,
            }],
            flicker_low_hz: 1e-3,
        };
        let m = g.to_model();
        assert!((m.random_walk - 1e-3 * std::f64::consts::PI / 180.0 / 60.0).abs() < 1e-20);
        let back = GyroNoiseConfig::from_model(&m);
        assert!((back.flicker_angle_deg_per_h_per_hz - 5e-3).abs() < 1e-17);
        assert!((back.rrw_deg_per_h_per_sqrt_h - 3e-3).abs() < 1e-17);
        assert!((back.gauss_markov[0].sigma_deg_per_h - 6e-3).abs() < 1e-17);
        let a = AccelNoiseConfig {
            vrw_m_per_s_per_sqrt_h: 6e-4,
            bias_instability_ug: 10.0,
            ..AccelNoiseConfig::default()
        };
        let m = a.to_model();
        assert!((m.random_walk - 1e-5).abs() < 1e-20);
        assert!((m.bias_instability - 9.80665e-5).abs() < 1e-18);
        assert_eq!(AccelNoiseConfig::from_model(&m).bias_instability_ug, 10.0);
    }

    #[test]
    fn zero_sigma_still_draws_the_six_normals() {
        let mut a = Xoshiro256PlusPlus::seed_from_u64(9);
        let mut b = a.clone();
        GyroConfig::default().build(100.0, &mut a).unwrap();
        for _ in 0..6 {
            let _: f64 = b.sample(StandardNormal);
        }
        assert_eq!(a, b);
    }

    #[test]
    fn inline_white_noise_is_the_noise_streams() {
        // The inline draw of a white-only model against the noise crate's streams, and a
        // model with more terms keeps the streams.
        let fs = 100.0;
        let cfg = GyroConfig {
            noise: GyroNoiseConfig {
                arw_deg_per_sqrt_h: 1e-3,
                ..GyroNoiseConfig::default()
            },
            ..GyroConfig::default()
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut triad = cfg.build(fs, &mut rng).unwrap();
        assert!(triad.white.is_some());
        let model = cfg.noise.to_model();
        let mut streams: [NoiseStream; 3] = std::array::from_fn(|_| {
            NoiseStream::new(&model, fs, &mut Xoshiro256PlusPlus::seed_from_u64(0)).unwrap()
        });
        let mut other = rng.clone();
        for _ in 0..1000 {
            let n = triad.draw_noise(&mut rng);
            for (i, s) in streams.iter_mut().enumerate() {
                assert_eq!(n[i].to_bits(), s.next(&mut other).to_bits());
            }
        }
        assert_eq!(rng, other);
        let cfg = GyroConfig {
            noise: GyroNoiseConfig {
                arw_deg_per_sqrt_h: 1e-3,
                rrw_deg_per_h_per_sqrt_h: 1e-3,
                ..GyroNoiseConfig::default()
            },
            ..GyroConfig::default()
        };
        assert!(cfg.build(fs, &mut rng).unwrap().white.is_none());
    }

    #[test]
    fn flicker_band_is_checked_against_the_sample_rate() {
        let cfg = AccelConfig {
            noise: AccelNoiseConfig {
                flicker_low_hz: 10.0,
                ..AccelNoiseConfig::default()
            },
            ..AccelConfig::default()
        };
        let e = cfg
            .build(100.0, &mut Xoshiro256PlusPlus::seed_from_u64(1))
            .unwrap_err();
        assert!(
            e.to_string().starts_with("accel.noise.flicker_low_hz = 10"),
            "{e}"
        );
    }
}
