//! Per-run alignment metrics, computed on the fly in O(1) memory.
//!
//! For each channel (pitch = φ_E, roll = φ_N, heading = φ_U, arcmin; see
//! `gyroalign_platform::frames`):
//!
//! * **settle time** — the time of the first sample after the *last* one outside the
//!   ±tolerance band (SPEC §4: "the last time |error| leaves the band"). A run whose final
//!   sample is outside the band has **not settled** (`None`), whatever its length.
//! * **steady state** — mean and standard deviation of the error over the samples after
//!   settling that also lie in the steady-state window (the last third of a run, from
//!   `steady_from`; [`super::run::run`]): the transient's tail inside the band is not
//!   steady state. `None` if not settled.
//! * **final error** — the last sample.
//!
//! The truth (φ) enters here only: algorithms never see it.

use gyroalign_platform::LANES;
use gyroalign_platform::lanes::{F4, M4};
use serde::{Deserialize, Serialize};

/// Index of the three channels.
pub const CHANNELS: [&str; 3] = ["pitch", "roll", "heading"];

/// Running metrics of one channel.
#[derive(Debug, Clone, Copy, Default)]
struct ChannelTracker {
    /// Time of the first sample after the last out-of-band one; `None` while outside.
    settled_at: Option<f64>,
    /// Samples since settling.
    n: u64,
    /// Welford mean and sum of squared deviations since settling.
    mean: f64,
    m2: f64,
    last: f64,
}

impl ChannelTracker {
    #[inline]
    fn push(&mut self, t: f64, e: f64, tol: f64, steady_from: f64) {
        self.last = e;
        if e.abs() > tol {
            self.settled_at = None;
            self.n = 0;
            self.mean = 0.0;
            self.m2 = 0.0;
            return;
        }
        if self.settled_at.is_none() {
            self.settled_at = Some(t);
        }
        if t < steady_from {
            return;
        }
        self.n += 1;
        let d = e - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (e - self.mean);
    }

    fn finish(&self) -> ChannelMetrics {
        let steady = self.settled_at.filter(|_| self.n > 0).map(|_| Steady {
            mean: self.mean,
            std: if self.n > 1 {
                (self.m2 / (self.n - 1) as f64).sqrt()
            } else {
                0.0
            },
            samples: self.n,
        });
        ChannelMetrics {
            settle_time: self.settled_at,
            steady,
            final_error: self.last,
        }
    }
}

/// Steady-state statistics of one channel after settling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Steady {
    /// Mean error \[arcmin\].
    pub mean: f64,
    /// Sample standard deviation \[arcmin\] (0 with a single sample).
    pub std: f64,
    /// Number of samples it is over.
    pub samples: u64,
}

/// Metrics of one channel of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelMetrics {
    /// Settle time \[s\], or `None`: never settled.
    pub settle_time: Option<f64>,
    /// Steady state after settling, `None` if never settled.
    pub steady: Option<Steady>,
    /// Error at the end of the run \[arcmin\].
    pub final_error: f64,
}

/// Metrics of one run: pitch, roll, heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Per channel, in the order of [`CHANNELS`].
    pub channels: [ChannelMetrics; 3],
}

impl RunMetrics {
    /// The run is settled when all three channels are.
    pub fn settled(&self) -> bool {
        self.channels.iter().all(|c| c.settle_time.is_some())
    }

    /// Time when all three channels are settled, `None` if one never is.
    pub fn settle_time_all(&self) -> Option<f64> {
        self.channels
            .iter()
            .map(|c| c.settle_time)
            .try_fold(0.0f64, |acc, t| t.map(|t| acc.max(t)))
    }
}

/// Accumulates a run's error history sample by sample.
#[derive(Debug, Clone)]
pub struct MetricsTracker {
    tol_arcmin: f64,
    steady_from: f64,
    ch: [ChannelTracker; 3],
}

impl MetricsTracker {
    /// A tracker with a ±`tol_arcmin` band whose steady-state window starts at
    /// `steady_from` \[s\].
    pub fn new(tol_arcmin: f64, steady_from: f64) -> Self {
        Self {
            tol_arcmin,
            steady_from,
            ch: [ChannelTracker::default(); 3],
        }
    }

