//! A sensor channel's noise as a sum of IEEE Std 952 terms, colours and Gauss–Markov
//! processes.

use crate::error::{NoiseError, Result, non_negative, positive};
use crate::powerlaw::{Color, PowerLaw};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A first-order Gauss–Markov (exponentially correlated) process, paper eq. 10:
/// autocorrelation `K(τ) = σ² e^{−|τ|/T_c}`.
///
/// Discretised exactly (`x_{k+1} = e^{−T/T_c} x_k + σ √(1 − e^{−2T/T_c}) w_k`), so that its
/// variance and correlation time do not depend on the sample rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussMarkov {
    /// Stationary standard deviation σ [unit].
    pub sigma: f64,
    /// Correlation time `T_c = 1/μ` (s).
    pub correlation_time: f64,
}

impl GaussMarkov {
    /// Allan variance at `tau` (s) (exact for the continuous process; IEEE Std 952 C.1.6,
    /// El-Sheimy et al. 2008 eq. 14 with `q_c² = 2σ²/T_c`):
    /// `σ²(τ) = (2σ²T_c/τ) [1 − (T_c/2τ)(3 − 4e^{−τ/T_c} + e^{−2τ/T_c})]`.
    pub fn allan_variance(&self, tau: f64) -> f64 {
        let tc = self.correlation_time;
        let u = tau / tc;
        let bracket = if u < 1e-3 {
            // Series of the bracket for small u, to avoid cancellation:
            // 1 − (3 − 4e^{−u} + e^{−2u})/(2u) = u²/3 − u³/4 + 7u⁴/60 − …
            u * u * (1.0 / 3.0 - u / 4.0 + 7.0 * u * u / 60.0)
        } else {
            1.0 - (3.0 - 4.0 * (-u).exp() + (-2.0 * u).exp()) / (2.0 * u)
        };
        2.0 * self.sigma * self.sigma * tc / tau * bracket
    }

    /// One-sided PSD `S₁(f) = 4σ²T_c / (1 + (2πfT_c)²)` [unit²/Hz].
    pub fn psd_one_sided(&self, f: f64) -> f64 {
        let tc = self.correlation_time;
        4.0 * self.sigma * self.sigma * tc / (1.0 + (2.0 * PI * f * tc).powi(2))
    }

    pub(crate) fn validate(&self) -> Result<()> {
        non_negative("gauss_markov.sigma", self.sigma)?;
        positive("gauss_markov.correlation_time", self.correlation_time)?;
        Ok(())
    }
}

/// The noise of one sensor channel, in SI: the sum of independent terms.
///
/// Units are those of the channel ("unit": rad/s for a gyro, m/s² for an accelerometer).
/// Each coefficient is the IEEE Std 952 one (Annex C, defined on the two-sided PSD);
/// zero switches a term off. The colour each stands for is given in brackets.
///
/// | field | symbol | unit | colour | Allan variance |
/// |---|---|---|---|---|
/// | `quantization` | Q | unit·s | violet | `3Q²/τ²` |
/// | `random_walk` | N | unit·√s | white | `N²/τ` |
/// | `bias_instability` | B | unit | pink | `(2 ln 2/π) B²` |
/// | `rate_random_walk` | K | unit/√s | red | `K²τ/3` |
/// | `rate_ramp` | R | unit/s | — | `R²τ²/2` |
/// | `flicker_angle` | h₁ | unit²/Hz² | blue | `h₁(1.038 + 3 ln 2πf_hτ)/(4π²τ²)` |
/// | `gauss_markov` | σ, T_c | unit, s | — | [`GaussMarkov::allan_variance`] |
///
/// The rate ramp is a deterministic trend `±R·t` (its sign drawn per realisation), as
/// IEEE Std 952 C.1.5 describes it; its Allan variance is exactly `R²τ²/2`.
/// Flicker terms (pink, blue) follow their power law down to `flicker_low_hz` and are flat
/// below it (see [`crate::stream`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseModel {
    /// Quantization noise Q [unit·s] (angle quantization for a gyro: rad).
    pub quantization: f64,
    /// Angle/velocity random walk N [unit·√s] (gyro: rad/√s; accelerometer: m/s/√s).
    pub random_walk: f64,
    /// Bias instability B [unit].
    pub bias_instability: f64,
    /// Rate/acceleration random walk K [unit/√s].
    pub rate_random_walk: f64,
    /// Rate ramp R [unit/s].
    pub rate_ramp: f64,
    /// Blue (flicker angle) noise: one-sided `h₁` of `S₁(f) = h₁ f` [unit²/Hz²].
    pub flicker_angle: f64,
    /// Exponentially correlated terms.
    pub gauss_markov: Vec<GaussMarkov>,
    /// Lower edge of the flicker (pink, blue) power laws (Hz); below it their PSD is flat.
    pub flicker_low_hz: f64,
}

