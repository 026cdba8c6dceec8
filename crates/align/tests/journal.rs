//! Contract: a journal (a shard's bytes) reads back every record bit for bit, traces
//! included; every record line checks itself, so a cut, altered, glued or foreign line is
//! refused naming its line; the one merge rule takes a job held twice once if both records are the
//! same, refuses different ones, other scenarios and missing jobs, naming the part.

use gyroalign_align::montecarlo::journal::encode;
use gyroalign_align::{Campaign, Journal, RunRecord, Shard, merge, preset};

/// The paper preset cut to 2 runs of 2 s, run 0 of each group traced: 60 jobs.
fn campaign(seed: u64) -> Campaign {
    let mut s = preset("paper").unwrap();
    s.runs = 2;
    s.duration_s = 2.0;
    s.trace_runs = 1;
    s.seed = seed;
    Campaign::new(s).unwrap()
}

fn bits(recs: &[RunRecord]) -> Vec<String> {
    recs.iter().map(|r| format!("{r:?}")).collect()
}

#[test]
fn records_and_traces_read_back_bit_for_bit() {
    let c = campaign(1);
    let all = c.run_all();
    assert!(all.iter().filter(|r| r.trace.is_some()).count() == 30);
    let bytes = encode(&c, 0..c.jobs(), &all);
    let j = Journal::decode(&bytes).unwrap();
    j.check(&c).unwrap();
    assert_eq!(j.range, 0..c.jobs());
    assert_eq!(j.records.len(), all.len());
    // Debug prints every float (and NaN) of the records and traces.
    assert_eq!(bits(&j.records), bits(&all));
}

/// The journal `bytes` with record line `i` (0 = the header) replaced by `f` of it.
fn edit_line(bytes: &[u8], i: usize, f: impl Fn(&str) -> String) -> Vec<u8> {
    let text = String::from_utf8(bytes.to_vec()).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[i] = f(&lines[i]);
    (lines.join("\n") + "\n").into_bytes()
}

fn refusal(bytes: &[u8]) -> String {
    Journal::decode(bytes).unwrap_err().to_string()
}

#[test]
fn every_record_line_checks_itself() {
    let c = campaign(1);
    let bytes = encode(&c, 0..6, &c.run_jobs(0..6));
    assert!(Journal::decode(&bytes).is_ok());
    // A kill or a full disk cut the last line.
    let e = refusal(&bytes[..bytes.len() - 40]);
    assert!(e.contains("ends in a cut line"), "{e}");
    // A line cut and the next one glued onto it: the checksum no longer holds.
    let text = String::from_utf8(bytes.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let glued = format!("{}\n{}{}\n", lines[0], &lines[1][..100], lines[2]);
    let e = refusal(glued.as_bytes());
    assert!(e.starts_with("line 2: fails its checksum"), "{e}");
    // One digit of a metric changed, keeping valid JSON.
    let altered = edit_line(&bytes, 3, |l| {
        let i = l.find("\"final_error\":").unwrap() + 15;
        let d = if &l[i..=i] == "1" { "2" } else { "1" };
        format!("{}{d}{}", &l[..i], &l[i + 1..])
    });
    assert!(refusal(&altered).starts_with("line 4: fails its checksum"));
    // A record without its checksum (an older format, or hand-written).
    let bare = edit_line(&bytes, 2, |l| format!("{{{}", &l[20..]));
    let e = refusal(&bare);
    assert!(e.starts_with("line 3: has no checksum"), "{e}");
    // Garbage, a bad checksum's digits, non-UTF-8 bytes.
    for (line, why) in [
        ("{\"job\": 2, garbage", "has no checksum"),
        (
            "{\"crc32\":\"zzzzzzzz\",\"job\":2}",
            "has a malformed checksum",
        ),
        ("\u{fffd}\u{fffd}", "has no checksum"),
        ("{\"crc32\":\"12", "is too short"),
    ] {
        let e = refusal(&edit_line(&bytes, 1, |_| line.into()));
        assert!(e.starts_with(&format!("line 2: {why}")), "{line}: {e}");
    }
    let mut raw = bytes.clone();
    let at = raw.iter().position(|&b| b == b'\n').unwrap() + 30;
    raw[at] = 0xff;
    assert!(refusal(&raw).starts_with("line 2: fails its checksum"));
    assert!(refusal(b"\x78\x9c junk\n").contains("zlib"));
}

#[test]
fn the_merge_rule() {
    let c = campaign(1);
    let jobs = c.jobs();
    let part = |k: u64, n: u64| {
        let r = Shard::new(k, n).unwrap().range(jobs);
        let j = Journal::decode(&encode(&c, r.clone(), &c.run_jobs(r))).unwrap();
        (format!("part {k}/{n}"), j)
    };
    let whole = c.run_all();
    // Three shards, one of them twice and an overlapping one: the whole campaign.
    let parts = vec![part(3, 3), part(1, 3), part(2, 3), part(1, 3), part(2, 4)];
    assert_eq!(bits(&merge(&c, parts).unwrap()), bits(&whole));
    // A missing shard.
    let e = merge(&c, vec![part(1, 3), part(3, 3)])
        .unwrap_err()
        .to_string();
    let r = Shard::new(2, 3).unwrap().range(jobs);
    assert!(
        e.contains(&format!(
            "missing {}: jobs {}..{}",
            r.end - r.start,
            r.start,
            r.end
        )),
        "{e}"
    );
    // A part of another scenario.
    let other = campaign(2);
    let foreign = Journal::decode(&encode(&other, 0..3, &other.run_jobs(0..3))).unwrap();
    let e = merge(&c, vec![part(1, 1), ("stranger".into(), foreign)])
        .unwrap_err()
        .to_string();
    assert_eq!(e, "stranger is of another scenario");
    // Two different records of one job (an altered part).
    let (label, mut altered) = part(1, 2);
    altered.records[0].run = 1;
    let e = merge(&c, vec![part(1, 1), (label.clone(), altered.clone())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("that is not one of its jobs"), "{e}");
    altered.records[0] = whole[0].clone();
    altered.records[0].aligned_at = Some(1.0);
    let e = merge(&c, vec![part(1, 1), (label, altered)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("hold different records of job 0"), "{e}");
}
