//! Studies: the designer's questions over many campaigns — a **sweep** of parameters over a
//! grid, the **solve** for the parameter value at which a requirement is just met, an error
//! **budget** of each source alone. A study file is a scenario (its base, `extends` as
//! usual) plus one `[study]` table ([`spec`]); its points are campaigns of that base with
//! [`path`]s set, each run by whatever the front end gives ([`Study::run`]: in memory, or a
//! campaign folder per point, `points/NNN`, which resumes, shards and merges as any).
//!
//! Every point keeps the base's seed, run count and the index of its noise case (a solve's
//! and a budget's one case is index 0 at all their points), so run `r` of every point draws
//! from the same stream (common random numbers): differences between points are the
//! parameter's, not sampling noise; a parameter an algorithm ignores leaves its records bit
//! for bit the same. The layer sits above `report`: a point's statistics are
//! its [`crate::Summary`]'s. Definitions, the solver and its interval: `docs/studies.md`.

pub mod budget;
pub mod folder;
pub mod path;
pub mod result;
pub mod solve;
pub mod spec;

use crate::report::intervals;
use crate::report::summary::{GroupSummary, Stats, quantile};
use crate::{AlignError, Campaign, Result, RunRecord, Scenario, summarize};
pub use result::{Estimate, GroupEstimate, PointResult, Solution, StudyResult};
pub use spec::{Plan, Requirement, Statistic};

/// Runs one point's campaign and returns its records in job order: `(index, name,
/// campaign)`; the front end's (in memory, or a campaign folder).
pub type Runner<'a> = dyn FnMut(usize, &str, &Campaign) -> Result<Vec<RunRecord>> + 'a;

/// A study: its base scenario and what to do with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    base: Scenario,
    table: toml::Table,
    plan: Plan,
}

impl Study {
    /// A study file's base scenario and `[study]` table (not yet checked against each
    /// other: set `runs` or `seed` on the base first, then [`Self::new`]).
    pub fn parse(text: &str) -> Result<(Scenario, toml::Table)> {
        let (base, table) = Scenario::from_study_toml(text)?;
        let table = table.ok_or_else(|| {
            AlignError::invalid(
                "study",
                "missing",
                "a study file needs a [study] table with kind = \"sweep\", \"solve\" or \"budget\" (a plain scenario runs with montecarlo --config)",
            )
        })?;
        Ok((base, table))
    }

    /// A study file read and checked.
    pub fn from_toml(text: &str) -> Result<Self> {
        let (base, table) = Self::parse(text)?;
        Self::new(base, table)
    }

    /// The study of `base` that `table` (a `[study]` table) describes, checked: the base
    /// as a campaign, the table's keys and paths; a sweep's or budget's every point.
    pub fn new(base: Scenario, table: toml::Table) -> Result<Self> {
        Campaign::new(base.clone())?;
        let plan = spec::plan(&table, &base)?;
        let me = Self { base, table, plan };
        me.campaigns()?;
        Ok(me)
    }

    /// The base scenario.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// What the study does.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The study as one TOML file (the base with every key, then `[study]`): what a study
    /// folder keeps to know its study again; it reads back to this study.
    pub fn to_toml(&self) -> String {
        let mut wrapper = toml::Table::new();
        wrapper.insert("study".into(), toml::Value::Table(self.table.clone()));
        format!(
            "{}\n{}",
            self.base.to_toml(),
            toml::to_string(&wrapper).expect("a table serialises")
        )
    }