/// Default lower edge of the flicker power laws: 10⁻⁴ Hz (a period of 2.8 h, far beyond
/// an alignment's 10 min).
pub const DEFAULT_FLICKER_LOW_HZ: f64 = 1e-4;

impl Default for NoiseModel {
    fn default() -> Self {
        Self {
            quantization: 0.0,
            random_walk: 0.0,
            bias_instability: 0.0,
            rate_random_walk: 0.0,
            rate_ramp: 0.0,
            flicker_angle: 0.0,
            gauss_markov: Vec::new(),
            flicker_low_hz: DEFAULT_FLICKER_LOW_HZ,
        }
    }
}

impl NoiseModel {
    /// No noise at all.
    pub fn none() -> Self {
        Self::default()
    }

    /// White rate noise of random walk coefficient `n` [unit·√s] only.
    pub fn white(n: f64) -> Self {
        Self {
            random_walk: n,
            ..Self::default()
        }
    }

    /// One colour at one-sided level `h` (see [`PowerLaw`]), at sample rate `fs`
    /// (needed for violet, whose IEEE coefficient Q depends on the sample interval).
    pub fn color(color: Color, h: f64, fs: f64) -> Result<Self> {
        let p = PowerLaw::new(color, h)?;
        let fs = positive("fs", fs)?;
        let mut m = Self::default();
        match color {
            Color::Violet => m.quantization = (p.h() * fs / (8.0 * PI * PI)).sqrt(),
            Color::Blue => m.flicker_angle = p.h(),
            Color::White => m.random_walk = (p.h() / 2.0).sqrt(),
            Color::Pink => m.bias_instability = (p.h() * PI).sqrt(),
            Color::Red => m.rate_random_walk = (p.h() * 2.0 * PI * PI).sqrt(),
        }
        Ok(m)
    }

    /// One colour at the level where its (asymptotic, IEEE Std 952) Allan deviation at
    /// `tau` (s) is `sigma` (unit), for data sampled at `fs` (Hz): a normalisation by a
    /// measurable quantity that does not depend on the sample rate for white, pink and red
    /// (violet and blue, whose Allan variance involves the bandwidth, use `f_h = fs/2`).
    ///
    /// ```
    /// use gyroalign_noise::{Color, NoiseModel};
    /// let m = NoiseModel::color_with_allan_deviation(Color::Red, 1e-3, 1.0, 100.0).unwrap();
    /// // K²τ/3 = σ² at τ = 1 s.
    /// assert!((m.rate_random_walk - 1e-3 * 3f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn color_with_allan_deviation(color: Color, sigma: f64, tau: f64, fs: f64) -> Result<Self> {
        non_negative("sigma", sigma)?;
        let tau = positive("tau", tau)?;
        let fs = positive("fs", fs)?;
        let unit = PowerLaw::new(color, 1.0)?.allan_variance(tau, fs);
        if !(unit.is_finite() && unit > 0.0) {
            return Err(NoiseError::invalid(
                "tau",
                tau,
                "must be longer than 1/(π fs) for violet and blue noise",
            ));
        }
        Self::color(color, sigma * sigma / unit, fs)
    }

    /// Checks every coefficient (finite, ≥ 0; correlation times and `flicker_low_hz` > 0).
    pub fn validate(&self) -> Result<()> {
        non_negative("quantization", self.quantization)?;
        non_negative("random_walk", self.random_walk)?;
        non_negative("bias_instability", self.bias_instability)?;
        non_negative("rate_random_walk", self.rate_random_walk)?;
        non_negative("rate_ramp", self.rate_ramp)?;
        non_negative("flicker_angle", self.flicker_angle)?;
        positive("flicker_low_hz", self.flicker_low_hz)?;
        for g in &self.gauss_markov {
            g.validate()?;
        }
        Ok(())
    }

    /// `true` when every term is zero.
    pub fn is_zero(&self) -> bool {
        self.power_laws(1.0).is_empty()
            && self.rate_ramp == 0.0
            && self.gauss_markov.iter().all(|g| g.sigma == 0.0)
    }

    /// The power-law terms that are switched on, at sample rate `fs`.
    pub fn power_laws(&self, fs: f64) -> Vec<PowerLaw> {
        let mut v = Vec::new();
        // The constructors cannot fail on validated, non-zero coefficients; a model that
        // was not validated yields whatever terms are valid.
        let mut push = |r: Result<PowerLaw>, coef: f64| {
            if coef != 0.0
                && let Ok(p) = r
            {
                v.push(p);
            }
        };
        push(
            PowerLaw::quantization(self.quantization, fs),
            self.quantization,
        );
        push(
            PowerLaw::new(Color::Blue, self.flicker_angle),
            self.flicker_angle,
        );
        push(PowerLaw::random_walk(self.random_walk), self.random_walk);
        push(
            PowerLaw::bias_instability(self.bias_instability),
            self.bias_instability,
        );
        push(
            PowerLaw::rate_random_walk(self.rate_random_walk),
            self.rate_random_walk,
        );
        v
    }

    /// Model Allan variance at `tau` (s) for data sampled at `fs` (Hz): the sum of the
    /// terms' asymptotic IEEE Std 952 forms (table above).
    pub fn allan_variance(&self, tau: f64, fs: f64) -> f64 {
        let pl: f64 = self
            .power_laws(fs)
            .iter()
            .map(|p| p.allan_variance(tau, fs))
            .sum();
        let gm: f64 = self
            .gauss_markov
            .iter()
            .map(|g| g.allan_variance(tau))
            .sum();
        pl + gm + 0.5 * (self.rate_ramp * tau).powi(2)
    }

    /// Model one-sided PSD [unit²/Hz] of the random terms (the ramp has none).
    pub fn psd_one_sided(&self, f: f64, fs: f64) -> f64 {
        let pl: f64 = self.power_laws(fs).iter().map(|p| p.psd_one_sided(f)).sum();
        let gm: f64 = self.gauss_markov.iter().map(|g| g.psd_one_sided(f)).sum();
        pl + gm
    }

    /// A copy with every coefficient multiplied by `k` (PSD levels by `k²`).
    pub fn scaled(&self, k: f64) -> Result<Self> {
        non_negative("scale", k)?;
        let mut m = self.clone();
        m.quantization *= k;
        m.random_walk *= k;
        m.bias_instability *= k;
        m.rate_random_walk *= k;
        m.rate_ramp *= k;
        m.flicker_angle *= k * k;
        for g in &mut m.gauss_markov {
            g.sigma *= k;
        }
        Ok(m)
    }
}

