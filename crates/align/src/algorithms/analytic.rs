//! What an engineer would pick instead (not in the paper): average, solve the attitude in
//! one shot, rotate there in servo mode, refine once.
//!
//! Caged, the platform's accelerometers read `f^p = C_n^p g^n` and its gyros
//! `ω^p = C_n^p Ω^n`: two vector observations of known reference vectors. Averaged over a
//! window, they give `C_n^p` directly:
//!
//! * **TRIAD** (Black 1964; Shuster & Oh, "Three-axis attitude determination from vector
//!   observations", JGC 4(1), 1981): up `u = f/|f|` (the accelerometers, far more accurate
//!   in direction, are the exact reference), east `e = (ω × u)/|ω × u|`, north `n = u × e`;
//!   `C_n^p = [e n u]`.
//! * **Wahba by SVD** (Markley, "Attitude determination using vector observations and the
//!   singular value decomposition", J. Astronaut. Sci. 36(3), 1988): `B = Σ w_i b_i r_iᵀ`,
//!   `C_n^p = U diag(1, 1, det U det V) Vᵀ`, weights `w_i = 1/σ_i²` of each observation's
//!   direction error (`σ_a/g`, `σ_ω/Ω`, from the configured `accel_direction_sigma` /
//!   `gyro_direction_sigma` ratio).
//!
//! Then it turns the platform by `δ = log(Ĉ_n^p)` (in platform axes, through the gimbals),
//! waits for the servo, averages again, solves and turns once more: aligned. Then (`track`,
//! the default) it keeps refining on a growing window whose sums turn with the platform,
//! solving again each time the averaging time has grown by `track_growth`.
//!
//! With white gyro noise of ARW N only, the heading error is that of the averaging time T:
//! `σ_ψ = N/(Ω cos L √T)` (the east gyro's mean over T has σ = N/√T), the bound of SPEC
//! §4 — after the refinement (1000 runs) and, tracking, at 600 s (`docs/analytic_tracking.md`).

use super::caged::{Means, Window, turn};
use crate::error::Result;
use crate::{Algorithm, Command, Marker, Measurement, Site};
use gyroalign_platform::LANES;
use gyroalign_platform::check::{non_negative, positive};
use gyroalign_platform::frames::{exp_rotation_vector, rotation_vector};
use gyroalign_platform::lanes::{F4, M4, columns3, lane3};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// How the attitude is solved from the two averaged vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// TRIAD, gravity exact.
    #[default]
    Triad,
    /// Weighted Wahba problem by SVD.
    Wahba,
}

/// Parameters of the analytic algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnalyticConfig {
    /// First averaging window \[s\].
    pub window_s: f64,
    /// Refinement window \[s\].
    pub refine_window_s: f64,
    /// Wait after each turn \[s\]. The default 5 s lets the 2 Hz, ζ = 0.7 servo finish a
    /// rate-limited turn of several degrees to 1e-9 rad: a caged gyro reads the platform's
    /// motion, and 1e-6 rad of residual motion over a 20 s window is a 3′ heading error.
    pub settle_s: f64,
    /// Attitude solver.
    pub solver: Solver,
    /// Wahba weights: ratio of the direction errors of the gravity and Earth-rate
    /// observations, `(σ_a/g)/(σ_ω/Ω)` (only for `solver = "wahba"`; small = trust gravity).
    pub direction_sigma_ratio: f64,
    /// Once aligned, keep refining: average every reading since (a growing window, its sums
    /// carried through each turn) and solve again whenever the averaging time has grown by
    /// `track_growth` (`docs/analytic_tracking.md`). `false`: hold after the refinement.
    pub track: bool,
    /// Factor by which the averaging time grows between two solves while tracking (> 1).
    pub track_growth: f64,
    /// Wait after each tracking turn (a small one) before averaging again \[s\].
    pub track_settle_s: f64,
}

impl Default for AnalyticConfig {
    fn default() -> Self {
        Self {
            window_s: 20.0,
            refine_window_s: 20.0,
            settle_s: 5.0,
            solver: Solver::Triad,
            direction_sigma_ratio: 0.01,
            track: true,
            track_growth: 1.15,
            track_settle_s: 1.0,
        }
    }
}

