//! Streaming noise generators: O(1) memory and O(1) cost per sample, for the simulation
//! loop.
//!
//! Every generator draws from the caller's RNG (`R: Rng + ?Sized`), one standard normal
//! per term and sample, so one RNG stream per Monte Carlo run drives all of a run's noise.
//!
//! With `w_k` unit white noise and `T = 1/fs`, the streaming forms realise the **discrete
//! power law** `S₁(f) = h · (sin(πfT)/(πT))^α`, equal to `h f^α` for `f ≪ fs` (Kasdin
//! 1995, Proc. IEEE 83(5), eq. 84):
//!
//! * white `y = c w_k`, red `y_k = y_{k−1} + c w_k` (`y_{−1} = 0`) and violet
//!   `y_k = c (w_k − w_{k−1})`: exact on `(0, fs/2]`;
//! * pink (flicker) and blue: an IIR of first-order sections approximating
//!   `(1 − z⁻¹)^{∓1/2}`, within ±0.04 dB (1 %) of the discrete law on `[5 f_low, fs/2]`,
//!   flat below `f_low`, its states started **stationary** (no hours-long transient).
//!
//! Against the continuous `h f^α` of [`crate::batch`] the discrete law differs by
//! `(sinc(fT))^α`: under 2.6 % for |α| ≤ 1 below `fs/8`, 1.6 dB (α = ±1) at Nyquist.
//! **Gauss–Markov** is discretised exactly and starts stationary. **Rate ramp** is
//! `±R·kT`, its sign drawn once.
//!
//! The exactness table and the flicker IIR's design: `docs/noise_generators.md`.

use crate::error::{NoiseError, Result, non_negative, positive};
use crate::gauss::gauss;
use crate::model::{GaussMarkov, NoiseModel};
use crate::powerlaw::{Color, PowerLaw};
use rand::{Rng, RngExt};
use std::f64::consts::PI;

mod lanes;
pub use lanes::StreamLanes;

/// Top eight zero corners `a_i` of the pink sections, in `θ = 2πf/fs`
/// (`tools/design_flicker.py`).
const PINK_A: [f64; 8] = [
    9.761292979529603,
    0.8479440375700167,
    0.19170301355128386,
    0.05176819485892724,
    0.014602168349122466,
    0.004104521148941768,
    0.0010840250825343756,
    0.0002501760569003261,
];
/// Top eight pole corners `b_i` of the pink sections, in `θ = 2πf/fs`.
const PINK_B: [f64; 8] = [
    2.223195996054062,
    0.3873695974625946,
    0.09864144997260345,
    0.0274381695328958,
    0.007766385830728151,
    0.0021372241387876234,
    0.0005301089609439644,
    0.00011612652219962365,
];
/// `ln G` of the fit: `|H_pink|² = G (2 sin πfT)^{−1}`.
const PINK_LN_GAIN: f64 = 3.212781405970938;
/// Lattice ratio below the fitted sections: 1.5 sections per decade, `10^(2/3)`.
const LATTICE_RATIO: f64 = 4.641588833612778;

/// A streaming pink (`α = −1`) or blue (`α = +1`) generator.
#[derive(Debug, Clone)]
pub struct Flicker {
    /// Poles of the parallel form.
    p: Vec<f64>,
    /// Residues.
    r: Vec<f64>,
    /// Direct term.
    d: f64,
    /// States (unit-variance input).
    s: Vec<f64>,
    /// Output scale.
    c: f64,
    /// Number of real sections (the arrays are padded beyond it).
    sections: usize,
}

/// Width of the partial sums in [`Flicker::next`].
const LANES: usize = 4;

