//! Contract: `montecarlo --imu-log` streams the log from its file and, unless `--quiet`,
//! prints each triad's five coefficients as `value ± σ unit` and one line per term it
//! dropped (within 2σ of zero); a log it cannot open is an error naming `--imu-log`, a bad
//! row one naming the file and the line.

mod imu_common;

use gyroalign_noise::NoiseModel;
use gyroalign_platform::units::{DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H};
use imu_common::SyntheticLog;
use std::process::{Command, Output};

fn mc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_montecarlo"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn the_coefficients_and_the_dropped_terms_are_printed() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("imu.csv");
    // 44 min of white noise: every term but N is within 2σ of zero (the pure-white
    // contract of imu_log_identify.rs; this seed keeps none of them).
    let gyro = NoiseModel::white(0.01 * DEG_PER_SQRT_H);
    let accel = NoiseModel::white(0.02 * M_PER_S_PER_SQRT_H);
    let mut log = SyntheticLog::new(&gyro, &accel, 1 << 18, 1);
    std::io::copy(&mut log, &mut std::fs::File::create(&path).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    let o = mc(&["--imu-log", p, "--gyro-unit", "deg/h", "--print-preset"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("262144 samples at 100 Hz identified (± 1σ):"),
        "{err}"
    );
    let triad = |name: &str| {
        err.lines()
            .find(|l| l.starts_with(&format!("  {name:<5} Q = ")))
            .unwrap_or_else(|| panic!("no {name} line: {err}"))
            .to_string()
    };
    let g = triad("gyro");
    for unit in ["arcsec, N", "°/√h, B", "°/h, K", "°/h/√h, R", "°/h²"] {
        assert!(g.contains(&format!(" {unit}")), "{g}");
    }
    assert_eq!(g.matches(" ± ").count(), 5, "{g}");
    let a = triad("accel");
    for unit in ["m/s, N", "m/s/√h, B", "µg, K", "µg/√h, R", "µg/h"] {
        assert!(a.contains(&format!(" {unit}")), "{a}");
    }
    for t in ["gyro", "accel"] {
        for s in ["B", "K", "R"] {
            let line = format!("montecarlo: dropped {t} {s} = ");
            let l = err.lines().find(|l| l.starts_with(&line));
            let l = l.unwrap_or_else(|| panic!("{t} {s} not dropped: {err}"));
            assert!(
                l.ends_with(" (within 2σ of zero)") && l.contains(" ± "),
                "{l}"
            );
        }
        assert!(!err.contains(&format!("dropped {t} N")), "{err}");
    }
    // --quiet: nothing.
    let o = mc(&[
        "--imu-log",
        p,
        "--gyro-unit",
        "deg/h",
        "--print-preset",
        "--quiet",
    ]);
    assert!(o.status.success() && o.stderr.is_empty(), "{o:?}");
    // The errors: a missing file names the option; a bad row the file and the line.
    let missing = d.path().join("missing.csv");
    let o = mc(&["--imu-log", missing.to_str().unwrap(), "--print-preset"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--imu-log = ") && err.contains("cannot open"),
        "{err}"
    );
    let bad = d.path().join("bad.csv");
    std::fs::write(&bad, "t,a\n0,1,2,3,4,5,6\n0.01,1,2,x,4,5,6\n").unwrap();
    let o = mc(&["--imu-log", bad.to_str().unwrap(), "--print-preset"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.csv: imu_log line 3 = x: must be a number (column 4 of 7)"),
        "{err}"
    );
}
