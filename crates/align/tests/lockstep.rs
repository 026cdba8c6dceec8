//! Contract: a campaign steps its runs four at a time in lockstep, and every record (metrics,
//! failure, alignment time, reported sigma, trace) is bit for bit the job run alone and the
//! campaign run one run at a time; the records are the same whatever the thread count and
//! wherever a range cuts a group.

use gyroalign_align::montecarlo::scenario;
use gyroalign_align::{Campaign, RunRecord};

/// Every record with its trace, to the bit.
fn bits(r: &RunRecord) -> String {
    let trace = r.trace.as_ref().map(|t| {
        t.rows()
            .iter()
            .map(|row| row.map(f64::to_bits))
            .collect::<Vec<_>>()
    });
    format!("{r:?} {trace:?}")
}

/// The paper's campaign (every noise case, the five algorithms of the default job) cut
/// to 13 runs of 150 s (the two-stage loops reach gyrocompassing at ~120 s): per case
/// three groups of four runs in lockstep — the first with the two traced runs, so
/// stepped lane by lane, the others with the two-stage runs in columns — and one run alone.
fn campaign() -> Campaign {
    let mut s = scenario::paper();
    s.runs = 13;
    s.duration_s = 150.0;
    s.trace_runs = 2;
    Campaign::new(s).unwrap()
}

#[test]
fn lockstep_records_are_the_jobs_alone_bit_for_bit() {
    let c = campaign();
    let all = c.run_all();
    assert_eq!(all.len() as u64, c.jobs());
    for (g, rec) in all.iter().enumerate() {
        assert_eq!(rec.job, g as u64);
        assert_eq!(bits(rec), bits(&c.run_job(g as u64)), "job {g}");
    }
    let one_by_one = campaign().with_lockstep(false).run_all();
    for (a, b) in all.iter().zip(&one_by_one) {
        assert_eq!(bits(a), bits(b), "job {}", a.job);
    }
    // The runs differ (each its own noise), so lanes did not share a stream.
    assert_ne!(all[5 * 13 + 5 * 4].metrics, all[5 * 13 + 5 * 5].metrics);
}

#[test]
fn thread_count_and_range_cuts_change_nothing() {
    let c = campaign();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| c.run_all());
    let two = pool(2).install(|| c.run_all());
    let cut: Vec<RunRecord> = [0..37u64, 37..222, 222..c.jobs()]
        .into_iter()
        .flat_map(|r| c.run_jobs(r))
        .collect();
    for ((a, b), d) in one.iter().zip(&two).zip(&cut) {
        assert_eq!(bits(a), bits(b), "job {}", a.job);
        assert_eq!(bits(a), bits(d), "job {}", a.job);
    }
}
