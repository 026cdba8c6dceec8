//! The `[study]` table, read by hand so that every error names its key
//! (`study.requirement.at_least`, `study.parameters."plant.site.latitude_deg"`).

use super::path;
use crate::{AlignError, CHANNELS, Result, Scenario};
use serde::Serialize;
use toml::{Table, Value};

/// What the requirement constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// Share of runs whose final |error| is within the tolerance (failed runs outside).
    ShareWithin,
    /// RMS of the final error \[arcmin\].
    Rms,
    /// 95th percentile of |final error| \[arcmin\].
    P95Abs,
    /// 95th percentile of the settle time over all runs, a run that never settled counting
    /// as infinitely late \[s\].
    SettleP95,
    /// Mean over the settled runs of each run's standard deviation of the error after
    /// settling, in the steady-state window (the last third of the run) \[arcmin\]: the
    /// paper's Tables 3 and 5; infinite if no run settled.
    SteadyStd,
}

impl Statistic {
    const NAMES: [&'static str; 5] = ["share_within", "rms", "p95_abs", "settle_p95", "steady_std"];

    /// Its name in the files.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// A requirement on one channel's statistic of one algorithm's runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Requirement {
    /// Index into [`CHANNELS`].
    #[serde(serialize_with = "channel_name")]
    pub channel: usize,
    /// The statistic.
    pub statistic: Statistic,
    /// When \[s\]: the points' runs are this long.
    pub at_s: f64,
    /// The band of `share_within` (and the runs' settling band) \[arcmin\].
    pub tolerance_arcmin: f64,
    /// The threshold.
    pub threshold: f64,
    /// `true`: the statistic must be at least the threshold; `false`: at most.
    pub at_least: bool,
}

fn channel_name<S: serde::Serializer>(c: &usize, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(CHANNELS[*c])
}

impl Requirement {
    /// Whether `value` meets it.
    pub fn met(&self, value: f64) -> bool {
        if self.at_least {
            value >= self.threshold
        } else {
            value <= self.threshold
        }
    }

    /// In words, e.g. `heading share_within(±3′) at 600 s >= 0.95`.
    pub fn describe(&self) -> String {
        let band = match self.statistic {
            Statistic::ShareWithin => format!("(±{}′)", self.tolerance_arcmin),
            _ => String::new(),
        };
        format!(
            "{} {}{band} at {} s {} {}",
            CHANNELS[self.channel],
            self.statistic.name(),
            self.at_s,
            if self.at_least { ">=" } else { "<=" },
            self.threshold
        )
    }
}

/// What a study does.
#[derive(Debug, Clone, PartialEq)]
pub enum Plan {
    /// The full grid of the parameters' values (first parameter outermost).
    Sweep {
        /// Each parameter's path and values.
        parameters: Vec<(String, Vec<f64>)>,
        /// Evaluated at every point, if given.
        requirement: Option<Requirement>,
    },
    /// The parameter's value where the requirement's statistic crosses its threshold.
    Solve {
        /// Its path.
        parameter: String,
        /// Where to look, `lo < hi`.
        range: [f64; 2],
        /// Search in log space (`lo > 0`, the default then) or linear.
        log: bool,
        /// The algorithm's label.
        algorithm: String,
        /// The noise case's name (of the base's cases).
        case: String,
        /// The requirement.
        requirement: Requirement,
        /// Stop when every bracket is this narrow, relative (log) or in units of the range
        /// (linear).
        tolerance: f64,
        /// At most this many points.
        max_points: usize,
    },
    /// Each error source alone against all of them.
    Budget {
        /// The noise case's name.
        case: String,
    },
}

/// The keys of `t` besides `allowed` are errors, named under `at`.
fn only(t: &Table, at: &str, allowed: &[&str]) -> Result<()> {
    match t.keys().find(|k| !allowed.contains(&k.as_str())) {
        None => Ok(()),
        Some(k) => Err(AlignError::invalid(
            format!("{at}.{k}"),
            crate::clip(&t[k].to_string(), 80),
            format!("unknown key; {at} takes: {}", allowed.join(", ")),
        )),
    }
}

fn num(v: &Value, at: &str) -> Result<f64> {
    let x = match v {
        Value::Float(x) => *x,
        Value::Integer(i) => *i as f64,
        other => {
            return Err(AlignError::invalid(
                at,
                crate::clip(&other.to_string(), 80),
                "must be a number",
            ));
        }
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(AlignError::invalid(at, x, "must be finite"))
    }
}

fn string<'a>(t: &'a Table, key: &str, at: &str) -> Result<Option<&'a str>> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(other) => Err(AlignError::invalid(
            format!("{at}.{key}"),
            crate::clip(&other.to_string(), 80),
            "must be a string",
        )),
    }
}