    /// `sweep`, `solve` or `budget`.
    pub fn kind(&self) -> &'static str {
        match self.plan {
            Plan::Sweep { .. } => "sweep",
            Plan::Solve { .. } => "solve",
            Plan::Budget { .. } => "budget",
        }
    }

    /// The requirement, if the study has one.
    fn requirement(&self) -> Option<&Requirement> {
        match &self.plan {
            Plan::Sweep { requirement, .. } => requirement.as_ref(),
            Plan::Solve { requirement, .. } => Some(requirement),
            Plan::Budget { .. } => None,
        }
    }

    /// The base with a requirement's run length and band, and only `case` (and
    /// `algorithm`) kept where given.
    fn narrowed(&self, case: Option<&str>, algorithm: Option<&str>) -> Scenario {
        let mut s = self.base.clone();
        if let Some(r) = self.requirement() {
            s.duration_s = r.at_s;
            s.tolerance_arcmin = r.tolerance_arcmin;
        }
        if let Some(case) = case {
            if s.noise_cases.is_empty() {
                s.noise_cases = vec![crate::NoiseCase {
                    name: case.to_string(),
                    gyro: s.plant.gyro.noise.clone(),
                    accel: s.plant.accel.noise.clone(),
                }];
            } else {
                s.noise_cases.retain(|c| c.name == case);
            }
        }
        if let Some(a) = algorithm {
            s.algorithms.retain(|x| x.label() == a);
        }
        s
    }

    /// `base` with each `(path, value)` set.
    fn with_values(base: &Scenario, values: &[(&str, f64)], name: &str) -> Result<Scenario> {
        let mut t = base.to_table();
        for (p, v) in values {
            path::set(&mut t, p, *v)
                .map_err(|why| AlignError::invalid(format!("study point {name}: {p}"), v, why))?;
        }
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| {
                AlignError::Config(format!(
                    "study point {name}: {}",
                    crate::clip(e.message(), 400)
                ))
            })
    }

    /// A point's campaign, its errors named by the point.
    fn campaign(&self, name: &str, s: Scenario) -> Result<Campaign> {
        Campaign::new(s).map_err(|e| match e {
            AlignError::InvalidParameter {
                field,
                value,
                allowed,
            } => AlignError::invalid(format!("study point {name}: {field}"), value, allowed),
            other => AlignError::Config(format!("study point {name}: {other}")),
        })
    }

    /// A sweep's grid or a budget's points (names and scenarios); `None` for a solve,
    /// whose points depend on the results.
    fn fixed_points(&self) -> Result<Option<Vec<(String, Scenario)>>> {
        match &self.plan {
            Plan::Sweep { parameters, .. } => {
                let base = self.narrowed(None, None);
                grid(parameters)
                    .iter()
                    .map(|vals| {
                        let pairs: Vec<(&str, f64)> = parameters
                            .iter()
                            .map(|(p, _)| p.as_str())
                            .zip(vals.iter().copied())
                            .collect();
                        let name = point_name(&pairs);
                        Ok((name.clone(), Self::with_values(&base, &pairs, &name)?))
                    })
                    .collect::<Result<Vec<_>>>()
                    .map(Some)
            }
            Plan::Budget { case } => Ok(Some(budget::points(&self.narrowed(Some(case), None)))),
            Plan::Solve { .. } => Ok(None),
        }
    }

    /// A sweep's or budget's points as campaigns (names and campaigns, in order); `None`
    /// for a solve, whose points depend on the results.
    pub fn campaigns(&self) -> Result<Option<Vec<(String, Campaign)>>> {
        let Some(points) = self.fixed_points()? else {
            return Ok(None);
        };
        points
            .into_iter()
            .map(|(name, s)| Ok((name.clone(), self.campaign(&name, s)?)))
            .collect::<Result<Vec<_>>>()
            .map(Some)
    }

    /// The parameter values of the fixed points, in order (a budget's: none).
    fn fixed_values(&self) -> Vec<Vec<f64>> {
        match &self.plan {
            Plan::Sweep { parameters, .. } => grid(parameters),
            _ => Vec::new(),
        }
    }

    /// One point's result from its campaign and records.
    fn point(
        &self,
        index: usize,
        name: String,
        values: Vec<f64>,
        c: &Campaign,
        recs: &[RunRecord],
    ) -> PointResult {
        let summary = summarize(c, recs);
        let requirement = self
            .requirement()
            .map(|r| group_estimates(r, c, &summary.groups, recs))
            .unwrap_or_default();
        PointResult {
            index,
            name,
            values,
            requirement,
            summary,
        }
    }

    /// Runs the study, each point's campaign by `runner`.
    pub fn run(&self, runner: &mut Runner<'_>) -> Result<StudyResult> {
        let mut result = StudyResult {
            kind: self.kind().to_string(),
            parameters: match &self.plan {
                Plan::Sweep { parameters, .. } => {
                    parameters.iter().map(|(p, _)| p.clone()).collect()
                }
                Plan::Solve { parameter, .. } => vec![parameter.clone()],
                Plan::Budget { .. } => Vec::new(),
            },
            requirement: self.requirement().cloned(),
            points: Vec::new(),
            solution: None,
            budget: Vec::new(),
        };
        let Plan::Solve {
            parameter,
            range,
            log,
            algorithm,
            case,
            requirement,
            tolerance,
            max_points,
        } = &self.plan
        else {
            self.run_fixed(runner, &mut result)?;
            return Ok(result);
        };
        let base = self.narrowed(Some(case), Some(algorithm));
        let points = &mut result.points;
        let sol = solve::solve(
            *range,
            *log,
            requirement,
            *tolerance,
            *max_points,
            &mut |x| {
                let (index, name) = (points.len(), point_name(&[(parameter, x)]));
                let c =
                    self.campaign(&name, Self::with_values(&base, &[(parameter, x)], &name)?)?;
                let recs = runner(index, &name, &c)?;
                let p = self.point(index, name, vec![x], &c, &recs);
                let est = p.requirement[0].estimate;
                points.push(p);
                Ok(est)
            },
        )?;
        result.solution = Some(sol);
        Ok(result)
    }

    /// [`Self::run`] of a sweep or a budget: its fixed points in order.
    fn run_fixed(&self, runner: &mut Runner<'_>, result: &mut StudyResult) -> Result<()> {
        let fixed = self
            .fixed_points()?
            .expect("a sweep's and a budget's points are fixed");
        let values = self.fixed_values();
        let mut all_recs = Vec::new();
        for (i, (name, s)) in fixed.into_iter().enumerate() {
            let c = self.campaign(&name, s)?;
            let recs = runner(i, &name, &c)?;
            let vals = values.get(i).cloned().unwrap_or_default();
            result.points.push(self.point(i, name, vals, &c, &recs));
            if matches!(self.plan, Plan::Budget { .. }) {
                all_recs.push(recs);
            }
        }
        if let Plan::Budget { case } = &self.plan {
            let names: Vec<String> = result.points.iter().map(|p| p.name.clone()).collect();
            let labels: Vec<String> = self
                .base
                .algorithms
                .iter()
                .map(|a| a.label().to_string())
                .collect();
            result.budget = budget::budget(&names, &all_recs, &labels, case);
        }
        Ok(())
    }
}

