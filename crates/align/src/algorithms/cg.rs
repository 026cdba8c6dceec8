//! Search directions of the optimization algorithm (paper eq. 18): `p_k = −g_k + β_k p_{k−1}`
//! with the classical nonlinear conjugate-gradient rules for `β_k`.
//!
//! Design after argmin (`solver/conjugategradient/beta.rs`): each rule is a tiny strategy
//! type behind one trait; [`BetaRule`] names them in configs. With `y = g_k − g_{k−1}`
//! (Nocedal & Wright, "Numerical Optimization", 2nd ed., §5.2):
//!
//! | rule | β_k |
//! |---|---|
//! | steepest descent | 0 |
//! | Fletcher–Reeves | `‖g_k‖² / ‖g_{k−1}‖²` (eq. 5.41a) |
//! | Polak–Ribière | `g_kᵀy / ‖g_{k−1}‖²` (eq. 5.44) |
//! | Polak–Ribière+ | `max(0, PR)` (eq. 5.45) |
//! | Hestenes–Stiefel | `g_kᵀy / p_{k−1}ᵀy` (eq. 5.46) |
//! | Dai–Yuan | `‖g_k‖² / p_{k−1}ᵀy` (eq. 5.49) |
//!
//! [`next_direction`] restarts with steepest descent (`β = 0`) when the rule's denominator
//! vanishes or the new direction is not a descent direction (`g_kᵀp_k ≥ 0`).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// One rule for `β_k`.
pub trait Beta {
    /// `β_k` from the new gradient `g`, the previous gradient `g_prev` and the previous
    /// direction `p_prev`. May return a non-finite value when a denominator is zero;
    /// [`next_direction`] then restarts.
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, p_prev: &Vector3<f64>) -> f64;
}

/// β = 0.
#[derive(Debug, Clone, Copy)]
pub struct SteepestDescent;
/// Fletcher–Reeves.
#[derive(Debug, Clone, Copy)]
pub struct FletcherReeves;
/// Polak–Ribière.
#[derive(Debug, Clone, Copy)]
pub struct PolakRibiere;
/// Polak–Ribière+, `max(0, β_PR)`.
#[derive(Debug, Clone, Copy)]
pub struct PolakRibierePlus;
/// Hestenes–Stiefel.
#[derive(Debug, Clone, Copy)]
pub struct HestenesStiefel;
/// Dai–Yuan.
#[derive(Debug, Clone, Copy)]
pub struct DaiYuan;

impl Beta for SteepestDescent {
    fn beta(&self, _: &Vector3<f64>, _: &Vector3<f64>, _: &Vector3<f64>) -> f64 {
        0.0
    }
}
impl Beta for FletcherReeves {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, _: &Vector3<f64>) -> f64 {
        g.norm_squared() / g_prev.norm_squared()
    }
}
impl Beta for PolakRibiere {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, _: &Vector3<f64>) -> f64 {
        g.dot(&(g - g_prev)) / g_prev.norm_squared()
    }
}
impl Beta for PolakRibierePlus {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
        PolakRibiere.beta(g, g_prev, p).max(0.0)
    }
}
impl Beta for HestenesStiefel {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
        let y = g - g_prev;
        g.dot(&y) / p.dot(&y)
    }
}
impl Beta for DaiYuan {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
        g.norm_squared() / p.dot(&(g - g_prev))
    }
}

/// The rules by name, for configs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BetaRule {
    /// β = 0.
    SteepestDescent,
    /// Fletcher–Reeves.
    FletcherReeves,
    /// Polak–Ribière.
    PolakRibiere,
    /// Polak–Ribière+ (the default: the most robust with restarts).
    #[default]
    PolakRibierePlus,
    /// Hestenes–Stiefel.
    HestenesStiefel,
    /// Dai–Yuan.
    DaiYuan,
}

impl BetaRule {
    /// Every rule.
    pub const ALL: [BetaRule; 6] = [
        BetaRule::SteepestDescent,
        BetaRule::FletcherReeves,
        BetaRule::PolakRibiere,
        BetaRule::PolakRibierePlus,
        BetaRule::HestenesStiefel,
        BetaRule::DaiYuan,
    ];

    fn rule(self) -> &'static dyn Beta {
        match self {
            BetaRule::SteepestDescent => &SteepestDescent,
            BetaRule::FletcherReeves => &FletcherReeves,
            BetaRule::PolakRibiere => &PolakRibiere,
            BetaRule::PolakRibierePlus => &PolakRibierePlus,
            BetaRule::HestenesStiefel => &HestenesStiefel,
            BetaRule::DaiYuan => &DaiYuan,
        }
    }
}

impl Beta for BetaRule {
    fn beta(&self, g: &Vector3<f64>, g_prev: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
        self.rule().beta(g, g_prev, p)
    }
}

/// The next direction `p_k = −g_k + β_k p_{k−1}` (the first one, with no previous
/// gradient, is `−g_k`), restarting with `−g_k` when β is not finite or `p_k` is not a
/// descent direction.
pub fn next_direction(
    rule: &impl Beta,
    g: &Vector3<f64>,
    prev: Option<(&Vector3<f64>, &Vector3<f64>)>,
) -> Vector3<f64> {
    let sd = -g;
    let Some((g_prev, p_prev)) = prev else {
        return sd;
    };
    let beta = rule.beta(g, g_prev, p_prev);
    if !beta.is_finite() {
        return sd;
    }
    let p = sd + beta * p_prev;
    if g.dot(&p) >= 0.0 { sd } else { p }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact-line-search CG on a convex quadratic ½xᵀAx − bᵀx in 3-D: every conjugate rule
    /// reaches the minimum in 3 steps (Nocedal & Wright Thm 5.2 — FR, PR, HS and DY all
    /// coincide with linear CG under exact line search); steepest descent does not.
    #[test]
    fn conjugate_rules_solve_a_quadratic_in_three_steps() {
        let a = nalgebra::Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let xstar = a.try_inverse().unwrap() * b;
        for rule in BetaRule::ALL {
            let mut x = Vector3::zeros();
            let mut prev: Option<(Vector3<f64>, Vector3<f64>)> = None;
            for _ in 0..3 {
                let g = a * x - b;
                let p = next_direction(&rule, &g, prev.as_ref().map(|(g, p)| (g, p)));
                let alpha = -g.dot(&p) / p.dot(&(a * p));
                x += alpha * p;
                prev = Some((g, p));
            }
            let err = (x - xstar).norm();
            if rule == BetaRule::SteepestDescent {
                assert!(
                    err > 1e-6,
                    "steepest descent should not be exact in 3 steps"
                );
            } else {
                assert!(err < 1e-12, "{rule:?}: error {err}");
            }
        }
    }

    #[test]
    fn restarts_on_bad_beta() {
        let g = Vector3::new(1.0, 0.0, 0.0);
        // p_prev·y = 0 → HS and DY divide by zero → restart.
        let g_prev = Vector3::new(1.0, 1.0, 0.0);
        let p_prev = Vector3::new(1.0, 0.0, 0.0);
        for rule in [BetaRule::HestenesStiefel, BetaRule::DaiYuan] {
            assert_eq!(next_direction(&rule, &g, Some((&g_prev, &p_prev))), -g);
        }
        // An ascent direction is replaced by −g.
        let p_prev = Vector3::new(10.0, 0.0, 0.0);
        let p = next_direction(
            &FletcherReeves,
            &g,
            Some((&Vector3::new(0.1, 0.0, 0.0), &p_prev)),
        );
        assert_eq!(p, -g);
    }
}
