//! The paper's optimization algorithm (eqs. 18–20), in servo mode.
//!
//! The platform is caged and turned through its gimbals. Each **iteration** waits for the
//! servo to settle after the last move (`settle_s`), averages the sensor outputs over
//! `window_s`, and evaluates a criterion ([`Criterion`]) of the horizontal accelerometers
//! and the **east** gyro (the paper's "north gyro → maximum" has no first-order
//! sensitivity; SPEC §4), `w = gyro_weight`:
//!
//! * `paper`: `ε = ½ [ (f_x/g)² + (f_y/g)² + w (ω_x/(Ω cos L))² ]`;
//! * `weighted` (default): `ε = ½ [ (f_x/g)² + (f_y/g)² + ρ (ω_x/(Ω cos L))² ]`, each term
//!   over the variance of its window mean (`ρ = w (v_a + φ²)/(w v_g + φ²)`, φ = 1″), searched
//!   in `(δ_x, δ_y, δ_z/s)`, `s = √(w/ρ)`: no noise, `ρ = w`, `s = 1` — the paper's form.
//!
//! * **Gradient (eq. 20):** `g = Jᵣᵀ r`, from `∂f/∂δ = [f×]`, `∂ω/∂δ = [ω×]` ([`jacobian`],
//!   6×3; the 6×6 `JacobianForm::AnglesRates` adds the gimbal rates).
//! * **Direction (eq. 18):** `p_k = −g_k + β_k p_{k−1}`, β by a rule of [`super::cg`],
//!   restarted every three iterations and whenever `p` is not a descent direction.
//! * **Step:** `μ* = −rᵀJᵣp / |Jᵣp|²`, times `step_scale`, cut to `max_turn_deg`; the
//!   platform turns by `δ = μ p` (through `caged::turn`).
//! * **Stop (eq. 19):** every channel's ordered turn below `stop_change_arcmin` for
//!   `stop_cycles` iterations, or `t ≥ max_time_s`; the platform stays caged.
//!
//! Noiseless, the defaults give pitch/roll/heading 42.1/42.1/64.1 s (Table 4: 45/42/65 s).
//! Derivation, the weights, servo settling and calibration: `docs/optimization.md`.

use super::caged::{Means, Window, WindowColumns, turn};
use super::cg::{BetaRule, next_direction};
use super::datasheet::{Datasheet, slow_variance};
use crate::error::{AlignError, Result};
use crate::{Algorithm, Command, Marker, Measurement, Site};
use gyroalign_noise::NoiseModel;
use gyroalign_platform::LANES;
use gyroalign_platform::check::{non_negative, positive};
use gyroalign_platform::lanes::{F4, M4};
use gyroalign_platform::units::ARCSEC;
use nalgebra::{Matrix3, Matrix6x3, Vector3};
use serde::{Deserialize, Serialize};

/// Which form of the Jacobian of paper eq. 20 the iterations use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianForm {
    /// The readings against the three angles (the paper's 3×6).
    #[default]
    Angles,
    /// Angles and angular rates (6×6): averaging during servo motion.
    AnglesRates,
}

/// The criterion the iterations minimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// The paper's: the east gyro weighted by `gyro_weight`, whatever the sensors' noise.
    Paper,
    /// Each reading over the variance of its window mean (weighted least squares, the
    /// maximum-likelihood form), the variances from the [`Datasheet`]: gyro noise cannot
    /// move the tilt. Without noise, the paper's.
    #[default]
    Weighted,
}

/// The floor φ on each normalised window-mean σ of [`Criterion::Weighted`] \[rad\]: 1″.
pub const WEIGHT_FLOOR_RAD: f64 = ARCSEC;

/// Parameters of the optimization algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizationConfig {
    /// Averaging window of each iteration \[s\].
    pub window_s: f64,
    /// Wait after a move before averaging \[s\].
    pub settle_s: f64,
    /// β rule of the search direction.
    pub beta: BetaRule,
    /// Factor on the model-optimal step, in (0, 2).
    pub step_scale: f64,
    /// Largest turn per iteration (trust region) \[deg\]: a longer step is cut to it.
    pub max_turn_deg: f64,
    /// Weight `w` of the east-gyro residual.
    pub gyro_weight: f64,
    /// Jacobian form.
    pub jacobian: JacobianForm,
    /// The criterion: `paper` or `weighted`.
    pub criterion: Criterion,
    /// Eq. 19 tolerance on the turn ordered per channel \[arcmin\].
    pub stop_change_arcmin: f64,
    /// Consecutive iterations under the tolerance that stop the search.
    pub stop_cycles: u32,
    /// Time limit `t_max` of eq. 19 \[s\].
    pub max_time_s: f64,
}

