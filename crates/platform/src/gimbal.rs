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
//! in [−π/2, π/2] ([`angles`]). The platform's attitude in n is
//! `C_p^n = C_b^n · C_p^b`; an algorithm that knows the geometry but not the base attitude
//! can still turn the platform by a wanted rotation `D` (in platform axes) with
//! `angles(attitude(α) · D)`, and the small-rotation relation is
//! `ω_bp^p = J(α) · α̇` ([`rate_axes`]).
//!
//! # Gimbal lock
//!
//! At α₁ = ±90° the outer and inner axes line up: one degree of freedom is lost and α₀, α₂
//! are no longer separately defined. Every conversion here and every plant step reports
//! [`PlatformError::GimbalLock`] when |α₁| exceeds `90° − lock_margin_deg`, instead of
//! returning an ill-defined angle.
//!
//! # Angle sensors
//!
//! Each axis reads `round((α + bias + σ w) / lsb) · lsb`, wrapped to (−π, π], with w a
//! standard normal drawn per step (outer, middle, inner) when σ > 0.

use crate::error::{PlatformError, Result, finite3, non_negative};
use crate::frames;
use crate::servo::ServoConfig;
use crate::units::{ARCSEC, DEG};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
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
    let w = a - TAU * (a * (1.0 / TAU)).round();
    if w <= -PI { w + TAU } else { w }
}

/// `a` wrapped to (−π, π], for `a` within one turn of that range.
#[inline]
fn wrap_near(a: f64) -> f64 {
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Steps between exact re-evaluations of the tracked angles.
const ANCHOR_EVERY: u32 = 1024;
/// Largest `tan Δθ` per step handled by the series (`atan u` to `u⁵`, relative error
/// `u⁶/7 < 2·10⁻¹⁹`); larger changes (over 0.057° per step) fall back to `atan2`.
const TRACK_MAX_TAN: f64 = 1e-3;

/// The gimbal angles of a slowly changing `C_p^b`, without an `atan2` per step.
///
/// Each step adds to the previous angle the exact angle between the previous and the new
/// `(x, y)` pair of [`pairs`], `atan(cross/dot)` by its series; the sum telescopes to the
/// new pair's angle, with only round-off accumulating, and an exact `atan2` every
/// [`ANCHOR_EVERY`] steps bounds that to below 10⁻¹² rad.
#[derive(Debug, Clone)]
pub(crate) struct AngleTracker {
    angles: Vector3<f64>,
    prev: [(f64, f64); 3],
    since_anchor: u32,
}

impl AngleTracker {
    pub(crate) fn new(attitude_pb: &UnitQuaternion<f64>) -> Self {
        let prev = pairs(attitude_pb);
        Self {
            angles: exact(&prev),
            prev,
            since_anchor: 0,
        }
    }

    /// The gimbal angles of the new `C_p^b`; the middle one is valid for any attitude, the
    /// others only away from gimbal lock (which the caller checks on the middle angle).
    #[inline]
    pub(crate) fn update(&mut self, attitude_pb: &UnitQuaternion<f64>) -> Vector3<f64> {
        let p = pairs(attitude_pb);
        self.since_anchor += 1;
        if self.since_anchor >= ANCHOR_EVERY {
            self.angles = exact(&p);
            self.since_anchor = 0;
        } else {
            let a = &mut self.angles;
            a.x = track(a.x, self.prev[0], p[0]);
            a.y = track(a.y, self.prev[1], p[1]);
            a.z = track(a.z, self.prev[2], p[2]);
        }
        self.prev = p;
        self.angles
    }
}

/// The angle of pair `p` given the angle of the previous pair `p0`: `angle + atan(tan Δ)`.
#[inline(always)]
fn track(angle: f64, (x0, y0): (f64, f64), (x, y): (f64, f64)) -> f64 {
    let cross = y * x0 - x * y0;
    let dot = x * x0 + y * y0;
    if dot > 0.0 && cross.abs() < TRACK_MAX_TAN * dot {
        let u = cross / dot;
        let u2 = u * u;
        wrap_near(angle + u * (1.0 - u2 * (1.0 / 3.0 - u2 * (1.0 / 5.0))))
    } else {
        y.atan2(x)
    }
}

/// Errors of the three gimbal angle sensors (outer, middle, inner). Ideal by default.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AngleSensorConfig {
    /// Constant bias per axis \[arcsec\].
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

    /// The readings \[rad\] of true angles `a` \[rad\], in (−π, π] (so are `a`).
    #[inline]
    pub(crate) fn read<R: Rng + ?Sized>(&self, a: &Vector3<f64>, rng: &mut R) -> Vector3<f64> {
        if self.ideal {
            return *a;
        }
        let mut r = a + self.bias;
        if self.sigma > 0.0 {
            r += Vector3::from_fn(|_, _| self.sigma * rng.sample::<f64, _>(StandardNormal));
        }
        if self.lsb > 0.0 {
            r = r.map(|v| (v * self.inv_lsb).round() * self.lsb);
        }
        r.map(wrap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn tracker_follows_atan2_over_many_turns() {
        // Inner gimbal spinning (wrapping many times), outer and middle wobbling.
        let mut t = AngleTracker::new(&attitude(&Vector3::new(0.1, 0.2, 0.3)));
        let mut worst: f64 = 0.0;
        for k in 1..20_000 {
            let s = k as f64 * 1e-3;
            let a = Vector3::new(
                0.1 + 0.3 * s.sin(),
                0.2 * (0.7 * s).cos(),
                wrap(0.3 + 5.0 * s),
            );
            let got = t.update(&attitude(&a));
            let want = angles(&attitude(&a), 5.0 * DEG).unwrap();
            for i in 0..3 {
                worst = worst.max(wrap(got[i] - want[i]).abs());
                assert!(got[i] > -PI && got[i] <= PI);
            }
        }
        assert!(worst < 1e-13, "{worst}");
        // A jump larger than the series handles falls back to atan2.
        let a = Vector3::new(1.0, -0.5, -2.0);
        let got = t.update(&attitude(&a));
        assert!((got - a).norm() < 1e-14);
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
        let r = s.read(
            &Vector3::new(10.2 * ARCSEC, 0.0, PI - 0.1 * ARCSEC),
            &mut rng,
        );
        assert!((r.x / ARCSEC - 11.0).abs() < 1e-9);
        assert!((r.y / ARCSEC + 2.0).abs() < 1e-9);
        // π − 0.1″ quantises to a multiple of 0.5″, close to ±π.
        assert!((r.z.abs() - PI).abs() < 0.5 * ARCSEC);
    }
}
