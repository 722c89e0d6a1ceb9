//! What a run measures while it steps: wave gauges ([`gauges`]), pressure probes ([`probes`])
//! and the dam-break front ([`dambreak`]).

pub mod dambreak;
pub mod gauges;
pub mod probes;
