//! Contract: every (case, algorithm, run) with a trace has a file of its own inside the
//! folder's `traces/`: `<case>-<label>-<run>.csv`, where the case name holds no `-`, so
//! the first `-` ends it; a case name that could leave the folder or share a file (a `/`,
//! `..`, a `-`, a duplicate ignoring case) is refused, naming `noise_cases[i].name`.

use gyroalign_align::{AlgorithmConfig, AlgorithmSpec, Campaign, outputs, preset};

#[test]
fn names_that_could_collide_each_get_a_file() {
    let mut s = preset("paper").unwrap();
    s.runs = 2;
    s.duration_s = 2.0;
    s.trace_runs = 2;
    s.noise_cases.truncate(2);
    // Before the rule, case "a" with label "b-two" and case "a-b" with label "two" were
    // both traces/a-b-two-0.csv. Now the second case must be "a_b" or "a.b".
    s.noise_cases[0].name = "a".into();
    s.noise_cases[1].name = "a.b".into();
    let kind = AlgorithmConfig::TwoStage(Default::default());
    s.algorithms = vec![
        AlgorithmSpec::labelled("b-two", kind.clone()),
        AlgorithmSpec::labelled("two", kind.clone()),
        AlgorithmSpec::labelled("b.two", kind),
    ];
    let c = Campaign::new(s).unwrap();
    let files = outputs(&c, &c.run_all(), true);
    let mut traces: Vec<&str> = (files.iter().map(|(n, _)| n.as_str()))
        .filter(|n| n.starts_with("traces/"))
        .collect();
    assert_eq!(
        traces.len(),
        2 * 3 * 2,
        "2 cases × 3 algorithms × 2 runs: {traces:?}"
    );
    traces.sort_unstable();
    traces.dedup();
    assert_eq!(traces.len(), 12, "no two groups share a file");
    for t in traces {
        let stem = t
            .strip_prefix("traces/")
            .unwrap()
            .strip_suffix(".csv")
            .unwrap();
        let (case, rest) = stem.split_once('-').unwrap();
        let (label, run) = rest.rsplit_once('-').unwrap();
        assert!(["a", "a.b"].contains(&case) && ["b-two", "two", "b.two"].contains(&label));
        assert!(run == "0" || run == "1", "{t}");
    }
}

#[test]
fn a_case_name_that_could_escape_or_collide_is_refused_naming_it() {
    let bad = [
        (
            "../../escaped",
            "noise_cases[1].name = \"../../escaped\": must be 1 to 64 characters",
        ),
        ("a-b", "noise_cases[1].name = \"a-b\": must be"),
        ("a/b", "noise_cases[1].name = \"a/b\": must be"),
        ("", "noise_cases[1].name = \"\": must be"),
        ("1st", "noise_cases[1].name = \"1st\": must be"),
        (
            "white, x10",
            "noise_cases[1].name = \"white, x10\": must be",
        ),
        (
            "NONE",
            "noise_cases[1].name = \"NONE\": must be unique (ignoring case): noise_cases[0] is already \"none\"",
        ),
    ];
    for (name, want) in bad {
        let mut s = preset("paper").unwrap();
        s.noise_cases[1].name = name.into();
        let e = Campaign::new(s).unwrap_err().to_string();
        assert!(e.starts_with(want), "{name:?}: {e}");
        assert!(
            e.contains("A-Z, a-z, 0-9, _ and .") || e.contains("unique"),
            "{e}"
        );
    }
}
