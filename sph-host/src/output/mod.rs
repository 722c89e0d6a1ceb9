//! What a run writes and how: atomic files and the run folder's record ([`io`], [`folder`],
//! [`runlog`]), columns of numbers ([`column`](mod@column)), the summary ([`summary`]), snapshots
//! ([`snapshot`], [`vtk`]) and SVG pictures ([`plot`]).

pub mod column;
pub mod folder;
pub mod io;
pub mod plot;
pub mod runlog;
pub mod snapshot;
pub mod summary;
pub mod vtk;
