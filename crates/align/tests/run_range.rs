//! Contract: `Campaign::run_range` hands its sink the records in job order, in batches of
//! whole runs of at least `chunk` jobs, while the workers go on with the next tasks; a stop
//! or a sink's error starts no new task, and what the sink received is then every job of
//! a prefix of the order, bit for bit what the campaign gives whole.

use gyroalign_align::montecarlo::scenario;
use gyroalign_align::{AlignError, Campaign, Result, RunRecord};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The default job's five algorithms on every paper case, 16 runs of 20 s: per noisy case
/// four lockstep groups, and the `none` case's 16 runs alone (computed once): 36 tasks.
fn campaign() -> Campaign {
    let mut s = scenario::paper();
    s.runs = 16;
    s.duration_s = 20.0;
    Campaign::new(s).unwrap()
}

const ALGORITHMS: u64 = 5;
const JOBS: u64 = 6 * 16 * ALGORITHMS;
/// Jobs of a lockstep group: the most a task computes.
const GROUP_JOBS: u64 = 4 * ALGORITHMS;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn bits(records: &[RunRecord]) -> Vec<String> {
    records.iter().map(|r| format!("{r:?}")).collect()
}

/// `run_range` of every job on two workers, a batch a task at least (chunk 1), no stop:
/// its outcome and the jobs the workers finished, which `sink` sees counted as they go.
fn counted(
    c: &Campaign,
    mut sink: impl FnMut(Vec<RunRecord>, &AtomicU64) -> Result<()> + Send,
) -> (Result<()>, u64) {
    let finished = AtomicU64::new(0);
    let never = AtomicBool::new(false);
    let outcome = pool(2).install(|| {
        c.run_range(
            0..JOBS,
            &[],
            1,
            &never,
            &|n| {
                finished.fetch_add(n, Ordering::Relaxed);
            },
            &mut |batch| sink(batch, &finished),
        )
    });
    (outcome, finished.into_inner())
}

#[test]
fn batches_are_whole_runs_in_job_order_of_at_least_chunk_jobs() {
    let c = campaign();
    let whole = c.run_all();
    // Jobs already done (a resumed folder): a run cut in two, and a whole group.
    let done: Vec<u64> = (12..14).chain(100..120).collect();
    for chunk in [1, 7, 64] {
        let mut batches: Vec<Vec<RunRecord>> = Vec::new();
        let never = AtomicBool::new(false);
        pool(2)
            .install(|| {
                c.run_range(0..JOBS, &done, chunk, &never, &|_| {}, &mut |b| {
                    batches.push(b);
                    Ok(())
                })
            })
            .unwrap();
        let got: Vec<RunRecord> = batches.concat();
        let want: Vec<RunRecord> = whole
            .iter()
            .filter(|r| done.binary_search(&r.job).is_err())
            .cloned()
            .collect();
        assert_eq!(bits(&got), bits(&want), "chunk {chunk}");
        // A batch ends once it holds ceil(chunk / 5) runs, adding a task (≤ 4 runs) at a
        // time; it starts and ends on a run's boundary (but where `done` cut a run).
        let runs = (chunk as u64).div_ceil(ALGORITHMS);
        let (last, full) = batches.split_last().unwrap();
        for b in full {
            let firsts: std::collections::BTreeSet<u64> =
                b.iter().map(|r| r.job / ALGORITHMS).collect();
            assert!(
                firsts.len() as u64 >= runs,
                "chunk {chunk}: {} runs",
                firsts.len()
            );
            assert!(
                firsts.len() as u64 <= runs + 3,
                "chunk {chunk}: {} runs",
                firsts.len()
            );
        }
        assert!(!last.is_empty());
        assert!(
            batches.windows(2).all(|w| {
                let (end, start) = (w[0].last().unwrap().job, w[1][0].job);
                end / ALGORITHMS != start / ALGORITHMS
            }),
            "chunk {chunk}: a run split between two batches"
        );
    }
}

#[test]
fn the_workers_go_on_while_the_sink_works() {
    // The sink's first call waits until the workers have finished five tasks beyond its
    // batch (five runs of the `none` case, first in the order): more than the two workers
    // can have in hand when it starts, fewer than they can finish meanwhile (one in hand
    // and two queued for the sink each). Were a batch a barrier, they would never get there.
    let (mut first, mut seen) = (true, 0);
    let (outcome, finished) = counted(&campaign(), |batch, finished| {
        if std::mem::take(&mut first) {
            let goal = batch.len() as u64 + 5 * ALGORITHMS;
            let deadline = Instant::now() + Duration::from_secs(120);
            while finished.load(Ordering::Relaxed) < goal {
                assert!(Instant::now() < deadline, "the workers waited for the sink");
                std::thread::sleep(Duration::from_millis(1));
            }
            seen = goal;
        }
        Ok(())
    });
    outcome.unwrap();
    assert_eq!(seen, 6 * ALGORITHMS);
    assert_eq!(finished, JOBS);
}

#[test]
fn a_stop_starts_no_new_task_and_the_sink_gets_a_prefix() {
    let c = campaign();
    let whole = c.run_all();
    let stop = AtomicBool::new(false);
    let mut got = Vec::new();
    let workers = 2;
    pool(workers)
        .install(|| {
            c.run_range(
                0..JOBS,
                &[],
                usize::MAX,
                &stop,
                &|_| stop.store(true, Ordering::Relaxed),
                &mut |b| {
                    got.extend(b);
                    Ok(())
                },
            )
        })
        .unwrap();
    // The first task to finish stops the others: at most one task a worker ran.
    assert!(!got.is_empty() && got.len() as u64 <= workers as u64 * GROUP_JOBS);
    assert_eq!(bits(&got), bits(&whole[..got.len()]));
}

#[test]
fn a_sink_error_stops_the_work_and_is_returned() {
    let (mut calls, mut at_failure) = (0, 0);
    let (outcome, ran) = counted(&campaign(), |_, finished| {
        calls += 1;
        at_failure = finished.load(Ordering::Relaxed);
        Err(AlignError::Folder("the disk is full".into()))
    });
    let e = outcome.unwrap_err();
    assert!(e.to_string().contains("the disk is full"), "{e}");
    assert_eq!(calls, 1);
    // After the failure the two workers finish at most what the channel to the sink holds
    // (two tasks a worker) and the task in each one's hands: three tasks a worker.
    assert!(
        ran <= at_failure + 3 * 2 * GROUP_JOBS,
        "{ran} jobs ran, {at_failure} before"
    );
    assert!(ran < JOBS);
}
