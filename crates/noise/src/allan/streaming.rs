//! The overlapping Allan deviation at octave taus in one pass and bounded memory
//! ([`StreamingAllan`]), for records too long to hold (IMU logs of days).
//!
//! A cascade of pairwise averages: level `ℓ` sees the rate averaged over blocks of `2^ℓ`
//! samples, and keeps only a ring of its last 128 (≥ 2·32 + 1) phase points (the running
//! sum of its values), the running sums of the squared second differences it estimates,
//! and the sums of its lag-1 autocorrelations. Level 0 gives the taus `m = 1, 2, …, 32`
//! exactly as [`oadev`](super::oadev) (every offset); level `ℓ ≥ 1` gives `m = 32·2^ℓ`
//! as the OADEV of its block averages at `m' = 32`, i.e. the OADEV terms whose offsets
//! are multiples of `2^ℓ` (stride `τ/32`, partially overlapping). Each tau gets the
//! number of its terms and Greenhall's edf for that stride
//! ([`edf_greenhall_stride`](super::edf_greenhall_stride)), with the noise type
//! identified from the level's lag-1 sums, so that [`identify::fit`](crate::identify::fit)
//! weights it for what it is. The state is `O(levels × OVERLAP)`: at most 64 levels
//! ([`StreamingAllan::MAX_STATE_BYTES`]), whatever the length.
//!
//! Derivation, edf, noise identification and their departures from the batch estimator:
//! docs/allan.md, "Streaming Allan deviation" (W. J. Riley, NIST SP 1065, 2008, §5.2.4
//! and §5.3; C. A. Greenhall and W. J. Riley, Proc. 35th PTTI, 2003; IEEE Std 952-1997
//! Annex C).

use super::edf::edf_alpha_range;
use super::intervals::chi2_interval;
use super::{
    AllanDeviation, NOISE_ID_MIN_POINTS, NOISE_ID_RELIABLE_POINTS, ONE_SIGMA_CI, Statistic,
    edf_greenhall_stride,
};
use crate::error::{NoiseError, Result, positive};

/// The averaging factor, in block averages, of the taus of every level `ℓ ≥ 1`.
const OVERLAP: usize = 32;
/// Phase points a level keeps: at least the `2·OVERLAP + 1` of `x_{i}, x_{i+m'},
/// x_{i+2m'}` for `m' ≤ OVERLAP`; a power of two, so that indices wrap by a mask.
const RING: usize = (2 * OVERLAP + 1).next_power_of_two();
/// Taus of level 0: `m = 1, 2, 4, …, OVERLAP`.
const LEVEL0_TAUS: usize = OVERLAP.trailing_zeros() as usize + 1;
/// Most levels: level `ℓ` needs `2^ℓ` samples, and the count is a `u64`.
const MAX_LEVELS: usize = 64;

/// The sums of the lag-1 autocorrelation of one series (Riley & Greenhall 2004 eq. 2),
/// the mean removed algebraically as in the batch identification.
#[derive(Debug, Clone, Copy, Default)]
struct Lag1 {
    n: u64,
    sum: f64,
    sum_sq: f64,
    sum_lag: f64,
    first: f64,
    last: f64,
}

impl Lag1 {
    #[inline]
    fn push(&mut self, z: f64) {
        if self.n == 0 {
            self.first = z;
        } else {
            self.sum_lag += self.last * z;
        }
        self.sum += z;
        self.sum_sq += z * z;
        self.last = z;
        self.n += 1;
    }

    /// `r₁ = Σ (z_t − z̄)(z_{t+1} − z̄) / Σ (z_t − z̄)²`; `None` if undefined.
    fn r1(&self) -> Option<f64> {
        if self.n < 2 {
            return None;
        }
        let lf = self.n as f64;
        let mu = self.sum / lf;
        let a =
            self.sum_lag - mu * (2.0 * self.sum - self.first - self.last) + (lf - 1.0) * mu * mu;
        let b = self.sum_sq - self.sum * mu;
        let r1 = a / b;
        (b > 0.0 && r1.is_finite()).then_some(r1)
    }
}

/// One level of the cascade: the rate averaged over blocks of `2^ℓ` samples.
#[derive(Debug, Clone)]
struct Level {
    /// The last `RING` phase points (running sum of the values), rebased to the newest
    /// each time the ring wraps.
    ring: [f64; RING],
    /// Index of the newest phase point.
    head: usize,
    /// Phase points so far (values + 1).
    points: u64,
    /// The running phase since the last rebase.
    phase: f64,
    /// `Σ (x_{i+2m'} − 2x_{i+m'} + x_i)²` for `m' = 2^j` (level 0: every `j`; above: the
    /// last only), and the number of its terms.
    sums: [f64; LEVEL0_TAUS],
    terms: [u64; LEVEL0_TAUS],
    /// The first of a pair still waiting for its partner (then averaged one level up).
    pending: Option<f64>,
    /// The level's first value (the shift of the undifferenced lag-1 sums) and its last.
    shift: f64,
    prev: f64,
    /// Lag-1 sums of the values (shifted) and of their first differences.
    lag: [Lag1; 2],
}