impl Flicker {
    /// A flicker generator of `color` (pink or blue) at one-sided level `h`, sample rate
    /// `fs` (Hz), power law down to `f_low` (Hz) (`f_low ≤ fs/20`), started stationary.
    pub fn new<R: Rng + ?Sized>(
        color: Color,
        h: f64,
        fs: f64,
        f_low: f64,
        rng: &mut R,
    ) -> Result<Self> {
        let sign = match color {
            Color::Pink => -1,
            Color::Blue => 1,
            _ => {
                return Err(NoiseError::invalid(
                    "color",
                    color,
                    "must be pink or blue for a flicker generator",
                ));
            }
        };
        non_negative("h", h)?;
        let fs = positive("fs", fs)?;
        let f_low = positive("flicker_low_hz", f_low)?;
        if f_low > fs / 20.0 {
            return Err(NoiseError::invalid(
                "flicker_low_hz",
                f_low,
                "must be <= fs/20 (at least a decade and a half of power law)",
            ));
        }
        let theta_low = 2.0 * PI * f_low / fs;
        // Corners (a: zeros, b: poles) of the pink design, down to f_low.
        let mut corners: Vec<(f64, f64)> = Vec::new();
        for i in 0.. {
            let (a, b) = if i < PINK_A.len() {
                (PINK_A[i], PINK_B[i])
            } else {
                let k = LATTICE_RATIO.powi((i + 1 - PINK_A.len()) as i32);
                (PINK_A[7] / k, PINK_B[7] / k)
            };
            // The second test ends the design where the first cannot: for an f_low so far
            // below fs that theta_low / LATTICE_RATIO underflows to 0 (b reaches 0, never
            // below it).
            if b < theta_low / LATTICE_RATIO || b < f64::MIN_POSITIVE {
                break;
            }
            corners.push(if sign < 0 { (a, b) } else { (b, a) });
        }
        // (x + a)/(x + b) with x = 1 − w = ((1+a)/(1+b)) (1 − w/(1+a))/(1 − w/(1+b)).
        let z: Vec<f64> = corners.iter().map(|&(a, _)| 1.0 / (1.0 + a)).collect();
        let p: Vec<f64> = corners.iter().map(|&(_, b)| 1.0 / (1.0 + b)).collect();
        let g: f64 = corners
            .iter()
            .map(|&(a, b)| (1.0 + a) / (1.0 + b))
            .product();
        // Partial fractions H(w) = d + Σ r_i/(1 − p_i w); d = H(∞) = g Π z_i / Π p_i.
        let d = g * z.iter().product::<f64>() / p.iter().product::<f64>();
        let r: Vec<f64> = p
            .iter()
            .enumerate()
            .map(|(i, &pi)| {
                let num: f64 = z.iter().map(|&zj| 1.0 - zj / pi).product();
                let den: f64 = p
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, &pj)| 1.0 - pj / pi)
                    .product();
                g * num / den
            })
            .collect();
        let ln_gain = f64::from(-sign) * PINK_LN_GAIN;
        // Output scale: (2/fs) c² |H|² = h (sin(πf/fs) fs/π)^α with |H|² = G (2 sin)^α.
        let alpha = f64::from(sign);
        let c = (h * fs.powf(alpha + 1.0) / (2.0 * (2.0 * PI).powf(alpha) * ln_gain.exp())).sqrt();
        let sections = p.len();
        let mut me = Self {
            s: vec![0.0; p.len()],
            p,
            r,
            d,
            c,
            sections,
        };
        me.draw_stationary_state(rng);
        // Pad to a multiple of LANES with inert sections (p = r = 0) for `next`.
        let padded = sections.next_multiple_of(LANES);
        me.p.resize(padded, 0.0);
        me.r.resize(padded, 0.0);
        me.s.resize(padded, 0.0);
        Ok(me)
    }

    /// Number of first-order sections.
    pub fn sections(&self) -> usize {
        self.sections
    }

    /// Draws the states from their stationary joint distribution
    /// `E[s_i s_j] = 1/(1 − p_i p_j)` (unit-variance input), by pivoted Cholesky:
    /// directions with variance below 1e-14 of the largest are dropped.
    fn draw_stationary_state<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let k = self.p.len();
        let cov = |i: usize, j: usize| 1.0 / (1.0 - self.p[i] * self.p[j]);
        // Pivoted Cholesky (Higham, "Accuracy and Stability of Numerical Algorithms",
        // §10.3): L columns stored as Vec<[k]>.
        let mut diag: Vec<f64> = (0..k).map(|i| cov(i, i)).collect();
        let dmax = diag.iter().cloned().fold(0.0, f64::max);
        let mut cols: Vec<Vec<f64>> = Vec::new();
        let mut used = vec![false; k];
        for _ in 0..k {
            let (piv, &dp) = diag
                .iter()
                .enumerate()
                .filter(|(i, _)| !used[*i])
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("k > 0 unused pivots remain");
            if dp <= 1e-14 * dmax {
                break;
            }
            used[piv] = true;
            let lpp = dp.sqrt();
            let col: Vec<f64> = (0..k)
                .map(|i| {
                    if used[i] && i != piv {
                        0.0
                    } else {
                        let s: f64 = cols.iter().map(|c| c[i] * c[piv]).sum();
                        (cov(i, piv) - s) / lpp
                    }
                })
                .collect();
            for i in 0..k {
                if !used[i] {
                    diag[i] -= col[i] * col[i];
                }
            }
            cols.push(col);
        }
        self.s.iter_mut().for_each(|s| *s = 0.0);
        for col in &cols {
            let z = gauss(rng);
            for (s, l) in self.s.iter_mut().zip(col) {
                *s += l * z;
            }
        }
    }

    /// Next sample.
    #[inline]
    pub fn next<R: Rng + ?Sized>(&mut self, rng: &mut R) -> f64 {
        let x = gauss(rng);
        // Four independent partial sums (the section arrays are padded to a multiple of
        // four with p = r = 0): no serial dependency through the sum, so it vectorises.
        let mut acc = [0.0; LANES];
        let s = self.s.as_chunks_mut::<LANES>().0;
        let (p, r) = (self.p.as_chunks::<LANES>().0, self.r.as_chunks::<LANES>().0);
        for ((s, p), r) in s.iter_mut().zip(p).zip(r) {
            // The new states formed whole, then stored: element-wise stores read back
            // as vectors would stall store-to-load forwarding.
            let new: [f64; LANES] = std::array::from_fn(|j| p[j] * s[j] + x);
            for j in 0..LANES {
                acc[j] += r[j] * new[j];
            }
            *s = new;
        }
        self.c * (self.d * x + acc.iter().sum::<f64>())
    }
}

