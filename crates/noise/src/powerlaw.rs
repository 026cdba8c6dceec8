//! Power-law noise: `S₁(f) = h_α f^α` (one-sided), the five colours, and their IEEE names.

use crate::error::{NoiseError, Result, positive};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The five colours of the paper (its Table 1 and Figs. 3–4), by the exponent α of the
/// rate PSD `S(f) ∝ f^α`.
///
/// | colour | α | IEEE Std 952 term of a rate sensor | Allan slope |
/// |---|---|---|---|
/// | violet | +2 | quantization Q (white angle noise) | −1 |
/// | blue | +1 | flicker angle noise | ≈ −1 |
/// | white | 0 | angle/velocity random walk N | −1/2 |
/// | pink | −1 | bias instability B (flicker rate) | 0 |
/// | red | −2 | rate/acceleration random walk K | +1/2 |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Color {
    /// α = +2.
    Violet,
    /// α = +1.
    Blue,
    /// α = 0.
    White,
    /// α = −1.
    Pink,
    /// α = −2 (also "brown").
    Red,
}

impl Color {
    /// All five, from the highest α to the lowest.
    pub const ALL: [Color; 5] = [
        Color::Violet,
        Color::Blue,
        Color::White,
        Color::Pink,
        Color::Red,
    ];

    /// The PSD exponent α.
    pub fn alpha(self) -> i32 {
        match self {
            Color::Violet => 2,
            Color::Blue => 1,
            Color::White => 0,
            Color::Pink => -1,
            Color::Red => -2,
        }
    }

    /// The slope μ of log σ against log τ of the Allan deviation of this colour
    /// (NIST SP 1065 Table 7: μ = −(α+1)/2 for −3 < α < 1, and −1 for α ≥ 1).
    pub fn allan_slope(self) -> f64 {
        match self {
            Color::Violet | Color::Blue => -1.0,
            c => -(f64::from(c.alpha()) + 1.0) / 2.0,
        }
    }

    /// Lower-case name, as in configs.
    pub fn name(self) -> &'static str {
        match self {
            Color::Violet => "violet",
            Color::Blue => "blue",
            Color::White => "white",
            Color::Pink => "pink",
            Color::Red => "red",
        }
    }
}

impl std::fmt::Display for Color {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Color {
    type Err = NoiseError;
    fn from_str(s: &str) -> Result<Self> {
        Color::ALL
            .into_iter()
            .find(|c| c.name() == s || (s == "brown" && *c == Color::Red))
            .ok_or_else(|| {
                NoiseError::invalid("color", s, "must be violet, blue, white, pink or red")
            })
    }
}

/// A power-law noise of one colour: one-sided PSD `S₁(f) = h · f^α` in unit²/Hz.
///
/// `h` is NIST SP 1065's `h_α` (one-sided). The IEEE Std 952 constructors below convert
/// from the two-sided coefficients of a rate sensor (`S₂ = S₁/2`):
///
/// | constructor | IEEE two-sided `S₂(f)` | `h` (one-sided) | Allan variance |
/// |---|---|---|---|
/// | [`PowerLaw::quantization`] | `(2πf)² Q² T_s` | `8π² Q² T_s` | `3Q²/τ²` |
/// | [`PowerLaw::random_walk`] | `N²` | `2N²` | `N²/τ` |
/// | [`PowerLaw::bias_instability`] | `B²/(2πf)` | `B²/π` | `(2 ln 2/π) B²` |
/// | [`PowerLaw::rate_random_walk`] | `K²/(2πf)²` | `K²/(2π²)` | `K²τ/3` |
///
/// (IEEE Std 952-1997 Annex C, Table C.2; the paper's Table 1 drops the `T_s` of the
/// quantization PSD.) Blue (α = +1) has no IEEE term and is set by `h` directly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    color: Color,
    h: f64,
}

impl PowerLaw {
    /// A colour at one-sided level `h` (unit²/Hz^(1+α)); `h ≥ 0`, finite.
    pub fn new(color: Color, h: f64) -> Result<Self> {
        crate::error::non_negative("h", h)?;
        Ok(Self { color, h })
    }

    /// Angle (velocity) quantization `q` [unit·s] at sample rate `fs` (Hz): violet.
    pub fn quantization(q: f64, fs: f64) -> Result<Self> {
        crate::error::non_negative("quantization", q)?;
        let fs = positive("fs", fs)?;
        Self::new(Color::Violet, 8.0 * PI * PI * q * q / fs)
    }