impl Default for OptimizationConfig {
    fn default() -> Self {
        Self {
            window_s: 9.0,
            settle_s: 2.0,
            beta: BetaRule::PolakRibierePlus,
            step_scale: 1.0,
            max_turn_deg: 5.0,
            gyro_weight: 0.2,
            jacobian: JacobianForm::Angles,
            criterion: Criterion::Weighted,
            stop_change_arcmin: 0.5,
            stop_cycles: 2,
            max_time_s: 600.0,
        }
    }
}

impl OptimizationConfig {
    /// Checks every field; errors name it as `optimization.<field>`.
    pub fn validate(&self) -> Result<()> {
        positive("optimization.window_s", self.window_s)?;
        non_negative("optimization.settle_s", self.settle_s)?;
        positive("optimization.step_scale", self.step_scale)?;
        if self.step_scale >= 2.0 {
            return Err(AlignError::invalid(
                "optimization.step_scale",
                self.step_scale,
                "must be in (0, 2): beyond 2 the step overshoots the model's minimum by more than it corrects",
            ));
        }
        positive("optimization.max_turn_deg", self.max_turn_deg)?;
        positive("optimization.gyro_weight", self.gyro_weight)?;
        positive("optimization.stop_change_arcmin", self.stop_change_arcmin)?;
        if self.stop_cycles == 0 {
            return Err(AlignError::invalid(
                "optimization.stop_cycles",
                0,
                "must be >= 1",
            ));
        }
        positive("optimization.max_time_s", self.max_time_s)?;
        Ok(())
    }
}

/// The six readings' sensitivity to a rotation δ of the platform in its own axes, at
/// specific force `f` \[m/s²\] and angular rate `w` \[rad/s\] (platform axes): rows
/// `A¹…A³` = `[f×]`, rows `G¹…G³` = `[ω×]` (paper eq. 20, transposed).
///
/// From `C_n^p → exp(−[δ×]) C_n^p`: `f → f − δ×f = f + [f×]δ`, likewise ω.
pub fn jacobian(f: &Vector3<f64>, w: &Vector3<f64>) -> Matrix6x3<f64> {
    let mut j = Matrix6x3::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&f.cross_matrix());
    j.fixed_view_mut::<3, 3>(3, 0).copy_from(&w.cross_matrix());
    j
}

/// The variance of the mean over a window of `t` seconds of one sensor's error \[unit²\]:
/// white `N²/t`, quantization `3Q²/t²` and random walk `K²t/3` (their Allan variances at
/// `τ = t`, IEEE Std 952 C.1), the slow part's [`slow_variance`], and the constant bias's
/// `bias_sigma²` (it does not average out).
pub fn window_mean_variance(model: &NoiseModel, bias_sigma: f64, t: f64, fs: f64) -> f64 {
    model.random_walk.powi(2) / t
        + 3.0 * (model.quantization / t).powi(2)
        + model.rate_random_walk.powi(2) * t / 3.0
        + slow_variance(model, t, fs)
        + bias_sigma.powi(2)
}

/// The east-gyro weight `ρ` and the heading scale `s` of `criterion` (module docs): the
/// paper's `(w, 1)`; weighted, `ρ = w (v_a + φ²)/(w v_g + φ²)`, `s = √(w/ρ)`, with `v_a`,
/// `v_g` the window-mean variances normalised by `g²` and `(Ω cos L)²`.
pub fn weights(site: &Site, cfg: &OptimizationConfig, sheet: &Datasheet) -> (f64, f64) {
    let w = cfg.gyro_weight;
    if cfg.criterion == Criterion::Paper {
        return (w, 1.0);
    }
    let t = cfg.window_s;
    let va = window_mean_variance(&sheet.accel, sheet.accel_bias_sigma, t, sheet.fs)
        / site.gravity.powi(2);
    let vg = window_mean_variance(&sheet.gyro, sheet.gyro_bias_sigma, t, sheet.fs)
        / site.omega_north().powi(2);
    let floor = WEIGHT_FLOOR_RAD.powi(2);
    // Written so that without noise ρ = w and s = 1 exactly (φ²/φ² = 1).
    let (a, b) = (va + floor, w * vg + floor);
    (w * (a / b), (b / a).sqrt())
}

/// Stage names of [`Optimization`].
pub const STAGES: &[&str] = &["settling", "averaging", "aligned"];

#[derive(Debug, Clone)]
enum Phase {
    /// Waiting for the servo until this time.
    Settling(f64),
    /// Averaging; the iteration ends at this time.
    Averaging(Window, f64),
    /// Stopped by eq. 19: held.
    Aligned,
}

