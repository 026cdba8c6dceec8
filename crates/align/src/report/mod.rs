//! The report layer: from a campaign's complete records to what a user reads — the
//! [`summary`] statistics per noise case, algorithm and channel, the paper's Tables 2–5
//! beside ours ([`paper`] holds the published values), and the CSV/JSON files.
//!
//! It reads the Monte Carlo layer's records and scenario; nothing below imports it.

pub mod paper;
pub mod summary;
