//! What an algorithm is told about its sensors: the scenario's sensors as a datasheet.
//!
//! A filter (and the weighted criterion) needs the noise levels of its sensors. By
//! default they are the truth of the noise case being run — the alignment designer knows
//! the datasheet — turned into the terms a finite-state model carries:
//!
//! * white noise (ARW, VRW) and random walks (RRW, acceleration random walk) as they are;
//! * every error that stays put over the run as an unknown constant bias of 1-σ
//!   [`Datasheet::gyro_bias_sigma`] / [`Datasheet::accel_bias_sigma`]: the turn-on bias,
//!   the fixed bias, scale-factor and axis-misalignment errors times the rate or force the
//!   sensor sees at rest, and the **slow noise** — the part of the noise that is neither
//!   white nor a random walk (pink, Gauss–Markov, the ramp) — as the variance of its mean
//!   over the run ([`slow_variance`]).
//!
//! The equations, their sources and what is left out: `docs/datasheet.md`.

use gyroalign_noise::NoiseModel;
use gyroalign_platform::PlantConfig;
use gyroalign_platform::earth::EARTH_RATE;
use gyroalign_platform::units::{ARCSEC, DEG_PER_H, PPM, UG};
use std::f64::consts::PI;

/// A triad's noise and bias as its algorithm is told them, SI, per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Datasheet {
    /// Gyro noise \[rad/s\].
    pub gyro: NoiseModel,
    /// Accelerometer noise \[m/s²\].
    pub accel: NoiseModel,
    /// 1-σ of a gyro's error that is constant over the run \[rad/s\].
    pub gyro_bias_sigma: f64,
    /// 1-σ of a horizontal accelerometer's error that is constant over the run \[m/s²\].
    pub accel_bias_sigma: f64,
    /// The run's length \[s\].
    pub horizon_s: f64,
    /// 1-σ of a gyro's scale-factor error, fixed and random together \[1\]: what turns
    /// a commanded turn into a bias (the carousel's).
    pub gyro_scale_factor_sigma: f64,
    /// RMS of the gyro triad's six axis-misalignment angles \[rad\].
    pub gyro_misalignment_sigma: f64,
    /// Sample rate of the readings \[Hz\].
    pub fs: f64,
}

impl Datasheet {
    /// The datasheet of the sensors of `plant`, for a run of `horizon_s` seconds (the
    /// scenario's duration: the time over which slow noise counts as a constant).
    pub fn of(plant: &PlantConfig, horizon_s: f64) -> Self {
        let fs = 1.0 / plant.dt_s;
        let (g, a) = (&plant.gyro, &plant.accel);
        let gyro = g.noise.to_model();
        let accel = a.noise.to_model();
        // At rest, level and north-aligned the gyros see Ω^p = Ω (0, cos L, sin L) and the
        // accelerometers (0, 0, g) (paper eqs. 1-2 with M = I + Δ).
        let lat = plant.site.latitude();
        let w = EARTH_RATE * nalgebra::Vector3::new(0.0, lat.cos(), lat.sin());
        let gm = g.misalignment_arcsec.scaled(ARCSEC).matrix();
        let mut gyro_fixed = 0.0;
        for i in 0..3 {
            let e = g.bias_deg_per_h[i] * DEG_PER_H
                + g.scale_factor_ppm[i] * PPM * w[i]
                + (gm.row(i) * w)[0]
                - w[i];
            gyro_fixed += (e * e + (g.scale_factor_sigma_ppm * PPM * w[i]).powi(2)) / 3.0;
        }
        let am = a.misalignment_arcsec.scaled(ARCSEC).matrix();
        let grav = plant.site.gravity();
        let mut accel_fixed = 0.0;
        for i in 0..2 {
            let e = a.bias_ug[i] * UG + am[(i, 2)] * grav;
            accel_fixed += e * e / 2.0;
        }
        Self {
            gyro_bias_sigma: ((g.turn_on_bias_sigma_deg_per_h * DEG_PER_H).powi(2)
                + gyro_fixed
                + slow_variance(&gyro, horizon_s, fs))
            .sqrt(),
            accel_bias_sigma: ((a.turn_on_bias_sigma_ug * UG).powi(2)
                + accel_fixed
                + slow_variance(&accel, horizon_s, fs))
            .sqrt(),
            horizon_s,
            gyro_scale_factor_sigma: ((g.scale_factor_ppm.iter().map(|k| k * k).sum::<f64>()
                / 3.0
                + g.scale_factor_sigma_ppm.powi(2))
            .sqrt())
                * PPM,
            gyro_misalignment_sigma: ((gm - nalgebra::Matrix3::identity()).norm_squared() / 6.0)
                .sqrt(),
            gyro,
            accel,
            fs,
        }
    }

