//! Gimbal geometry, gimbal angles ↔ attitude, gimbal lock, and the angle sensors.
//!
//! # Geometry
//!
//! Three gimbals carry the platform on the base (the vehicle body, frame b):
//! * **outer** gimbal: turns about the base's x_b axis by α₀;
//! * **middle** gimbal: turns about the outer gimbal's y axis by α₁;
//! * **inner** gimbal = the platform: turns about the middle gimbal's z axis by α₂, which
//!   is the **platform's vertical** z_p.
//!
//! So `C_p^b = R_x(α₀) · R_y(α₁) · R_z(α₂)` ([`attitude`]), and with all angles zero the
//! platform axes are the body axes. Angles are in rad, outer and inner in (−π, π], middle
//! in [−π/2, π/2] ([`angles`]). The platform's attitude in n is `C_p^n = C_b^n · C_p^b`;
//! an algorithm that knows the geometry but not the base attitude can still turn the
//! platform by a wanted rotation `D` (in platform axes) with `angles(attitude(α) · D)`,
//! and the small-rotation relation is `ω_bp^p = J(α) · α̇` ([`rate_axes`]).
//!
//! **Gimbal lock.** At α₁ = ±90° the outer and inner axes line up: one degree of freedom
//! is lost and α₀, α₂ are no longer separately defined. Every conversion here and every
//! plant step reports [`PlatformError::GimbalLock`] when |α₁| exceeds
//! `90° − lock_margin_deg`, instead of returning an ill-defined angle.
//!
//! **Angle sensors.** Each axis reads `round((α + bias + σ w) / lsb) · lsb`, wrapped to
//! (−π, π], with w a standard normal drawn per step (outer, middle, inner) when σ > 0.

use crate::error::{PlatformError, Result, finite3, non_negative};
use crate::frames;
use crate::servo::ServoConfig;
use crate::units::{ARCSEC, DEG};
use gyroalign_noise::gauss::gauss;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// `C_p^b` of gimbal angles (α₀ outer, α₁ middle, α₂ inner) \[rad\] (module doc).
pub fn attitude(angles: &Vector3<f64>) -> UnitQuaternion<f64> {
    frames::rotation_xyz(angles)
}

/// The gimbal angles \[rad\] of `C_p^b`, or [`PlatformError::GimbalLock`] when the middle
/// angle is beyond `π/2 − lock_margin` \[rad\].
pub fn angles(attitude_pb: &UnitQuaternion<f64>, lock_margin: f64) -> Result<Vector3<f64>> {
    let p = pairs(attitude_pb);
    check_lock(p[1].1.atan2(p[1].0), lock_margin)?;
    Ok(exact(&p))
}

/// `J(α)` \[dimensionless\]: its columns are the outer, middle and inner gimbal axes in
/// platform axes, so that the platform's angular velocity relative to the base is
/// `ω_bp^p = J(α) α̇` [rad/s]. Singular at gimbal lock.
pub fn rate_axes(angles: &Vector3<f64>) -> Matrix3<f64> {
    frames::rate_axes_xyz(angles)
}

/// [`PlatformError::GimbalLock`] if |middle| > π/2 − margin \[rad\].
pub(crate) fn check_lock(middle: f64, lock_margin: f64) -> Result<()> {
    if middle.abs() > FRAC_PI_2 - lock_margin {
        Err(PlatformError::GimbalLock {
            middle_deg: middle / DEG,
            limit_deg: 90.0 - lock_margin / DEG,
        })
    } else {
        Ok(())
    }
}

/// For each gimbal angle θ, a pair `(x, y) ∝ (cos θ, sin θ)` from the elements of
/// `C = C_p^b = R_x(α₀)R_y(α₁)R_z(α₂)`: outer `(C₂₂, −C₁₂)`, middle
/// `(√(C₀₀² + C₀₁²), C₀₂)`, inner `(C₀₀, −C₀₁)`.
#[inline]
fn pairs(q: &UnitQuaternion<f64>) -> [(f64, f64); 3] {
    let q = q.quaternion();
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let c00 = 1.0 - 2.0 * (y * y + z * z);
    let c01 = 2.0 * (x * y - w * z);
    let c02 = 2.0 * (x * z + w * y);
    let c12 = 2.0 * (y * z - w * x);
    let c22 = 1.0 - 2.0 * (x * x + y * y);
    [
        (c22, -c12),
        ((c00 * c00 + c01 * c01).sqrt(), c02),
        (c00, -c01),
    ]
}

