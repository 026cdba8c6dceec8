//! Contract: the README's studies are valid; a bad study spec is refused before any run, naming its key (`study.…`, the
//! path, the point), the value and what is allowed — an unknown path, a path into a list
//! without `*`, a path into the plant's noise that the noise cases replace, a range with
//! lo ≥ hi, values that are no list, an unknown statistic, a point whose values make the
//! scenario invalid — and a plain scenario is not a study (nor a study a scenario).

use gyroalign_align::{Scenario, Study};

const BASE: &str = r#"
extends = "paper"
runs = 4
duration_s = 60.0
"#;

fn err(study: &str) -> String {
    Study::from_toml(&format!("{BASE}\n[study]\n{study}"))
        .unwrap_err()
        .to_string()
}

/// Bad `[study]` tables and what their error says.
const BAD: &[(&str, &str)] = &[
    (
        "",
        "study.kind = missing: must be given: sweep, solve or budget",
    ),
    (
        "kind = \"grid\"",
        "study.kind = \"grid\": must be sweep, solve or budget",
    ),
    ("kind = \"sweep\"", "study.parameters = missing"),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitud_deg\" = [1] }",
        "study.parameters.\"plant.site.latitud_deg\" = \"plant.site.latitud_deg\": plant.site has no key \"latitud_deg\"",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"noise_cases.gyro.arw_deg_per_sqrt_h\" = [1] }",
        "noise_cases is a list: the next segment must be `*` (every element), an index 0..6 or one of the names none, white, pink, red, blue, violet",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.gyro.noise.arw_deg_per_sqrt_h\" = [1] }",
        "the plant's gyro noise is replaced by each noise case's: address noise_cases.*.gyro.arw_deg_per_sqrt_h instead",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = { log = [10, 1, 3] } }",
        "study.parameters.\"plant.site.latitude_deg\".log = [10, 1, 3]: must have lo < hi",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = { lin = [0, 10, 0] } }",
        "study.parameters.\"plant.site.latitude_deg\".lin[2] = 0: the number of values must be an integer in 1..=10000",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = \"52\" }",
        "must be a list of numbers, { log = [lo, hi, n] } or { lin = [lo, hi, n] }",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10, \"x\"] }",
        "study.parameters.\"plant.site.latitude_deg\"[1] = \"x\": must be a number",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10, 95] }",
        "study point latitude_deg=95: plant.site.latitude_deg = 95",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nrequirement = { channel = \"yaw\", statistic = \"rms\", at_most = 1 }",
        "study.requirement.channel = \"yaw\": must be pitch, roll or heading",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nrequirement = { channel = \"heading\", statistic = \"p99\", at_most = 1 }",
        "study.requirement.statistic = \"p99\": must be share_within, rms, p95_abs, settle_p95 or steady_std",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nrequirement = { channel = \"heading\", statistic = \"rms\" }",
        "must give exactly one of at_least = … or at_most = …",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nrequirement = { channel = \"heading\", statistic = \"share_within\", at_least = 95 }",
        "study.requirement.at_least = 95: a share must be in 0..=1",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nrequirement = { channel = \"heading\", statistic = \"rms\", at_most = 1, at_s = 0.005 }",
        "study.requirement.at_s = 0.005: must be a whole number (>= 1) of plant.dt_s",
    ),
    (
        "kind = \"sweep\"\nparameters = { \"plant.site.latitude_deg\" = [10] }\nsteps = 3",
        "study.steps = 3: unknown key; study takes: kind, parameters, requirement",
    ),
    (
        "kind = \"solve\"\nparameter = \"plant.site.latitude_deg\"\nrange = [50, 10]\nalgorithm = \"kalman\"\ncase = \"white\"\nrequirement = { channel = \"heading\", statistic = \"rms\", at_most = 1 }",
        "study.range = [50, 10]: must have lo < hi",
    ),
    (
        "kind = \"solve\"\nparameter = \"plant.site.latitude_deg\"\nrange = [10, 50]\nalgorithm = \"kalman9\"\ncase = \"white\"\nrequirement = { channel = \"heading\", statistic = \"rms\", at_most = 1 }",
        "study.algorithm = \"kalman9\": must be one of the scenario's algorithms: two_stage, optimization, analytic, kalman",
    ),
    (
        "kind = \"solve\"\nparameter = \"plant.site.latitude_deg\"\nrange = [10, 50]\nalgorithm = \"kalman\"\nrequirement = { channel = \"heading\", statistic = \"rms\", at_most = 1 }",
        "study.case = missing: the scenario has 6 noise cases: say which",
    ),
    (
        "kind = \"solve\"\nparameter = \"plant.site.latitude_deg\"\nrange = [-10, 50]\nscale = \"log\"\nalgorithm = \"kalman\"\ncase = \"white\"\nrequirement = { channel = \"heading\", statistic = \"rms\", at_most = 1 }",
        "study.scale = \"log\": needs a range with 0 < lo",
    ),
    ("kind = \"budget\"", "study.case = missing"),
    (
        "kind = \"budget\"\ncase = \"pinkish\"",
        "study.case = \"pinkish\": must be one of the noise cases: none, white, pink, red, blue, violet",
    ),
];

#[test]
fn bad_study_tables_name_their_key() {
    for (study, want) in BAD {
        let e = err(study);
        assert!(e.contains(want), "{study:?}:\n  got  {e}\n  want {want}");
        assert!(e.contains("study"), "{e}");
    }
}

#[test]
fn a_scenario_is_not_a_study_nor_a_study_a_scenario() {
    let e = Study::from_toml(BASE).unwrap_err().to_string();
    assert!(
        e.starts_with("study = missing: a study file needs a [study] table"),
        "{e}"
    );
    let e = Scenario::from_toml(&format!("{BASE}\n[study]\nkind = \"budget\""))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("study: this file is a study"), "{e}");
    let e = Study::from_toml(&format!("{BASE}\nstudy = 3"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("study = 3: must be a table"), "{e}");
    // A type error in the base still has its line and key.
    let e = Study::from_toml("runs = \"x\"\n[study]\nkind = \"budget\"")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("line 1, column 8: runs: invalid type"), "{e}");
}

#[test]
fn a_study_reads_back_from_its_own_toml() {
    let s = Study::from_toml(&format!(
        "{BASE}\n[study]\nkind = \"sweep\"\nparameters = {{ \"noise_cases.*.gyro.arw_deg_per_sqrt_h\" = {{ log = [1e-4, 1e-2, 3] }} }}"
    ))
    .unwrap();
    let back = Study::from_toml(&s.to_toml()).unwrap();
    assert_eq!(back, s);
}

#[test]
fn the_readme_studies_are_valid() {
    let readme = include_str!("../../../README.md");
    let studies: Vec<&str> = readme
        .split("```toml\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .filter(|b| b.contains("[study]"))
        .collect();
    let kinds: Vec<&str> = studies
        .iter()
        .map(|text| {
            Study::from_toml(text)
                .unwrap_or_else(|e| panic!("{text}: {e}"))
                .kind()
        })
        .collect();
    assert_eq!(kinds, ["sweep", "solve", "budget"]);
}
