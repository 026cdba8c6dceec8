//! Base sway: the angular motion of the vehicle on the pad (wind).
//!
//! Three sway angles `s = (s₀, s₁, s₂)` turn the body from its nominal pad attitude by the
//! x–y–z sequence of [`crate::frames::rotation_xyz`] about the body axes:
//! `C_b^n(t) = C_b0^n · R_x(s₀) R_y(s₁) R_z(s₂)`. Each angle is the sum of a sinusoid
//! `A sin(2πf t + φ)` and a first-order Gauss–Markov angle of standard deviation σ and
//! correlation time T_c, discretised exactly and started stationary (the noise crate's
//! [`Term::gauss_markov`]); between steps the random part is linear in time. A first-order
//! process has no defined rate: the gyros see its mean rate over each step, whose variance
//! grows as `2σ²/(T_c dt)` — use the sinusoid for a smooth sway.
//!
//! Per-run draws: each enabled axis's Gauss–Markov initial state and first transition at
//! construction (x, y, z), then one standard normal per enabled axis and step.

use crate::error::{PlatformError, Result, finite3, non_negative3};
use crate::units::DEG;
use gyroalign_noise::GaussMarkov;
use gyroalign_noise::stream::{NoiseStream, Term};
use nalgebra::Vector3;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Sway of the base about its x, y, z axes (all off by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwayConfig {
    /// Sinusoid amplitude per axis \[deg\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub amplitude_deg: [f64; 3],
    /// Sinusoid frequency per axis \[Hz\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub frequency_hz: [f64; 3],
    /// Sinusoid phase per axis \[deg\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub phase_deg: [f64; 3],
    /// Gauss–Markov angle standard deviation per axis \[deg\].
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub random_sigma_deg: [f64; 3],
    /// Gauss–Markov correlation time per axis \[s\], > 0. Default 1 s.
    #[serde(deserialize_with = "crate::units::exactly_three")]
    pub random_correlation_time_s: [f64; 3],
}

impl Default for SwayConfig {
    fn default() -> Self {
        Self {
            amplitude_deg: [0.0; 3],
            frequency_hz: [0.0; 3],
            phase_deg: [0.0; 3],
            random_sigma_deg: [0.0; 3],
            random_correlation_time_s: [1.0; 3],
        }
    }
}

impl SwayConfig {
    /// Checks every field; errors name it as `base.sway.<field>\[axis\]`.
    pub fn validate(&self) -> Result<()> {
        non_negative3("base.sway.amplitude_deg", &self.amplitude_deg)?;
        non_negative3("base.sway.frequency_hz", &self.frequency_hz)?;
        finite3("base.sway.phase_deg", &self.phase_deg)?;
        non_negative3("base.sway.random_sigma_deg", &self.random_sigma_deg)?;
        for (i, &t) in self.random_correlation_time_s.iter().enumerate() {
            crate::error::positive(format!("base.sway.random_correlation_time_s[{i}]"), t)?;
        }
        Ok(())
    }
}

/// The sway generator of one run.
#[derive(Debug, Clone)]
pub(crate) struct Sway {
    amplitude: Vector3<f64>,
    omega: Vector3<f64>,
    phase: Vector3<f64>,
    random: [NoiseStream; 3],
    sinusoid: bool,
    noisy: bool,
    angles: Vector3<f64>,
}

impl Sway {
    /// Builds the sway at step `dt` \[s\] (config validated), drawing the random parts'
    /// initial states; the angles are those at t = 0.
    pub(crate) fn new<R: Rng + ?Sized>(c: &SwayConfig, dt: f64, rng: &mut R) -> Result<Self> {
        let mut random: [NoiseStream; 3] = Default::default();
        for (i, s) in random.iter_mut().enumerate() {
            if c.random_sigma_deg[i] > 0.0 {
                let gm = GaussMarkov {
                    sigma: c.random_sigma_deg[i] * DEG,
                    correlation_time: c.random_correlation_time_s[i],
                };
                let term = Term::gauss_markov(&gm, 1.0 / dt, rng).map_err(|source| {
                    PlatformError::Noise {
                        field: "base.sway".into(),
                        source,
                    }
                })?;
                *s = NoiseStream::from_term(term);
            }
        }
        let mut me = Self {
            amplitude: Vector3::from(c.amplitude_deg) * DEG,
            omega: Vector3::from(c.frequency_hz) * TAU,
            phase: Vector3::from(c.phase_deg) * DEG,
            sinusoid: c.amplitude_deg.iter().any(|&a| a > 0.0),
            noisy: random.iter().any(|s| !s.is_silent()),
            random,
            angles: Vector3::zeros(),
        };
        me.angles = me.sample(0.0, rng);
        Ok(me)
    }

    /// `true` if the base never moves.
    pub(crate) fn is_static(&self) -> bool {
        !self.sinusoid && !self.noisy
    }

    /// `true` if the sway has a random part.
    pub(crate) fn is_random(&self) -> bool {
        self.noisy
    }

    /// Sway angles at the current time \[rad\].
    pub(crate) fn angles(&self) -> Vector3<f64> {
        self.angles
    }

    /// Moves to time `t` \[s\] (the next step) and returns the new angles \[rad\].
    pub(crate) fn advance<R: Rng + ?Sized>(&mut self, t: f64, rng: &mut R) -> Vector3<f64> {
        self.angles = self.sample(t, rng);
        self.angles
    }

    fn sample<R: Rng + ?Sized>(&mut self, t: f64, rng: &mut R) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        if self.sinusoid {
            s += Vector3::from_fn(|i, _| {
                self.amplitude[i] * (self.omega[i] * t + self.phase[i]).sin()
            });
        }
        if self.noisy {
            let [x, y, z] = &mut self.random;
            s += Vector3::new(x.next(rng), y.next(rng), z.next(rng));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn sinusoid_and_random_parts() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(2);
        let c = SwayConfig {
            amplitude_deg: [0.1, 0.0, 0.0],
            frequency_hz: [0.5, 0.0, 0.0],
            phase_deg: [90.0, 0.0, 0.0],
            ..SwayConfig::default()
        };
        let mut s = Sway::new(&c, 0.01, &mut rng).unwrap();
        assert!((s.angles().x - 0.1 * DEG).abs() < 1e-15);
        let a = s.advance(1.0, &mut rng);
        assert!((a.x + 0.1 * DEG).abs() < 1e-15 && a.y == 0.0);
        assert!(
            Sway::new(&SwayConfig::default(), 0.01, &mut rng)
                .unwrap()
                .is_static()
        );
        // Gauss–Markov: stationary variance σ².
        let c = SwayConfig {
            random_sigma_deg: [0.0, 0.2, 0.0],
            random_correlation_time_s: [1.0, 0.05, 1.0],
            ..SwayConfig::default()
        };
        let mut s = Sway::new(&c, 0.01, &mut rng).unwrap();
        let n = 200_000;
        let var = (0..n)
            .map(|k| s.advance(k as f64 * 0.01, &mut rng).y.powi(2))
            .sum::<f64>()
            / n as f64;
        // Correlation time 5 samples: ~n/10 effective samples, relative std ≈ √(2·10/n) = 1 %.
        assert!((var / (0.2 * DEG).powi(2) - 1.0).abs() < 0.05, "{var}");
    }
}