impl AnalyticConfig {
    /// Checks every field; errors name it as `analytic.<field>`.
    pub fn validate(&self) -> Result<()> {
        positive("analytic.window_s", self.window_s)?;
        positive("analytic.refine_window_s", self.refine_window_s)?;
        non_negative("analytic.settle_s", self.settle_s)?;
        positive("analytic.direction_sigma_ratio", self.direction_sigma_ratio)?;
        non_negative("analytic.track_settle_s", self.track_settle_s)?;
        if !(self.track_growth > 1.0 && self.track_growth <= 100.0) {
            return Err(crate::AlignError::invalid(
                "analytic.track_growth",
                self.track_growth,
                "must be in (1, 100]",
            ));
        }
        Ok(())
    }
}

/// `C_n^p` from averaged specific force and angular rate in platform axes, by TRIAD.
/// `None` if the two are parallel (no heading information) or zero.
pub fn triad(f: &Vector3<f64>, w: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let u = f.try_normalize(0.0)?;
    let e = w.cross(&u).try_normalize(0.0)?;
    let n = u.cross(&e);
    Some(Matrix3::from_columns(&[e, n, u]))
}

/// `C_n^p` by the weighted Wahba problem (SVD) from the body vectors `f`, `w` and their
/// references `g^n`, `Ω^n`, with direction errors in the ratio `ratio = σ_f/σ_ω`.
pub fn wahba(
    f: &Vector3<f64>,
    w: &Vector3<f64>,
    g_n: &Vector3<f64>,
    omega_n: &Vector3<f64>,
    ratio: f64,
) -> Option<Matrix3<f64>> {
    let (bf, bw) = (f.try_normalize(0.0)?, w.try_normalize(0.0)?);
    let (rf, rw) = (g_n.try_normalize(0.0)?, omega_n.try_normalize(0.0)?);
    // Weights 1/σ², σ_f = ratio·σ_ω.
    let b = bf * rf.transpose() / (ratio * ratio) + bw * rw.transpose();
    let svd = b.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let d = (u.determinant() * vt.determinant()).signum();
    Some(u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt)
}

/// Stage names of [`Analytic`].
pub const STAGES: &[&str] = &["averaging", "turning", "refining", "settling", "aligned"];

#[derive(Debug, Clone)]
enum Phase {
    Averaging(Window),
    Turning(f64),
    Refining(Window),
    Settling(f64),
    Aligned,
    /// Aligned, and refining on: the growing window's sums, averaging time and the time
    /// of the next solve's averaging; after a turn, averaging resumes at `resume`.
    Tracking(Track),
}

/// The growing window of tracking: sums of the readings since the end of the first
/// settling, in the platform axes of now (rotated with the platform at each turn).
#[derive(Debug, Clone)]
struct Track {
    accel: Vector3<f64>,
    gyro: Vector3<f64>,
    n: u64,
    /// Averaging time at which to solve next \[s\].
    next: f64,
    /// No averaging before this time (the servo finishing a turn) \[s\].
    resume: f64,
}

/// The analytic algorithm, running.
#[derive(Debug, Clone)]
pub struct Analytic {
    cfg: AnalyticConfig,
    site: Site,
    phase: Phase,
    setpoint: Option<Vector3<f64>>,
    solves: u32,
    aligned_at: Option<f64>,
}

impl Analytic {
    /// The algorithm at `site` with `cfg`. Errors: invalid `cfg`; a site too close to a
    /// pole.
    pub fn new(site: &Site, cfg: &AnalyticConfig) -> Result<Self> {
        cfg.validate()?;
        site.require_gyrocompass("analytic")?;
        Ok(Self {
            cfg: *cfg,
            site: *site,
            phase: Phase::Averaging(Window::starting_at(0.0)),
            setpoint: None,
            solves: 0,
            aligned_at: None,
        })
    }

    /// The turn `δ` \[rad, platform axes\] that brings the platform onto the solved n.
    fn solve(&mut self, m: &Means) -> Vector3<f64> {
        self.solves += 1;
        let c_np = match self.cfg.solver {
            Solver::Triad => triad(&m.accel, &m.gyro),
            Solver::Wahba => wahba(
                &m.accel,
                &m.gyro,
                &Vector3::new(0.0, 0.0, self.site.gravity),
                &self.site.earth_rate_n(),
                self.cfg.direction_sigma_ratio,
            ),
        };
        c_np.map_or(Vector3::zeros(), |c| {
            rotation_vector(&UnitQuaternion::from_rotation_matrix(
                &Rotation3::from_matrix_unchecked(c),
            ))
        })
    }

