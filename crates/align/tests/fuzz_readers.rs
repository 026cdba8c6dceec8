//! Contract: the readers of outside data — the journal/shard reader, the scenario parser
//! and validation (its algorithm entries and labels too), a study's `[study]` table, the
//! IMU-log reader — never
//! panic and never hang on any input; every error they return says what is wrong (a
//! non-empty message naming a field or a line).

use gyroalign_align::montecarlo::journal::encode;
use gyroalign_align::{
    AccelUnit, Campaign, GyroUnit, Journal, LogUnits, Scenario, Study, identify_log, preset,
};
use proptest::prelude::*;
use std::sync::OnceLock;

/// A small campaign and its journal, made once.
fn sample() -> &'static (Campaign, Vec<u8>) {
    static S: OnceLock<(Campaign, Vec<u8>)> = OnceLock::new();
    S.get_or_init(|| {
        let mut s = preset("paper").unwrap();
        s.runs = 1;
        s.duration_s = 1.0;
        s.trace_runs = 1;
        let c = Campaign::new(s).unwrap();
        let bytes = encode(&c, 0..c.jobs(), &c.run_all());
        (c, bytes)
    })
}

/// One `[[algorithms]]` entry as TOML: maybe a label (any string, a kind's name, a
/// repeated one, a number), zero to two algorithm tables (maybe with a bad key), maybe an
/// unknown key.
fn entry() -> impl Strategy<Value = String> {
    let label = prop_oneof![
        Just(None),
        "[a-zA-Z0-9_.-]{0,3}".prop_map(|l| Some(toml::Value::String(l).to_string())),
        any::<String>().prop_map(|l| Some(toml::Value::String(l).to_string())),
        proptest::sample::select(&["\"kalman\"", "\"Kalman\"", "\"a\"", "\"A\"", "7", "[]"][..])
            .prop_map(|l| Some(l.to_string())),
    ];
    let kinds = proptest::collection::vec(
        proptest::sample::select(
            &["two_stage", "optimization", "analytic", "kalman", "kalmann"][..],
        ),
        0..3,
    );
    let body = proptest::sample::select(
        &["", "two_position = true\n", "update_s = -1.0\n", "zz = 1\n"][..],
    );
    (label, kinds, body, any::<bool>()).prop_map(|(label, kinds, body, unknown)| {
        let mut e = String::from("[[algorithms]]\n");
        if let Some(l) = label {
            e.push_str(&format!("label = {l}\n"));
        }
        if unknown {
            e.push_str("lable = \"x\"\n");
        }
        for k in kinds {
            e.push_str(&format!("[algorithms.{k}]\n{body}"));
        }
        e
    })
}

/// A study's `requirement = { … }`, good or bad in each key.
fn study_requirement() -> impl Strategy<Value = String> {
    (
        proptest::sample::select(&["heading", "pitch", "yaw", "3"][..]),
        proptest::sample::select(&["share_within", "rms", "p95_abs", "settle_p95", "p99"][..]),
        proptest::sample::select(&["at_least", "at_most", "at_s", "both"][..]),
        -2.0f64..700.0,
    )
        .prop_map(|(ch, st, bound, v)| {
            let b = match bound {
                "both" => format!("at_least = {v}, at_most = {v}"),
                other => format!("{other} = {v}"),
            };
            format!("{{ channel = {ch:?}, statistic = {st:?}, {b} }}")
        })
}