    /// Adds the errors `[pitch, roll, heading]` \[arcmin\] at time `t` \[s\].
    #[inline]
    pub fn push(&mut self, t: f64, err_arcmin: [f64; 3]) {
        for (c, e) in self.ch.iter_mut().zip(err_arcmin) {
            c.push(t, e, self.tol_arcmin, self.steady_from);
        }
    }

    /// The run's metrics.
    pub fn finish(&self) -> RunMetrics {
        RunMetrics {
            channels: [
                self.ch[0].finish(),
                self.ch[1].finish(),
                self.ch[2].finish(),
            ],
        }
    }
}

/// Four [`MetricsTracker`]s of one tolerance and window in columns, for runs in lockstep:
/// [`Self::push`] is each lane's [`MetricsTracker::push`], bit for bit (the same
/// operations lane by lane; the sample count is held as an exact `f64`).
#[derive(Debug, Clone)]
pub(crate) struct MetricsLanes {
    tol: F4,
    steady_from: f64,
    ch: [ChannelLanes; 3],
}

/// One channel of [`MetricsLanes`].
#[derive(Debug, Clone, Copy)]
struct ChannelLanes {
    settled: M4,
    settled_at: F4,
    n: F4,
    mean: F4,
    m2: F4,
    last: F4,
}

impl ChannelLanes {
    /// `ChannelTracker::push`'s Welford step with `e` in every lane: `(n, mean, m2)`.
    #[inline(always)]
    fn welford(&self, e: F4) -> (F4, F4, F4) {
        let n = self.n + F4::splat(1.0);
        let d = e - self.mean;
        let mean = self.mean + d / n;
        (n, mean, self.m2 + d * (e - mean))
    }
}

impl MetricsLanes {
    /// The four trackers (of one tolerance and window) in columns.
    pub(crate) fn new(t: [&MetricsTracker; LANES]) -> Self {
        let ch = std::array::from_fn(|c| {
            let of = |f: &dyn Fn(&ChannelTracker) -> f64| F4::from_fn(|l| f(&t[l].ch[c]));
            ChannelLanes {
                settled: M4::of(std::array::from_fn(|l| t[l].ch[c].settled_at.is_some())),
                settled_at: of(&|k| k.settled_at.unwrap_or(0.0)),
                n: of(&|k| k.n as f64),
                mean: of(&|k| k.mean),
                m2: of(&|k| k.m2),
                last: of(&|k| k.last),
            }
        });
        Self {
            tol: F4::splat(t[0].tol_arcmin),
            steady_from: t[0].steady_from,
            ch,
        }
    }

    /// Lane `l`'s tracker.
    pub(crate) fn lane(&self, l: usize) -> MetricsTracker {
        MetricsTracker {
            tol_arcmin: self.tol.0[l],
            steady_from: self.steady_from,
            ch: self.ch.map(|c| ChannelTracker {
                settled_at: c.settled.lane(l).then_some(c.settled_at.0[l]),
                n: c.n.0[l] as u64,
                mean: c.mean.0[l],
                m2: c.m2.0[l],
                last: c.last.0[l],
            }),
        }
    }

    /// [`MetricsTracker::push`] of `lane3(err_arcmin, l)` at `t` in every `live` lane `l`
    /// (the others are left as they are).
    #[inline(always)]
    pub(crate) fn push(&mut self, t: f64, err_arcmin: &[F4; 3], live: M4) {
        let steady = t >= self.steady_from;
        let zero = F4::splat(0.0);
        let all_live = live.all();
        for (c, &e) in self.ch.iter_mut().zip(err_arcmin) {
            let out = self.tol.lt_mask(e.abs());
            // The usual case, every lane live, settled and inside: what the picks below
            // keep of it (the last error, and the Welford step once steady) without them.
            if all_live && !out.any() && c.settled.all() {
                c.last = e;
                if steady {
                    (c.n, c.mean, c.m2) = c.welford(e);
                }
                continue;
            }
            // The Welford step of every lane, kept where it applies (picks, no branches).
            let (n, mean, m2) = c.welford(e);
            let reset = live & out;
            let inside = live & !out;
            let settles = inside & !c.settled;
            let update = if steady { inside } else { M4::NONE };
            c.last = live.pick(e, c.last);
            c.settled_at = settles.pick(F4::splat(t), c.settled_at);
            c.settled = inside | (c.settled & !reset);
            c.n = reset.pick(zero, update.pick(n, c.n));
            c.mean = reset.pick(zero, update.pick(mean, c.mean));
            c.m2 = reset.pick(zero, update.pick(m2, c.m2));
        }
    }
}