impl Level {
    fn new() -> Self {
        Level {
            ring: [0.0; RING],
            head: 0,
            points: 1,
            phase: 0.0,
            sums: [0.0; LEVEL0_TAUS],
            terms: [0; LEVEL0_TAUS],
            pending: None,
            shift: 0.0,
            prev: 0.0,
            lag: [Lag1::default(); 2],
        }
    }

    /// Number of values the level has seen.
    fn values(&self) -> u64 {
        self.points - 1
    }

    /// Adds one value; updates the taus `m' = 2^j`, `j ≥ first_j`.
    #[inline]
    fn push(&mut self, u: f64, first_j: usize) {
        if self.points == 1 {
            self.shift = u;
        } else {
            self.lag[1].push(u - self.prev);
        }
        self.lag[0].push(u - self.shift);
        self.prev = u;
        self.phase += u;
        self.head += 1;
        if self.head == RING {
            // Rebase: the phase differences are unchanged, and the stored phases stay of
            // the order of RING values (no loss of precision over a long record).
            let base = self.phase;
            for x in &mut self.ring {
                *x -= base;
            }
            self.phase = 0.0;
            self.head = 0;
        }
        self.ring[self.head] = self.phase;
        self.points += 1;
        let x0 = self.phase;
        for j in first_j..LEVEL0_TAUS {
            let m = 1usize << j;
            if self.points <= 2 * m as u64 {
                break;
            }
            let x1 = self.ring[(self.head + RING - m) & (RING - 1)];
            let x2 = self.ring[(self.head + RING - 2 * m) & (RING - 1)];
            let d = x0 - 2.0 * x1 + x2;
            self.sums[j] += d * d;
            self.terms[j] += 1;
        }
    }

    /// The noise type `α` of the level's series by the lag-1 autocorrelation (rate form:
    /// `d = 0` or `1` differences, `α = −round(2ρ) − 2d`), `None` on fewer than
    /// [`NOISE_ID_MIN_POINTS`] values or a degenerate series.
    fn noise_id(&self) -> Option<i32> {
        if self.values() < NOISE_ID_MIN_POINTS as u64 {
            return None;
        }
        for d in 0..2u32 {
            let r1 = self.lag[d as usize].r1()?;
            let rho = r1 / (1.0 + r1);
            if !rho.is_finite() {
                return None;
            }
            if rho < 0.25 || d == 1 {
                // Saturating cast: |rho| is bounded here, but never panic.
                return Some((-(2.0 * rho).round_ties_even() - 2.0 * f64::from(d)) as i32);
            }
        }
        None
    }
}

/// The overlapping Allan deviation of a rate signal fed sample by sample, at octave taus,
/// in one pass and bounded memory (module docs; docs/allan.md).
///
/// ```
/// use gyroalign_noise::allan::{oadev, DataType, StreamingAllan, Taus};
///
/// let y: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5).collect();
/// let mut s = StreamingAllan::new();
/// y.iter().for_each(|&v| s.push(v));
/// let (stream, batch) = (s.deviation(100.0)?, oadev(&y, 100.0, DataType::Rate, &Taus::Octave)?);
/// // m ≤ 32: the same estimator (to rounding); above, the stride-τ/32 subset of its terms.
/// for k in 0..6 {
///     assert_eq!(stream.ns[k], batch.ns[k]);
///     assert!((stream.devs[k] / batch.devs[k] - 1.0).abs() < 1e-9);
/// }
/// assert!(s.state_bytes() <= StreamingAllan::MAX_STATE_BYTES);
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct StreamingAllan {
    levels: Vec<Level>,
    samples: u64,
    /// The first sample, subtracted from every sample (precision; no deviation changes).
    offset: f64,
    /// The first non-finite sample (index, value): it is skipped, and
    /// [`deviation`](Self::deviation) reports it.
    non_finite: Option<(u64, f64)>,
}

impl StreamingAllan {
    /// Upper bound of [`state_bytes`](Self::state_bytes), whatever the number of samples.
    pub const MAX_STATE_BYTES: usize =
        std::mem::size_of::<Self>() + MAX_LEVELS * std::mem::size_of::<Level>();

    /// An estimator that has seen no sample.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds one rate sample (unit, e.g. rad/s). A non-finite sample is skipped and
    /// remembered: [`deviation`](Self::deviation) then fails, naming it.
    #[inline]
    pub fn push(&mut self, y: f64) {
        if !y.is_finite() {
            self.non_finite.get_or_insert((self.samples, y));
            return;
        }
        if self.samples == 0 {
            self.offset = y;
        }
        self.samples += 1;
        let mut u = y - self.offset;
        let mut l = 0;
        loop {
            if l == self.levels.len() {
                self.levels.push(Level::new());
            }
            let level = &mut self.levels[l];
            level.push(u, if l == 0 { 0 } else { LEVEL0_TAUS - 1 });
            match level.pending.take() {
                None => {
                    level.pending = Some(u);
                    return;
                }
                Some(a) => {
                    u = 0.5 * (a + u);
                    l += 1;
                }
            }
        }
    }