fn required<T>(v: Option<T>, at: &str, what: &str) -> Result<T> {
    v.ok_or_else(|| AlignError::invalid(at, "missing", what.to_string()))
}

/// Most points of one parameter's list or `{ log/lin = [lo, hi, n] }`.
pub const MAX_VALUES: usize = 10_000;

/// `{ log = [lo, hi, n] }` or `{ lin = [lo, hi, n] }` at `at`: its values, the ends exactly
/// as written.
fn spaced(t: &Table, at: &str) -> Result<Vec<f64>> {
    let (key, spec) = match (t.len(), t.iter().next()) {
        (1, Some((k, v))) if k == "log" || k == "lin" => (k.as_str(), v),
        _ => {
            return Err(AlignError::invalid(
                at,
                crate::clip(&Value::Table(t.clone()).to_string(), 80),
                "must be a list of numbers, { log = [lo, hi, n] } or { lin = [lo, hi, n] }",
            ));
        }
    };
    let at = format!("{at}.{key}");
    let parts = match spec.as_array() {
        Some(a) if a.len() == 3 => a,
        _ => {
            return Err(AlignError::invalid(
                &at,
                crate::clip(&spec.to_string(), 80),
                "must be [lo, hi, n]",
            ));
        }
    };
    let (lo, hi) = (num(&parts[0], &at)?, num(&parts[1], &at)?);
    let n = match parts[2].as_integer() {
        Some(n) if (1..=MAX_VALUES as i64).contains(&n) => n as usize,
        _ => {
            return Err(AlignError::invalid(
                format!("{at}[2]"),
                parts[2].to_string(),
                format!("the number of values must be an integer in 1..={MAX_VALUES}"),
            ));
        }
    };
    if lo >= hi && n > 1 {
        return Err(AlignError::invalid(
            &at,
            format!("[{lo}, {hi}, {n}]"),
            "must have lo < hi",
        ));
    }
    if key == "log" && lo <= 0.0 {
        return Err(AlignError::invalid(
            &at,
            format!("[{lo}, {hi}, {n}]"),
            "a log spacing needs 0 < lo",
        ));
    }
    let u = |i: usize| {
        if n == 1 {
            0.0
        } else {
            i as f64 / (n - 1) as f64
        }
    };
    // The ends exactly as written.
    Ok((0..n)
        .map(|i| match i {
            0 => lo,
            i if i + 1 == n => hi,
            i if key == "log" => lo * (hi / lo).powf(u(i)),
            i => lo + u(i) * (hi - lo),
        })
        .collect())
}

/// A parameter's values: a list of numbers, or `{ log = [lo, hi, n] }` (n values evenly
/// spaced in log, `0 < lo < hi`) or `{ lin = [lo, hi, n] }`.
fn values(v: &Value, at: &str) -> Result<Vec<f64>> {
    match v {
        Value::Array(a) if !a.is_empty() && a.len() <= MAX_VALUES => a
            .iter()
            .enumerate()
            .map(|(i, x)| num(x, &format!("{at}[{i}]")))
            .collect(),
        Value::Array(a) => Err(AlignError::invalid(
            at,
            format!("a list of {}", a.len()),
            format!("must list 1..={MAX_VALUES} values"),
        )),
        Value::Table(t) => spaced(t, at),
        other => Err(AlignError::invalid(
            at,
            crate::clip(&other.to_string(), 80),
            "must be a list of numbers, { log = [lo, hi, n] } or { lin = [lo, hi, n] }",
        )),
    }
}

