//! Contract: the readers of outside data — the journal/shard reader, the scenario parser
//! and validation, the IMU-log reader — never panic and never hang on any input; every
//! error they return says what is wrong (a non-empty message naming a field or a line).

use gyroalign_align::montecarlo::journal::encode;
use gyroalign_align::{
    AccelUnit, Campaign, GyroUnit, Journal, LogUnits, Scenario, identify_log, preset,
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn the_journal_reader_survives_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        for tolerant in [false, true] {
            if let Err(e) = Journal::decode(&bytes, tolerant) {
                prop_assert!(!e.to_string().is_empty());
            }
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
        for tolerant in [false, true] {
            match Journal::decode(&bytes, tolerant) {
                Ok(j) => {
                    if let Err(e) = j.check(c) {
                        prop_assert!(!e.to_string().is_empty());
                    }
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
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
    fn the_imu_log_reader_survives_any_lines(
        lines in proptest::collection::vec("[0-9eE.+-]{0,6}([,; \t][0-9eE.+,; -]{0,8}){0,8}", 0..120),
        rate in prop_oneof![Just(None), Just(Some(100.0)), Just(Some(-1.0)), Just(Some(f64::NAN))],
    ) {
        let text = lines.join("\n");
        let units = LogUnits { rate_hz: rate, gyro: GyroUnit::DegPerH, accel: AccelUnit::G, ..LogUnits::default() };
        if let Err(e) = identify_log(&text, &units) {
            prop_assert!(e.to_string().contains(" = "), "{e}");
        }
    }
}