/// The attainable-accuracy bound of SPEC §4 for white sensor noise over an averaging
/// time `t` \[s\]: heading `N_g/(Ω cos L √T)`, tilt `N_a/(g √T)` (the Cramér–Rao bound of
/// estimating a constant from white noise; e.g. Titterton & Weston §10.2.3).
///
/// `arw` [rad/√s] of the east gyro, `vrw` [m/s/√s] of the horizontal accelerometers,
/// `omega_n = Ω cos L` [rad/s], `g` [m/s²]. Returns `[pitch, roll, heading]` in arcmin.
pub fn white_noise_bound(arw: f64, vrw: f64, omega_n: f64, g: f64, t: f64) -> [f64; 3] {
    let arcmin = 180.0 * 60.0 / std::f64::consts::PI;
    let tilt = vrw / (g * t.sqrt()) * arcmin;
    [tilt, tilt, arw / (omega_n * t.sqrt()) * arcmin]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settle_time_is_the_last_exit_and_never_settled_is_none() {
        let mut m = MetricsTracker::new(3.0, 0.0);
        // pitch: 10, 5, 2 (in), 4 (out), 1, 1 → settles at t = 4
        // roll: always in → settles at t = 0
        // heading: in, then out at the end → never settled
        let hist = [
            [10.0, 0.0, 0.0],
            [5.0, 1.0, 1.0],
            [2.0, -1.0, 2.0],
            [4.0, 1.0, 2.0],
            [1.0, -1.0, 2.0],
            [1.0, 0.0, 3.5],
        ];
        for (i, e) in hist.iter().enumerate() {
            m.push(i as f64, *e);
        }
        let r = m.finish();
        assert_eq!(r.channels[0].settle_time, Some(4.0));
        let s = r.channels[0].steady.unwrap();
        assert_eq!((s.mean, s.std, s.samples), (1.0, 0.0, 2));
        assert_eq!(r.channels[1].settle_time, Some(0.0));
        let s = r.channels[1].steady.unwrap();
        assert_eq!(s.samples, 6);
        assert!(s.mean.abs() < 1e-15);
        assert!((s.std - (4.0f64 / 5.0).sqrt()).abs() < 1e-15);
        assert_eq!(r.channels[2].settle_time, None);
        assert_eq!(r.channels[2].steady, None);
        assert_eq!(r.channels[2].final_error, 3.5);
        assert!(!r.settled());
        assert_eq!(r.settle_time_all(), None);
    }

    #[test]
    fn steady_state_is_taken_from_its_window_only() {
        let mut m = MetricsTracker::new(3.0, 2.0);
        for (i, e) in [2.5, 2.0, 1.0, 1.0, 1.0].iter().enumerate() {
            m.push(i as f64, [*e; 3]);
        }
        let c = m.finish().channels[0];
        assert_eq!(c.settle_time, Some(0.0));
        let s = c.steady.unwrap();
        assert_eq!((s.mean, s.std, s.samples), (1.0, 0.0, 3));
        // Settled, but the run ended before the window: no steady state.
        let mut m = MetricsTracker::new(3.0, 10.0);
        m.push(0.0, [1.0; 3]);
        let c = m.finish().channels[0];
        assert_eq!((c.settle_time, c.steady), (Some(0.0), None));
    }

    #[test]
    fn bound_formula() {
        let [p, r, h] = white_noise_bound(1e-6, 1e-5, 5e-5, 10.0, 100.0);
        let arcmin = 180.0 * 60.0 / std::f64::consts::PI;
        assert!((p - 1e-7 * arcmin).abs() < 1e-18 * arcmin);
        assert_eq!(p, r);
        assert!((h - 2e-3 * arcmin).abs() < 1e-15 * arcmin);
    }
}