/// A path checked against the base (as TOML), named `at` if it is not one.
fn checked_path(base: &Table, p: &str, at: &str) -> Result<String> {
    path::check(base, p).map_err(|why| AlignError::invalid(at, format!("{p:?}"), why))?;
    Ok(p.to_string())
}

/// A requirement's `channel` and `statistic`.
fn channel_and_statistic(t: &Table, at: &str) -> Result<(usize, Statistic)> {
    let ch = required(
        string(t, "channel", at)?,
        &format!("{at}.channel"),
        "must be given: pitch, roll or heading",
    )?;
    let channel = CHANNELS.iter().position(|c| *c == ch).ok_or_else(|| {
        AlignError::invalid(
            format!("{at}.channel"),
            format!("{ch:?}"),
            "must be pitch, roll or heading",
        )
    })?;
    let st = required(
        string(t, "statistic", at)?,
        &format!("{at}.statistic"),
        "must be given: share_within, rms, p95_abs, settle_p95 or steady_std",
    )?;
    let statistic = match st {
        "share_within" => Statistic::ShareWithin,
        "rms" => Statistic::Rms,
        "p95_abs" => Statistic::P95Abs,
        "settle_p95" => Statistic::SettleP95,
        "steady_std" => Statistic::SteadyStd,
        other => {
            return Err(AlignError::invalid(
                format!("{at}.statistic"),
                format!("{other:?}"),
                "must be share_within, rms, p95_abs, settle_p95 or steady_std",
            ));
        }
    };
    Ok((channel, statistic))
}

/// A requirement's threshold and its sense (`at_least`: true), checked for `statistic`.
fn bound(t: &Table, v: &Value, at: &str, statistic: Statistic) -> Result<(f64, bool)> {
    let (threshold, at_least) = match (t.get("at_least"), t.get("at_most")) {
        (Some(v), None) => (num(v, &format!("{at}.at_least"))?, true),
        (None, Some(v)) => (num(v, &format!("{at}.at_most"))?, false),
        _ => {
            return Err(AlignError::invalid(
                at,
                crate::clip(&v.to_string(), 80),
                "must give exactly one of at_least = … or at_most = …",
            ));
        }
    };
    let key = if at_least { "at_least" } else { "at_most" };
    if statistic == Statistic::ShareWithin && !(0.0..=1.0).contains(&threshold) {
        return Err(AlignError::invalid(
            format!("{at}.{key}"),
            threshold,
            "a share must be in 0..=1",
        ));
    }
    if statistic != Statistic::ShareWithin && threshold <= 0.0 {
        return Err(AlignError::invalid(
            format!("{at}.{key}"),
            threshold,
            "must be > 0",
        ));
    }
    Ok((threshold, at_least))
}

