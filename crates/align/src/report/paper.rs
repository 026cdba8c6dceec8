//! The paper's published results (Naumchenko et al. 2022, Tables 2–5), to print beside
//! ours. Channels in the paper's order: pitch ν, roll γ, heading ψ.
//!
//! They stand beside a row of ours only where that row repeats the paper's experiment
//! ([`beside`]): the scenario's plant, run length and settling band are those of one of
//! the [`experiments`] (`paper`, or `paper_matched`: the same at the levels that reproduce
//! Table 3), its noise case of that name is that preset's, and the algorithm's parameters
//! are the preset's algorithm of that kind. Name, label, runs and seed do not matter (a
//! copy of the preset under another name or with more runs is still the experiment); any
//! other change does (`navigation_grade`, a case at other levels, a shorter run).

use crate::Scenario;

/// One row of Table 3 / 5: noise, std (— for none), mean \[deg\].
pub type SteadyRow = (&'static str, Option<[f64; 3]>, [f64; 3]);

/// One algorithm's tables.
#[derive(Debug)]
pub struct PaperTables {
    /// Noiseless settle times \[s\] (first row of Table 2 / 4).
    pub settle_none: [f64; 3],
    /// Settle-time increase per noise \[%\].
    pub increase: [(&'static str, [f64; 3]); 5],
    /// Steady-state std (— for none) and mean \[deg\] per noise (Table 3 / 5).
    pub steady: [SteadyRow; 6],
}

/// The two-stage algorithm: Tables 2 and 3.
pub const TWO_STAGE: PaperTables = PaperTables {
    settle_none: [191.0, 163.0, 257.0],
    increase: [
        ("white", [16.2, 21.4, 9.7]),
        ("pink", [27.7, 50.3, 12.8]),
        ("red", [52.8, 79.7, 16.0]),
        ("blue", [14.6, 14.1, 12.0]),
        ("violet", [15.2, 20.8, 12.4]),
    ],
    steady: [
        ("none", None, [0.01, 0.03, -0.03]),
        ("white", Some([0.015, 0.016, 0.015]), [0.02, 0.01, -0.02]),
        ("pink", Some([0.032, 0.031, 0.03]), [0.03, 0.02, -0.01]),
        ("red", Some([0.29, 0.32, 0.21]), [-0.1, -0.12, -0.24]),
        ("blue", Some([0.021, 0.019, 0.018]), [0.02, 0.01, -0.01]),
        ("violet", Some([0.020, 0.019, 0.019]), [0.02, 0.01, -0.03]),
    ],
};

/// The optimization algorithm: Tables 4 and 5.
pub const OPTIMIZATION: PaperTables = PaperTables {
    settle_none: [45.0, 42.0, 65.0],
    increase: [
        ("white", [35.5, 19.0, 16.9]),
        ("pink", [51.1, 42.8, 38.4]),
        ("red", [262.2, 359.5, 258.4]),
        ("blue", [55.0, 40.4, 18.4]),
        ("violet", [75.0, 45.2, 23.0]),
    ],
    steady: [
        ("none", None, [0.008, 0.004, 0.015]),
        ("white", Some([0.02, 0.019, 0.023]), [0.007, 0.008, -0.01]),
        ("pink", Some([0.041, 0.04, 0.042]), [0.01, 0.01, -0.01]),
        ("red", Some([0.31, 0.27, 0.29]), [-0.011, -0.013, -0.01]),
        ("blue", Some([0.02, 0.018, 0.019]), [0.01, 0.01, -0.017]),
        ("violet", Some([0.017, 0.018, 0.018]), [0.004, 0.005, -0.01]),
    ],
};

/// The paper's tables of an algorithm, if it has them.
pub fn tables(algorithm: &str) -> Option<&'static PaperTables> {
    match algorithm {
        "two_stage" => Some(&TWO_STAGE),
        "optimization" => Some(&OPTIMIZATION),
        _ => None,
    }
}

/// The presets that are the paper's experiment: `paper`, and `paper_matched` (its noise
/// cases at the levels that reproduce Table 3), for [`beside`].
pub fn experiments() -> [Scenario; 2] {
    ["paper", "paper_matched"].map(|n| crate::preset(n).expect("the presets exist"))
}

/// The paper's tables for the row of noise case `case` and the algorithm labelled `label`
/// of scenario `s`, where that row is the paper's experiment (the module's rule) in one of
/// `experiments` (those of [`experiments`], built once by the caller).
pub fn beside(
    experiments: &[Scenario],
    s: &Scenario,
    case: &str,
    label: &str,
) -> Option<&'static PaperTables> {
    let spec = s.algorithms.iter().find(|a| a.label() == label)?;
    let theirs = tables(spec.config.name())?;
    let ours = s.noise_cases.iter().find(|c| c.name == case)?;
    let same = |p: &Scenario| {
        s.plant == p.plant
            && s.duration_s == p.duration_s
            && s.tolerance_arcmin == p.tolerance_arcmin
            && p.noise_cases.iter().any(|c| c == ours)
            && p.algorithms.iter().any(|a| a.config == spec.config)
    };
    experiments.iter().any(same).then_some(theirs)
}

impl PaperTables {
    /// Settle time \[s\] for `none`, increase \[%\] for the colours.
    pub fn settle(&self, case: &str, ch: usize) -> Option<f64> {
        if case == "none" {
            return Some(self.settle_none[ch]);
        }
        self.increase
            .iter()
            .find(|(c, _)| *c == case)
            .map(|(_, v)| v[ch])
    }

    /// (std, mean) \[deg\] of the steady state.
    pub fn steady(&self, case: &str, ch: usize) -> Option<(Option<f64>, f64)> {
        self.steady
            .iter()
            .find(|(c, _, _)| *c == case)
            .map(|(_, s, m)| (s.map(|s| s[ch]), m[ch]))
    }
}