/// One streaming term of a [`NoiseStream`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Term {
    /// `c w_k`.
    White {
        /// Scale.
        c: f64,
    },
    /// `c (w_k − w_{k−1})`.
    Violet {
        /// Scale.
        c: f64,
        /// `w_{k−1}`.
        prev: f64,
    },
    /// Random walk `y_k = y_{k−1} + c w_k` from 0.
    Red {
        /// Scale.
        c: f64,
        /// Current value.
        y: f64,
    },
    /// Pink or blue IIR.
    Flicker(Flicker),
    /// Exact first-order Gauss–Markov.
    GaussMarkov {
        /// `e^{−T/T_c}`.
        phi: f64,
        /// `σ √(1 − φ²)`.
        q: f64,
        /// Current value.
        x: f64,
    },
    /// `slope · k T`.
    Ramp {
        /// Signed slope times the sample interval [unit per sample].
        step: f64,
        /// Current value.
        y: f64,
    },
}

impl Term {
    /// A power-law term at sample rate `fs`, flicker band down to `f_low`, started in its
    /// stationary state where it has one (all but red).
    pub fn power_law<R: Rng + ?Sized>(
        pl: &PowerLaw,
        fs: f64,
        f_low: f64,
        rng: &mut R,
    ) -> Result<Self> {
        let fs = positive("fs", fs)?;
        let alpha = f64::from(pl.alpha());
        // Discrete power law with the exact filters 1, (1−z⁻¹)^{±1}:
        // c² = h fs^{α+1} / (2 (2π)^α).
        let c = (pl.h() * fs.powf(alpha + 1.0) / (2.0 * (2.0 * PI).powf(alpha))).sqrt();
        Ok(match pl.color() {
            Color::White => Term::White { c },
            Color::Red => Term::Red { c, y: 0.0 },
            Color::Violet => Term::Violet {
                c,
                prev: gauss(rng),
            },
            Color::Pink | Color::Blue => {
                Term::Flicker(Flicker::new(pl.color(), pl.h(), fs, f_low, rng)?)
            }
        })
    }

    /// A Gauss–Markov term at sample rate `fs`, started stationary.
    pub fn gauss_markov<R: Rng + ?Sized>(gm: &GaussMarkov, fs: f64, rng: &mut R) -> Result<Self> {
        gm.validate()?;
        let fs = positive("fs", fs)?;
        let phi = (-1.0 / (fs * gm.correlation_time)).exp();
        // 1 − φ² by expm1 keeps its precision when T ≪ T_c.
        let q = gm.sigma * (-(-2.0 / (fs * gm.correlation_time)).exp_m1()).sqrt();
        Ok(Term::GaussMarkov {
            phi,
            q,
            x: gm.sigma * gauss(rng),
        })
    }

    /// A rate ramp of slope `±r` [unit/s] (sign drawn from `rng`) at sample rate `fs`.
    pub fn ramp<R: Rng + ?Sized>(r: f64, fs: f64, rng: &mut R) -> Result<Self> {
        non_negative("rate_ramp", r)?;
        let fs = positive("fs", fs)?;
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        Ok(Term::Ramp {
            step: sign * r / fs,
            y: -sign * r / fs,
        })
    }

