//! What a run writes and how: atomic files and the run folder's record ([`io`], [`folder`],
//! [`runlog`]), the summary ([`summary`]) and snapshots ([`snapshot`], [`vtk`]). The SVG
//! pictures and the columns of numbers they and the snapshots read are the `sph-plot` crate
//! ([`sph_plot`]).

pub mod folder;
pub mod io;
pub mod runlog;
pub mod snapshot;
pub mod summary;
pub mod vtk;