/// Allan variance from a two-sided PSD by paper eq. 5 (IEEE Std 952 eq. C.2):
/// `σ²(τ) = 4 ∫ S₂(f) sin⁴(πfτ)/(πfτ)² df` over `[f_low, f_high]`.
///
/// With `sample_interval = Some(T)` the kernel is that of the Allan variance computed from
/// samples (rate averaged by summing `m = τ/T` samples):
/// `4 ∫ S₂(f) sin⁴(πfτ)/(m sin πfT)² df` over `[f_low, 1/(2T)]`, which tends to eq. 5
/// for `f ≪ 1/T`. Composite Simpson on a grid fine enough to resolve the `sin⁴`
/// oscillation (32 points per period `1/τ`) and logarithmic below `1/τ`.
pub fn allan_variance_from_psd(
    psd_two_sided: impl Fn(f64) -> f64,
    tau: f64,
    f_low: f64,
    f_high: f64,
    sample_interval: Option<f64>,
) -> Result<f64> {
    let tau = positive("tau", tau)?;
    let f_low = positive("f_low", f_low)?;
    let mut f_high = positive("f_high", f_high)?;
    if let Some(t) = sample_interval {
        positive("sample_interval", t)?;
        f_high = f_high.min(0.5 / t);
    }
    if f_high <= f_low {
        return Err(NoiseError::invalid("f_high", f_high, "must be > f_low"));
    }
    let kernel = |f: f64| -> f64 {
        let x = PI * f * tau;
        let s = x.sin();
        let den = match sample_interval {
            Some(t) => (tau / t) * (PI * f * t).sin(),
            None => x,
        };
        4.0 * psd_two_sided(f) * s.powi(4) / (den * den)
    };
    let simpson = |a: f64, b: f64, n: usize, g: &dyn Fn(f64) -> f64| -> f64 {
        let n = n.max(2) + n % 2;
        let h = (b - a) / n as f64;
        let mut s = g(a) + g(b);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += w * g(a + h * i as f64);
        }
        s * h / 3.0
    };
    // Below f_split the integrand is smooth in log f: integrate over u = ln f.
    let f_split = (1.0 / tau).clamp(f_low, f_high);
    let mut total = 0.0;
    if f_split > f_low {
        let decades = (f_split / f_low).log10();
        let n = ((decades * 200.0).ceil() as usize).max(8);
        let g = |u: f64| {
            let f = u.exp();
            kernel(f) * f
        };
        total += simpson(f_low.ln(), f_split.ln(), n, &g);
    }
    if f_high > f_split {
        let periods = (f_high - f_split) * tau;
        let n = ((periods * 32.0).ceil() as usize).max(64);
        total += simpson(f_split, f_high, n, &kernel);
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn eq5_reproduces_the_ieee_allan_variances() {
        // Paper eq. 5 integrated numerically against the closed forms of IEEE Std 952.
        let fs = 100.0;
        let n = 1e-3;
        let w = |_f: f64| n * n; // two-sided white
        for tau in [0.1, 1.0, 10.0] {
            // Eq. 5 over (0, ∞): the tail above 10⁴/τ is below 1e-4 relative.
            let v = allan_variance_from_psd(w, tau, 1e-6 / tau, 1e4 / tau, None).unwrap();
            assert!(rel(v, n * n / tau) < 2e-4, "white tau {tau}: {v}");
            // Sampled kernel: exactly N²/τ for white noise sampled at fs.
            let v = allan_variance_from_psd(w, tau, 1e-6 / tau, 1e9, Some(1.0 / fs)).unwrap();
            assert!(rel(v, n * n / tau) < 1e-5, "white sampled tau {tau}: {v}");
        }
        let k = 1e-4;
        let red = |f: f64| (k / (2.0 * PI * f)).powi(2);
        for tau in [1.0, 10.0] {
            let v = allan_variance_from_psd(red, tau, 1e-5 / tau, 1e4 / tau, None).unwrap();
            assert!(rel(v, k * k * tau / 3.0) < 1e-4, "red tau {tau}: {v}");
        }
        let b = 1e-4;
        let pink = |f: f64| b * b / (2.0 * PI * f);
        // Flicker FM: the plateau (2 ln2/π)B² is reached for f_low·τ → 0, f_high·τ → ∞.
        let v = allan_variance_from_psd(pink, 1.0, 1e-8, 1e5, None).unwrap();
        assert!(
            rel(v, 2.0 * std::f64::consts::LN_2 / PI * b * b) < 1e-3,
            "pink {v}"
        );
        let gm = GaussMarkov {
            sigma: 2e-3,
            correlation_time: 5.0,
        };
        let gpsd = |f: f64| gm.psd_one_sided(f) / 2.0;
        for tau in [0.5, 5.0, 50.0] {
            let v = allan_variance_from_psd(gpsd, tau, 1e-7, 1e4 / tau, None).unwrap();
            assert!(rel(v, gm.allan_variance(tau)) < 1e-4, "gm tau {tau}: {v}");
        }
    }

    #[test]
    fn color_constructor_round_trips_through_the_ieee_fields() {
        let fs = 100.0;
        for c in Color::ALL {
            let m = NoiseModel::color(c, 3e-9, fs).unwrap();
            let p = m.power_laws(fs);
            assert_eq!(p.len(), 1);
            assert_eq!(p[0].color(), c);
            assert!(rel(p[0].h(), 3e-9) < 1e-12, "{c}");
        }
    }

    #[test]
    fn colors_at_an_allan_deviation_have_it() {
        let fs = 100.0;
        for c in Color::ALL {
            for tau in [0.1, 1.0, 10.0] {
                let m = NoiseModel::color_with_allan_deviation(c, 2e-4, tau, fs).unwrap();
                assert!(
                    rel(m.allan_variance(tau, fs).sqrt(), 2e-4) < 1e-12,
                    "{c} tau {tau}"
                );
            }
        }
        let e = NoiseModel::color_with_allan_deviation(Color::Pink, -1.0, 1.0, fs).unwrap_err();
        assert!(e.to_string().starts_with("sigma = -1"), "{e}");
    }

    #[test]
    fn validation_names_the_field() {
        let m = NoiseModel {
            bias_instability: -1.0,
            ..NoiseModel::default()
        };
        assert_eq!(
            m.validate().unwrap_err().to_string(),
            "bias_instability = -1: must be finite and >= 0"
        );
        let m = NoiseModel {
            gauss_markov: vec![GaussMarkov {
                sigma: 1.0,
                correlation_time: f64::NAN,
            }],
            ..NoiseModel::default()
        };
        assert!(
            m.validate()
                .unwrap_err()
                .to_string()
                .starts_with("gauss_markov.correlation_time = NaN")
        );
        assert!(NoiseModel::white(1.0).validate().is_ok());
        assert!(NoiseModel::none().is_zero());
        assert!(!NoiseModel::white(1.0).is_zero());
    }

    #[test]
    fn gauss_markov_allan_variance_limits() {
        let g = GaussMarkov {
            sigma: 1.0,
            correlation_time: 10.0,
        };
        // τ ≪ T_c: random-walk-like, 2σ²τ/(3T_c) (the series branch), and the two
        // branches meet at u = 1e-3.
        assert!(rel(g.allan_variance(1e-4), 2.0 * 1e-4 / 30.0) < 1e-4);
        let below = g.allan_variance(0.999_999e-2);
        let above = g.allan_variance(1.000_001e-2);
        assert!(rel(below, above) < 1e-5);
        // τ ≫ T_c: white-like 2σ²T_c/τ.
        assert!(rel(g.allan_variance(1e6), 2.0 * 10.0 / 1e6) < 1e-4);
    }
}
