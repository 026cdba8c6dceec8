//! The paper's optimization algorithm (eqs. 18–20), in servo mode.
//!
//! The platform is caged and turned through its gimbals. Each **iteration** waits for the
//! servo to settle after the last move (`settle_s`), averages the sensor outputs over
//! `window_s`, and evaluates the criterion
//!
//! `ε = ½ [ (f_x/g)² + (f_y/g)² + w (ω_x/(Ω cos L))² ]`
//!
//! — horizontal accelerometers and the **east** gyro to zero, each normalised by its
//! sensitivity to a rotation (g, `Ω cos L`), the east gyro weighted by `w =
//! gyro_weight`. The paper asks for "north gyro → maximum"; near the optimum the north
//! gyro changes by `Ω cos L·ψ²/2` (3.5e-6 °/h for ψ = 3′ at 52° N) — no first-order
//! sensitivity, far below any gyro bias — while the east gyro changes by `Ω cos L·ψ`
//! (8.1e-3 °/h for 3′), so the east gyro is nulled instead (SPEC §4).
//!
//! **Gradient (paper eq. 20).** The readings depend on a rotation δ of the platform (its
//! own axes, `C_p^n → C_p^n exp([δ×])`) as `∂f/∂δ = [f×]`, `∂ω/∂δ = [ω×]`
//! ([`jacobian`]: the 6×3 sensitivity of the six readings A¹…A³, G¹…G³ to the three angles,
//! whose transpose is the paper's 3×6 form), evaluated at the averaged readings — exact
//! at the current attitude, whatever its size. The gradient is `g = Jᵣᵀ r` with `r` the
//! three normalised residuals and `Jᵣ` their rows.
//!
//! **Direction (eq. 18).** `p_k = −g_k + β_k p_{k−1}`, β by any rule of [`super::cg`]
//! (steepest descent, Fletcher–Reeves, Polak–Ribière(+), Hestenes–Stiefel, Dai–Yuan),
//! restarted with steepest descent every three iterations (the dimension) and whenever
//! `p` is not a descent direction.
//!
//! **Variable step.** `μ_k` minimises the local quadratic model `½|r + μ Jᵣ p|²` along
//! `p`: `μ* = −rᵀJᵣp / |Jᵣp|²`, scaled by `step_scale` (≤ 1 damps against noise), and cut
//! to `max_turn_deg` (a trust region: a window spoiled by servo motion must not throw the
//! platform far away). Each iteration moves the platform by `δ = μ p` (through
//! `caged::turn`).
//!
//! **Why the servo must be still.** Caged, the gyros read the Earth rate plus the
//! platform's motion, and a window's mean rate is `Δα/T`: a residual servo motion of
//! 5e-6 rad over a 4 s window is `0.03 Ω cos L`, a 1.7° heading error. Hence the settling
//! wait, sized to the servo's time constant.
//!
//! **The 6×6 form** (`JacobianForm::AnglesRates`) adds the readings' sensitivity to the
//! platform's angular rate (`∂G/∂α̇ = J(α)`, the gimbal rate axes; `∂A/∂α̇ = 0` without a
//! lever arm): it lets an iteration average while the servo is still moving and remove
//! the motion from the gyro mean, so the settling wait can be short or zero. The 9×6 form
//! of the paper adds angular accelerations, whose rows vanish for a platform at the
//! centre of rotation (our plant has no lever arm), so it is not offered.
//!
//! **Stop (eq. 19).** Aligned when, for `stop_cycles` consecutive iterations, the turn
//! ordered in each channel (pitch, roll, heading) is below `stop_change_arcmin`, or when
//! `t ≥ max_time_s`; then the platform is held caged where it is.
//!
//! # Calibration against the paper's Table 4 (noiseless: 45 s / 42 s / 65 s)
//!
//! Defaults: window 9 s, settling 2 s (the 2 Hz, ζ = 0.7 servo's motion decays as
//! `e^{−ζω_n t}`, 1e-7 of a move after 2 s), Polak–Ribière+, step scale 1, east-gyro
//! weight 0.2, trust region 5°, stop at turns < 0.5′ on 2 consecutive iterations. A scan
//! of window 4–11 s, settling 1–2.5 s, weight 0.1–3, every β rule and step scale 0.7–1
//! (52° N, noiseless, the paper's 3°/2°/1°) put these closest: pitch 42.1 s, roll 42.1 s,
//! heading 64.1 s (test `paper_calibration`), against the paper's 45/42/65. Settle times
//! come in steps of one iteration (11 s), and pitch and roll converge together because
//! the search moves all three angles at once; the lower gyro weight lets the tilts converge
//! an iteration or two before the heading, as in the paper.

use super::caged::{Means, Window, turn};
use super::cg::{BetaRule, next_direction};
use crate::error::{AlignError, Result};
use crate::{Algorithm, Command, Marker, Measurement, Site};
use gyroalign_platform::check::{non_negative, positive};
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
}

impl Optimization {
    /// The algorithm at `site` with `cfg`. Errors: invalid `cfg`; a site too close to a
    /// pole.
    pub fn new(site: &Site, cfg: &OptimizationConfig) -> Result<Self> {
        cfg.validate()?;
        site.require_gyrocompass("optimization")?;
        Ok(Self {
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
        let sw = self.cfg.gyro_weight.sqrt();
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
        let delta = p * (mu * self.cfg.step_scale);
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
}
