//! Numbers computed from runs and their limits: figures of merit ([`metrics`]), the lattice's
//! modes ([`lattice`]), comparisons of runs ([`compare`]), accuracy against cost ([`pareto`])
//! and the machine's limits ([`limits`]).

pub mod compare;
pub mod lattice;
pub mod limits;
pub mod metrics;
pub mod pareto;
