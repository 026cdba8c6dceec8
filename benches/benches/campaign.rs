//! Monte Carlo throughput in simulated run-steps per second on one and on two threads
//! (`Throughput::Elements` = runs × steps): the ratio of the two is the parallel speed-up
//! (target ≥ 1.8 on two cores).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_align::campaign::Campaign;
use gyroalign_align::scenario;
use std::hint::black_box;

fn throughput(c: &mut Criterion) {
    // The paper's campaign cut to 2 runs per group of 300 s: 6 × 4 × 2 = 48 runs.
    let mut s = scenario::paper();
    s.runs = 2;
    s.duration_s = 300.0;
    let campaign = Campaign::new(s).unwrap();
    let steps = campaign.jobs() * campaign.scenario().steps() as u64;
    let mut g = c.benchmark_group("campaign");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(BenchmarkId::new("threads", threads), |b| {
            b.iter(|| pool.install(|| black_box(campaign.run_all())))
        });
    }
    g.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
