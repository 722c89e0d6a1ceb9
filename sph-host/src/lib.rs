//! # sph-host
//!
//! The `sph` command's library: case files ([`case`]), the run driver ([`run`]), the parallel
//! executor ([`exec`]), figures of merit ([`metrics`]) and output ([`io`]).

#![deny(missing_docs)]

pub mod case;
pub mod catalog;
pub mod checkpoint;
pub mod column;
pub mod compare;
pub mod dambreak;
pub mod exec;
pub mod folder;
pub mod gauges;
pub mod initial;
pub mod io;
pub mod lattice;
pub mod limits;
pub mod metrics;
pub mod origin;
pub mod pareto;
pub mod plot;
pub mod probes;
pub mod progress;
pub mod resolved;
pub mod run;
pub mod runlog;
pub mod schema;
pub mod snapshot;
pub mod summary;
pub mod sweep;
pub mod vtk;