/// A `[study]` table as TOML: a kind (maybe a bad one), then any of its keys with good or
/// bad values — paths good and bad, value lists, spacings, ranges, requirements.
fn study_table() -> impl Strategy<Value = String> {
    let path = proptest::sample::select(
        &[
            "\"plant.site.latitude_deg\"",
            "\"noise_cases.*.gyro.arw_deg_per_sqrt_h\"",
            "\"noise_cases.white.scale\"",
            "\"noise_cases.gyro.arw_deg_per_sqrt_h\"",
            "\"algorithms.kalman.update_s\"",
            "\"algorithms.*.label\"",
            "\"plant.gyro.bias_deg_per_h.*\"",
            "\"plant.gyro.noise.arw_deg_per_sqrt_h\"",
            "\"\"",
            "\"runs\"",
            "\"a..b\"",
            "\"plant.site.latitude_deg.x\"",
        ][..],
    );
    let values = prop_oneof![
        proptest::collection::vec(-100.0f64..100.0, 0..4).prop_map(|v| format!("{v:?}")),
        (-10.0f64..100.0, -10.0f64..100.0, -2i64..40)
            .prop_map(|(a, b, n)| format!("{{ log = [{a}, {b}, {n}] }}")),
        (-10.0f64..100.0, -10.0f64..100.0, -2i64..40)
            .prop_map(|(a, b, n)| format!("{{ lin = [{a}, {b}, {n}] }}")),
        Just("\"x\"".to_string()),
        Just("{ log = [1, 2] }".to_string()),
        Just("{ lin = [0, 1, 100000000] }".to_string()),
        Just("[nan]".to_string()),
    ];
    let requirement = study_requirement();
    (
        proptest::sample::select(&["sweep", "solve", "budget", "grid", ""][..]),
        proptest::collection::vec((path.clone(), values), 0..3),
        proptest::option::of(requirement),
        proptest::option::of(path),
        proptest::option::of((-10.0f64..10.0, -10.0f64..10.0)),
        proptest::option::of(proptest::sample::select(
            &["kalman", "two_stage", "nope"][..],
        )),
        proptest::option::of(proptest::sample::select(&["white", "none", "nope"][..])),
        any::<bool>(),
    )
        .prop_map(|(kind, params, req, parameter, range, alg, case, extra)| {
            let mut t = String::from("[study]\n");
            if !kind.is_empty() {
                t.push_str(&format!("kind = {kind:?}\n"));
            }
            if !params.is_empty() {
                let ps: Vec<String> = params.iter().map(|(p, v)| format!("{p} = {v}")).collect();
                t.push_str(&format!("parameters = {{ {} }}\n", ps.join(", ")));
            }
            if let Some(r) = req {
                t.push_str(&format!("requirement = {r}\n"));
            }
            if let Some(p) = parameter {
                t.push_str(&format!("parameter = {p}\n"));
            }
            if let Some((a, b)) = range {
                t.push_str(&format!("range = [{a}, {b}]\n"));
            }
            if let Some(a) = alg {
                t.push_str(&format!("algorithm = {a:?}\n"));
            }
            if let Some(c) = case {
                t.push_str(&format!("case = {c:?}\n"));
            }
            if extra {
                t.push_str("points = 3\n");
            }
            t
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn the_study_reader_survives_any_study_table(table in study_table()) {
        let text = format!("runs = 1\nduration_s = 1.0\n{table}");
        match Study::from_toml(&text) {
            // What is accepted writes back to itself.
            Ok(s) => prop_assert_eq!(&Study::from_toml(&s.to_toml()).unwrap(), &s),
            // The base is valid: the error is about the study, by its key or its point (or
            // by line: a key given twice).
            Err(e) => {
                let e = e.to_string();
                prop_assert!(
                    (e.starts_with("study") && e.contains(" = ")) || e.starts_with("line "),
                    "{text}: {e}"
                );
            }
        }
    }

    #[test]
    fn the_journal_reader_survives_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        if let Err(e) = Journal::decode(&bytes) {
            prop_assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn the_journal_reader_survives_any_edit_of_a_journal(
        at in 0usize..100_000, len in 0usize..64, with in proptest::collection::vec(any::<u8>(), 0..16),
    ) {
        let (c, good) = sample();
        let at = at % good.len();
        let end = (at + len).min(good.len());
        let mut bytes = good[..at].to_vec();
        bytes.extend(&with);
        bytes.extend(&good[end..]);
        // Never a different record trusted: what reads back and checks is the original.
        match Journal::decode(&bytes).and_then(|j| j.check(c).map(|()| j)) {
            Ok(j) => {
                let original = Journal::decode(good).unwrap();
                prop_assert_eq!(format!("{:?}", j.records), format!("{:?}", original.records));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn the_scenario_reader_survives_any_edit_of_the_preset(
        line in 0usize..1000, value in prop_oneof![
            Just("-1.0".to_string()), Just("1e308".to_string()), Just("nan".to_string()),
            Just("\"abc\"".to_string()), Just("[1, 2, 3, 4]".to_string()), Just("{}".to_string()),
            Just("0".to_string()), Just("inf".to_string()), any::<f64>().prop_map(|v| format!("{v:e}")),
        ],
    ) {
        let text = preset("paper").unwrap().to_toml();
        let lines: Vec<&str> = text.lines().collect();
        let i = line % lines.len();
        let edited: String = lines.iter().enumerate().map(|(k, l)| {
            match l.split_once(" = ") {
                Some((key, _)) if k == i => format!("{key} = {value}\n"),
                _ => format!("{l}\n"),
            }
        }).collect();
        match Scenario::from_toml(&edited).and_then(|s| {
            let mut s = s;
            s.runs = 1;
            s.duration_s = 1.0;
            Campaign::new(s)
        }) {
            Ok(_) => {}
            Err(e) => prop_assert!(e.to_string().contains(" = ") || e.to_string().contains("line "), "{e}"),
        }
    }

    #[test]
    fn the_scenario_reader_survives_any_algorithm_entries(
        entries in proptest::collection::vec(entry(), 0..5),
    ) {
        let mut text = String::from("runs = 1\nduration_s = 1.0\n");
        for e in &entries {
            text.push_str(e);
        }
        match Scenario::from_toml(&text).and_then(Campaign::new) {
            Ok(c) => {
                // What is accepted is well-formed, unique ignoring case, and writes back.
                let s = c.scenario();
                let labels: Vec<String> =
                    s.algorithms.iter().map(|a| a.label().to_ascii_lowercase()).collect();
                for (i, l) in labels.iter().enumerate() {
                    prop_assert!(!labels[..i].contains(l), "{text}");
                    prop_assert!(s.algorithms[i].check_label().is_ok(), "{text}");
                }
                prop_assert_eq!(&Scenario::from_toml(&s.to_toml()).unwrap(), s);
            }
            // Everything but the entries is valid: the error is about them, by path (or
            // by line: a table given twice).
            Err(e) => {
                let e = e.to_string();
                prop_assert!(e.contains("algorithms") || e.starts_with("line "), "{text}: {e}");
            }
        }
    }

    #[test]
    fn the_imu_log_reader_survives_any_lines(
        lines in proptest::collection::vec("[0-9eE.+-]{0,6}([,; \t][0-9eE.+,; -]{0,8}){0,8}", 0..120),
        rate in prop_oneof![Just(None), Just(Some(100.0)), Just(Some(-1.0)), Just(Some(f64::NAN))],
    ) {
        let text = lines.join("\n");
        let units = LogUnits { rate_hz: rate, gyro: GyroUnit::DegPerH, accel: AccelUnit::G, ..LogUnits::default() };
        if let Err(e) = identify_log(text.as_bytes(), &units) {
            prop_assert!(names_its_field(&e.to_string()), "{e}");
        }
    }

    #[test]
    fn the_imu_log_reader_survives_any_bytes(
        bytes in proptest::collection::vec(any::<u8>(), 0..2000),
        rate in prop_oneof![Just(None), Just(Some(100.0))],
    ) {
        let units = LogUnits { rate_hz: rate, ..LogUnits::default() };
        if let Err(e) = identify_log(&bytes[..], &units) {
            prop_assert!(names_its_field(&e.to_string()), "{e}");
        }
    }

    #[test]
    fn the_imu_log_reader_survives_any_edit_of_a_log(
        delimiter in proptest::sample::select(&[",", ";", "\t", "  ", ", "][..]),
        time in any::<bool>(),
        at in 0usize..100_000, len in 0usize..40,
        with in prop_oneof![
            proptest::collection::vec(any::<u8>(), 0..12),
            proptest::sample::select(&[
                ",", ",,,,,,", "\n", "\r\n", "\n\n#", "NaN", "inf", "-", "1e999", "\"", "\u{00b0}", "\u{fffd}", " ",
            ][..]).prop_map(|s| s.as_bytes().to_vec()),
        ],
        chunk in 1usize..64,
    ) {
        let good = imu_log(delimiter, time);
        let at = at % good.len();
        let end = (at + len).min(good.len());
        let mut bytes = good[..at].to_vec();
        bytes.extend(&with);
        bytes.extend(&good[end..]);
        let units = LogUnits { rate_hz: (!time).then_some(100.0), ..LogUnits::default() };
        let whole = identify_log(&bytes[..], &units);
        if let Err(e) = &whole {
            let e = e.to_string();
            prop_assert!(names_its_field(&e), "{e}");
            // A line named is one of the input's.
            if let Some(n) = e.strip_prefix("imu_log line ").and_then(|r| r.split(' ').next()) {
                let n: usize = n.parse().unwrap();
                prop_assert!(n >= 1 && n <= bytes.split(|&b| b == b'\n').count(), "{e}");
            }
        }
        // Read in small pieces (the line limit's bookkeeping across reads), the same outcome.
        let pieces = identify_log(Chunked(&bytes, chunk), &units);
        prop_assert_eq!(
            whole.map(|id| (id.samples, id.rate_hz)).map_err(|e| e.to_string()),
            pieces.map(|id| (id.samples, id.rate_hz)).map_err(|e| e.to_string())
        );
    }

    #[test]
    fn the_imu_log_reader_names_the_line_where_reading_failed(after in 0usize..20_000) {
        let good = imu_log(",", true);
        let e = identify_log(Failing(&good[..after.min(good.len())]), &LogUnits::default())
            .unwrap_err()
            .to_string();
        prop_assert!(e.starts_with("imu_log line ") && e.contains("must be readable"), "{e}");
    }
}

/// Whether an IMU-log error names what it is about: a line, column or the time column of
/// the log (`imu_log …`), or an option (`rate_hz`, `time_unit`, `gyro_unit`, `accel_unit`),
/// then ` = ` its value.
fn names_its_field(e: &str) -> bool {
    ["imu_log", "rate_hz", "time_unit", "gyro_unit", "accel_unit"]
        .iter()
        .any(|f| e.starts_with(f))
        && e.contains(" = ")
}

/// A good 100 Hz static log of 200 rows, with or without its time column, in SI units:
/// a header, a comment, noise-like values (a deterministic sequence) on gravity.
fn imu_log(delimiter: &str, time: bool) -> Vec<u8> {
    let mut s = String::from("# static\nheader line\n");
    for i in 0..200u64 {
        let v = |c: u64| ((i * 7919 + c * 104_729) % 1000) as f64 * 1e-6;
        let mut row: Vec<String> = (0..6)
            .map(|c| format!("{}", v(c) + if c == 5 { 9.81 } else { 0.0 }))
            .collect();
        if time {
            row.insert(0, format!("{}", i as f64 / 100.0));
        }
        s.push_str(&row.join(delimiter));
        s.push('\n');
    }
    s.into_bytes()
}

/// A reader that hands out at most `.1` bytes per read.
struct Chunked<'a>(&'a [u8], usize);

impl std::io::Read for Chunked<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.1.min(buf.len()).min(self.0.len());
        buf[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}

/// A reader that fails once its bytes are read.
struct Failing<'a>(&'a [u8]);

impl std::io::Read for Failing<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.0.is_empty() {
            return Err(std::io::Error::other("disk on fire"));
        }
        let n = buf.len().min(self.0.len());
        buf[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}