    /// Strength of a gyro bias random walk \[rad/s/√s\]: the rate random walk and the
    /// slow noise's drift over the run ([`drift_strength`]).
    pub fn gyro_bias_rw(&self) -> f64 {
        (self.gyro.rate_random_walk).hypot(drift_strength(&self.gyro, self.horizon_s, self.fs))
    }

    /// Strength of an accelerometer bias random walk \[m/s²/√s\], likewise.
    pub fn accel_bias_rw(&self) -> f64 {
        (self.accel.rate_random_walk).hypot(drift_strength(&self.accel, self.horizon_s, self.fs))
    }

    /// The gyro and accelerometer white noise `N` (ARW, VRW \[unit·√s\]) that a filter
    /// turning at `f` \[Hz\] must add: the slow noise at `f`, `N² = S(f)/2`, which the
    /// turn brings to zero frequency where nothing tells it from the heading (its
    /// one-sided PSD `S`; `docs/carousel.md`).
    pub fn modulated_white(&self, f: f64) -> (f64, f64) {
        let white = |m: &NoiseModel| {
            m.random_walk
                .hypot((0.5 * slow_part(m).psd_one_sided(f, self.fs)).sqrt())
        };
        (white(&self.gyro), white(&self.accel))
    }

    /// Perfect sensors at sample rate `fs`.
    pub fn perfect(fs: f64) -> Self {
        Self {
            gyro: NoiseModel::none(),
            accel: NoiseModel::none(),
            gyro_bias_sigma: 0.0,
            accel_bias_sigma: 0.0,
            horizon_s: 0.0,
            gyro_scale_factor_sigma: 0.0,
            gyro_misalignment_sigma: 0.0,
            fs,
        }
    }
}

/// The variance of the mean over `t` seconds of the slow part of `model` (everything but
/// its white noise and its random walk, which a filter models as they are) \[unit²\]:
///
/// `Var(ȳ_t) = ∫₀^{fs/2} S(f) sinc²(π f t) df` (Papoulis, *Probability, Random Variables
/// and Stochastic Processes*, 4th ed., eq. 9-130, for the one-sided PSD `S`), plus the
/// ramp's `(R t/2)²` (its mean over the run). Simpson's rule on a logarithmic grid below
/// `1/t`, a linear one resolving the `sinc²` lobes to `20/t`, and the lobes' mean
/// `1/(2(π f t)²)` beyond.
pub fn slow_variance(model: &NoiseModel, t: f64, fs: f64) -> f64 {
    let slow = slow_part(model);
    let ramp = (0.5 * model.rate_ramp * t).powi(2);
    if slow.is_zero() || t <= 0.0 {
        return ramp;
    }
    let laws = slow.power_laws(fs);
    // The flicker laws (α = ±1) are flat below their low edge, as generated
    // (`gyroalign_noise::stream`).
    let f_low = slow.flicker_low_hz;
    let psd = |f: f64| -> f64 {
        (laws.iter())
            .map(|p| {
                p.psd_one_sided(if p.alpha().abs() == 1 {
                    f.max(f_low)
                } else {
                    f
                })
            })
            .sum::<f64>()
            + slow
                .gauss_markov
                .iter()
                .map(|g| g.psd_one_sided(f))
                .sum::<f64>()
    };
    let sinc2 = |f: f64| {
        let x = PI * f * t;
        if x < 1e-6 { 1.0 } else { (x.sin() / x).powi(2) }
    };
    let nyquist = 0.5 * fs;
    let (f0, f1, f2) = (1e-4 / t, 1.0 / t, 20.0 / t);
    // Below f0 the kernel is 1 and every PSD here is flat.
    let mut v = psd(f0) * f0;
    v += simpson_log(f0, f1.min(nyquist), 256, &|f| psd(f) * sinc2(f));
    if nyquist > f1 {
        v += simpson(f1, f2.min(nyquist), 19 * 32, &|f| psd(f) * sinc2(f));
    }
    if nyquist > f2 {
        v += simpson_log(f2, nyquist, 256, &|f| psd(f) / (2.0 * (PI * f * t).powi(2)));
    }
    v + ramp
}