    /// Next sample.
    #[inline]
    pub fn next<R: Rng + ?Sized>(&mut self, rng: &mut R) -> f64 {
        match self {
            Term::White { c } => *c * gauss(rng),
            Term::Violet { c, prev } => {
                let w = gauss(rng);
                let y = *c * (w - *prev);
                *prev = w;
                y
            }
            Term::Red { c, y } => {
                *y += *c * gauss(rng);
                *y
            }
            Term::Flicker(f) => f.next(rng),
            Term::GaussMarkov { phi, q, x } => {
                let out = *x;
                *x = *phi * *x + *q * gauss(rng);
                out
            }
            Term::Ramp { step, y } => {
                *y += *step;
                *y
            }
        }
    }
}

/// The streaming noise of one sensor channel: the sum of its model's terms.
///
/// ```
/// use gyroalign_noise::{NoiseModel, stream::NoiseStream};
/// use rand::SeedableRng;
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let model = NoiseModel { random_walk: 1e-3, bias_instability: 1e-5, ..NoiseModel::none() };
/// let mut s = NoiseStream::new(&model, 100.0, &mut rng).unwrap();
/// let x: Vec<f64> = (0..1000).map(|_| s.next(&mut rng)).collect();
/// assert!(x.iter().all(|v| v.is_finite()));
/// ```
#[derive(Debug, Clone, Default)]
pub struct NoiseStream {
    terms: Vec<Term>,
}

impl NoiseStream {
    /// Builds the terms of `model` at sample rate `fs` (Hz), drawing their initial states
    /// from `rng` in a fixed order (quantization, blue, white, pink, red, ramp,
    /// Gauss–Markov terms).
    pub fn new<R: Rng + ?Sized>(model: &NoiseModel, fs: f64, rng: &mut R) -> Result<Self> {
        model.validate()?;
        let fs = positive("fs", fs)?;
        let mut terms = Vec::new();
        for pl in model.power_laws(fs) {
            terms.push(Term::power_law(&pl, fs, model.flicker_low_hz, rng)?);
        }
        if model.rate_ramp > 0.0 {
            terms.push(Term::ramp(model.rate_ramp, fs, rng)?);
        }
        for gm in model.gauss_markov.iter().filter(|g| g.sigma > 0.0) {
            terms.push(Term::gauss_markov(gm, fs, rng)?);
        }
        Ok(Self { terms })
    }

    /// A stream of one term.
    pub fn from_term(term: Term) -> Self {
        Self { terms: vec![term] }
    }

    /// `true` if the stream always returns 0 (no terms) — then it draws nothing.
    pub fn is_silent(&self) -> bool {
        self.terms.is_empty()
    }

    /// Next sample: the sum of the terms.
    #[inline(always)]
    pub fn next<R: Rng + ?Sized>(&mut self, rng: &mut R) -> f64 {
        // The common single white term inline (one normal and a product, no dispatch);
        // everything else out of line, so that a caller with several streams stays small.
        if let [Term::White { c }] = self.terms.as_slice() {
            return *c * gauss(rng);
        }
        self.next_general(rng)
    }

    /// [`Self::next`] for any terms.
    #[inline(never)]
    fn next_general<R: Rng + ?Sized>(&mut self, rng: &mut R) -> f64 {
        match self.terms.as_mut_slice() {
            [] => 0.0,
            [t] => t.next(rng),
            ts => ts.iter_mut().map(|t| t.next(rng)).sum(),
        }
    }

