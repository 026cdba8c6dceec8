//! Earth model: rotation rate at the site and WGS-84 normal gravity.
//!
//! Earth rate in ENU (SPEC §1): `Ω^n = Ω (0, cos L, sin L)`, `Ω = 7.292115·10⁻⁵ rad/s`
//! (15.041 °/h; the paper's "15.047" is a misprint). Specific force at rest:
//! `f^n = (0, 0, g)` — normal gravity (gravitation plus centrifugal) is along the ellipsoid
//! normal, which is the n frame's up axis.
//!
//! Normal gravity on the WGS-84 ellipsoid by Somigliana's formula, with the second-order
//! height correction (NIMA TR8350.2, *WGS-84*, 3rd ed., ch. 4; Groves, *Principles of GNSS,
//! Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed., §2.4.7):
//!
//! `γ₀(L) = γ_e (1 + k sin²L) / √(1 − e² sin²L)`,
//! `γ(L, h) = γ₀(L) [1 − (2/a)(1 + f + m − 2f sin²L) h + (3/a²) h²]`.

use crate::error::{Result, within};
use crate::units::DEG;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Earth rotation rate Ω [rad/s] (WGS-84).
pub const EARTH_RATE: f64 = 7.292_115e-5;

/// WGS-84 defining and derived constants used by the normal gravity formula.
pub mod wgs84 {
    /// Semi-major axis a \[m\].
    pub const A: f64 = 6_378_137.0;
    /// Flattening f.
    pub const F: f64 = 1.0 / 298.257_223_563;
    /// Semi-minor axis b = a(1 − f) \[m\].
    pub const B: f64 = A * (1.0 - F);
    /// Geocentric gravitational constant GM [m³/s²].
    pub const GM: f64 = 3.986_004_418e14;
    /// First eccentricity squared e² = f(2 − f).
    pub const E2: f64 = F * (2.0 - F);
    /// Normal gravity at the equator γ_e [m/s²].
    pub const GAMMA_E: f64 = 9.780_325_335_9;
    /// Normal gravity at the poles γ_p [m/s²].
    pub const GAMMA_P: f64 = 9.832_184_937_9;
    /// Somigliana's constant k = (b γ_p − a γ_e)/(a γ_e), as published (from the unrounded
    /// γ_e, γ_p; the rounded ones above give it to 4·10⁻¹²).
    pub const K: f64 = 0.001_931_852_652_41;
    /// m = ω² a² b / GM.
    pub const M: f64 = super::EARTH_RATE * super::EARTH_RATE * A * A * B / GM;
}

/// Earth rate in the navigation frame (ENU) at geodetic latitude `latitude` \[rad\]:
/// `Ω (0, cos L, sin L)` [rad/s].
pub fn earth_rate_n(latitude: f64) -> Vector3<f64> {
    let (s, c) = latitude.sin_cos();
    Vector3::new(0.0, EARTH_RATE * c, EARTH_RATE * s)
}

/// WGS-84 normal gravity [m/s²] at geodetic latitude `latitude` \[rad\] and height
/// `height` \[m\] above the ellipsoid (Somigliana with the height correction, module doc).
pub fn normal_gravity(latitude: f64, height: f64) -> f64 {
    use wgs84::*;
    let s2 = latitude.sin().powi(2);
    let g0 = GAMMA_E * (1.0 + K * s2) / (1.0 - E2 * s2).sqrt();
    g0 * (1.0 - 2.0 / A * (1.0 + F + M - 2.0 * F * s2) * height + 3.0 / (A * A) * height * height)
}

/// Which gravity the plant uses.
///
/// TOML: `gravity = "wgs84"` or `gravity = { fixed_m_per_s2 = 9.81 }` (the paper's value).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum GravityModel {
    /// WGS-84 normal gravity at the site's latitude and height ([`normal_gravity`]).
    #[default]
    Wgs84,
    /// A fixed magnitude [m/s²].
    #[serde(rename = "fixed_m_per_s2")]
    Fixed(f64),
}

/// The launch site: where on Earth, and which gravity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SiteConfig {
    /// Geodetic latitude \[deg\], within [−90, 90]. Default 52° N.
    pub latitude_deg: f64,
    /// Height above the WGS-84 ellipsoid \[m\], within [−10 000, 100 000]. Default 0.
    pub height_m: f64,
    /// Gravity model. Default WGS-84.
    pub gravity: GravityModel,
}

impl Default for SiteConfig {
    fn default() -> Self {
        Self {
            latitude_deg: 52.0,
            height_m: 0.0,
            gravity: GravityModel::Wgs84,
        }
    }
}

impl SiteConfig {
    /// Checks every field; errors name it as `site.<field>`.
    pub fn validate(&self) -> Result<()> {
        within(
            "site.latitude_deg",
            self.latitude_deg,
            -90.0,
            90.0,
            "must be within [-90, 90] deg",
        )?;
        within(
            "site.height_m",
            self.height_m,
            -1e4,
            1e5,
            "must be within [-10000, 100000] m",
        )?;
        if let GravityModel::Fixed(g) = self.gravity {
            within(
                "site.gravity.fixed_m_per_s2",
                g,
                f64::MIN_POSITIVE,
                1000.0,
                "must be > 0 and <= 1000 m/s²",
            )?;
        }
        Ok(())
    }

    /// Latitude \[rad\].
    pub fn latitude(&self) -> f64 {
        self.latitude_deg * DEG
    }

    /// Gravity magnitude at the site [m/s²].
    pub fn gravity(&self) -> f64 {
        match self.gravity {
            GravityModel::Wgs84 => normal_gravity(self.latitude(), self.height_m),
            GravityModel::Fixed(g) => g,
        }
    }

    /// Earth rate at the site in ENU [rad/s] ([`earth_rate_n`]).
    pub fn earth_rate_n(&self) -> Vector3<f64> {
        earth_rate_n(self.latitude())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_constants_match_wgs84() {
        // TR8350.2 table 3.4 (to the digits published): k = 0.00193185265241,
        // m = 0.00344978650684,
        // e² = 0.00669437999014, b = 6356752.3142 m.
        let k =
            (wgs84::B * wgs84::GAMMA_P - wgs84::A * wgs84::GAMMA_E) / (wgs84::A * wgs84::GAMMA_E);
        assert!((wgs84::K - k).abs() < 1e-11);
        assert!((wgs84::M - 0.003_449_786_506_84).abs() < 1e-13);
        assert!((wgs84::E2 - 0.006_694_379_990_14).abs() < 5e-15);
        assert!((wgs84::B - 6_356_752.314_2).abs() < 1e-3);
    }

    #[test]
    fn height_correction_is_about_3_086_mgal_per_m() {
        // The free-air gradient near the surface: 0.3086 mGal/m = 3.086e-6 s⁻².
        let l = 45.0 * DEG;
        let grad = (normal_gravity(l, 0.0) - normal_gravity(l, 100.0)) / 100.0;
        assert!((grad - 3.086e-6).abs() < 5e-9, "{grad}");
    }

    #[test]
    fn earth_rate_components() {
        let w = earth_rate_n(0.0);
        assert_eq!(w, Vector3::new(0.0, EARTH_RATE, 0.0));
        let w = earth_rate_n(90.0 * DEG);
        assert!(w.y.abs() < 1e-20 && (w.z - EARTH_RATE).abs() < 1e-20);
    }
}