fn exact(p: &[(f64, f64); 3]) -> Vector3<f64> {
    Vector3::from_fn(|i, _| p[i].1.atan2(p[i].0))
}

/// `a` \[rad\] wrapped to (−π, π].
#[inline]
pub(crate) fn wrap(a: f64) -> f64 {
    let w = a - TAU * round(a * (1.0 / TAU));
    if w <= -PI { w + TAU } else { w }
}

/// Exactly [`f64::round`] (half away from zero), without the library call that x86-64
/// makes for it when SSE4.1 is not enabled: below 2⁵², `x ± (½ − 2⁻⁵⁴)` truncated (the
/// sum rounds up to the next integer exactly when the fraction is at least ½), the sign
/// kept for −0; from 2⁵² on every `f64` is an integer.
#[inline]
pub(crate) fn round(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        ((x + 0.499_999_999_999_999_94_f64.copysign(x)) as i64 as f64).copysign(x)
    } else {
        x
    }
}

/// Errors of the three gimbal angle sensors (outer, middle, inner). Ideal by default.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AngleSensorConfig {
    /// Constant bias per axis \[arcsec\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub bias_arcsec: [f64; 3],
    /// White noise 1σ per reading \[arcsec\].
    pub noise_arcsec: f64,
    /// Quantisation step \[arcsec\]; 0 = none.
    pub lsb_arcsec: f64,
}

/// The gimbal: lock margin, servo motors, angle sensors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GimbalConfig {
    /// Gimbal lock is reported when |middle angle| > 90° − this \[deg\], within (0, 90).
    /// Default 5°.
    pub lock_margin_deg: f64,
    /// The per-axis servo of servo (caged) mode.
    pub servo: ServoConfig,
    /// The angle sensors.
    pub angle_sensor: AngleSensorConfig,
}

impl Default for GimbalConfig {
    fn default() -> Self {
        Self {
            lock_margin_deg: 5.0,
            servo: ServoConfig::default(),
            angle_sensor: AngleSensorConfig::default(),
        }
    }
}

impl GimbalConfig {
    /// Checks every field; errors name it as `gimbal.<field>`.
    pub fn validate(&self) -> Result<()> {
        let m = self.lock_margin_deg;
        if !(m > 0.0 && m < 90.0) {
            return Err(PlatformError::invalid(
                "gimbal.lock_margin_deg",
                m,
                "must be within (0, 90) deg",
            ));
        }
        self.servo.validate()?;
        let s = &self.angle_sensor;
        finite3("gimbal.angle_sensor.bias_arcsec", &s.bias_arcsec)?;
        non_negative("gimbal.angle_sensor.noise_arcsec", s.noise_arcsec)?;
        non_negative("gimbal.angle_sensor.lsb_arcsec", s.lsb_arcsec)?;
        Ok(())
    }
}

/// The three angle sensors in SI.
#[derive(Debug, Clone)]
pub(crate) struct AngleSensor {
    /// No bias, noise or quantisation: a reading is the true angle.
    ideal: bool,
    bias: Vector3<f64>,
    sigma: f64,
    lsb: f64,
    inv_lsb: f64,
}

impl AngleSensor {
    pub(crate) fn new(c: &AngleSensorConfig) -> Self {
        let lsb = c.lsb_arcsec * ARCSEC;
        Self {
            ideal: *c == AngleSensorConfig::default(),
            bias: Vector3::from(c.bias_arcsec) * ARCSEC,
            sigma: c.noise_arcsec * ARCSEC,
            lsb,
            inv_lsb: if lsb > 0.0 { 1.0 / lsb } else { 0.0 },
        }
    }

    /// `true` if a reading is the true angle (no bias, noise or quantisation).
    pub(crate) fn is_ideal(&self) -> bool {
        self.ideal
    }

    /// `true` if the readings carry noise.
    pub(crate) fn is_random(&self) -> bool {
        self.sigma > 0.0
    }

    /// The σ of the readings' white noise \[rad\] ([`Self::draw_noise`]).
    pub(crate) fn sigma(&self) -> f64 {
        self.sigma
    }

    /// This step's noise \[rad\] (outer, middle, inner): three normal draws when σ > 0,
    /// none otherwise.
    #[inline(always)]
    pub(crate) fn draw_noise<R: Rng + ?Sized>(&self, rng: &mut R) -> Vector3<f64> {
        if self.sigma > 0.0 {
            Vector3::from_fn(|_, _| self.sigma * gauss(rng))
        } else {
            Vector3::zeros()
        }
    }

