//! Contract: an algorithm entry goes by its label (by default its kind's name) wherever
//! results are named or keyed — summary, runs.csv, trace files, tables — so two entries of
//! one kind are two groups; a label that is malformed or not unique, or an entry that is
//! not one algorithm, is refused naming its path (`algorithms[i].label`), the value and
//! what is allowed; a scenario without labels reads and writes exactly as before.

use gyroalign_align::{
    AlgorithmConfig, AlgorithmSpec, Campaign, KalmanConfig, PRESETS, Scenario, outputs, preset,
    summarize,
};

/// Single- and two-position Kalman filters side by side, one noise case, traced.
const TWO_KALMANS: &str = r#"
runs = 2
duration_s = 40.0
trace_runs = 1
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 1.0e-3 }
accel = { vrw_m_per_s_per_sqrt_h = 1.0e-3 }
[[algorithms]]
label = "kalman_1pos"
[algorithms.kalman]
[[algorithms]]
label = "kalman_2pos"
[algorithms.kalman]
two_position = true
turn_at_s = 5.0
"#;

fn file<'a>(files: &'a [(String, String)], name: &str) -> &'a str {
    &files
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
}

#[test]
fn two_kalmans_labelled_apart_are_two_groups_in_every_file() {
    let s = Scenario::from_toml(TWO_KALMANS).unwrap();
    let labels: Vec<&str> = s.algorithms.iter().map(AlgorithmSpec::label).collect();
    assert_eq!(labels, ["kalman_1pos", "kalman_2pos"]);
    assert!(matches!(s.algorithms[1].config, AlgorithmConfig::Kalman(k) if k.two_position));
    let c = Campaign::new(s).unwrap();
    let records = c.run_all();
    assert!(records.iter().all(|r| r.failure.is_none()), "{records:?}");
    let files = outputs(&c, &records, true);

    // summary.json: a group per label, each saying its kind.
    let json: serde_json::Value = serde_json::from_str(file(&files, "summary.json")).unwrap();
    let groups: Vec<(&str, &str)> = json["groups"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            (
                g["algorithm"].as_str().unwrap(),
                g["kind"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        groups,
        [("kalman_1pos", "kalman"), ("kalman_2pos", "kalman")]
    );
    // summary.csv and runs.csv: the label in the algorithm column, a group per label.
    for (name, column, rows) in [("summary.csv", 1, 2 * 3), ("runs.csv", 2, 2 * 2)] {
        let cells: Vec<String> = csv::Reader::from_reader(file(&files, name).as_bytes())
            .records()
            .map(|r| r.unwrap()[column].to_string())
            .collect();
        assert_eq!(cells.len(), rows, "{name}");
        for label in ["kalman_1pos", "kalman_2pos"] {
            assert_eq!(
                cells.iter().filter(|c| *c == label).count(),
                rows / 2,
                "{name}"
            );
        }
    }
    // Two trace files, of two different runs (the two-position filter turns at 5 s).
    let traces: Vec<&(String, String)> = files
        .iter()
        .filter(|(n, _)| n.starts_with("traces/"))
        .collect();
    let names: Vec<&str> = traces.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "traces/white-kalman_1pos-0.csv",
            "traces/white-kalman_2pos-0.csv"
        ]
    );
    assert_ne!(traces[0].1, traces[1].1);
    // The tables: each label's own, set apart by its kind, not in the paper.
    let tables = summarize(&c, &records).paper_tables(c.scenario());
    for label in ["kalman_1pos", "kalman_2pos"] {
        let title = format!("\n{label} (kalman) — settle time");
        assert_eq!(tables.matches(&title).count(), 1, "{tables}");
    }
}

#[test]
fn a_labelled_paper_algorithm_keeps_the_papers_values_beside_it() {
    // The paper's experiment (its 600 s runs: the paper's values stand beside that only),
    // one run of the preset's two-stage under another label.
    let s = Scenario::from_toml(
        "runs = 1\n[[algorithms]]\nlabel = \"classic\"\n[algorithms.two_stage]",
    )
    .unwrap();
    let c = Campaign::new(s).unwrap();
    let tables = summarize(&c, &c.run_all()).paper_tables(c.scenario());
    assert!(
        tables.contains("classic (two_stage) — settle time") && tables.contains("[paper Table 2]"),
        "{tables}"
    );
}

