//! Inertial-sensor noise: generation, Allan deviations, PSD, identification.
//!
//! This crate knows nothing of platforms or alignment; it deals in one scalar sensor channel
//! at a time, in its SI unit ("unit" below: rad/s for a gyro, m/s² for an accelerometer).
//!
//! # Conventions (written once, used everywhere)
//!
//! * **PSD.** [`PowerLaw`] and [`psd`] use the **one-sided** density `S₁(f)`, unit²/Hz,
//!   `f ≥ 0`, variance `∫₀^∞ S₁ df` (NIST SP 1065's `S_y`, `S₁(f) = h_α f^α`). The IEEE
//!   Std 952 coefficients (Q, N, B, K, R) are defined on the **two-sided** `S₂ = S₁/2`, as
//!   is paper eq. 5, `σ²(τ) = 4 ∫₀^∞ S₂(f) sin⁴(πfτ)/(πfτ)² df`. Every function says which.
//! * **Allan variance** is of the rate ("frequency") signal; phase (angle) input is the
//!   integral of rate, as in AllanTools (see [`allan`]).
//! * **Sample value.** Sample `k` of a generated rate is its value at `t = k/fs`
//!   (point sampling), not an average over the interval.
//!
//! # Map of the crate
//!
//! * [`PowerLaw`], [`NoiseModel`]: what a noise is (colour and level, or IEEE terms).
//! * [`batch`]: N samples at once, exact power law over the band (FFT).
//! * [`stream`]: O(1)-per-sample generators for the simulation loop ([`lanes`]: four runs).
//! * [`gauss`]: the normal draw they all use (rand_distr's, inlined; [`xoshiro4`]: 4 RNGs).
//! * [`allan`]: ADEV, OADEV, MDEV, TDEV, HDEV, OHDEV with EDF confidence intervals.
//! * [`psd`]: Welch's periodogram and log-binned smoothing.
//! * [`identify`]: from an Allan curve back to a [`NoiseModel`].

#![warn(missing_docs)]

pub mod allan;
pub mod batch;
mod error;
pub mod gauss;
pub mod identify;
pub mod lanes;
mod model;
mod powerlaw;
pub mod psd;
pub mod stream;
pub mod xoshiro4;

pub use error::{NoiseError, Result};
pub use model::{DEFAULT_FLICKER_LOW_HZ, GaussMarkov, NoiseModel, allan_variance_from_psd};
pub use powerlaw::{Color, PowerLaw};