    /// Number of (finite) samples fed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Bytes of the estimator's state (itself and its levels' heap): about 1.3 kB per
    /// level, one level per doubling of the samples; at most [`Self::MAX_STATE_BYTES`].
    pub fn state_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.levels.capacity() * std::mem::size_of::<Level>()
    }

    /// The taus the estimator has, as `(m, stride, level of the sums, j)`.
    fn points(&self) -> Vec<(usize, usize, usize, usize)> {
        let mut pts = Vec::new();
        for j in 0..LEVEL0_TAUS {
            pts.push((1usize << j, 1, 0, j));
        }
        for l in 1..self.levels.len() {
            pts.push((OVERLAP << l, 1 << l, l, LEVEL0_TAUS - 1));
        }
        pts.retain(|&(_, _, l, j)| self.levels.get(l).is_some_and(|v| v.terms[j] >= 2));
        pts
    }

    /// The overlapping Allan deviation of the samples so far at the sample rate `rate`
    /// (Hz): the taus of [`Taus::Octave`](super::Taus::Octave) with at least 2 terms
    /// (but the longest, when the last level has fewer than 65 values), `ns` the terms of
    /// each, `edf` Greenhall's for its stride and the identified `α`, the 68.27 % chi-squared
    /// intervals; `statistic` is [`Statistic::Oadev`]. For [`identify::fit`](crate::identify::fit).
    ///
    /// Errors: `rate` not finite and > 0; a non-finite sample (`data[index]`); fewer than
    /// 3 samples (`data`).
    pub fn deviation(&self, rate: f64) -> Result<AllanDeviation> {
        positive("rate", rate)?;
        if let Some((index, value)) = self.non_finite {
            return Err(NoiseError::NonFinite {
                name: "data",
                index: usize::try_from(index).unwrap_or(usize::MAX),
                value,
            });
        }
        if self.samples < 3 {
            return Err(NoiseError::TooShort {
                name: "data",
                len: usize::try_from(self.samples).unwrap_or(usize::MAX),
                allowed: "at least 3 rate samples needed for oadev".into(),
            });
        }
        let n_phase = usize::try_from(self.samples + 1).unwrap_or(usize::MAX);
        let pts = self.points();
        let mut out = AllanDeviation {
            statistic: Statistic::Oadev,
            taus: Vec::with_capacity(pts.len()),
            devs: Vec::with_capacity(pts.len()),
            errs: Vec::with_capacity(pts.len()),
            ns: Vec::with_capacity(pts.len()),
            edf: Vec::with_capacity(pts.len()),
            ci: ONE_SIGMA_CI,
            dev_low: Vec::with_capacity(pts.len()),
            dev_high: Vec::with_capacity(pts.len()),
            alpha: Vec::with_capacity(pts.len()),
        };
        let (alpha_lo, alpha_hi) = edf_alpha_range(2);
        let mut last_alpha: Option<i32> = None;
        for (m, stride, l, j) in pts {
            let level = &self.levels[l];
            let n = level.terms[j];
            let mb = (m / stride) as f64;
            let dev = (level.sums[j] / (2.0 * mb * mb * n as f64)).sqrt();
            // The noise type from the blocks of m samples (level log₂ m), as the batch
            // identification decimates by m; the same conservative rules (module docs of
            // `allan`, docs/allan.md).
            let id_level = self.levels.get(m.trailing_zeros() as usize);
            let id = id_level.and_then(Level::noise_id);
            let points = id_level.map_or(0, Level::values);
            let alpha = match (id, last_alpha) {
                (Some(a), Some(prev)) if points < NOISE_ID_RELIABLE_POINTS as u64 => {
                    a.clamp(alpha_lo, alpha_hi).min(prev)
                }
                (Some(a), _) => a.clamp(alpha_lo, alpha_hi),
                (None, prev) => prev.unwrap_or(0),
            };
            last_alpha = Some(alpha);
            let edf = edf_greenhall_stride(alpha, 2, m, stride, false, n_phase);
            let (lo, hi) = chi2_interval(dev, edf, ONE_SIGMA_CI);
            out.taus.push(m as f64 / rate);
            out.devs.push(dev);
            out.errs.push(dev / (n as f64).sqrt());
            out.ns.push(usize::try_from(n).unwrap_or(usize::MAX));
            out.edf.push(edf);
            out.dev_low.push(lo);
            out.dev_high.push(hi);
            out.alpha.push(alpha);
        }
        Ok(out)
    }
}