/// The error of reading and checking `text` (a scenario of 1 run of 1 s).
fn refused(text: &str) -> String {
    let s = Scenario::from_toml(&format!("runs = 1\nduration_s = 1.0\n{text}"));
    match s.and_then(Campaign::new) {
        Ok(_) => panic!("accepted {text:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn duplicate_labels_are_refused_naming_both_entries() {
    let kalman = "[[algorithms]]\n[algorithms.kalman]\n";
    let two_pos = "[[algorithms]]\n[algorithms.kalman]\ntwo_position = true\n";
    for (text, want) in [
        (
            format!("{kalman}{two_pos}"),
            "algorithms[1].label = \"kalman\" (no label: the kind's name): must be unique (ignoring case): algorithms[0] is already \"kalman\"; give one of them a label = \"...\" of its own",
        ),
        (
            format!("[[algorithms]]\nlabel = \"kalman\"\n[algorithms.two_stage]\n{kalman}"),
            "algorithms[1].label = \"kalman\" (no label: the kind's name): must be unique (ignoring case): algorithms[0] is already \"kalman\"",
        ),
        (
            format!("{kalman}[[algorithms]]\n[algorithms.analytic]\n[[algorithms]]\nlabel = \"Kalman\"\n[algorithms.kalman]\n"),
            "algorithms[2].label = \"Kalman\": must be unique (ignoring case): algorithms[0] is already \"kalman\"",
        ),
        (
            "[[algorithms]]\nlabel = \"a\"\n[algorithms.kalman]\n[[algorithms]]\nlabel = \"a\"\n[algorithms.analytic]\n".to_string(),
            "algorithms[1].label = \"a\": must be unique",
        ),
    ] {
        let e = refused(&text);
        assert!(e.starts_with(want), "{text:?}: {e}");
    }
}

#[test]
fn malformed_labels_are_refused_with_what_is_allowed() {
    let allowed = "must be 1 to 64 characters of A-Z, a-z, 0-9, _, . and -, starting with a letter";
    let long = "a".repeat(65);
    for label in [
        "", "2pos", "_x", ".hidden", "a b", "a/b", "a,b", "kälman", "a\\nb", &long,
    ] {
        let text = format!("[[algorithms]]\nlabel = {label:?}\n[algorithms.kalman]\n");
        let e = refused(&text);
        assert!(
            e.starts_with("algorithms[0].label = \"") && e.contains(allowed),
            "{label:?}: {e}"
        );
    }
    // A huge label is shown in part.
    let huge = "b".repeat(10_000);
    let e = refused(&format!(
        "[[algorithms]]\nlabel = \"{huge}\"\n[algorithms.kalman]\n"
    ));
    assert!(e.len() < 400 && e.contains("(10000 characters)"), "{e}");
    // The longest and the most varied accepted.
    for label in ["a".repeat(64), "K-2.pos_B".to_string()] {
        let text = format!(
            "runs = 1\nduration_s = 1.0\n[[algorithms]]\nlabel = {label:?}\n[algorithms.kalman]\n"
        );
        Campaign::new(Scenario::from_toml(&text).unwrap()).unwrap();
    }
}

#[test]
fn an_entry_that_is_not_one_algorithm_is_refused_naming_its_path() {
    for (text, want) in [
        (
            "[[algorithms]]\nlabel = \"x\"",
            "algorithms[0]: holds no algorithm: must hold one table of two_stage, optimization, analytic or kalman",
        ),
        (
            "[[algorithms]]\n[algorithms.kalman]\n[algorithms.analytic]",
            "algorithms[0]: holds two algorithms, analytic and kalman: must hold one",
        ),
        (
            "[[algorithms]]\n[algorithms.kalman]\n[[algorithms]]\nlable = \"x\"\n[algorithms.analytic]",
            "algorithms[1]: unknown field `lable`, expected one of `label`, `two_stage`, `optimization`, `analytic`, `kalman`",
        ),
        (
            "[[algorithms]]\nlabel = 5\n[algorithms.kalman]",
            "algorithms[0].label: invalid type: integer `5`, expected a string",
        ),
        (
            "[[algorithms]]\n[algorithms.kalman]\n[[algorithms]]\nlabel = \"k2\"\n[algorithms.kalman]\nupdate_s = \"abc\"",
            "algorithms[1].kalman.update_s: invalid type: string \"abc\", expected",
        ),
        (
            "[[algorithms]]\n[algorithms.kalman]\nupdate_z = 1.0",
            "algorithms[0].kalman: unknown field `update_z`",
        ),
        (
            "algorithms = [\"kalman\"]",
            "algorithms[0]: invalid type: string \"kalman\"",
        ),
    ] {
        let e = Scenario::from_toml(text).unwrap_err().to_string();
        assert!(e.starts_with("line ") && e.contains(want), "{text:?}: {e}");
    }
    // Out of range, after the labels are checked: under the entry, as before.
    let e = refused("[[algorithms]]\nlabel = \"k\"\n[algorithms.kalman]\nupdate_s = -1.0");
    assert!(
        e.starts_with("algorithms[0].kalman.update_s = -1: must be finite and > 0"),
        "{e}"
    );
}

#[test]
fn unlabelled_scenarios_write_exactly_what_their_configs_did() {
    // What a scenario's algorithms wrote before labels: the bare configs.
    #[derive(serde::Serialize)]
    struct Before {
        algorithms: Vec<AlgorithmConfig>,
    }
    #[derive(serde::Serialize)]
    struct Now {
        algorithms: Vec<AlgorithmSpec>,
    }
    let configs = AlgorithmConfig::defaults().to_vec();
    let before = toml::to_string(&Before {
        algorithms: configs.clone(),
    })
    .unwrap();
    let now = toml::to_string(&Now {
        algorithms: configs.into_iter().map(AlgorithmSpec::new).collect(),
    })
    .unwrap();
    assert_eq!(now, before);
    for name in PRESETS {
        let s = preset(name).unwrap();
        let text = s.to_toml();
        // The one labelled row: the carousel (a second kalman).
        assert_eq!(text.matches("label = ").count(), 1, "{name}");
        assert!(text.contains("label = \"carousel\""), "{name}");
        let back = Scenario::from_toml(&text).unwrap();
        assert_eq!(back, s, "{name}");
        assert_eq!(back.to_toml(), text, "{name}");
    }
    // A label equal to the kind's name is no label; another one round-trips.
    let s = Scenario::from_toml("[[algorithms]]\nlabel = \"kalman\"\n[algorithms.kalman]").unwrap();
    assert_eq!(
        s.algorithms,
        [AlgorithmSpec::new(AlgorithmConfig::Kalman(
            KalmanConfig::default()
        ))]
    );
    let s = Scenario::from_toml(TWO_KALMANS).unwrap();
    let text = s.to_toml();
    assert!(
        text.contains("[[algorithms]]\nlabel = \"kalman_2pos\"\n"),
        "{text}"
    );
    assert_eq!(Scenario::from_toml(&text).unwrap(), s);
}
