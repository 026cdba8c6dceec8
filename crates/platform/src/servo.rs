//! The per-axis gimbal servo of servo (caged) mode: a second-order loop with rate and
//! acceleration limits (motor and gearbox).
//!
//! Each gimbal angle α follows its command α_c (held constant over a step) through
//!
//! `α̈ = sat_A(ω_n²(α_c − α) − 2ζω_n α̇)`,  `|α̇| ≤ V`,
//!
//! with natural frequency ω_n, damping ζ, acceleration limit A and rate limit V.
//!
//! **Discretisation.** While no limit is active the loop is the linear system
//! `ẋ = F x`, `x = (α − α_c, α̇)`, `F = [[0, 1], [−ω_n², −2ζω_n]]`, stepped exactly by the
//! zero-order-hold transition `Φ = exp(F dt)` (closed form by Cayley–Hamilton,
//! precomputed). A step is linear when the demanded acceleration at both its ends and the
//! rate at its end are within the limits; otherwise the step is integrated in
//! `n = ⌈50 ω_n dt⌉` sub-steps (h ≤ 0.02/ω_n) with clamping — acceleration clamped to ±A,
//! rate to ±V, angle by the trapezoid of the rate — so the limits hold exactly at every
//! sub-step. (An interior acceleration peak of a linear step can exceed the end values by
//! O((ω_n dt)²) only.)

use crate::error::{Result, limit, positive};
use crate::frames::same_vector_bits;
use crate::units::DEG;
use nalgebra::{Matrix2, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The servo of each gimbal axis (the same on all three).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoConfig {
    /// Natural frequency f_n = ω_n/2π \[Hz\], > 0. Default 2 Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio ζ, > 0. Default 0.7.
    pub damping: f64,
    /// Rate limit V [°/s], > 0 (inf: none). Default 10 °/s.
    pub rate_limit_deg_per_s: f64,
    /// Acceleration limit A [°/s²], > 0 (inf: none). Default 20 °/s².
    pub accel_limit_deg_per_s2: f64,
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            natural_frequency_hz: 2.0,
            damping: 0.7,
            rate_limit_deg_per_s: 10.0,
            accel_limit_deg_per_s2: 20.0,
        }
    }
}

impl ServoConfig {
    /// Checks every field; errors name it as `gimbal.servo.<field>`.
    pub fn validate(&self) -> Result<()> {
        positive(
            "gimbal.servo.natural_frequency_hz",
            self.natural_frequency_hz,
        )?;
        positive("gimbal.servo.damping", self.damping)?;
        limit(
            "gimbal.servo.rate_limit_deg_per_s",
            self.rate_limit_deg_per_s,
        )?;
        limit(
            "gimbal.servo.accel_limit_deg_per_s2",
            self.accel_limit_deg_per_s2,
        )?;
        Ok(())
    }
}

/// `exp(F t)` for `F = [[0, 1], [−w², −2ζw]]`:
/// `e^{−ζwt} [C I + S (F + ζw I)]` with `d² = w²(ζ² − 1)`, `C = cosh(dt)`, `S = sinh(dt)/d`
/// (cos and sin of |d|t for d² < 0, `C = 1`, `S = t` for d = 0).
fn transition(w: f64, zeta: f64, t: f64) -> Matrix2<f64> {
    let a = zeta * w;
    let d2 = w * w * (zeta * zeta - 1.0);
    let (c, s) = if d2 > 0.0 {
        let d = d2.sqrt();
        ((d * t).cosh(), (d * t).sinh() / d)
    } else if d2 < 0.0 {
        let d = (-d2).sqrt();
        ((d * t).cos(), (d * t).sin() / d)
    } else {
        (1.0, t)
    };
    (-a * t).exp() * Matrix2::new(c + s * a, s, -s * w * w, c - s * a)
}