    /// A tracking step: the reading into the growing window (unless a turn is settling);
    /// once its averaging time has grown by `track_growth`, a solve and a turn, the sums
    /// rotated into the new platform axes.
    fn track(&mut self, m: &Measurement, hold: Vector3<f64>) {
        let Phase::Tracking(tr) = &mut self.phase else {
            return;
        };
        let half = 0.5 * self.site.dt;
        if m.t + half > tr.resume {
            tr.accel += m.accel;
            tr.gyro += m.gyro;
            tr.n += 1;
        }
        let averaged = tr.n as f64 * self.site.dt;
        if averaged + half < tr.next {
            return;
        }
        tr.next = averaged * self.cfg.track_growth;
        let k = 1.0 / tr.n as f64;
        let means = Means {
            accel: tr.accel * k,
            gyro: tr.gyro * k,
            gimbal: hold,
            gimbal_rate: Vector3::zeros(),
        };
        let delta = self.solve(&means);
        let now = self.setpoint.unwrap_or(hold);
        let Some(a) = turn(&now, &delta, self.site.lock_margin) else {
            return;
        };
        self.setpoint = Some(a);
        if let Phase::Tracking(tr) = &mut self.phase {
            // The platform turns by exp([δ×]): a vector fixed in n reads exp([δ×])ᵀ v in
            // the new platform axes.
            let back = exp_rotation_vector(&delta).inverse();
            tr.accel = back * tr.accel;
            tr.gyro = back * tr.gyro;
            tr.resume = m.t + self.cfg.track_settle_s;
        }
    }

    fn turn_to(&mut self, m: &Means) {
        let delta = self.solve(m);
        if let Some(a) = turn(&m.gimbal, &delta, self.site.lock_margin) {
            self.setpoint = Some(a);
        }
    }
}

impl Algorithm for Analytic {
    fn stages(&self) -> &'static [&'static str] {
        STAGES
    }

    fn start(&mut self) -> Command {
        Command::Stabilized {
            rate: self.site.earth_rate_n(),
        }
    }

    fn step(&mut self, m: &Measurement) -> Command {
        let hold = *self.setpoint.get_or_insert_with(|| m.gimbal());
        let half = 0.5 * self.site.dt;
        match &mut self.phase {
            Phase::Averaging(w) => {
                w.push(m);
                if w.span() + half >= self.cfg.window_s {
                    let means = w.means();
                    self.turn_to(&means);
                    self.phase = Phase::Turning(m.t + self.cfg.settle_s);
                }
            }
            Phase::Turning(until) => {
                if m.t + half >= *until {
                    self.phase = Phase::Refining(Window::starting_at(m.t));
                }
            }
            Phase::Refining(w) => {
                w.push(m);
                if w.span() + half >= self.cfg.refine_window_s {
                    let means = w.means();
                    self.turn_to(&means);
                    self.phase = Phase::Settling(m.t + self.cfg.settle_s);
                }
            }
            Phase::Settling(until) => {
                if m.t + half >= *until {
                    self.aligned_at = Some(m.t);
                    self.phase = if self.cfg.track {
                        Phase::Tracking(Track {
                            accel: Vector3::zeros(),
                            gyro: Vector3::zeros(),
                            n: 0,
                            next: self.cfg.refine_window_s * self.cfg.track_growth,
                            resume: m.t,
                        })
                    } else {
                        Phase::Aligned
                    };
                }
            }
            Phase::Aligned => {}
            Phase::Tracking(_) => self.track(m, hold),
        }
        Command::Servo {
            gimbal: self.setpoint.unwrap_or(hold),
        }
    }

    fn never_turns_reference(&self) -> bool {
        true
    }

    fn marker(&self) -> Marker {
        Marker {
            stage: match self.phase {
                Phase::Averaging(_) => 0,
                Phase::Turning(_) => 1,
                Phase::Refining(_) => 2,
                Phase::Settling(_) => 3,
                Phase::Aligned | Phase::Tracking(_) => 4,
            },
            iteration: self.solves,
        }
    }

    fn aligned_at(&self) -> Option<f64> {
        self.aligned_at
    }

    /// Aligned (not tracking): the setpoint is held.
    fn holds(&self) -> bool {
        matches!(self.phase, Phase::Aligned)
    }

    fn analytic(&mut self) -> Option<&mut Analytic> {
        Some(self)
    }
}

/// The growing windows of four analytic algorithms of one job group that all track, in
/// columns: a step that does not solve only adds its readings to the windows (the lanes
/// whose `resume` has passed), as `Analytic::track` does, bit for bit; a lane whose step
/// solves takes that step on its own algorithm ([`Self::put`], [`Algorithm::step`],
/// [`Self::take`]).
#[derive(Debug, Clone)]
pub struct TrackingLanes {
    accel: [F4; 3],
    gyro: [F4; 3],
    /// The readings in each window, as exact `f64` (`Track::n` below 2⁵³).
    n: F4,
    next: F4,
    resume: F4,
    /// The site's `dt` and half of it, as `track` forms it.
    dt: f64,
    half: f64,
}