fn requirement(v: Option<&Value>, base: &Scenario) -> Result<Option<Requirement>> {
    let Some(v) = v else { return Ok(None) };
    let at = "study.requirement";
    let t = v.as_table().ok_or_else(|| {
        AlignError::invalid(
            at,
            crate::clip(&v.to_string(), 80),
            "must be a table { channel, statistic, at_s, tolerance_arcmin, at_least | at_most }",
        )
    })?;
    only(
        t,
        at,
        &[
            "channel",
            "statistic",
            "at_s",
            "tolerance_arcmin",
            "at_least",
            "at_most",
        ],
    )?;
    let (channel, statistic) = channel_and_statistic(t, at)?;
    let at_s = t
        .get("at_s")
        .map(|v| num(v, &format!("{at}.at_s")))
        .transpose()?
        .unwrap_or(base.duration_s);
    let steps = at_s / base.plant.dt_s;
    if !(steps >= 1.0 && (steps - steps.round()).abs() <= 1e-6) {
        return Err(AlignError::invalid(
            format!("{at}.at_s"),
            at_s,
            format!(
                "must be a whole number (>= 1) of plant.dt_s = {} s",
                base.plant.dt_s
            ),
        ));
    }
    let tolerance_arcmin = t
        .get("tolerance_arcmin")
        .map(|v| num(v, &format!("{at}.tolerance_arcmin")))
        .transpose()?
        .unwrap_or(base.tolerance_arcmin);
    if tolerance_arcmin <= 0.0 {
        return Err(AlignError::invalid(
            format!("{at}.tolerance_arcmin"),
            tolerance_arcmin,
            "must be > 0",
        ));
    }
    let (threshold, at_least) = bound(t, v, at, statistic)?;
    Ok(Some(Requirement {
        channel,
        statistic,
        at_s,
        tolerance_arcmin,
        threshold,
        at_least,
    }))
}

/// The case `study.case` names (the only case by default).
fn case(t: &Table, base: &Scenario) -> Result<String> {
    let names = base.case_names();
    match string(t, "case", "study")? {
        Some(c) if names.iter().any(|n| n == c) => Ok(c.to_string()),
        Some(c) => Err(AlignError::invalid(
            "study.case",
            format!("{c:?}"),
            format!("must be one of the noise cases: {}", names.join(", ")),
        )),
        None if names.len() == 1 => Ok(names[0].clone()),
        None => Err(AlignError::invalid(
            "study.case",
            "missing",
            format!(
                "the scenario has {} noise cases: say which, one of {}",
                names.len(),
                names.join(", ")
            ),
        )),
    }
}

/// A sweep's `[study]` table (`base_toml`: the base as TOML, for the paths).
fn sweep(t: &Table, base: &Scenario, base_toml: &Table) -> Result<Plan> {
    only(t, "study", &["kind", "parameters", "requirement"])?;
    let ps = required(
        t.get("parameters"),
        "study.parameters",
        "must be given: { \"dotted.path\" = [values] , … }",
    )?;
    let ps = ps.as_table().filter(|p| !p.is_empty()).ok_or_else(|| {
        AlignError::invalid(
            "study.parameters",
            crate::clip(&ps.to_string(), 80),
            "must be a table of one or more { \"dotted.path\" = values }",
        )
    })?;
    let mut parameters = Vec::new();
    let mut points = 1usize;
    for (p, v) in ps {
        let at = format!("study.parameters.{p:?}");
        let p = checked_path(base_toml, p, &at)?;
        let vals = values(v, &at)?;
        points = points.saturating_mul(vals.len());
        parameters.push((p, vals));
    }
    if points > MAX_VALUES {
        return Err(AlignError::invalid(
            "study.parameters",
            format!("a grid of {points} points"),
            format!("must be at most {MAX_VALUES} points (the product of the lists' lengths)"),
        ));
    }
    Ok(Plan::Sweep {
        parameters,
        requirement: requirement(t.get("requirement"), base)?,
    })
}

