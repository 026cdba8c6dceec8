//! Requirement solving: where along a parameter a Monte Carlo statistic crosses its
//! threshold, with a confidence interval for that value.
//!
//! With common random numbers the statistic is a (step) function of the parameter, assumed
//! monotone over the range (checked on a coarse grid of quarters first, and at every point
//! after: a statistic seen to turn back is refused). Three crossings are bracketed by bisection in `u = ln x` (or
//! `x`): the statistic's own (the solution), and those of the two ends of its 95 %
//! interval. The solution's interval is the set of parameter values at which the
//! threshold lies inside the statistic's interval — the values the Monte Carlo cannot tell
//! from the boundary (a confidence set by test inversion; Casella & Berger, *Statistical
//! Inference*, 2nd ed., §9.2.1). Each crossing is reported by linear interpolation inside
//! its final bracket; `docs/studies.md` has the derivation and its limits.

use super::result::{Estimate, Solution};
use super::spec::Requirement;
use crate::{AlignError, Result};

/// One evaluated point: the parameter and the requirement's statistic there.
#[derive(Debug, Clone, Copy)]
struct Point {
    u: f64,
    est: Estimate,
}

/// The three crossings: of the statistic, of its pessimistic and optimistic interval ends.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Which {
    Value,
    Sure,
    Maybe,
}

impl Which {
    /// Whether point `p` meets the requirement by this measure.
    fn met(self, req: &Requirement, e: &Estimate) -> bool {
        let [lo, hi] = e.ci.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        match (self, req.at_least) {
            (Which::Value, _) => req.met(e.value),
            (Which::Sure, true) | (Which::Maybe, false) => req.met(lo),
            (Which::Sure, false) | (Which::Maybe, true) => req.met(hi),
        }
    }

    /// The number compared with the threshold.
    fn of(self, req: &Requirement, e: &Estimate) -> f64 {
        let [lo, hi] = e.ci.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        match (self, req.at_least) {
            (Which::Value, _) => e.value,
            (Which::Sure, true) | (Which::Maybe, false) => lo,
            (Which::Sure, false) | (Which::Maybe, true) => hi,
        }
    }
}

/// A bracket of one crossing: indices `(a, b)` of adjacent points in met-end-first order,
/// `a` meeting and `b` not; `None` at an end where the crossing is outside the range.
type Bracket = (Option<usize>, Option<usize>);

fn bracket(which: Which, req: &Requirement, pts: &[Point]) -> Bracket {
    let met: Vec<bool> = pts.iter().map(|p| which.met(req, &p.est)).collect();
    match which {
        // The optimistic end: the last point that may meet it.
        Which::Maybe => match met.iter().rposition(|&m| m) {
            None => (None, Some(0)),
            Some(j) if j + 1 == pts.len() => (Some(j), None),
            Some(j) => (Some(j), Some(j + 1)),
        },
        // The statistic and the pessimistic end: the first point that does not.
        _ => match met.iter().position(|&m| !m) {
            None => (Some(pts.len() - 1), None),
            Some(0) => (None, Some(0)),
            Some(i) => (Some(i - 1), Some(i)),
        },
    }
}

/// Whether the requirement is met at the range's low end, after checking that it is met
/// at exactly one end (`pts`: the two ends, low first).
fn ends_differ(range: [f64; 2], req: &Requirement, pts: &[Point]) -> Result<bool> {
    let (at_lo, at_hi) = (req.met(pts[0].est.value), req.met(pts[1].est.value));
    let ends = format!(
        "{} = {} at {} and {} at {}",
        req.statistic.name(),
        pts[0].est.value,
        range[0],
        pts[1].est.value,
        range[1]
    );
    if at_lo == at_hi {
        return Err(if at_lo {
            AlignError::invalid(
                "study.range",
                format!("[{}, {}]", range[0], range[1]),
                format!(
                    "the requirement {} is met at both ends ({ends}): the boundary is outside the range; widen it",
                    req.describe()
                ),
            )
        } else {
            AlignError::invalid(
                "study.requirement",
                req.describe(),
                format!("is infeasible over study.range: met at neither end ({ends})"),
            )
        });
    }
    Ok(at_lo)
}

