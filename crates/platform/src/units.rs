//! Human units → SI: every conversion factor of the crate, written once.
//!
//! Configs carry human units with the unit in the key name (SPEC §1); multiplying a config
//! value by the constant of its unit gives SI (rad, rad/s, m/s², s). Dividing converts back.
//!
//! ```
//! use gyroalign_platform::units::{DEG_PER_H, ARCMIN};
//! let earth = 15.041_067 * DEG_PER_H; // rad/s
//! assert!((earth - 7.292_115e-5).abs() < 1e-10);
//! assert!((3.0 * ARCMIN - 8.726_646e-4).abs() < 1e-9);
//! ```

use std::f64::consts::PI;

/// One degree \[rad\].
pub const DEG: f64 = PI / 180.0;
/// One arc minute \[rad\].
pub const ARCMIN: f64 = DEG / 60.0;
/// One arc second \[rad\].
pub const ARCSEC: f64 = DEG / 3600.0;
/// One hour \[s\].
pub const HOUR: f64 = 3600.0;
/// One √hour [√s].
pub const SQRT_HOUR: f64 = 60.0;
/// One part per million \[dimensionless\].
pub const PPM: f64 = 1e-6;
/// Standard gravity g₀ [m/s²] (CGPM 1901), the reference of the µg unit.
pub const STANDARD_GRAVITY: f64 = 9.806_65;
/// One micro-g [m/s²] (10⁻⁶ g₀).
pub const UG: f64 = 1e-6 * STANDARD_GRAVITY;

/// 1 °/h [rad/s]: gyro bias, bias instability, Earth rate.
pub const DEG_PER_H: f64 = DEG / HOUR;
/// 1 °/√h [rad/√s]: angle random walk N.
pub const DEG_PER_SQRT_H: f64 = DEG / SQRT_HOUR;
/// 1 °/h/√h [rad/s/√s]: rate random walk K.
pub const DEG_PER_H_PER_SQRT_H: f64 = DEG_PER_H / SQRT_HOUR;
/// 1 °/h² [rad/s²]: rate ramp R.
pub const DEG_PER_H2: f64 = DEG_PER_H / HOUR;
/// 1 (°/h)/Hz [rad/s/Hz]: √h₁ of blue (flicker angle) noise, `S₁(f) = h₁ f`.
pub const DEG_PER_H_PER_HZ: f64 = DEG_PER_H;
/// 1 m/s/√h [m/s/√s]: velocity random walk N.
pub const M_PER_S_PER_SQRT_H: f64 = 1.0 / SQRT_HOUR;
/// 1 µg/√h [m/s²/√s]: acceleration random walk K.
pub const UG_PER_SQRT_H: f64 = UG / SQRT_HOUR;
/// 1 µg/h [m/s³]: accelerometer ramp R.
pub const UG_PER_H: f64 = UG / HOUR;
/// 1 µg/Hz [m/s²/Hz]: √h₁ of blue (flicker velocity) noise.
pub const UG_PER_HZ: f64 = UG;

/// Serde of a per-axis `[f64; 3]` config key that accepts exactly three numbers (serde's
/// own array reader stops after three and would silently drop a fourth).
pub(crate) fn exactly_three<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v: Vec<f64> = serde::Deserialize::deserialize(d)?;
    let n = v.len();
    <[f64; 3]>::try_from(v).map_err(|_| {
        serde::de::Error::custom(format!(
            "{n} values where one per axis (x, y, z), 3, belong"
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_against_hand_values() {
        assert!((DEG_PER_H - 4.848_136_811e-6).abs() < 1e-15);
        assert!((ARCSEC - 4.848_136_811e-6).abs() < 1e-15);
        // 1 °/√h = (π/180)/60 rad/√s.
        assert!((DEG_PER_SQRT_H - 2.908_882_087e-4).abs() < 1e-13);
        assert!((UG - 9.806_65e-6).abs() < 1e-20);
        assert_eq!(M_PER_S_PER_SQRT_H * 60.0, 1.0);
    }
}
