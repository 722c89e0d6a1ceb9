//! Particle snapshots: the CSV of the fluid, the VTK XML files of the fluid and the boundary
//! points ([`crate::output::vtk`]), and the run's index of snapshots (`snapshot_times.csv`, with the
//! time and step of each) with its ParaView collection (`snapshots.pvd`).
//!
//! Every file is written atomically ([`crate::output::io::write_atomic_with`]) and streams to disk:
//! each value is read from the kernel's arrays through the particle order, with no copy of a
//! field (the text of a 250,000-particle snapshot is tens of MB).

use crate::error::RunError;
use crate::output::io::{write_atomic, write_atomic_with};
use crate::output::vtk::{self, CollectionEntry, IdField, PointField, VectorField};
use sph_kernel::{Real, Simulation};
use sph_plot::column::{Column, Indexed};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// The index of the run's snapshots: `stem,t,step`.
pub const INDEX: &str = "snapshot_times.csv";
/// The ParaView collection of the run's snapshots.
pub const COLLECTION: &str = "snapshots.pvd";
/// The header of a snapshot CSV.
pub const CSV_HEADER: [&str; 7] = ["id", "x", "y", "vx", "vy", "rho", "p"];

/// An output error naming the file.
fn io_err(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::io(path, "", e)
}

/// Starts the index of a run in `out`: a fresh run (not resumed from a checkpoint) removes the
/// index and collection an earlier run may have left, so that they list only its snapshots.
pub fn start(out: &Path, resumed: bool) {
    if !resumed {
        let _ = std::fs::remove_file(out.join(INDEX));
        let _ = std::fs::remove_file(out.join(COLLECTION));
    }
}

/// Writes `STEM.csv`: the header `id,x,y,vx,vy,rho,p`, then one row per fluid particle in
/// order of particle number (shortest decimals that read back to the same value). `order[i]`
/// is the storage slot of particle `i`.
pub fn write_csv<R: Real>(
    sim: &Simulation<'_, R>,
    order: &[u32],
    out: &Path,
    stem: &str,
) -> Result<(), RunError> {
    let f = sim.fluid();
    let eos = sim.scene().eos;
    let path = out.join(format!("{stem}.csv"));
    write_atomic_with(&path, |w| {
        let mut c = csv::Writer::from_writer(w);
        c.write_record(CSV_HEADER)?;
        // Each value as the shortest decimal that reads back to it, in exponent form when
        // that is shorter (`7.4712e-16`, not sixteen zeros).
        let mut row: [String; 7] = Default::default();
        for (i, &s) in order.iter().enumerate() {
            let s = s as usize;
            let vals = [
                f.x[s],
                f.y[s],
                f.vx[s],
                f.vy[s],
                f.rho[s],
                eos.pressure(f.rho[s]),
            ];
            row[0].clear();
            let _ = write!(row[0], "{i}");
            for (cell, v) in row[1..].iter_mut().zip(vals) {
                cell.clear();
                let _ = write!(cell, "{:?}", v.to_f64());
            }
            c.write_record(&row)?;
        }
        c.flush()?;
        Ok(())
    })
    .map_err(io_err(&path))
}

/// Writes `STEM_fluid.vtp` (the fluid in order of particle number: `id`, `pressure` \[Pa\],
/// `density` \[kg/m^3\], `velocity` \[m/s\]) and `STEM_boundary.vtp` (the ghost and dummy points
/// of the last step: `id` is the fluid particle a ghost mirrors, -1 for a dummy), then adds the
/// snapshot to the run's index and collection.
pub fn write_vtp<R: Real>(
    sim: &Simulation<'_, R>,
    order: &[u32],
    out: &Path,
    stem: &str,
) -> Result<(), RunError> {
    let f = sim.fluid();
    let b = sim.boundary();
    let eos = sim.scene().eos;
    let (t, step) = (sim.time().to_f64(), sim.steps());
    let n = order.len();
    let by_id = |a| by_id(order, a);
    let (x, y, vx, vy, rho) = (
        by_id(f.x),
        by_id(f.y),
        by_id(f.vx),
        by_id(f.vy),
        by_id(f.rho),
    );
    let p = Indexed(n, |i: usize| {
        eos.pressure(f.rho[order[i] as usize]).to_f64()
    });
    let id = |i: usize| i as i32;
    let fields = Points {
        x: &x,
        y: &y,
        id: &id,
        p: &p,
        rho: &rho,
        vx: &vx,
        vy: &vy,
    };
    points_file(&out.join(format!("{stem}_fluid.vtp")), t, step, &fields)?;

    let col = plain;
    let (x, y, vx, vy, rho, p) = (
        col(b.x),
        col(b.y),
        col(b.vx),
        col(b.vy),
        col(b.rho),
        col(b.p),
    );
    let source = |i: usize| match b.id[i] {
        u32::MAX => -1,
        s => s as i32,
    };
    let fields = Points {
        x: &x,
        y: &y,
        id: &source,
        p: &p,
        rho: &rho,
        vx: &vx,
        vy: &vy,
    };
    points_file(&out.join(format!("{stem}_boundary.vtp")), t, step, &fields)?;
    record(out, stem, t, step)
}

