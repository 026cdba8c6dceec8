//! A study's cost against its points' runs: one campaign, and a 7-point sweep of the same
//! campaign (of the settling band: every point the same runs, so the ratio is the per-point
//! overhead alone), in memory on one thread, each summarised. `Throughput::Elements` = run-steps, so equal rates mean no per-point
//! overhead beyond the runs (issue 14's budget: the sweep ≤ 7.5 × one point).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gyroalign_align::{Campaign, Study, summarize};
use std::hint::black_box;

const BASE: &str = r#"
extends = "paper"
runs = 10
duration_s = 300.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.002 }
accel = { vrw_m_per_s_per_sqrt_h = 0.01 }
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.kalman]
"#;

fn study(c: &mut Criterion) {
    let sweep = format!(
        "{BASE}\n[study]\nkind = \"sweep\"\nparameters = {{ \"tolerance_arcmin\" = {{ lin = [2, 4, 7] }} }}\n"
    );
    let (base, _) = Study::parse(&sweep).unwrap();
    let study = Study::from_toml(&sweep).unwrap();
    let steps = Campaign::new(base.clone()).unwrap().jobs() * base.steps() as u64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.throughput(Throughput::Elements(steps));
    g.bench_function("one_point", |b| {
        b.iter(|| {
            let campaign = Campaign::new(base.clone()).unwrap();
            let recs = pool.install(|| campaign.run_all());
            black_box(summarize(&campaign, &recs))
        })
    });
    g.throughput(Throughput::Elements(7 * steps));
    g.bench_function("sweep_7_points", |b| {
        b.iter(|| {
            black_box(
                study
                    .run(&mut |_, _, c| Ok(pool.install(|| c.run_all())))
                    .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