    /// Fills `out` with the next `out.len()` samples.
    pub fn fill<R: Rng + ?Sized>(&mut self, out: &mut [f64], rng: &mut R) {
        for v in out {
            *v = self.next(rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rng(seed: u64) -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(seed)
    }

    /// |H(e^{−iθ})|² of a flicker generator's parallel form.
    fn response(f: &Flicker, theta: f64) -> f64 {
        let (c, s) = (theta.cos(), theta.sin());
        // w = e^{−iθ}; 1/(1 − p w)
        let mut re = f.d;
        let mut im = 0.0;
        for (&p, &r) in f.p.iter().zip(&f.r) {
            let (dr, di) = (1.0 - p * c, p * s);
            let den = dr * dr + di * di;
            re += r * dr / den;
            im += r * -di / den;
        }
        re * re + im * im
    }

    #[test]
    fn flicker_response_follows_the_discrete_power_law_over_its_band() {
        let fs = 100.0;
        let f_low = 1e-4;
        for color in [Color::Pink, Color::Blue] {
            let fl = Flicker::new(color, 1.0, fs, f_low, &mut rng(1)).unwrap();
            assert_eq!(fl.sections(), 10);
            let alpha = f64::from(color.alpha());
            // One-sided PSD of the output: (2/fs) c² |H|²; target h (fs/π sin(πf/fs))^α.
            let mut worst: f64 = 0.0;
            for i in 0..=400 {
                let f = 5.0 * f_low * (fs / 2.0 / (5.0 * f_low)).powf(i as f64 / 400.0);
                let th = 2.0 * PI * f / fs;
                let s = 2.0 / fs * fl.c * fl.c * response(&fl, th);
                let target = (fs / PI * (PI * f / fs).sin()).powf(alpha);
                worst = worst.max((10.0 * (s / target).log10()).abs());
            }
            // The fit's own error is 0.034 dB (design_flicker.py); truncating the lattice
            // one section below f_low adds almost nothing at 5 f_low (0.0343 dB measured
            // in all). Deterministic, so no statistical margin: 0.04 dB.

            assert!(worst < 0.04, "{color}: worst deviation {worst} dB");
        }
    }

    #[test]
    fn flicker_rejects_bad_bands() {
        let e = Flicker::new(Color::Pink, 1.0, 100.0, 10.0, &mut rng(1)).unwrap_err();
        assert!(e.to_string().starts_with("flicker_low_hz = 10"), "{e}");
        let e = Flicker::new(Color::Red, 1.0, 100.0, 1e-3, &mut rng(1)).unwrap_err();
        assert!(e.to_string().starts_with("color = red"), "{e}");
        let e = Flicker::new(Color::Pink, f64::NAN, 100.0, 1e-3, &mut rng(1)).unwrap_err();
        assert!(e.to_string().starts_with("h = NaN"), "{e}");
    }

    #[test]
    fn stationary_start_has_the_stationary_variance() {
        // The variance of the very first sample over many independent starts equals the
        // long-run variance: no transient. Long-run variance of the parallel form with
        // unit input: Σ_k (d δ_k0 + Σ r_i p_i^k)² = d² + 2d Σr_i + Σ_ij r_i r_j/(1 − p_i p_j).
        let fs = 100.0;
        let mut r = rng(7);
        let proto = Flicker::new(Color::Pink, 1.0, fs, 1e-4, &mut r).unwrap();
        let (d, p, rr) = (proto.d, &proto.p, &proto.r);
        let mut var = d * d + 2.0 * d * rr.iter().sum::<f64>();
        for i in 0..p.len() {
            for j in 0..p.len() {
                var += rr[i] * rr[j] / (1.0 - p[i] * p[j]);
            }
        }
        var *= proto.c * proto.c;
        let n = 20_000;
        let mut sum2 = 0.0;
        for _ in 0..n {
            let mut f = Flicker::new(Color::Pink, 1.0, fs, 1e-4, &mut r).unwrap();
            let x = f.next(&mut r);
            sum2 += x * x;
        }
        let est = sum2 / n as f64;
        // Sample variance of n Gaussian draws: relative std √(2/n) = 1 %; 4σ.
        let tol = 4.0 * (2.0 / n as f64).sqrt();
        assert!(((est - var) / var).abs() < tol, "est {est} want {var}");
    }

    #[test]
    fn gauss_markov_and_ramp_are_exact() {
        let gm = GaussMarkov {
            sigma: 2.0,
            correlation_time: 3.0,
        };
        let mut r = rng(3);
        let mut t = Term::gauss_markov(&gm, 10.0, &mut r).unwrap();
        if let Term::GaussMarkov { phi, q, .. } = t {
            assert!((phi - (-1.0f64 / 30.0).exp()).abs() < 1e-15);
            assert!((q * q + 4.0 * phi * phi - 4.0).abs() < 1e-12);
        } else {
            panic!("not a Gauss–Markov term");
        }
        let _ = t.next(&mut r);
        let mut ramp = Term::ramp(0.5, 4.0, &mut r).unwrap();
        let v: Vec<f64> = (0..4).map(|_| ramp.next(&mut r)).collect();
        let s = v[1].signum();
        assert_eq!(v, vec![0.0, s * 0.125, s * 0.25, s * 0.375]);
    }

    #[test]
    fn empty_model_is_silent_and_draws_nothing() {
        let mut r = rng(5);
        let mut s = NoiseStream::new(&NoiseModel::none(), 100.0, &mut r).unwrap();
        assert!(s.is_silent());
        let before = r.clone();
        assert_eq!(s.next(&mut r), 0.0);
        assert_eq!(r, before);
    }
}