    /// Angle (velocity) random walk `n` [unit/√Hz = unit·√s]: white.
    pub fn random_walk(n: f64) -> Result<Self> {
        crate::error::non_negative("random_walk", n)?;
        Self::new(Color::White, 2.0 * n * n)
    }

    /// Bias instability `b` [unit]: pink.
    pub fn bias_instability(b: f64) -> Result<Self> {
        crate::error::non_negative("bias_instability", b)?;
        Self::new(Color::Pink, b * b / PI)
    }

    /// Rate (acceleration) random walk `k` [unit/√s]: red.
    pub fn rate_random_walk(k: f64) -> Result<Self> {
        crate::error::non_negative("rate_random_walk", k)?;
        Self::new(Color::Red, k * k / (2.0 * PI * PI))
    }

    /// The colour.
    pub fn color(&self) -> Color {
        self.color
    }

    /// The exponent α.
    pub fn alpha(&self) -> i32 {
        self.color.alpha()
    }

    /// The one-sided coefficient `h_α`.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// One-sided PSD `S₁(f) = h f^α` [unit²/Hz], `f > 0`.
    pub fn psd_one_sided(&self, f: f64) -> f64 {
        self.h * f.powi(self.alpha())
    }

    /// Two-sided PSD `S₂(f) = S₁(|f|)/2` [unit²/Hz], the `S` of paper eq. 5.
    pub fn psd_two_sided(&self, f: f64) -> f64 {
        0.5 * self.psd_one_sided(f.abs())
    }

    /// Allan variance of this noise at `tau` (s), sampled at `fs` (Hz) (so with the
    /// high cut-off `f_h = fs/2` that white and flicker angle noise need).
    ///
    /// NIST SP 1065 Table 6 (Barnes et al. 1971), one-sided `h_α`:
    /// violet `3 f_h h₂/(4π²τ²)`, blue `h₁ (1.038 + 3 ln(2π f_h τ))/(4π²τ²)`,
    /// white `h₀/(2τ)`, pink `2 ln 2 · h₋₁`, red `(2π²/3) h₋₂ τ`. These are the
    /// asymptotic forms (τ ≫ 1/f_h); [`crate::allan_variance_from_psd`] evaluates
    /// paper eq. 5 itself.
    pub fn allan_variance(&self, tau: f64, fs: f64) -> f64 {
        let fh = fs / 2.0;
        let h = self.h;
        match self.color {
            Color::Violet => 3.0 * fh * h / (4.0 * PI * PI * tau * tau),
            Color::Blue => {
                h * (1.038 + 3.0 * (2.0 * PI * fh * tau).ln()) / (4.0 * PI * PI * tau * tau)
            }
            Color::White => h / (2.0 * tau),
            Color::Pink => 2.0 * std::f64::consts::LN_2 * h,
            Color::Red => 2.0 * PI * PI / 3.0 * h * tau,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ieee_constructors_give_the_ieee_allan_variances() {
        let fs = 100.0;
        let tau = 7.0;
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let q = 1e-6;
        assert!(
            rel(
                PowerLaw::quantization(q, fs)
                    .unwrap()
                    .allan_variance(tau, fs),
                3.0 * q * q / (tau * tau)
            ) < 1e-12
        );
        let n = 2e-5;
        assert!(
            rel(
                PowerLaw::random_walk(n).unwrap().allan_variance(tau, fs),
                n * n / tau
            ) < 1e-12
        );
        let b = 3e-7;
        let want = 2.0 * std::f64::consts::LN_2 / PI * b * b;
        assert!(
            rel(
                PowerLaw::bias_instability(b)
                    .unwrap()
                    .allan_variance(tau, fs),
                want
            ) < 1e-12
        );
        let k = 4e-8;
        assert!(
            rel(
                PowerLaw::rate_random_walk(k)
                    .unwrap()
                    .allan_variance(tau, fs),
                k * k * tau / 3.0
            ) < 1e-12
        );
    }

    #[test]
    fn colors_parse_and_reject() {
        assert_eq!("pink".parse::<Color>().unwrap(), Color::Pink);
        assert_eq!("brown".parse::<Color>().unwrap(), Color::Red);
        let e = "grey".parse::<Color>().unwrap_err().to_string();
        assert!(e.contains("color = grey"), "{e}");
        assert!(
            PowerLaw::new(Color::Red, -1.0)
                .unwrap_err()
                .to_string()
                .starts_with("h = -1")
        );
        assert!(
            PowerLaw::quantization(1.0, 0.0)
                .unwrap_err()
                .to_string()
                .starts_with("fs = 0")
        );
    }
}
