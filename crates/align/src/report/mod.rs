//! The report layer: from a campaign's complete records to what a user reads — the
//! [`summary`] statistics per noise case, algorithm and channel with their 95 %
//! [`intervals`], the [`tables`] shaped like
//! the paper's Tables 2–5 beside its values ([`paper`]), laid out by [`grid`], and the
//! result [`files`].
//!
//! It reads the Monte Carlo layer's records and campaign; nothing below imports it.

pub mod files;
pub mod grid;
pub mod intervals;
pub mod paper;
pub mod summary;
pub mod tables;
