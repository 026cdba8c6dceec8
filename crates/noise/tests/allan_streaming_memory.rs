//! Contract: `StreamingAllan`'s memory does not grow with the record: 20 million samples,
//! generated on the fly and never stored, leave a state of a few tens of kB, below the
//! bound `StreamingAllan::MAX_STATE_BYTES` that holds for any length, and the heap never
//! holds more than that while they stream through.

use gyroalign_noise::allan::StreamingAllan;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        // SAFETY: forwarded as is to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded as is to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

#[test]
fn twenty_million_samples_fit_in_a_bounded_state() {
    const N: u64 = 20_000_000;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    let mut s = StreamingAllan::new();
    let mut walk = 0.0;
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let mut at_1m = 0;
    for i in 0..N {
        // White rate noise plus a slow random walk, drawn sample by sample.
        let w: f64 = rng.sample(StandardNormal);
        let r: f64 = rng.sample(StandardNormal);
        walk += 1e-4 * r;
        s.push(w + walk);
        if i + 1 == 1 << 20 {
            at_1m = s.state_bytes();
        }
    }
    let state = s.state_bytes();
    // 20 M samples are 160 MB as f64; the state is 25 levels of 1.3 kB
    // (in a vector of capacity 32).
    assert!(state <= StreamingAllan::MAX_STATE_BYTES, "{state}");
    const { assert!(StreamingAllan::MAX_STATE_BYTES < 128 * 1024) };
    assert!(state < 64 * 1024, "{state} bytes");
    // From 2²⁰ to 2e7 samples (×19) the state may only grow by the levels' vector
    // doubling once (its capacity is 32 levels at both points, or 32 → 64 at most).
    assert!(state <= 2 * at_1m, "{at_1m} → {state}");
    // Nothing else was held while streaming: the heap grew by the state at most.
    let peak = PEAK.load(Ordering::Relaxed) - before;
    assert!(
        peak <= StreamingAllan::MAX_STATE_BYTES,
        "peak heap {peak} bytes"
    );
    // And the estimate is sound: at τ₀ the white part dominates (σ = 1).
    let d = s.deviation(100.0).unwrap();
    assert!((d.devs[0] - 1.0).abs() < 0.01, "{}", d.devs[0]);
    assert_eq!(d.ns[0] as u64, N - 1);
}