/// Three servo axes (outer, middle, inner) with their state.
#[derive(Debug, Clone)]
pub(crate) struct Servo {
    phi: Matrix2<f64>,
    w2: f64,
    two_zeta_w: f64,
    rate_limit: f64,
    accel_limit: f64,
    substeps: usize,
    h: f64,
    angle: Vector3<f64>,
    rate: Vector3<f64>,
    /// The command of the last step, when that step left the angles and rates as they
    /// were, bit for bit: the same command maps them to themselves again.
    fixed_under: Option<Vector3<f64>>,
}

impl Servo {
    /// A servo at rest at `angle` \[rad\], stepping by `dt` \[s\] (config validated).
    pub(crate) fn new(c: &ServoConfig, dt: f64, angle: Vector3<f64>) -> Self {
        let w = TAU * c.natural_frequency_hz;
        let substeps = ((50.0 * w * dt).ceil() as usize).max(1);
        Self {
            phi: transition(w, c.damping, dt),
            w2: w * w,
            two_zeta_w: 2.0 * c.damping * w,
            rate_limit: c.rate_limit_deg_per_s * DEG,
            accel_limit: c.accel_limit_deg_per_s2 * DEG,
            substeps,
            h: dt / substeps as f64,
            angle,
            rate: Vector3::zeros(),
            fixed_under: None,
        }
    }

    /// Engages the servo at `angle` \[rad\], at rest (caging).
    pub(crate) fn cage(&mut self, angle: Vector3<f64>) {
        self.angle = angle;
        self.rate = Vector3::zeros();
        self.fixed_under = None;
    }

    /// Forgets the fixed point of the last step (tests: the shortcut against the steps).
    #[cfg(test)]
    pub(crate) fn forget_rest(&mut self) {
        self.fixed_under = None;
    }

    /// Whether the last step left the angles and rates as they were.
    #[cfg(test)]
    pub(crate) fn at_rest(&self) -> bool {
        self.fixed_under.is_some()
    }