    /// The error of this step's readings, with its `noise` ([`Self::draw_noise`]); `None`
    /// for ideal sensors (a reading is the true angle).
    #[inline(always)]
    pub(crate) fn error(&self, noise: &Vector3<f64>) -> Option<AngleError> {
        (!self.ideal).then(|| AngleError {
            offset: if self.sigma > 0.0 {
                self.bias + noise
            } else {
                self.bias
            },
            lsb: self.lsb,
            inv_lsb: self.inv_lsb,
        })
    }
}

/// The angle sensors' error at one step: the bias plus that step's noise, then the
/// quantisation (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngleError {
    /// `bias + σ w` \[rad\].
    offset: Vector3<f64>,
    /// Quantisation step \[rad\]; 0 = none.
    lsb: f64,
    inv_lsb: f64,
}

impl AngleError {
    /// The readings \[rad\] of true angles `a` \[rad\], in (−π, π].
    fn apply(&self, a: &Vector3<f64>) -> Vector3<f64> {
        let mut r = a + self.offset;
        if self.lsb > 0.0 {
            r = r.map(|v| round(v * self.inv_lsb) * self.lsb);
        }
        r.map(wrap)
    }
}

/// The true gimbal angles at the end of a step, as the plant holds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TrueAngles {
    /// The angles \[rad\] (servo mode: the servo's own), in (−π, π].
    Known(Vector3<f64>),
    /// `C_p^n` and `C_n^b` (stabilized mode): the angles of `C_p^b = C_n^b C_p^n`,
    /// formed only when read.
    Of {
        attitude: UnitQuaternion<f64>,
        base_inv: UnitQuaternion<f64>,
    },
}

impl TrueAngles {
    /// The angles \[rad\]: outer and inner in (−π, π], middle in [−π/2, π/2] (in stabilized
    /// mode three `atan2` of [`pairs`], exact to round-off for any attitude; the plant has
    /// checked for gimbal lock).
    pub(crate) fn angles(&self) -> Vector3<f64> {
        match self {
            Self::Known(a) => *a,
            Self::Of { attitude, base_inv } => exact(&pairs(&(base_inv * attitude))),
        }
    }
}

/// One step's angle-sensor readings, formed when read ([`crate::Measurement::gimbal`]):
/// an algorithm that never reads them in stabilized mode (most do not) never pays the
/// three `atan2` they take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Readout {
    pub(crate) angles: TrueAngles,
    pub(crate) error: Option<AngleError>,
}

impl Readout {
    /// The readings \[rad\], in (−π, π].
    pub(crate) fn read(&self) -> Vector3<f64> {
        let a = self.angles.angles();
        self.error.map_or(a, |e| e.apply(&a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn round_is_the_library_round() {
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
            4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            2_251_799_813_685_247.5,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
        ];
        let mut x = 1e-3;
        while x < 1e17 {
            for d in [-2.0, -1.0, 0.0, 1.0, 2.0] {
                let v = x + d * x * f64::EPSILON;
                cases.extend([v, -v, v + 0.5, -(v + 0.5), v.floor() + 0.5]);
            }
            x *= 1.37;
        }
        for v in cases {
            assert_eq!(round(v).to_bits(), v.round().to_bits(), "{v:e}");
        }
        assert!(round(f64::NAN).is_nan());
    }

    #[test]
    fn wrap_lands_in_the_half_open_range() {
        for &(a, w) in &[
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (7.0, 7.0 - TAU),
            (-1e3, -1e3 + 159.0 * TAU),
        ] {
            assert!((wrap(a) - w).abs() < 1e-12, "{a}: {}", wrap(a));
        }
    }

    #[test]
    fn angle_sensor_bias_and_quantisation() {
        let s = AngleSensor::new(&AngleSensorConfig {
            bias_arcsec: [1.0, -2.0, 0.0],
            noise_arcsec: 0.0,
            lsb_arcsec: 0.5,
        });
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let noise = s.draw_noise(&mut rng);
        assert_eq!(noise, Vector3::zeros());
        let r = Readout {
            angles: TrueAngles::Known(Vector3::new(10.2 * ARCSEC, 0.0, PI - 0.1 * ARCSEC)),
            error: s.error(&noise),
        }
        .read();
        assert!((r.x / ARCSEC - 11.0).abs() < 1e-9);
        assert!((r.y / ARCSEC + 2.0).abs() < 1e-9);
        // π − 0.1″ quantises to a multiple of 0.5″, close to ±π.
        assert!((r.z.abs() - PI).abs() < 0.5 * ARCSEC);
    }
}
