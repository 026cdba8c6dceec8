//! Cross-crate integration tests of gyroalign (`cargo test -p gyroalign-tests`): the
//! targets under `tests/tests/` exercise the chain across the crates — noise terms of
//! `gyroalign_noise` inside the sensors of `gyroalign_platform`'s plant, read back by the
//! Allan deviation and identification that `gyroalign_align`'s IMU-log path uses. The
//! library itself is empty.
