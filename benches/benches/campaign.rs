//! Monte Carlo throughput in simulated run-steps per second on one and on two threads
//! (`Throughput::Elements` = runs × steps): the ratio of the two is the parallel speed-up
//! (issue 17's target: ≥ 1.85 on two cores). `campaign_folder`: a smaller campaign in
//! memory and through a campaign folder (its SQLite database of runs, one transaction per
//! chunk), on one thread: the ratio is the database's cost (issue 13's budget: ≤ 5 %).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_align::montecarlo::scenario;
use gyroalign_align::{Campaign, CampaignFolder, Scenario};
use std::hint::black_box;

/// The paper's campaign cut to `runs` runs of 300 s per case and algorithm, without its
/// `none` case (computed once for all its runs, it would not be stepped run by run): with
/// a multiple of 4 runs, 5 × `runs` / 4 tasks, each a lockstep group of 4 runs of the 5
/// algorithms.
fn bench_scenario(runs: usize) -> Scenario {
    let mut s = scenario::paper();
    s.runs = runs;
    s.duration_s = 300.0;
    s.noise_cases.retain(|c| c.name != "none");
    s
}

fn throughput(c: &mut Criterion) {
    // 30 tasks (24 runs a case). The tasks are not of one size (26–38 ms on one thread
    // with 8 runs a case: the noise cases differ), so with the 10 tasks of 8 runs a case
    // the best split over two threads was ~1.9×, the bench measuring its own tail; with
    // 30 the tail is a task in fifteen. A campaign has hundreds (the full paper campaign
    // 1251, its `none` case one). A new campaign each iteration (one keeps what it has
    // computed).
    let s = bench_scenario(24);
    let steps = Campaign::new(s.clone()).unwrap().jobs() * s.steps() as u64;
    let mut g = c.benchmark_group("campaign");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(BenchmarkId::new("threads", threads), |b| {
            b.iter(|| {
                let campaign = Campaign::new(s.clone()).unwrap();
                pool.install(|| black_box(campaign.run_all()))
            })
        });
    }
    g.finish();
    // The folder's cost on the 8-run campaign (10 tasks), one thread.
    let s = bench_scenario(8);
    let steps = Campaign::new(s.clone()).unwrap().jobs() * s.steps() as u64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("campaign_folder");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    g.bench_function("in_memory", |b| {
        b.iter(|| {
            let campaign = Campaign::new(s.clone()).unwrap();
            pool.install(|| black_box(campaign.run_all()))
        })
    });
    g.bench_function("folder", |b| {
        b.iter(|| {
            let dir = tempfile::tempdir().unwrap();
            let campaign = Campaign::new(s.clone()).unwrap();
            let mut f = CampaignFolder::start(dir.path(), campaign, None).unwrap();
            pool.install(|| f.run(16, &|_| {}, &|| false)).unwrap();
            black_box(f.records().len())
        })
    });
    g.finish();
}

/// The lockstep engine against the runs one at a time, in one process on one thread: the
/// paper's two algorithms (two-stage, in columns; optimization, lane by lane) and the
/// default job's five, on the campaign of `throughput` (ratio = the engine's gain).
fn engine(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let s = bench_scenario(8);
    let mut paper = s.clone();
    paper.algorithms.truncate(2);
    for (name, s) in [("paper_algorithms", paper), ("default_algorithms", s)] {
        let steps = Campaign::new(s.clone()).unwrap().jobs() * s.steps() as u64;
        let mut g = c.benchmark_group(format!("campaign_engine/{name}"));
        g.throughput(Throughput::Elements(steps));
        g.sample_size(10);
        for lockstep in [false, true] {
            let id = if lockstep { "lockstep" } else { "one_by_one" };
            g.bench_function(id, |b| {
                b.iter(|| {
                    let campaign = Campaign::new(s.clone()).unwrap().with_lockstep(lockstep);
                    pool.install(|| black_box(campaign.run_all()))
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, throughput, engine);
criterion_main!(benches);