/// The optimization algorithm, running.
#[derive(Debug, Clone)]
pub struct Optimization {
    cfg: OptimizationConfig,
    site: Site,
    phase: Phase,
    /// Gimbal setpoint \[rad\]; `None` until the first reading.
    setpoint: Option<Vector3<f64>>,
    /// Previous gradient and direction.
    prev: Option<(Vector3<f64>, Vector3<f64>)>,
    iteration: u32,
    quiet: u32,
    aligned_at: Option<f64>,
    /// East-gyro weight ρ of the criterion ([`weights`]).
    rho: f64,
    /// Heading scale s: the search runs in `(δ_x, δ_y, δ_z/s)`.
    heading_scale: f64,
}

impl Optimization {
    /// The algorithm at `site` with `cfg`, its sensors' noise as `sheet` tells it (used by
    /// [`Criterion::Weighted`]). Errors: invalid `cfg`; a site too close to a pole.
    pub fn new(site: &Site, cfg: &OptimizationConfig, sheet: &Datasheet) -> Result<Self> {
        cfg.validate()?;
        site.require_gyrocompass("optimization")?;
        let (rho, heading_scale) = weights(site, cfg, sheet);
        Ok(Self {
            rho,
            heading_scale,
            cfg: *cfg,
            site: *site,
            phase: Phase::Settling(0.0),
            setpoint: None,
            prev: None,
            iteration: 0,
            quiet: 0,
            aligned_at: None,
        })
    }

    /// The normalised residuals `r` and their Jacobian rows `Jᵣ` from window means.
    fn residuals(&self, m: &Means) -> (Vector3<f64>, Matrix3<f64>) {
        let g = self.site.gravity;
        let on = self.site.omega_north();
        let sw = self.rho.sqrt();
        let mut gyro = m.gyro;
        if self.cfg.jacobian == JacobianForm::AnglesRates {
            // ω = Ω^p + J(α) α̇: remove the gimbal motion over the window.
            gyro -= gyroalign_platform::gimbal::rate_axes(&m.gimbal) * m.gimbal_rate;
        }
        let j6 = jacobian(&m.accel, &gyro);
        let scale = Vector3::new(1.0 / g, 1.0 / g, sw / on);
        let r = Vector3::new(m.accel.x, m.accel.y, gyro.x).component_mul(&scale);
        let mut jr = Matrix3::zeros();
        for (row, (src, k)) in [(0usize, scale.x), (1, scale.y), (3, scale.z)]
            .into_iter()
            .enumerate()
        {
            jr.set_row(row, &(j6.row(src) * k));
        }
        // The search variable z = δ_z/s (s = 1 for the paper's criterion).
        jr.column_mut(2).scale_mut(self.heading_scale);
        (r, jr)
    }

    /// One iteration from a window: the turn δ to order \[rad, platform axes\].
    fn iterate(&mut self, m: &Means) -> Vector3<f64> {
        let (r, jr) = self.residuals(m);
        let grad = jr.transpose() * r;
        // Restart every three iterations (the dimension of the search).
        if self.iteration.is_multiple_of(3) {
            self.prev = None;
        }
        let p = next_direction(
            &self.cfg.beta,
            &grad,
            self.prev.as_ref().map(|(g, p)| (g, p)),
        );
        let jp = jr * p;
        let denom = jp.norm_squared();
        let mu = if denom > 0.0 {
            -r.dot(&jp) / denom
        } else {
            0.0
        };
        self.prev = Some((grad, p));
        self.iteration += 1;
        let mut delta = p * (mu * self.cfg.step_scale);
        delta.z *= self.heading_scale;
        let limit = self.cfg.max_turn_deg.to_radians();
        let n = delta.norm();
        if n > limit {
            delta * (limit / n)
        } else {
            delta
        }
    }
}

