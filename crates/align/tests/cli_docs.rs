//! Contract: `montecarlo completions SHELL` and `montecarlo man` are generated from the
//! command line's own definition: every option and subcommand `--help` lists is in them,
//! every shell clap_complete knows is served, and a bad shell or an unwritable `--dir`
//! exits 2 naming what is wrong.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_montecarlo");

fn mc(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(args: &[&str]) -> String {
    let o = mc(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("UTF-8 output")
}

/// The long options `--help` lists, read from `--help` itself, so a new option is checked
/// without editing this test.
fn long_options() -> Vec<String> {
    let help = stdout(&["--help"]);
    let opts: Vec<String> = help
        .split_whitespace()
        .filter_map(|w| w.strip_prefix("--"))
        .map(|w| w.trim_end_matches([',', '.', ')']).to_string())
        .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase() || c == '-'))
        .collect();
    assert!(opts.len() >= 15, "--help lists the options: {opts:?}");
    opts
}

#[test]
fn every_shell_completes_every_option_and_subcommand() {
    let opts = long_options();
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let script = stdout(&["completions", shell]);
        for word in opts
            .iter()
            .map(String::as_str)
            .chain(["study", "completions", "man"])
        {
            assert!(script.contains(word), "{shell} completion lacks {word}");
        }
    }
}

#[test]
fn the_manual_page_documents_every_option() {
    let page = stdout(&["man"]);
    assert!(page.contains(".TH montecarlo 1"), "a section-1 page");
    // roff escapes '-' as "\-".
    for o in long_options() {
        let roff = format!("\\-\\-{}", o.replace('-', "\\-"));
        assert!(page.contains(&roff), "the page lacks --{o}");
    }
    // NAME is one short line, not the whole description.
    let name = page
        .lines()
        .skip_while(|l| *l != ".SH NAME")
        .nth(1)
        .unwrap();
    assert!(name.len() < 120, "NAME line: {name}");
}

#[test]
fn man_dir_writes_a_page_per_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("man1");
    stdout(&["man", "--dir", out.to_str().unwrap()]);
    for page in [
        "montecarlo.1",
        "montecarlo-study.1",
        "montecarlo-completions.1",
    ] {
        let text = std::fs::read_to_string(out.join(page)).unwrap();
        assert!(text.starts_with(".ie"), "{page} is roff");
    }
}

#[test]
fn bad_shell_and_unwritable_dir_exit_2_naming_them() {
    let o = mc(&["completions", "tcsh"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("tcsh") && err.contains("bash, elvish, fish, powershell, zsh"),
        "{err}"
    );

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").unwrap();
    let bad = file.join("man1");
    let o = mc(&["man", "--dir", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("--dir") && err.contains("a-file"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}
