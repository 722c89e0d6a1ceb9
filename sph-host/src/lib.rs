//! # sph-host
//!
//! The `sph` command's library, in layers; a module imports only from the layers below it
//! (ARCHITECTURE.md):
//!
//! - [`cli`]: the command line, its subcommands (`main.rs` parses and dispatches);
//! - [`sweep`]: grids of runs, their shards and merge;
//! - [`run`]: the run driver, checkpoints, progress, the parallel executor;
//! - [`instruments`] (gauges, probes, the dam-break front) and [`analysis`] (figures of
//!   merit, comparisons, limits);
//! - [`case`]: case files, their overrides, the initial state, the resolved case;
//! - [`output`]: files written atomically, snapshots (the pictures are the `sph-plot` crate);
//! - [`error`]: bad input and how a run ended badly; [`series`]: interpolation of time series.

#![deny(missing_docs)]

pub mod analysis;
pub mod case;
pub mod cli;
pub mod error;
pub mod instruments;
pub mod output;
pub mod run;
pub mod series;
pub mod sweep;