impl TrackingLanes {
    /// The windows of four algorithms at one site that all track; `None` otherwise.
    pub fn new(lanes: [&Analytic; LANES]) -> Option<Self> {
        let dt = lanes[0].site.dt;
        let mut tracks = [None; LANES];
        for (t, a) in tracks.iter_mut().zip(lanes) {
            if let Phase::Tracking(tr) = &a.phase
                && a.site.dt.to_bits() == dt.to_bits()
            {
                *t = Some(tr);
            }
        }
        let [Some(a), Some(b), Some(c), Some(d)] = tracks else {
            return None;
        };
        let tr = [a, b, c, d];
        let by_axis = |f: &dyn Fn(&Track) -> Vector3<f64>| columns3(|l| f(tr[l]));
        Some(Self {
            accel: by_axis(&|t| t.accel),
            gyro: by_axis(&|t| t.gyro),
            n: F4::from_fn(|l| tr[l].n as f64),
            next: F4::from_fn(|l| tr[l].next),
            resume: F4::from_fn(|l| tr[l].resume),
            dt,
            half: 0.5 * dt,
        })
    }

    /// A step of every `live` lane, which measured `accel` and `gyro` (by axis) at `t`:
    /// the lanes whose step solves, left as they were for their algorithms to step; the
    /// others' readings added to their windows.
    #[inline(always)]
    pub fn step(
        &mut self,
        t: f64,
        accel: &[F4; 3],
        gyro: &[F4; 3],
        live: [bool; LANES],
    ) -> [bool; LANES] {
        let (dt, half) = (F4::splat(self.dt), F4::splat(self.half));
        // `track`'s tests: a reading added once `t + half > resume`, a solve once
        // `n dt + half` is no longer below `next`.
        let adds = self.resume.lt_mask(F4::splat(t + self.half));
        let n = adds.pick(self.n + F4::splat(1.0), self.n);
        let waits = (n * dt + half).lt_mask(self.next) & M4::of(live);
        let add = waits & adds;
        if add.any() {
            for i in 0..3 {
                self.accel[i] = add.pick(self.accel[i] + accel[i], self.accel[i]);
                self.gyro[i] = add.pick(self.gyro[i] + gyro[i], self.gyro[i]);
            }
            self.n = add.pick(n, self.n);
        }
        (!waits & M4::of(live)).flags()
    }

    /// Lane `l`'s window written into `a`, its algorithm.
    pub fn put(&self, l: usize, a: &mut Analytic) {
        a.phase = Phase::Tracking(Track {
            accel: lane3(&self.accel, l),
            gyro: lane3(&self.gyro, l),
            n: self.n.0[l] as u64,
            next: self.next.0[l],
            resume: self.resume.0[l],
        });
    }

    /// Lane `l`'s window read back from `a`, its algorithm, after a step of its own
    /// (a tracking algorithm tracks to the end).
    pub fn take(&mut self, l: usize, a: &Analytic) {
        let Phase::Tracking(tr) = &a.phase else {
            return;
        };
        for i in 0..3 {
            self.accel[i].0[l] = tr.accel[i];
            self.gyro[i].0[l] = tr.gyro[i];
        }
        (self.n.0[l], self.next.0[l], self.resume.0[l]) = (tr.n as f64, tr.next, tr.resume);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gyroalign_platform::frames::exp_rotation_vector;

    #[test]
    fn triad_and_wahba_recover_an_exact_attitude() {
        let g_n = Vector3::new(0.0, 0.0, 9.8);
        let om = Vector3::new(0.0, 4.5e-5, 5.7e-5);
        for phi in [
            Vector3::new(0.05, -0.03, 0.02),
            Vector3::new(0.4, 0.2, -1.3),
        ] {
            let c_pn = exp_rotation_vector(&phi).to_rotation_matrix().into_inner();
            let c_np = c_pn.transpose();
            let (f, w) = (c_np * g_n, c_np * om);
            let t = triad(&f, &w).unwrap();
            assert!((t - c_np).abs().max() < 1e-12, "triad {phi}");
            let s = wahba(&f, &w, &g_n, &om, 0.01).unwrap();
            assert!((s - c_np).abs().max() < 1e-12, "wahba {phi}");
        }
        assert!(triad(&Vector3::zeros(), &om).is_none());
        assert!(triad(&g_n, &g_n).is_none());
    }
}
