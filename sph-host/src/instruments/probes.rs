//! Pressure probes and wall forces of a run (`[probes]` in a case, docs/reference/cases.md): sampling
//! every `probes.interval`, `probes.csv`, `forces.csv` and their pictures (docs/reference/outputs.md).
//!
//! The readings come from the kernel ([`sph_kernel::probe`]): the hydrostatically corrected
//! Shepard interpolation of the fluid's pressure at a point, and its integral along a wall
//! (docs/reference/physics.md, pressure probes and wall forces, says why the fluid's pressure and not the
//! boundary points').
//!
//! Walls (their names are the columns of `forces.csv`), each a straight segment at the time of
//! the sample, forces per unit width \[N/m\] pushing into the solid:
//! - `left_wall`, `right_wall`: x = 0 and x = length, from the bed to the tank's top;
//! - `bed`: y = 0 from wall to wall, less the plate's span and the ramp's;
//! - `plate_top` (a scene with a plate): the plate's top over its span, at its current height
//!   (while the plate is at rest at the bed it is the part of the bed above it);
//! - `plate_face_right` (and `plate_face_left` when the plate does not touch the left wall):
//!   its vertical faces between the bed and its top, zero while the top is at the bed;
//! - `ramp_slope` (a scene with a ramp): the slope from the ramp's top to the bed.

use crate::case::ProbeSpec;
use crate::output::io::write_atomic;
use sph_kernel::{Real, Simulation};
use sph_plot::{panels_svg, Panel, Series};
use std::path::Path;

/// A named straight wall segment: `(name, start, end)`, points (x, y) in metres.
pub type Segment = (&'static str, (f64, f64), (f64, f64));

/// The wall segments of a scene at one instant.
pub fn wall_segments<R: Real>(sim: &Simulation<'_, R>) -> Vec<Segment> {
    let s = sim.scene();
    let (l, top_tank) = (s.length.to_f64(), s.height.to_f64());
    let mut walls = vec![
        ("left_wall", (0.0, 0.0), (0.0, top_tank)),
        ("right_wall", (l, 0.0), (l, top_tank)),
    ];
    // The bed: the gaps between the plate's and the ramp's spans.
    let mut cut: Vec<(f64, f64)> = Vec::new();
    // The plate where it is now (from its table, or where an embedding program drove it).
    let plate = s
        .plate
        .as_ref()
        .zip(sim.plate_state())
        .map(|(p, state)| (p.x0.to_f64(), p.x1.to_f64(), state.top.to_f64()));
    if let Some((x0, x1, _)) = plate {
        cut.push((x0, x1));
    }
    let ramp = s
        .ramp
        .map(|r| (r.x0.to_f64(), r.height.to_f64(), (r.x0 + r.length).to_f64()));
    if let Some((x0, _, x_end)) = ramp {
        cut.push((x0, x_end));
    }
    cut.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut bed: Vec<(f64, f64)> = Vec::new();
    let mut x = 0.0;
    for (a, b) in cut {
        if a > x {
            bed.push((x, a));
        }
        x = x.max(b);
    }
    if x < l {
        bed.push((x, l));
    }
    // One `bed` column: its pieces are summed (see `sample`).
    for (a, b) in bed {
        walls.push(("bed", (a, 0.0), (b, 0.0)));
    }
    if let Some((x0, x1, top)) = plate {
        walls.push(("plate_top", (x0, top), (x1, top)));
        walls.push(("plate_face_right", (x1, 0.0), (x1, top)));
        if x0 > 0.0 {
            walls.push(("plate_face_left", (x0, 0.0), (x0, top)));
        }
    }
    if let Some((x0, height, x_end)) = ramp {
        walls.push(("ramp_slope", (x0, height), (x_end, 0.0)));
    }
    walls
}

/// The column names of `forces.csv` for a scene, in order (segments of one name summed).
pub fn force_names<R: Real>(sim: &Simulation<'_, R>) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for (n, _, _) in wall_segments(sim) {
        if !names.contains(&n) {
            names.push(n);
        }
    }
    names
}

/// The probe and force records of a run (saved in checkpoints).
#[derive(Debug, Clone)]
pub struct ProbeRecord {
    /// What is probed.
    pub spec: ProbeSpec,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// Pressure \[Pa\] of each probe at each sample time.
    pub p: Vec<Vec<f64>>,
    /// Force per unit width \[N/m\] on each named wall at each sample time.
    pub force: Vec<Vec<f64>>,
    /// The wall names ([`force_names`]), empty without forces.
    pub walls: Vec<&'static str>,
}

impl ProbeRecord {
    /// An empty record for a scene.
    pub fn new<R: Real>(spec: ProbeSpec, sim: &Simulation<'_, R>) -> Self {
        let walls = if spec.forces {
            force_names(sim)
        } else {
            Vec::new()
        };
        ProbeRecord {
            p: vec![Vec::new(); spec.points.len()],
            force: vec![Vec::new(); walls.len()],
            walls,
            spec,
            t: Vec::new(),
        }
    }

    /// The number of values recorded per sample time.
    pub fn channels(&self) -> usize {
        self.p.len() + self.force.len()
    }

