//! Contract: the result files are CSV any reader parses — every row as wide as its header
//! (names cannot hold a comma or a quote: case names and labels are checked, and a text
//! cell that holds one, a failure's message, is quoted by the csv writer) — and a cell
//! without a finite value is empty (summary.json's `null`), never `NaN` or `inf`.

use gyroalign_align::{Campaign, outputs, preset};

fn rows(text: &str) -> Vec<csv::StringRecord> {
    csv::Reader::from_reader(text.as_bytes())
        .records()
        .map(|r| r.unwrap())
        .collect()
}

#[test]
fn every_file_parses_with_names_quoted_and_no_value_empty() {
    let mut s = preset("paper").unwrap();
    s.runs = 2;
    s.duration_s = 5.0;
    s.trace_runs = 1;
    s.noise_cases.truncate(2);
    s.noise_cases[1].name = "white.x10".into();
    let c = Campaign::new(s).unwrap();
    let files = outputs(&c, &c.run_all(), true);
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert!(names.contains(&"runs.csv") && names.contains(&"summary.csv"));
    for (name, text) in &files {
        if !name.ends_with(".csv") {
            continue;
        }
        let width = text.lines().next().unwrap().split(',').count();
        let parsed = rows(text);
        assert!(!parsed.is_empty(), "{name}");
        for r in &parsed {
            assert_eq!(r.len(), width, "{name}: {r:?}");
            assert!(
                r.iter()
                    .all(|cell| !cell.contains("NaN") && !cell.contains("inf")),
                "{name}"
            );
        }
    }
    let runs = rows(&files[0].1);
    assert_eq!(runs.len(), 2 * 2 * 5);
    assert_eq!(&runs[10][1], "white.x10");
    // Runs of 5 s never settle the heading: no value, an empty cell.
    assert_eq!(&runs[10][16], "");
    let trace = files
        .iter()
        .find(|(n, _)| n.starts_with("traces/"))
        .unwrap();
    // The sensor outputs at t = 0 have no value.
    assert_eq!(&rows(&trace.1)[0][4], "");
}