    /// The constants of [`Self::axis_step`]'s linear step, for the lockstep kernel
    /// (`plant::servo_lanes`): `Φ` by row, ω², 2ζω, the acceleration and rate limits.
    #[inline]
    pub(crate) fn linear(&self) -> ([f64; 4], [f64; 4]) {
        let p = &self.phi;
        (
            [p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]],
            [self.w2, self.two_zeta_w, self.accel_limit, self.rate_limit],
        )
    }

    /// Angles and rates set as a step of the lockstep kernel left them (no fixed point
    /// remembered: the next step is computed).
    pub(crate) fn set(&mut self, angle: Vector3<f64>, rate: Vector3<f64>) {
        self.angle = angle;
        self.rate = rate;
        self.fixed_under = None;
    }

    /// Gimbal angles \[rad\].
    pub(crate) fn angle(&self) -> Vector3<f64> {
        self.angle
    }

    /// Gimbal rates [rad/s].
    pub(crate) fn rate(&self) -> Vector3<f64> {
        self.rate
    }

    /// The last step was under `cmd` and left the angles and rates as they were.
    #[inline(always)]
    pub(crate) fn is_fixed_under(&self, cmd: &Vector3<f64>) -> bool {
        self.fixed_under
            .as_ref()
            .is_some_and(|c| same_vector_bits(c, cmd))
    }

    /// One step towards the commanded angles `cmd` \[rad\].
    #[inline]
    pub(crate) fn step(&mut self, cmd: &Vector3<f64>) {
        // At rest: the step is a function of (command, angles, rates), and the last one
        // mapped these angles and rates to themselves under this command.
        if self.is_fixed_under(cmd) {
            return;
        }
        let (angle, rate) = self.next(cmd);
        self.commit(cmd, angle, rate);
    }

    /// [`Self::step`] when it leaves the angles as they are, bit for bit (the rates may
    /// change: a cycle in their last bits), and `true`; otherwise nothing and `false`.
    #[inline]
    pub(crate) fn step_if_still(&mut self, cmd: &Vector3<f64>) -> bool {
        if self.is_fixed_under(cmd) {
            return true;
        }
        let (angle, rate) = self.next(cmd);
        if !same_vector_bits(&angle, &self.angle) {
            return false;
        }
        self.commit(cmd, angle, rate);
        true
    }

    /// The angles and rates one step towards `cmd`.
    #[inline(always)]
    fn next(&self, cmd: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        // In locals, stored whole (element-wise stores into the state followed by vector
        // loads of it would stall store-to-load forwarding).
        let (mut angle, mut rate) = (self.angle, self.rate);
        for i in 0..3 {
            let (a, v) = self.axis_step(angle[i] - cmd[i], rate[i]);
            angle[i] = cmd[i] + a;
            rate[i] = v;
        }
        (angle, rate)
    }

    /// The state after a step under `cmd` that reached `angle`, `rate`.
    #[inline(always)]
    fn commit(&mut self, cmd: &Vector3<f64>, angle: Vector3<f64>, rate: Vector3<f64>) {
        let fixed = same_vector_bits(&angle, &self.angle) && same_vector_bits(&rate, &self.rate);
        self.fixed_under = fixed.then_some(*cmd);
        self.angle = angle;
        self.rate = rate;
    }

    /// One step of one axis from error `e = α − α_c` and rate `v`; returns the new pair.
    #[inline]
    fn axis_step(&self, e: f64, v: f64) -> (f64, f64) {
        let accel = |e: f64, v: f64| -self.w2 * e - self.two_zeta_w * v;
        let x = self.phi * Vector2::new(e, v);
        if accel(e, v).abs() <= self.accel_limit
            && accel(x.x, x.y).abs() <= self.accel_limit
            && x.y.abs() <= self.rate_limit
        {
            return (x.x, x.y);
        }
        self.clamped_step(e, v)
    }

    /// [`Self::axis_step`] when a limit is active: sub-steps with clamping.
    #[inline(never)]
    pub(crate) fn clamped_step(&self, e: f64, v: f64) -> (f64, f64) {
        let accel = |e: f64, v: f64| -self.w2 * e - self.two_zeta_w * v;
        let (mut e, mut v) = (e, v);
        for _ in 0..self.substeps {
            let a = accel(e, v).max(-self.accel_limit).min(self.accel_limit);
            let v_new = (v + a * self.h).max(-self.rate_limit).min(self.rate_limit);
            e += 0.5 * (v + v_new) * self.h;
            v = v_new;
        }
        (e, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp(F t) by its Taylor series with scaling and squaring.
    fn expm_series(f: Matrix2<f64>, t: f64) -> Matrix2<f64> {
        let m = f * (t / 1024.0);
        let mut term = Matrix2::identity();
        let mut sum = Matrix2::identity();
        for k in 1..30 {
            term = term * m / k as f64;
            sum += term;
        }
        for _ in 0..10 {
            sum = sum * sum;
        }
        sum
    }

    #[test]
    fn closed_form_transition_matches_the_series_for_every_damping() {
        let w = 5.0;
        for zeta in [0.1, 0.7, 0.999_999, 1.0, 1.000_001, 2.5] {
            let f = Matrix2::new(0.0, 1.0, -w * w, -2.0 * zeta * w);
            let a = transition(w, zeta, 0.37);
            let b = expm_series(f, 0.37);
            assert!((a - b).norm() < 1e-12, "zeta {zeta}: {}", (a - b).norm());
        }
    }

    #[test]
    fn caging_stops_the_servo_where_it_is() {
        let mut s = Servo::new(&ServoConfig::default(), 0.01, Vector3::zeros());
        s.step(&Vector3::new(0.1, 0.0, 0.0));
        assert!(s.rate().x > 0.0);
        let here = s.angle();
        s.cage(here);
        assert_eq!(s.rate(), Vector3::zeros());
        s.step(&here);
        assert_eq!(s.angle(), here);
    }
}