impl Algorithm for Optimization {
    fn stages(&self) -> &'static [&'static str] {
        STAGES
    }

    fn start(&mut self) -> Command {
        // Nothing is known before the first reading: hold the platform stabilized for one
        // step, then cage it where the angle sensors say it is.
        Command::Stabilized {
            rate: self.site.earth_rate_n(),
        }
    }

    fn step(&mut self, m: &Measurement) -> Command {
        let setpoint = *self.setpoint.get_or_insert_with(|| m.gimbal());
        let dt = self.site.dt;
        match &mut self.phase {
            Phase::Settling(until) => {
                if m.t + 0.5 * dt >= *until {
                    let end = m.t + self.cfg.window_s;
                    self.phase = Phase::Averaging(Window::starting_at(m.t), end);
                }
            }
            Phase::Averaging(w, end) => {
                w.push(m);
                if m.t + 0.5 * dt >= *end {
                    let means = w.means();
                    let delta = self.iterate(&means);
                    let tol = self.cfg.stop_change_arcmin.to_radians() / 60.0;
                    self.quiet = if delta.amax() < tol {
                        self.quiet + 1
                    } else {
                        0
                    };
                    if let Some(a) = turn(&means.gimbal, &delta, self.site.lock_margin) {
                        self.setpoint = Some(a);
                    }
                    self.phase = if self.quiet >= self.cfg.stop_cycles || m.t >= self.cfg.max_time_s
                    {
                        self.aligned_at = Some(m.t);
                        Phase::Aligned
                    } else {
                        Phase::Settling(m.t + self.cfg.settle_s)
                    };
                }
            }
            Phase::Aligned => {}
        }
        Command::Servo {
            gimbal: self.setpoint.unwrap_or(setpoint),
        }
    }

    fn never_turns_reference(&self) -> bool {
        true
    }

    fn marker(&self) -> Marker {
        Marker {
            stage: match self.phase {
                Phase::Settling(_) => 0,
                Phase::Averaging(..) => 1,
                Phase::Aligned => 2,
            },
            iteration: self.iteration,
        }
    }

    fn aligned_at(&self) -> Option<f64> {
        self.aligned_at
    }

    /// Stopped by eq. 19: the setpoint is held.
    fn holds(&self) -> bool {
        matches!(self.phase, Phase::Aligned)
    }

    fn optimization(&mut self) -> Option<&mut Optimization> {
        Some(self)
    }
}

/// The schedules and averaging windows of four optimization algorithms at one site in
/// columns (the lockstep engine's, for a caged member): a step that neither ends a
/// settling nor a window only adds its readings to the averaging lanes' windows, as
/// [`Optimization`]'s step does, bit for bit (the command stays the setpoint); a lane
/// whose step ends one takes that step on its own algorithm ([`Self::put`],
/// [`Algorithm::step`], [`Self::take`]).
#[derive(Debug, Clone)]
pub struct WindowLanes {
    averaging: M4,
    /// The end of each lane's settling or window (never, once aligned).
    until: F4,
    windows: WindowColumns,
    /// Half the site's `dt`, as `step` forms it.
    half: f64,
}

impl WindowLanes {
    /// The four algorithms' schedules, if they are at one site and past their first step
    /// (their setpoints set); `None` otherwise.
    pub fn new(lanes: [&Optimization; LANES]) -> Option<Self> {
        let dt = lanes[0].site.dt;
        if lanes
            .iter()
            .any(|a| a.setpoint.is_none() || a.site.dt.to_bits() != dt.to_bits())
        {
            return None;
        }
        let mut w = Self {
            averaging: M4::NONE,
            until: F4::splat(0.0),
            windows: WindowColumns::new(),
            half: 0.5 * dt,
        };
        for (l, a) in lanes.into_iter().enumerate() {
            w.take(l, a);
        }
        Some(w)
    }

    /// The `live` lanes whose step at `t` ends their settling or window (they step on their
    /// own), and the averaging lanes that only add their readings.
    #[inline(always)]
    pub fn due(&self, t: f64, live: [bool; LANES]) -> ([bool; LANES], M4) {
        let live = M4::of(live);
        let ends = self.until.le_mask(F4::splat(t + self.half)) & live;
        (ends.flags(), self.averaging & live & !ends)
    }

    /// `Window::push` in the lanes `add` (from [`Self::due`]) of a measurement at `t` with
    /// the outputs `accel`, `gyro` and the gimbal readings `gimbal`, by axis.
    #[inline(always)]
    pub fn push(&mut self, add: M4, t: f64, accel: &[F4; 3], gyro: &[F4; 3], gimbal: &[F4; 3]) {
        self.windows.push(add, t, accel, gyro, gimbal);
    }

    /// Lane `l`'s schedule and window written into `a`, its algorithm.
    pub fn put(&self, l: usize, a: &mut Optimization) {
        let until = self.until.0[l];
        a.phase = if self.averaging.lane(l) {
            Phase::Averaging(self.windows.lane(l), until)
        } else if until == f64::INFINITY {
            Phase::Aligned
        } else {
            Phase::Settling(until)
        };
    }

    /// Lane `l`'s schedule and window read back from `a`, its algorithm.
    pub fn take(&mut self, l: usize, a: &Optimization) {
        let (averaging, until) = match &a.phase {
            Phase::Settling(until) => (false, *until),
            Phase::Averaging(w, end) => {
                self.windows.set(l, w);
                (true, *end)
            }
            Phase::Aligned => (false, f64::INFINITY),
        };
        self.averaging.0[l] = if averaging { u64::MAX } else { 0 };
        self.until.0[l] = until;
    }
}