/// Finds the parameter value in `range` where the requirement's statistic crosses its
/// threshold; `eval(x)` runs the point at `x` and returns the statistic with its interval.
pub fn solve(
    range: [f64; 2],
    log: bool,
    req: &Requirement,
    tolerance: f64,
    max_points: usize,
    eval: &mut dyn FnMut(f64) -> Result<Estimate>,
) -> Result<Solution> {
    let to_u = |x: f64| if log { x.ln() } else { x };
    let to_x = |u: f64| if log { u.exp() } else { u };
    let tol_u = if log {
        tolerance.ln_1p()
    } else {
        tolerance * (range[1] - range[0])
    };
    let mut pts: Vec<Point> = Vec::new();
    for x in range {
        pts.push(Point {
            u: to_u(x),
            est: eval(x)?,
        });
    }
    let met_first = ends_differ(range, req, &pts)?;
    // Met end first.
    let order = |pts: &mut Vec<Point>| {
        pts.sort_by(|a, b| a.u.total_cmp(&b.u));
        if !met_first {
            pts.reverse();
        }
    };
    // A coarse grid first (quarters of the range), so that a statistic that turns back
    // shows it.
    let (u0, u1) = (to_u(range[0]), to_u(range[1]));
    for i in 1..4 {
        if pts.len() >= max_points {
            break;
        }
        let u = u0 + (u1 - u0) * f64::from(i) / 4.0;
        pts.push(Point {
            u,
            est: eval(to_x(u))?,
        });
    }
    order(&mut pts);
    let mut converged = false;
    while pts.len() < max_points {
        // Monotone: once the statistic fails, it fails on towards the far end.
        let met: Vec<bool> = pts.iter().map(|p| req.met(p.est.value)).collect();
        if let Some(i) = met.iter().position(|&m| !m)
            && let Some(j) = met[i..].iter().position(|&m| m)
        {
            let show = |p: &Point| format!("{} at {}", p.est.value, to_x(p.u));
            return Err(AlignError::invalid(
                "study.requirement",
                req.describe(),
                format!(
                    "is not monotone over the range: {} = {}, then {}, then {}; solve needs a statistic that crosses its threshold once (narrow the range, or sweep it)",
                    req.statistic.name(),
                    show(&pts[i - 1]),
                    show(&pts[i]),
                    show(&pts[i + j])
                ),
            ));
        }
        let widest = [Which::Value, Which::Sure, Which::Maybe]
            .iter()
            .filter_map(|&w| match bracket(w, req, &pts) {
                (Some(a), Some(b)) => Some((pts[a].u - pts[b].u).abs()).zip(Some((a, b))),
                _ => None,
            })
            .filter(|(w, _)| *w > tol_u)
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let Some((_, (a, b))) = widest else {
            converged = true;
            break;
        };
        let u = 0.5 * (pts[a].u + pts[b].u);
        let est = eval(to_x(u))?;
        pts.push(Point { u, est });
        order(&mut pts);
    }
    Ok(report(&pts, req, &to_x, converged))
}

