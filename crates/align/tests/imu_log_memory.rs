//! Contract: `identify_log` reads a log as a stream, in memory independent of its length:
//! a 1 M-row CSV (~110 MB) generated on the fly through `Read`, never held, is identified
//! with a heap that never holds more than a fixed bound below 1 MB (six `StreamingAllan`
//! states, the read buffers, one record) — the same heap as a log a tenth as long.

mod imu_common;

use gyroalign_align::{AccelUnit, GyroUnit, LogUnits, TimeUnit, identify_log};
use gyroalign_noise::NoiseModel;
use gyroalign_noise::allan::StreamingAllan;
use gyroalign_platform::units::{DEG_PER_H_PER_SQRT_H, DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H};
use imu_common::SyntheticLog;
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Read;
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

/// Counts the bytes that pass.
struct Counted<R>(R, u64);

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.0.read(buf)?;
        self.1 += n as u64;
        Ok(n)
    }
}

/// Peak heap growth (bytes) while identifying a `rows`-row log, and the log's size.
fn peak_heap(rows: u64) -> (usize, u64) {
    let gyro = NoiseModel {
        random_walk: 0.01 * DEG_PER_SQRT_H,
        rate_random_walk: 0.5 * DEG_PER_H_PER_SQRT_H,
        ..NoiseModel::none()
    };
    let accel = NoiseModel::white(0.02 * M_PER_S_PER_SQRT_H);
    let units = LogUnits {
        rate_hz: None,
        time: TimeUnit::S,
        gyro: GyroUnit::DegPerH,
        accel: AccelUnit::MPerS2,
    };
    let mut log = Counted(SyntheticLog::new(&gyro, &accel, rows, 4), 0);
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let id = identify_log(&mut log, &units).unwrap();
    let peak = PEAK.load(Ordering::Relaxed) - before;
    assert_eq!(id.samples as u64, rows);
    let n = id.gyro_fit.coefficients[1];
    assert!((n.value() / 0.01 - 1.0).abs() < 0.05, "{n}");
    (peak, log.1)
}

#[test]
fn a_long_log_streams_through_a_bounded_heap() {
    // One test (one global counter): the short log first, then the long one.
    let (short, _) = peak_heap(100_000);
    let (long, bytes) = peak_heap(1_000_000);
    assert!(bytes > 100_000_000, "{bytes} bytes of CSV");
    // The bound, for any length: six estimators at their largest (64 levels, ~50 kB
    // each), the 64 kB line buffer, csv's 8 kB and one record, and 128 kB for the fits'
    // vectors and slack.
    let bound = 6 * StreamingAllan::MAX_STATE_BYTES + 64 * 1024 + 16 * 1024 + 128 * 1024;
    assert!(bound < 1024 * 1024, "{bound}");
    assert!(
        long <= bound,
        "peak heap {long} bytes for {bytes} bytes of CSV"
    );
    // Ten times the log, the same heap but for a few more levels (3.3 doublings).
    assert!(long <= short + 8 * 1024, "{short} → {long}");
    println!("peak heap {long} bytes for {bytes} bytes of CSV (bound {bound})");
}
