//! Criterion benchmarks of gyroalign; the benchmarks are the `benches/*.rs` targets
//! (`cargo bench -p gyroalign-benches`). This library is empty: it exists only because a
//! Cargo package needs a target besides its benchmarks.