    /// The values of sample `k`: the probes, then the forces.
    pub fn row(&self, k: usize) -> Vec<f64> {
        self.p.iter().chain(&self.force).map(|s| s[k]).collect()
    }

    /// Appends a sample (time and [`ProbeRecord::row`] values), as a checkpoint stores it.
    pub fn push_row(&mut self, t: f64, row: &[f64]) {
        self.t.push(t);
        let np = self.p.len();
        for (k, s) in self.p.iter_mut().enumerate() {
            s.push(row[k]);
        }
        for (k, s) in self.force.iter_mut().enumerate() {
            s.push(row[np + k]);
        }
    }

    /// Samples the current state. The fluid must be in the cell order of its positions, as
    /// it is between steps.
    pub fn sample<R: Real>(&mut self, sim: &Simulation<'_, R>) {
        let field = sim.fluid_field();
        let nan = f64::NAN;
        let mut row = Vec::with_capacity(self.channels());
        for &(x, y) in &self.spec.points {
            let r = field.pressure_at(R::from_f64(x), R::from_f64(y));
            row.push(r.map_or(nan, |r| r.p.to_f64()));
        }
        if self.spec.forces {
            // Midpoints every dx/2 along each wall.
            let ds = 0.5 * sim.scene().dx.to_f64();
            let mut sums = vec![0.0; self.walls.len()];
            for (name, a, b) in wall_segments(sim) {
                let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
                let Some(k) = self.walls.iter().position(|w| *w == name) else {
                    continue;
                };
                if len <= 0.0 {
                    continue;
                }
                let pieces = (len / ds).ceil().clamp(1.0, u32::MAX as f64) as u32;
                let to = |v: (f64, f64)| (R::from_f64(v.0), R::from_f64(v.1));
                sums[k] += field
                    .wall_force(to(a), to(b), pieces)
                    .map_or(nan, |v| v.to_f64());
            }
            row.extend(sums);
        }
        self.push_row(sim.time().to_f64(), &row);
    }

    /// `probes.csv`: `t,P1,...,Pn`, pressures \[Pa\]; `None` without probe points.
    pub fn probes_csv(&self) -> Option<Vec<u8>> {
        if self.p.is_empty() {
            return None;
        }
        let names: Vec<String> = (1..=self.p.len()).map(|k| format!("P{k}")).collect();
        Some(table_csv(&self.t, &names, &self.p))
    }

    /// `forces.csv`: `t` and one column per wall, forces per unit width \[N/m\]; `None`
    /// without forces.
    pub fn forces_csv(&self) -> Option<Vec<u8>> {
        if self.force.is_empty() {
            return None;
        }
        let names: Vec<String> = self.walls.iter().map(|w| w.to_string()).collect();
        Some(table_csv(&self.t, &names, &self.force))
    }

    /// Writes `probes.csv`, `probes.svg`, `forces.csv` and `forces.svg` (those that apply).
    pub fn write_outputs(&self, out: &Path, case_name: &str) -> std::io::Result<()> {
        let series = |y: &[f64]| Series {
            label: String::new(),
            x: self.t.clone(),
            y: y.to_vec(),
            dashed: false,
            markers: false,
            color: None,
        };
        if let Some(csv) = self.probes_csv() {
            write_atomic(&out.join("probes.csv"), &csv)?;
            let panels: Vec<Panel> = self
                .p
                .iter()
                .zip(&self.spec.points)
                .enumerate()
                .map(|(k, (p, (x, y)))| Panel {
                    title: format!("P{} (x = {x} m, y = {y} m)", k + 1),
                    x_label: "t [s]".into(),
                    y_label: "p [Pa]".into(),
                    series: vec![series(p)],
                    ..Default::default()
                })
                .collect();
            let svg = panels_svg(&format!("{case_name}: pressure at the probes"), &panels, 2);
            write_atomic(&out.join("probes.svg"), svg.as_bytes())?;
        }
        if let Some(csv) = self.forces_csv() {
            write_atomic(&out.join("forces.csv"), &csv)?;
            let panels: Vec<Panel> = self
                .force
                .iter()
                .zip(&self.walls)
                .map(|(f, w)| Panel {
                    title: w.replace('_', " "),
                    x_label: "t [s]".into(),
                    y_label: "F [N/m]".into(),
                    series: vec![series(f)],
                    ..Default::default()
                })
                .collect();
            let svg = panels_svg(
                &format!("{case_name}: pressure force per unit width on the walls"),
                &panels,
                2,
            );
            write_atomic(&out.join("forces.svg"), svg.as_bytes())?;
        }
        Ok(())
    }
}

/// A table `t,<names>` with t to 6 decimals and values to 7 significant digits (the header on
/// the first line).
pub fn table_csv(t: &[f64], names: &[String], cols: &[Vec<f64>]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = std::iter::once("t".to_string()).chain(names.iter().cloned());
    w.write_record(header).expect("a CSV in memory");
    for (i, ti) in t.iter().enumerate() {
        let row =
            std::iter::once(format!("{ti:.6}")).chain(cols.iter().map(|c| format!("{:.6e}", c[i])));
        w.write_record(row).expect("a CSV in memory");
    }
    w.into_inner().expect("a CSV in memory")
}