/// The full grid of the parameters' values, the first parameter outermost.
fn grid(parameters: &[(String, Vec<f64>)]) -> Vec<Vec<f64>> {
    parameters.iter().fold(vec![Vec::new()], |grid, (_, vals)| {
        grid.into_iter()
            .flat_map(|prefix| {
                vals.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push(*v);
                    p
                })
            })
            .collect()
    })
}

/// `a=1, b=2` with each path's last name (`scale` with its case's).
fn point_name(values: &[(&str, f64)]) -> String {
    values
        .iter()
        .map(|(p, v)| {
            let segs: Vec<&str> = p.split('.').collect();
            let short = match segs.as_slice() {
                [.., case, "scale"] => format!("{case}.scale"),
                [.., last] => (*last).to_string(),
                [] => String::new(),
            };
            format!("{short}={v}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The requirement's statistic for each group of a point (`groups` in the campaign's
/// order: cases outer, algorithms inner; group `gi` is case `gi / A`, algorithm `gi % A`
/// of the `A` algorithms).
fn group_estimates(
    r: &Requirement,
    c: &Campaign,
    groups: &[GroupSummary],
    recs: &[RunRecord],
) -> Vec<GroupEstimate> {
    let algs = c.scenario().algorithms.len();
    groups
        .iter()
        .enumerate()
        .map(|(gi, g)| {
            let ch = &g.channels[r.channel];
            let (case, alg) = (gi / algs, gi % algs);
            let runs = recs
                .iter()
                .filter(move |x| x.case == case && x.algorithm == alg);
            let estimate = match r.statistic {
                Statistic::ShareWithin => Estimate {
                    value: ch.within_tolerance,
                    ci: Some(ch.within_tolerance_ci),
                },
                Statistic::Rms => Estimate {
                    value: ch.final_error.rms.unwrap_or(f64::INFINITY),
                    ci: ch.final_error.rms_ci,
                },
                Statistic::P95Abs => Estimate {
                    value: ch.p95_abs.unwrap_or(f64::INFINITY),
                    ci: ch.p95_abs_ci,
                },
                Statistic::SettleP95 => {
                    let mut t: Vec<f64> = runs
                        .map(|x| {
                            x.metrics
                                .and_then(|m| m.channels[r.channel].settle_time)
                                .unwrap_or(f64::INFINITY)
                        })
                        .collect();
                    t.sort_by(f64::total_cmp);
                    settle_p95(&t)
                }
                Statistic::SteadyStd => steady_std(ch.steady_std, runs, r.channel),
            };
            GroupEstimate {
                case: g.case.clone(),
                algorithm: g.algorithm.clone(),
                met: r.met(estimate.value),
                estimate,
            }
        })
        .collect()
}

/// The steady-state std of a group: `value` the channel summary's `steady_std` (the mean
/// over the settled runs of each run's within-run std after settling, arcmin), `∞` if no
/// run settled; its interval the Student-t 95 % interval of the mean of those per-run
/// stds (none with fewer than two settled runs).
fn steady_std<'a>(
    value: Option<f64>,
    runs: impl Iterator<Item = &'a RunRecord>,
    channel: usize,
) -> Estimate {
    let stds: Vec<f64> = runs
        .filter_map(|x| x.metrics.and_then(|m| m.channels[channel].steady))
        .map(|s| s.std)
        .collect();
    let st = Stats::of(&stds);
    Estimate {
        value: value.unwrap_or(f64::INFINITY),
        ci: st
            .mean
            .zip(st.std)
            .and_then(|(m, sd)| intervals::mean_t(m, sd, st.n)),
    }
}

/// The 95th percentile of ascending settle times, `∞` for a run that never settled (then
/// the percentile is `∞` where it interpolates towards one), with its order-statistic
/// interval (an end may be `∞`).
fn settle_p95(sorted: &[f64]) -> Estimate {
    let n = sorted.len();
    if n == 0 {
        return Estimate {
            value: f64::INFINITY,
            ci: None,
        };
    }
    let h = (n as f64 - 1.0) * 0.95;
    let lo = h.floor() as usize;
    let value = if sorted[lo].is_infinite()
        || (h > lo as f64 && sorted[(lo + 1).min(n - 1)].is_infinite())
    {
        f64::INFINITY
    } else {
        quantile(sorted, 0.95)
    };
    let ci = intervals::quantile_ranks(n, 0.95).map(|(l, u)| [sorted[l - 1], sorted[u - 1]]);
    Estimate { value, ci }
}