/// The columns of one `.vtp` point set.
struct Points<'a> {
    x: &'a dyn Column,
    y: &'a dyn Column,
    id: &'a dyn Fn(usize) -> i32,
    p: &'a dyn Column,
    rho: &'a dyn Column,
    vx: &'a dyn Column,
    vy: &'a dyn Column,
}

/// Writes one point set as a `.vtp` file at `path`: `id`, `pressure` \[Pa\], `density`
/// \[kg/m^3\], `velocity` \[m/s\].
fn points_file(path: &Path, t: f64, step: u64, f: &Points<'_>) -> Result<(), RunError> {
    write_atomic_with(path, |w| {
        vtk::polydata(
            w,
            t,
            step,
            f.x,
            f.y,
            &[IdField {
                name: "id",
                values: f.id,
            }],
            &[
                PointField {
                    name: "pressure",
                    values: f.p,
                },
                PointField {
                    name: "density",
                    values: f.rho,
                },
            ],
            &[VectorField {
                name: "velocity",
                x: f.vx,
                y: f.vy,
            }],
        )
    })
    .map_err(io_err(path))
}

/// The values of `a` by particle number (`order[i]` is the slot of particle `i`).
fn by_id<'a, R: Real>(order: &'a [u32], a: &'a [R]) -> impl Column + 'a {
    Indexed(order.len(), move |i: usize| a[order[i] as usize].to_f64())
}

/// The values of `a` in its own order.
fn plain<R: Real>(a: &[R]) -> impl Column + '_ {
    Indexed(a.len(), move |i: usize| a[i].to_f64())
}

/// One row of `snapshot_times.csv`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IndexRow {
    /// File stem: `STEM.csv`, `STEM_fluid.vtp`, `STEM_boundary.vtp`.
    pub stem: String,
    /// Simulated time of the state \[s\].
    pub t: f64,
    /// Steps taken to reach it.
    pub step: u64,
}

/// Reads `snapshot_times.csv` in `out` (empty if there is none or it cannot be read).
pub fn read_index(out: &Path) -> Vec<IndexRow> {
    let Ok(mut r) = csv::Reader::from_path(out.join(INDEX)) else {
        return Vec::new();
    };
    r.deserialize().map_while(Result::ok).collect()
}

/// Adds a snapshot to the index and rewrites the collection. Rows of the same stem, or at the
/// same or a later time (left by a run that went further before it was resumed from an
/// earlier checkpoint), are replaced.
fn record(out: &Path, stem: &str, t: f64, step: u64) -> Result<(), RunError> {
    let mut rows: Vec<IndexRow> = read_index(out)
        .into_iter()
        .filter(|r| r.stem != stem && r.t < t)
        .collect();
    rows.push(IndexRow {
        stem: stem.to_string(),
        t,
        step,
    });
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        w.serialize(r).map_err(|e| RunError::Io(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| RunError::Io(e.to_string()))?;
    let path = out.join(INDEX);
    write_atomic(&path, &bytes).map_err(io_err(&path))?;
    let entries: Vec<CollectionEntry> = rows
        .iter()
        .map(|r| CollectionEntry {
            t: r.t,
            files: vec![
                format!("{}_fluid.vtp", r.stem),
                format!("{}_boundary.vtp", r.stem),
            ],
        })
        .collect();
    let path = out.join(COLLECTION);
    write_atomic_with(&path, |w: &mut dyn Write| vtk::collection(w, &entries))
        .map_err(io_err(&path))
}