/// The strength `K` of the random walk with the slow part of `model`'s Allan variance at
/// `τ = t`: `K² = 3 σ²(t)/t` (IEEE Std 952 C.1.4) \[unit/√s\].
pub fn drift_strength(model: &NoiseModel, t: f64, fs: f64) -> f64 {
    let slow = slow_part(model);
    if slow.is_zero() || t <= 0.0 {
        return 0.0;
    }
    (3.0 * slow.allan_variance(t, fs) / t).sqrt()
}

/// `model` without its white noise, random walk and ramp.
fn slow_part(model: &NoiseModel) -> NoiseModel {
    NoiseModel {
        random_walk: 0.0,
        rate_random_walk: 0.0,
        rate_ramp: 0.0,
        ..model.clone()
    }
}

/// Simpson's rule on `[a, b]` with `n` (made even) intervals.
fn simpson(a: f64, b: f64, n: usize, g: &dyn Fn(f64) -> f64) -> f64 {
    let n = n.max(2) + n % 2;
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| g(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (g(a) + g(b) + inner) * h / 3.0
}

/// Simpson's rule on `[a, b]` in `ln f` (`∫ g df = ∫ g(f) f d ln f`).
fn simpson_log(a: f64, b: f64, n: usize, g: &dyn Fn(f64) -> f64) -> f64 {
    simpson(a.ln(), b.ln(), n, &|u| {
        let f = u.exp();
        g(f) * f
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use gyroalign_noise::GaussMarkov;

    #[test]
    fn slow_variance_of_a_gauss_markov_term_is_its_closed_form() {
        // First-order Gauss–Markov, σ² e^{−|τ|/T}: Var(ȳ_t) = 2σ²(T/t)(1 − (T/t)(1 − e^{−t/T}))
        // (Papoulis eq. 9-130 with the exponential autocorrelation).
        for (tc, t) in [(10.0, 600.0), (100.0, 600.0), (1000.0, 60.0)] {
            let m = NoiseModel {
                gauss_markov: vec![GaussMarkov {
                    sigma: 1.0,
                    correlation_time: tc,
                }],
                ..NoiseModel::none()
            };
            let r = tc / t;
            let exact = 2.0 * r * (1.0 - r * (1.0 - (-1.0 / r).exp()));
            let got = slow_variance(&m, t, 100.0);
            // The PSD is cut at Nyquist (50 Hz): the lost tail is ~2σ²/(π² T t · 50) < 1e-4.
            assert!(
                (got / exact - 1.0).abs() < 2e-3,
                "T={tc} t={t}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn white_noise_and_random_walks_are_not_slow_but_the_ramp_is() {
        let m = NoiseModel {
            random_walk: 1.0,
            rate_random_walk: 1.0,
            rate_ramp: 2.0,
            ..NoiseModel::none()
        };
        assert_eq!(slow_variance(&m, 10.0, 100.0), 100.0); // (2·10/2)²
    }
}