/// A solve's `range` and `scale` (log by default where `lo > 0`).
fn range_and_scale(t: &Table) -> Result<([f64; 2], bool)> {
    let r = required(t.get("range"), "study.range", "must be given: [lo, hi]")?;
    let range = match r.as_array().map(Vec::as_slice) {
        Some([lo, hi]) => [num(lo, "study.range[0]")?, num(hi, "study.range[1]")?],
        _ => {
            return Err(AlignError::invalid(
                "study.range",
                crate::clip(&r.to_string(), 80),
                "must be [lo, hi]",
            ));
        }
    };
    if range[0] >= range[1] {
        return Err(AlignError::invalid(
            "study.range",
            format!("[{}, {}]", range[0], range[1]),
            "must have lo < hi",
        ));
    }
    let log = match string(t, "scale", "study")? {
        None => range[0] > 0.0,
        Some("log") if range[0] > 0.0 => true,
        Some("log") => {
            return Err(AlignError::invalid(
                "study.scale",
                "\"log\"",
                "needs a range with 0 < lo",
            ));
        }
        Some("lin") => false,
        Some(other) => {
            return Err(AlignError::invalid(
                "study.scale",
                format!("{other:?}"),
                "must be log or lin",
            ));
        }
    };
    Ok((range, log))
}

/// A solve's `algorithm` (the only one by default).
fn algorithm(t: &Table, base: &Scenario) -> Result<String> {
    let labels: Vec<String> = base
        .algorithms
        .iter()
        .map(|a| a.label().to_string())
        .collect();
    match string(t, "algorithm", "study")? {
        Some(a) if labels.iter().any(|l| l == a) => Ok(a.to_string()),
        Some(a) => Err(AlignError::invalid(
            "study.algorithm",
            format!("{a:?}"),
            format!(
                "must be one of the scenario's algorithms: {}",
                labels.join(", ")
            ),
        )),
        None if labels.len() == 1 => Ok(labels[0].clone()),
        None => Err(AlignError::invalid(
            "study.algorithm",
            "missing",
            format!(
                "say which algorithm the requirement is on: one of {}",
                labels.join(", ")
            ),
        )),
    }
}

/// A solve's `[study]` table.
fn solve(t: &Table, base: &Scenario, base_toml: &Table) -> Result<Plan> {
    only(
        t,
        "study",
        &[
            "kind",
            "parameter",
            "range",
            "scale",
            "algorithm",
            "case",
            "requirement",
            "tolerance",
            "max_points",
        ],
    )?;
    let p = required(
        string(t, "parameter", "study")?,
        "study.parameter",
        "must be given: a dotted path",
    )?;
    let parameter = checked_path(base_toml, p, "study.parameter")?;
    let (range, log) = range_and_scale(t)?;
    let algorithm = algorithm(t, base)?;
    let requirement = required(
        requirement(t.get("requirement"), base)?,
        "study.requirement",
        "must be given: { channel, statistic, at_least | at_most, … }",
    )?;
    let tolerance = t
        .get("tolerance")
        .map(|v| num(v, "study.tolerance"))
        .transpose()?
        .unwrap_or(0.01);
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(AlignError::invalid(
            "study.tolerance",
            tolerance,
            "must be in (0, 1)",
        ));
    }
    let max_points = match t.get("max_points") {
        None => 60,
        Some(v) => match v.as_integer() {
            Some(n) if (2..=1000).contains(&n) => n as usize,
            _ => {
                return Err(AlignError::invalid(
                    "study.max_points",
                    v.to_string(),
                    "must be an integer in 2..=1000",
                ));
            }
        },
    };
    Ok(Plan::Solve {
        parameter,
        range,
        log,
        algorithm,
        case: case(t, base)?,
        requirement,
        tolerance,
        max_points,
    })
}

/// Reads the `[study]` table of a study over `base`.
pub fn plan(t: &Table, base: &Scenario) -> Result<Plan> {
    let kind = required(
        string(t, "kind", "study")?,
        "study.kind",
        "must be given: sweep, solve or budget",
    )?;
    let base_toml = base.to_table();
    match kind {
        "sweep" => sweep(t, base, &base_toml),
        "solve" => solve(t, base, &base_toml),
        "budget" => {
            only(t, "study", &["kind", "case"])?;
            Ok(Plan::Budget {
                case: case(t, base)?,
            })
        }
        other => Err(AlignError::invalid(
            "study.kind",
            format!("{other:?}"),
            "must be sweep, solve or budget",
        )),
    }
}
