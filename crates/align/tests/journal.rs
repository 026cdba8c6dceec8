//! Contract: a journal (a campaign folder's, or a shard's bytes) reads back every record
//! bit for bit, traces included; a cut last line is dropped when resuming and refused
//! when merging; the one merge rule takes a job held twice once if both records are the
//! same, refuses different ones, other scenarios and missing jobs, naming the part.

use gyroalign_align::montecarlo::journal::encode;
use gyroalign_align::{Campaign, Journal, RunRecord, Shard, merge, preset};

/// The paper preset cut to 2 runs of 2 s, run 0 of each group traced: 48 jobs.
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
    assert!(all.iter().filter(|r| r.trace.is_some()).count() == 24);
    let bytes = encode(&c, 0..c.jobs(), &all);
    let j = Journal::decode(&bytes, false).unwrap();
    j.check(&c).unwrap();
    assert_eq!(j.range, 0..c.jobs());
    assert_eq!(j.records.len(), all.len());
    // Debug prints every float (and NaN) of the records and traces.
    assert_eq!(bits(&j.records), bits(&all));
    assert_eq!(j.complete_len, bytes.len());
}

#[test]
fn a_cut_last_line_is_dropped_on_resume_and_refused_in_a_merge() {
    let c = campaign(1);
    let all = c.run_jobs(0..6);
    let bytes = encode(&c, 0..6, &all);
    let cut = &bytes[..bytes.len() - 40];
    let j = Journal::decode(cut, true).unwrap();
    assert_eq!((j.records.len(), j.dropped), (5, 1));
    assert!(j.complete_len < cut.len() && cut[j.complete_len - 1] == b'\n');
    let e = Journal::decode(cut, false).unwrap_err().to_string();
    assert!(e.contains("ends in a cut line"), "{e}");
    // A corrupt line in the middle: dropped (and its job redone) when resuming, an error
    // naming its line when merging.
    let text = String::from_utf8(bytes.clone()).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"job\": 2, garbage";
    let bad = lines.join("\n") + "\n";
    let j = Journal::decode(bad.as_bytes(), true).unwrap();
    assert_eq!((j.records.len(), j.dropped), (5, 1));
    let e = Journal::decode(bad.as_bytes(), false)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("line 4: not a run record"), "{e}");
    let e = Journal::decode(b"\x78\x9c junk\n", false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("zlib"), "{e}");
}

#[test]
fn the_merge_rule() {
    let c = campaign(1);
    let jobs = c.jobs();
    let part = |k: u64, n: u64| {
        let r = Shard::new(k, n).unwrap().range(jobs);
        let j = Journal::decode(&encode(&c, r.clone(), &c.run_jobs(r)), false).unwrap();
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
    let foreign = Journal::decode(&encode(&other, 0..3, &other.run_jobs(0..3)), false).unwrap();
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