/// The solution from the points run (met end first): each crossing interpolated in its
/// bracket.
fn report(
    pts: &[Point],
    req: &Requirement,
    to_x: &dyn Fn(f64) -> f64,
    converged: bool,
) -> Solution {
    let crossing = |w: Which| -> (f64, bool) {
        match bracket(w, req, pts) {
            (Some(a), Some(b)) => {
                let (fa, fb) = (w.of(req, &pts[a].est), w.of(req, &pts[b].est));
                let t = (req.threshold - fa) / (fb - fa);
                let t = if t.is_finite() {
                    t.clamp(0.0, 1.0)
                } else {
                    0.5
                };
                (to_x(pts[a].u + t * (pts[b].u - pts[a].u)), false)
            }
            (None, _) => (to_x(pts[0].u), true),
            (_, None) => (to_x(pts[pts.len() - 1].u), true),
        }
    };
    let (value, _) = crossing(Which::Value);
    let (sure, clip_sure) = crossing(Which::Sure);
    let (maybe, clip_maybe) = crossing(Which::Maybe);
    let mut points: Vec<(f64, Estimate)> = pts.iter().map(|p| (to_x(p.u), p.est)).collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    Solution {
        value,
        ci: [sure.min(maybe), sure.max(maybe)],
        ci_reaches_range_end: clip_sure || clip_maybe,
        converged,
        evaluations: points.len(),
        points,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::spec::Statistic;

    fn req(at_least: bool, threshold: f64) -> Requirement {
        Requirement {
            channel: 2,
            statistic: Statistic::Rms,
            at_s: 600.0,
            tolerance_arcmin: 3.0,
            threshold,
            at_least,
        }
    }

    /// A statistic `f(x)` with the interval `f(x) ± 0.1`.
    fn band(f: fn(f64) -> f64) -> impl FnMut(f64) -> Result<Estimate> {
        move |x| {
            let v = f(x);
            Ok(Estimate {
                value: v,
                ci: Some([v - 0.1, v + 0.1]),
            })
        }
    }

    #[test]
    fn a_smooth_statistic_is_solved_with_its_interval() {
        // rms = x (at most 2 ⇔ x <= 2); the interval: where 2 ∈ [x − 0.1, x + 0.1].
        let r = req(false, 2.0);
        let s = solve([0.1, 10.0], true, &r, 1e-4, 200, &mut band(|x| x)).unwrap();
        assert!(s.converged);
        assert!((s.value - 2.0).abs() < 1e-3, "{s:?}");
        assert!(
            (s.ci[0] - 1.9).abs() < 1e-3 && (s.ci[1] - 2.1).abs() < 1e-3,
            "{s:?}"
        );
        assert!(!s.ci_reaches_range_end);
        // Decreasing and at_least: share = 1 − x/10 >= 0.5 ⇔ x <= 5, linear search.
        let r = req(true, 0.5);
        let s = solve(
            [0.0, 10.0],
            false,
            &r,
            1e-5,
            200,
            &mut band(|x| 1.0 - x / 10.0),
        )
        .unwrap();
        assert!(
            (s.value - 5.0).abs() < 1e-3
                && (s.ci[0] - 4.0).abs() < 1e-3
                && (s.ci[1] - 6.0).abs() < 1e-3,
            "{s:?}"
        );
        // Too few points: reported, not converged.
        let s = solve(
            [0.1, 10.0],
            true,
            &req(false, 2.0),
            1e-6,
            5,
            &mut band(|x| x),
        )
        .unwrap();
        assert!(!s.converged && s.evaluations == 5);
    }

    #[test]
    fn infeasible_unbounded_and_non_monotone_requirements_are_refused() {
        let e = solve(
            [1.0, 10.0],
            true,
            &req(false, 0.5),
            0.01,
            60,
            &mut band(|x| x),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("study.requirement = heading rms at 600 s <= 0.5: is infeasible"),
            "{e}"
        );
        let e = solve(
            [1.0, 10.0],
            true,
            &req(false, 50.0),
            0.01,
            60,
            &mut band(|x| x),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("study.range = [1, 10]: the requirement"),
            "{e}"
        );
        assert!(e.contains("met at both ends"), "{e}");
        // Met at 1, failing at 10, met again in between (a dip at 3..6).
        // Met at 1, failing at 10, failing on 1.5..2.5 (where the first quarter of the log
        // range falls, 10^0.25 = 1.78) and met again after it.
        let bump = |x: f64| {
            if (1.5..2.5).contains(&x) {
                10.0
            } else {
                x / 4.0
            }
        };
        let e = solve(
            [1.0, 10.0],
            true,
            &req(false, 2.0),
            0.001,
            60,
            &mut band(bump),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("is not monotone over the range"), "{e}");
    }
}
