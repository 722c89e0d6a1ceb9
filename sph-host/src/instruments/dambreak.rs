//! Dam-break figures of merit (SPEC 4): the surge front and the water height on the back wall,
//! compared with Martin & Moyce (1952).
//!
//! # Conventions (docs/refdata/README.md section 1.1)
//!
//! A column `a` wide and `n^2 a` high stands against the left (back) wall at x = 0 and is
//! released at t = 0. With z the front position measured from the back wall and eta the
//! water height on the back wall:
//!
//! - front: `Z = z/a` (Z = 1 at t = 0) against `T = n t sqrt(g/a)` (for n^2 = 2,
//!   `T = t sqrt(2 g/a)`);
//! - height: `H = eta/(n^2 a)` (H = 1 at t = 0) against `tau = t sqrt(g/a)`.
//!
//! # What is measured
//!
//! Both quantities are extremes of the particle cloud with isolated spray ignored. A particle
//! is *attached* when at least one other fluid particle lies within `1.5 dx` of it (a particle
//! in the bulk has eight within that distance on the initial lattice; a lone droplet none).
//!
//! - Front `z`: the largest x among attached particles in contact with the bed (`y < 2 dx`,
//!   the two bottom layers), plus `dx/2`.
//! - Sheet front `z_sheet`: the front of the water at least [`SHEET_MIN_A`]` a` deep. The bed
//!   is cut into strips `dx` wide; the depth of a strip is the area of the particles in it
//!   below `2 SHEET_MIN_A a` (their number times `dx^2`) over its width; `z_sheet` is the right
//!   edge of the farthest strip at least that deep. On a frictionless (slip) bed the detected
//!   front is a tongue one or two particles thick that runs ahead of the water behind it; the
//!   sheet front is where the water is deep enough to be seen as the surge.
//! - Wall height `eta`: the largest y among attached particles in contact with the back wall
//!   (`x < 2 dx`), plus `dx/2`.
//!
//! The `dx/2` is the half spacing a particle stands for: the initial lattice puts particle
//! centres at `(i + 1/2) dx`, so the outermost centres are half a spacing inside the block, and
//! with the offset `Z = H = 1` at t = 0 exactly.
//!
//! # Metrics (`summary.csv` keys, see [`DamBreakProbe::metrics`])
//!
//! The reference follows the column's aspect ratio ([`Column::of`]): for n^2 = 2 Martin &
//! Moyce's Table 2 front ([`MM_FRONT_TABLE2`]) and Table 6 height ([`MM_HEIGHT_TABLE6`]), for
//! the square column (n^2 = 1) their square-column front ([`MM_N2SQ1_FRONT`]) and height
//! ([`MM_N2SQ1_HEIGHT`]). A column of any other shape has no data: its metrics are `nan`.
//!
//! - `front_rms_error`: RMS over the front points with `T <= 3` that lie at least a/4 from the
//!   far wall (`Z <= L/a - 1/4`) of `Z_sim(T) - Z_exp`, with `Z_sim` linearly interpolated
//!   between samples at each data T. Data points outside the sampled time span are skipped
//!   and `front_points` counts those used.
//! - `front_sheet_rms_error`: the same for the sheet front.
//! - `height_rms_error`: the same for `H` against the height data, over the points with `tau`
//!   within the run (`height_points`).
//! - `front_t_end_Z`, `front_sheet_t_end_Z`, `height_t_end_H`: the last sampled values.
//! - `front_shift_T_best`, `front_rms_error_shifted`: the delay `s` in [0, 0.5] (steps of
//!   0.01) that minimises the RMS of `Z_sim(T - s) - Z_exp`, and that RMS. For information only.
//!
//! **No time shift** is applied to the headline metrics. Martin & Moyce's dam was not released
//! instantaneously, so their fronts lag an ideal release early on (docs/refdata/README.md
//! section 1.2); codes often delay the simulation to compensate (lethe adds 0.175 to the
//! simulated T). The `front_shift_T_best` key shows how large such a shift would have to be for
//! this run.
//!
//! # Sources
//!
//! J. C. Martin & W. J. Moyce (1952), "Part IV. An experimental study of the collapse of liquid
//! columns on a rigid horizontal plane", Phil. Trans. R. Soc. Lond. A 244, 312-324,
//! doi:10.1098/rsta.1952.0006. The numbers below are copied from the CSV files of
//! `docs/refdata/dambreak/`, which give their own provenance (repeated at each array); a unit
//! test checks the copies against those files.

use crate::output::io::write_atomic;
use crate::series::Lerp;
use sph_plot::{panels_svg, Panel, Series};
use std::path::Path;

/// Martin & Moyce (1952), n^2 = 2, a = 2.25 in: surge front `(T, Z)`, `T = t sqrt(2 g/a)`,
/// `Z = z/a`. From refdata `dambreak/MM1952_n2sq2_a2.25in_front_table2.csv` (columns T, Z),
/// transcribed from TormodLandet/Ocellaris `scripts/plot_dam_break.py` @6b4b2515fb88
/// ("Data from Martin and Moyce (1952), Table 2 and 6").
pub const MM_FRONT_TABLE2: [(f64, f64); 15] = [
    (0.41, 1.11),
    (0.84, 1.22),
    (1.19, 1.44),
    (1.43, 1.67),
    (1.63, 1.89),
    (1.83, 2.11),
    (1.98, 2.33),
    (2.20, 2.56),
    (2.32, 2.78),
    (2.51, 3.00),
    (2.65, 3.22),
    (2.83, 3.44),
    (2.98, 3.67),
    (3.11, 3.89),
    (3.33, 4.11),
];

/// Martin & Moyce (1952), n^2 = 2, a = 2.25 in: height on the back wall `(tau, H)`,
/// `tau = t sqrt(g/a)`, `H = eta/(n^2 a)`. From refdata
/// `dambreak/MM1952_n2sq2_a2.25in_height_table6.csv`, transcribed from TormodLandet/Ocellaris
/// `scripts/plot_dam_break.py` @6b4b2515fb88.
pub const MM_HEIGHT_TABLE6: [(f64, f64); 17] = [
    (0.56, 0.94),
    (0.77, 0.89),
    (0.93, 0.83),
    (1.08, 0.78),
    (1.28, 0.72),
    (1.46, 0.67),
    (1.66, 0.61),
    (1.84, 0.56),
    (2.00, 0.50),
    (2.21, 0.44),
    (2.45, 0.39),
    (2.70, 0.33),
    (3.06, 0.28),
    (3.44, 0.22),
    (4.20, 0.17),
    (5.25, 0.11),
    (7.40, 0.06),
];

/// Martin & Moyce (1952) Fig. 3, n^2 = 2, surge front `(a [in], T, Z)` for the two column
/// widths 1.125 in and 2.25 in (their spread, about 10 % late on, is the experimental
/// uncertainty). From refdata `dambreak/MM1952_n2sq2_front_fig3_pysph.csv`, digitised in
/// pypr/pysph `pysph/examples/db_exp_data.py` @483e4449f507 (`mm_data_1`, `mm_data_2`).
pub const MM_FRONT_FIG3: [(f64, f64, f64); 25] = [
    (1.125, 0.849, 1.245),
    (1.125, 1.212, 1.443),
    (1.125, 1.602, 1.884),
    (1.125, 2.283, 2.689),
    (1.125, 2.950, 3.728),
    (1.125, 3.598, 4.528),
    (1.125, 3.905, 4.999),
    (1.125, 4.592, 5.841),
    (1.125, 4.961, 6.271),
    (1.125, 5.316, 6.717),
    (2.25, 0.832, 1.217),
    (2.25, 1.219, 1.474),
    (2.25, 1.997, 2.292),
    (2.25, 2.547, 2.995),
    (2.25, 3.345, 4.134),
    (2.25, 4.034, 4.944),
    (2.25, 4.418, 5.881),
    (2.25, 5.091, 6.980),
    (2.25, 5.685, 7.945),
    (2.25, 6.306, 8.966),
    (2.25, 6.822, 9.986),
    (2.25, 7.439, 10.963),
    (2.25, 8.031, 11.977),
    (2.25, 8.633, 13.005),
    (2.25, 9.237, 13.970),
];

/// The front data shipped with DualSPHysics for its 1 m x 2 m column (CaseDambreakVal2D),
/// `(t [s], x_front [m])`, g = 9.81. From refdata `dambreak/DualSPHysics_front_L1m_n2sq2.csv`
/// (columns t_s, x_front_m), copied from DualSPHysics/DualSPHysics
/// `examples/main/01_DamBreak/EXP_X-DamTipPosition_Koshizula&Oka1996.txt` @43dbc5e242c6. The
/// file cites Koshizuka & Oka (1996); in MM variables it coincides with [`MM_FRONT_TABLE2`]
/// within about 0.02 in T, so it is Martin & Moyce's data re-plotted by K&O at a = 1 m.
pub const DSPH_FRONT_L1M: [(f64, f64); 15] = [
    (0.092031603, 1.128),
    (0.190699774, 1.244),
    (0.266343115, 1.464),
    (0.32214447, 1.695),
    (0.368058691, 1.903),
    (0.413950339, 2.123),
    (0.446591422, 2.365),
    (0.495801354, 2.584),
    (0.521851016, 2.804),
    (0.56462754, 3.034),
    (0.594018059, 3.219),
    (0.636591422, 3.462),
    (0.669255079, 3.704),
    (0.70214447, 3.9),
    (0.751331828, 4.132),
];

/// Column width \[m\] of [`DSPH_FRONT_L1M`].
pub const DSPH_COLUMN_WIDTH: f64 = 1.0;
/// Gravity \[m/s^2\] of [`DSPH_FRONT_L1M`].
pub const DSPH_GRAVITY: f64 = 9.81;

/// Martin & Moyce (1952), the square column (n^2 = 1, a = 2.25 in): surge front `(T, Z)`,
/// `T = t sqrt(g/a)`, `Z = z/a`. From refdata `dambreak/MM1952_n2sq1_front_jaxsph.csv`,
/// transcribed in tumaer/jax-sph `validation/ref/dambreak_data.py` @25a0ee1ba6da
/// (`time_front`, `y_front`).
pub const MM_N2SQ1_FRONT: [(f64, f64); 20] = [
    (0.43, 1.11),
    (0.62, 1.22),
    (0.80, 1.44),
    (0.97, 1.67),
    (1.14, 1.89),
    (1.29, 2.11),
    (1.45, 2.33),
    (1.62, 2.56),
    (1.76, 2.78),
    (1.93, 3.00),
    (2.07, 3.22),
    (2.24, 3.44),
    (2.40, 3.67),
    (2.54, 3.89),
    (2.71, 4.11),
    (2.87, 4.33),
    (3.04, 4.56),
    (3.21, 4.78),
    (3.29, 4.89),
    (3.32, 5.00),
];

/// Martin & Moyce (1952), the square column: height on the back wall `(tau, H)`,
/// `tau = t sqrt(g/a)`, `H = eta/a`. From refdata `dambreak/MM1952_n2sq1_height_jaxsph.csv`,
/// tumaer/jax-sph `validation/ref/dambreak_data.py` @25a0ee1ba6da (`time_height`,
/// `y_height`).
pub const MM_N2SQ1_HEIGHT: [(f64, f64); 9] = [
    (0.00, 1.00),
    (0.80, 0.89),
    (1.29, 0.78),
    (1.74, 0.67),
    (2.15, 0.56),
    (2.57, 0.44),
    (3.08, 0.33),
    (4.27, 0.22),
    (6.29, 0.11),
];

/// The square column's front digitised separately by the TrixiParticles.jl developers
/// (`(T, Z)`, first 10 points): refdata `dambreak/MM1952_n2sq1_front_trixiparticles.csv`,
/// trixi-framework/TrixiParticles.jl `validation/dam_break_2d/exp_surge_front.csv`
/// @56bd567b0d25. It agrees with [`MM_N2SQ1_FRONT`] within 0.01 (drawn, not used in metrics).
pub const TRIXI_N2SQ1_FRONT: [(f64, f64); 10] = [
    (0.43012, 1.10782),
    (0.61418, 1.218),
    (0.79556, 1.43732),
    (0.97016, 1.67128),
    (1.13698, 1.89286),
    (1.29153, 2.10882),
    (1.44156, 2.33378),
    (1.62065, 2.56436),
    (1.75728, 2.78708),
    (1.92861, 3.00078),
];

/// The column shapes that have data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    /// Twice as high as wide (n^2 = 2).
    Tall,
    /// Square (n^2 = 1).
    Square,
}

/// How far, relatively, a scene's n^2 may be from a data set's (1 %).
pub const ASPECT_TOLERANCE: f64 = 0.01;

impl Column {
    /// The data set of a column of aspect ratio `n2`, if there is one.
    pub fn of(n2: f64) -> Option<Column> {
        let near = |v: f64| (n2 - v).abs() <= ASPECT_TOLERANCE * v;
        if near(2.0) {
            Some(Column::Tall)
        } else if near(1.0) {
            Some(Column::Square)
        } else {
            None
        }
    }

    /// The front data `(T, Z)` the metrics use.
    pub fn front(self) -> &'static [(f64, f64)] {
        match self {
            Column::Tall => &MM_FRONT_TABLE2,
            Column::Square => &MM_N2SQ1_FRONT,
        }
    }

    /// The height data `(tau, H)` the metrics use.
    pub fn height(self) -> &'static [(f64, f64)] {
        match self {
            Column::Tall => &MM_HEIGHT_TABLE6,
            Column::Square => &MM_N2SQ1_HEIGHT,
        }
    }
}

/// The sheet front's minimum depth, as a fraction of the column width a (module docs): 0.05 a
/// is 2.9 mm in Martin & Moyce's 2.25 in column, 2.5 spacings at the shipped cases' a/50.
pub const SHEET_MIN_A: f64 = 0.05;

/// The front metric uses the data points up to this T (the front reaches the far wall of a
/// 4a tank at about T = 3.3).
pub const FRONT_T_MAX: f64 = 3.0;

/// Radius, in spacings, within which another particle must lie for a particle to count as
/// attached rather than spray.
pub const SPRAY_RADIUS_DX: f64 = 1.5;

/// Width, in spacings, of the band along the bed (front) or the back wall (height) in which
/// the extreme particle is looked for.
pub const CONTACT_BAND_DX: f64 = 2.0;

/// Records the surge front and the back-wall height of a dam-break run (module docs).
#[derive(Clone, Debug)]
pub struct DamBreakProbe {
    /// Column width a \[m\].
    pub a: f64,
    /// Aspect ratio n^2 = height/width of the column.
    pub n2: f64,
    /// Gravity \[m/s^2\].
    pub g: f64,
    /// Particle spacing \[m\].
    pub dx: f64,
    /// Tank length \[m\] (the far wall).
    pub length: f64,
    t: Vec<f64>,
    front: Vec<f64>,
    height: Vec<f64>,
    sheet: Vec<f64>,
}

/// The largest `u + dx/2` over points with `v < band` that have another point within `r`
/// (`u` is the coordinate to maximise, `v` the distance from the wall they must touch).
fn attached_extreme(u: &[f64], v: &[f64], dx: f64) -> Option<f64> {
    let band = CONTACT_BAND_DX * dx;
    let r = SPRAY_RADIUS_DX * dx;
    let r2 = r * r;
    // Neighbours of a band point lie within v < band + r: sort those by u.
    let mut pool: Vec<(f64, f64, bool)> = u
        .iter()
        .zip(v)
        .filter(|(&a, &b)| a.is_finite() && b.is_finite() && b < band + r)
        .map(|(&a, &b)| (a, b, b < band))
        .collect();
    pool.sort_by(|p, q| p.0.total_cmp(&q.0));
    for k in (0..pool.len()).rev() {
        let (uk, vk, in_band) = pool[k];
        if !in_band {
            continue;
        }
        let near = |p: &(f64, f64, bool)| (p.0 - uk).powi(2) + (p.1 - vk).powi(2) <= r2;
        let lo = pool.partition_point(|p| p.0 < uk - r);
        let attached = pool[lo..]
            .iter()
            .enumerate()
            .take_while(|(_, p)| p.0 <= uk + r)
            .any(|(j, p)| lo + j != k && near(p));
        if attached {
            return Some(uk + 0.5 * dx);
        }
    }
    None
}

/// Surge-front position z \[m\] from the back wall: the largest x among attached particles with
/// `y < 2 dx`, plus `dx/2` (module docs). `None` when no particle qualifies.
pub fn surge_front(x: &[f64], y: &[f64], dx: f64) -> Option<f64> {
    attached_extreme(x, y, dx)
}

/// Water height eta \[m\] on the back wall: the largest y among attached particles with
/// `x < 2 dx`, plus `dx/2` (module docs). `None` when no particle qualifies.
pub fn wall_height(x: &[f64], y: &[f64], dx: f64) -> Option<f64> {
    attached_extreme(y, x, dx)
}

/// Front z \[m\] of the water at least `min_depth` deep on the bed (module docs): strips of
/// width `dx` from x = 0, each as deep as the area of its particles below `2 min_depth`
/// (`dx^2` each) over `dx`; the right edge of the farthest strip at least `min_depth` deep.
/// `None` when no strip is.
pub fn sheet_front(x: &[f64], y: &[f64], dx: f64, min_depth: f64) -> Option<f64> {
    let cap = 2.0 * min_depth;
    let mut strips: Vec<u32> = Vec::new();
    for (&xp, &yp) in x.iter().zip(y) {
        if !(xp.is_finite() && yp.is_finite() && xp >= 0.0 && yp < cap) {
            continue;
        }
        let k = (xp / dx) as usize;
        if k >= strips.len() {
            strips.resize(k + 1, 0);
        }
        strips[k] += 1;
    }
    strips
        .iter()
        .rposition(|&n| n as f64 * dx >= min_depth)
        .map(|k| (k + 1) as f64 * dx)
}

/// `v` at `at` by [`crate::series::interpolate`] under the rule of the dam-break comparisons
/// ([`Lerp::Weight`]).
fn interpolate(t: &[f64], v: &[f64], at: f64) -> Option<f64> {
    crate::series::interpolate(t, v, at, Lerp::Weight)
}

/// RMS of `v(t_k) - v_k` over the data points `(t_k, v_k)` that `interpolate` can evaluate,
/// and how many those were; `None` when there are none.
pub fn rms_error(t: &[f64], v: &[f64], data: &[(f64, f64)]) -> Option<(f64, usize)> {
    let (mut s, mut n) = (0.0, 0usize);
    for &(tk, vk) in data {
        if let Some(sim) = interpolate(t, v, tk) {
            s += (sim - vk) * (sim - vk);
            n += 1;
        }
    }
    (n > 0).then(|| ((s / n as f64).sqrt(), n))
}

fn fmt_opt(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.6}"),
        _ => "nan".into(),
    }
}

impl DamBreakProbe {
    /// A probe for a column `a` \[m\] wide and `n2 a` high against the wall at x = 0, gravity
    /// `g` \[m/s^2\], particle spacing `dx` \[m\].
    pub fn new(a: f64, n2: f64, g: f64, dx: f64) -> Self {
        DamBreakProbe {
            a,
            n2,
            g,
            dx,
            length: f64::INFINITY,
            t: Vec::new(),
            front: Vec::new(),
            height: Vec::new(),
            sheet: Vec::new(),
        }
    }

    /// The same probe in a tank `length` \[m\] long (the front metrics skip the data points
    /// within a/4 of the far wall).
    pub fn in_tank(self, length: f64) -> Self {
        DamBreakProbe { length, ..self }
    }

    /// The data set of this column's shape ([`Column::of`]).
    pub fn column(&self) -> Option<Column> {
        Column::of(self.n2)
    }

    /// The sheet front's minimum depth \[m\].
    pub fn sheet_min_depth(&self) -> f64 {
        SHEET_MIN_A * self.a
    }

    /// A probe for a scene: `a = fluid_x1` (the column must stand against the left wall,
    /// `fluid_x0 = 0`), `n2 = depth / a`, the scene's g and dx.
    pub fn for_scene(cfg: &sph_kernel::SceneConfig<'_>) -> Self {
        let a = cfg.fluid_x1;
        Self::new(a, cfg.depth / a, cfg.g, cfg.dx).in_tank(cfg.tank_length)
    }

    /// Points farther than this from both the floor and the back wall \[m\] play no part in a
    /// sample (a caller may leave them out, which keeps a large run's copies small).
    pub fn reach(&self) -> f64 {
        ((CONTACT_BAND_DX + SPRAY_RADIUS_DX) * self.dx).max(2.0 * self.sheet_min_depth())
    }

    /// Records the front and the wall height of the fluid positions `x`, `y` \[m\] at time `t`
    /// \[s\] (samples must come in increasing time; a quantity not found is stored as NaN).
    pub fn sample(&mut self, t: f64, x: &[f64], y: &[f64]) {
        if self.t.last().is_some_and(|&last| t <= last) {
            return;
        }
        let front = surge_front(x, y, self.dx).unwrap_or(f64::NAN);
        let height = wall_height(x, y, self.dx).unwrap_or(f64::NAN);
        let sheet = sheet_front(x, y, self.dx, self.sheet_min_depth()).unwrap_or(f64::NAN);
        self.push_raw(t, front, height, sheet);
    }

    /// Appends an already measured sample: time \[s\], front z \[m\], wall height eta \[m\]
    /// and sheet front \[m\] (NaN for not found), e.g. when restoring a checkpoint from
    /// [`Self::times`], [`Self::fronts`], [`Self::heights`] and [`Self::sheet_fronts`].
    /// Ignored unless `t` is after the last sample.
    pub fn push_raw(&mut self, t: f64, front: f64, height: f64, sheet: f64) {
        if self.t.last().is_some_and(|&last| t <= last) {
            return;
        }
        self.t.push(t);
        self.front.push(front);
        self.height.push(height);
        self.sheet.push(sheet);
    }

    /// Sample times \[s\].
    pub fn times(&self) -> &[f64] {
        &self.t
    }
    /// Front positions z \[m\] at [`Self::times`].
    pub fn fronts(&self) -> &[f64] {
        &self.front
    }
    /// Back-wall heights eta \[m\] at [`Self::times`].
    pub fn heights(&self) -> &[f64] {
        &self.height
    }
    /// Sheet fronts \[m\] at [`Self::times`].
    pub fn sheet_fronts(&self) -> &[f64] {
        &self.sheet
    }
    /// `Z_sheet = z_sheet/a` of each sample.
    pub fn big_z_sheet(&self) -> Vec<f64> {
        self.sheet.iter().map(|z| z / self.a).collect()
    }

    /// The front data points the metrics use: `T <= 3`, at least a/4 from the far wall.
    fn front_data(&self) -> Vec<(f64, f64)> {
        let z_max = self.length / self.a - 0.25;
        self.column()
            .map_or(&[][..], Column::front)
            .iter()
            .copied()
            .filter(|p| p.0 <= FRONT_T_MAX && p.1 <= z_max)
            .collect()
    }

    /// `T = n t sqrt(g/a)` of each sample.
    pub fn big_t(&self) -> Vec<f64> {
        let s = (self.n2 * self.g / self.a).sqrt();
        self.t.iter().map(|t| t * s).collect()
    }
    /// `tau = t sqrt(g/a)` of each sample.
    pub fn tau(&self) -> Vec<f64> {
        let s = (self.g / self.a).sqrt();
        self.t.iter().map(|t| t * s).collect()
    }
    /// `Z = z/a` of each sample.
    pub fn big_z(&self) -> Vec<f64> {
        self.front.iter().map(|z| z / self.a).collect()
    }
    /// `H = eta/(n^2 a)` of each sample.
    pub fn big_h(&self) -> Vec<f64> {
        self.height.iter().map(|e| e / (self.n2 * self.a)).collect()
    }

    /// The figures of merit for `summary.csv`, in order (keys in the module docs):
    /// `front_rms_error`, `front_points`, `height_rms_error`, `height_points`,
    /// `front_t_end_Z`, `height_t_end_H`, `front_shift_T_best`, `front_rms_error_shifted`,
    /// `front_sheet_rms_error`, `front_sheet_t_end_Z`. A value that cannot be computed (or a
    /// column shape without data) is `nan`.
    pub fn metrics(&self) -> Vec<(String, String)> {
        let (tt, z, tau, h) = (self.big_t(), self.big_z(), self.tau(), self.big_h());
        let zs = self.big_z_sheet();
        let front_data = self.front_data();
        let front = rms_error(&tt, &z, &front_data);
        let sheet = rms_error(&tt, &zs, &front_data);
        let height_data = self.column().map_or(&[][..], Column::height);
        let height = rms_error(&tau, &h, height_data);
        // Best delay: Z_sim(T - s) = the series shifted right by s.
        let mut best: Option<(f64, f64)> = None;
        for k in 0..=50 {
            let s = k as f64 * 0.01;
            let shifted: Vec<f64> = tt.iter().map(|t| t + s).collect();
            if let Some((e, n)) = rms_error(&shifted, &z, &front_data) {
                if n == front.map_or(0, |f| f.1) && best.is_none_or(|b| e < b.1) {
                    best = Some((s, e));
                }
            }
        }
        let count = |r: Option<(f64, usize)>| r.map_or(0, |r| r.1).to_string();
        vec![
            ("front_rms_error".into(), fmt_opt(front.map(|r| r.0))),
            ("front_points".into(), count(front)),
            ("height_rms_error".into(), fmt_opt(height.map(|r| r.0))),
            ("height_points".into(), count(height)),
            ("front_t_end_Z".into(), fmt_opt(z.last().copied())),
            ("height_t_end_H".into(), fmt_opt(h.last().copied())),
            (
                "front_shift_T_best".into(),
                best.map_or("nan".into(), |b| format!("{:.2}", b.0)),
            ),
            ("front_rms_error_shifted".into(), fmt_opt(best.map(|b| b.1))),
            ("front_sheet_rms_error".into(), fmt_opt(sheet.map(|r| r.0))),
            ("front_sheet_t_end_Z".into(), fmt_opt(zs.last().copied())),
        ]
    }

    /// The time series as CSV: `t,T,front_m,Z,height_m,H,front_sheet_m,Z_sheet`.
    pub fn csv(&self) -> String {
        let (tt, z, h, zs) = (self.big_t(), self.big_z(), self.big_h(), self.big_z_sheet());
        let mut w = csv::Writer::from_writer(Vec::new());
        let rows = (0..self.t.len()).map(|i| {
            [
                self.t[i],
                tt[i],
                self.front[i],
                z[i],
                self.height[i],
                h[i],
                self.sheet[i],
                zs[i],
            ]
            .map(|v| format!("{v:.6}"))
        });
        let header = [
            "t",
            "T",
            "front_m",
            "Z",
            "height_m",
            "H",
            "front_sheet_m",
            "Z_sheet",
        ]
        .map(String::from);
        for r in std::iter::once(header).chain(rows) {
            w.write_record(&r).expect("a CSV in memory");
        }
        String::from_utf8(w.into_inner().expect("a CSV in memory")).expect("ASCII")
    }

    /// The two-panel picture (front Z against T, height H against tau) as SVG text, with the
    /// data of the column's shape ([`Column::of`]; none for another shape).
    pub fn svg(&self) -> String {
        let (tt, z, tau, h) = (self.big_t(), self.big_z(), self.tau(), self.big_h());
        let zs = self.big_z_sheet();
        let t_last = tt.last().copied().unwrap_or(0.0);
        // Show the data up to the run's end, and at least over the span of the front metric.
        let t_max = t_last.max(FRONT_T_MAX + 0.4);
        let tau_max = t_max / self.n2.sqrt();
        let marker = |label: &str, pts: Vec<(f64, f64)>, color: &str| Series {
            label: label.into(),
            x: pts.iter().map(|p| p.0).collect(),
            y: pts.iter().map(|p| p.1).collect(),
            dashed: false,
            markers: true,
            color: Some(color.into()),
        };
        let fig3 = |a_in: f64| {
            upto(
                MM_FRONT_FIG3
                    .iter()
                    .filter(|p| p.0 == a_in)
                    .map(|p| (p.1, p.2)),
                t_max,
            )
        };
        // Drawn in order, the metric's data (black) last so that it stays on top.
        let (front_data, height_data): (Vec<Series>, Vec<Series>) = match self.column() {
            Some(Column::Tall) => {
                let dsph_scale = (2.0 * DSPH_GRAVITY / DSPH_COLUMN_WIDTH).sqrt();
                let dsph = upto(
                    DSPH_FRONT_L1M
                        .iter()
                        .map(|p| (p.0 * dsph_scale, p.1 / DSPH_COLUMN_WIDTH)),
                    t_max,
                );
                (
                    vec![
                        // The K&O points coincide with Table 2: dashed to stay visible.
                        Series {
                            dashed: true,
                            ..marker("K&O 1996 exp. (DualSPHysics file)", dsph, "#ff7f0e")
                        },
                        marker("M&M 1952 Fig. 3 (a = 1.125 in)", fig3(1.125), "#2ca02c"),
                        marker("M&M 1952 Fig. 3 (a = 2.25 in)", fig3(2.25), "#9467bd"),
                        marker(
                            "M&M 1952 Table 2 (a = 2.25 in)",
                            upto(MM_FRONT_TABLE2.iter().copied(), t_max),
                            "black",
                        ),
                    ],
                    vec![marker(
                        "M&M 1952 Table 6 (a = 2.25 in)",
                        upto(MM_HEIGHT_TABLE6.iter().copied(), tau_max),
                        "black",
                    )],
                )
            }
            Some(Column::Square) => (
                vec![
                    Series {
                        dashed: true,
                        ..marker(
                            "M&M 1952 (TrixiParticles)",
                            upto(TRIXI_N2SQ1_FRONT.iter().copied(), t_max),
                            "#2ca02c",
                        )
                    },
                    marker(
                        "M&M 1952 n^2 = 1 (a = 2.25 in)",
                        upto(MM_N2SQ1_FRONT.iter().copied(), t_max),
                        "black",
                    ),
                ],
                vec![marker(
                    "M&M 1952 n^2 = 1 (a = 2.25 in)",
                    upto(MM_N2SQ1_HEIGHT.iter().copied(), tau_max),
                    "black",
                )],
            ),
            None => (Vec::new(), Vec::new()),
        };
        let sim_label = format!("SPH, dx/a = {}", fmt_g(self.dx / self.a));
        let line = |label: String, x: Vec<f64>, y: Vec<f64>, dashed: bool| Series {
            label,
            x,
            y,
            dashed,
            markers: false,
            color: Some("#1f77b4".into()),
        };
        // Ritter's ideal front Z = 1 + 2T (docs/refdata/README.md 1.3) is not drawn: it is far
        // ahead of every data set and would fill the free corner the legend needs.
        let z_max = front_data
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .chain(z.iter().copied())
            .filter(|v| v.is_finite())
            .fold(1.0, f64::max);
        let mut front_series = front_data;
        front_series.push(line(
            format!("{sim_label}, sheet >= {} a", fmt_g(SHEET_MIN_A)),
            tt.clone(),
            zs,
            true,
        ));
        front_series.push(line(sim_label.clone(), tt, z, false));
        let no_data = if self.column().is_none() {
            " (no data for this n^2)"
        } else {
            ""
        };
        let front_panel = Panel {
            title: format!("Surge front, n^2 = {}{no_data}", fmt_g(self.n2)),
            x_label: format!("T = t sqrt({} g/a)", fmt_g(self.n2)),
            y_label: "Z = z/a".into(),
            series: front_series,
            x_range: Some((0.0, t_max)),
            y_range: Some((0.8, 1.12 * z_max)),
            ..Default::default()
        };
        let mut height_series = height_data;
        height_series.push(line(sim_label, tau, h, false));
        let height_panel = Panel {
            title: "Water height on the back wall".into(),
            x_label: "tau = t sqrt(g/a)".into(),
            y_label: "H = eta/(n^2 a)".into(),
            series: height_series,
            x_range: Some((0.0, tau_max)),
            y_range: Some((0.0, 1.05)),
            ..Default::default()
        };
        panels_svg(
            &format!(
                "Dam break: column a = {} m, n^2 = {}, against Martin & Moyce (1952)",
                fmt_g(self.a),
                fmt_g(self.n2)
            ),
            &[front_panel, height_panel],
            2,
        )
    }

    /// Writes `dam_break.csv` ([`Self::csv`]) and `dam_break.svg` ([`Self::svg`]) into `out`.
    pub fn write_outputs(&self, out: &Path) -> std::io::Result<()> {
        write_atomic(&out.join("dam_break.csv"), self.csv().as_bytes())?;
        write_atomic(&out.join("dam_break.svg"), self.svg().as_bytes())
    }
}

/// The points with abscissa up to `max`.
fn upto(pts: impl Iterator<Item = (f64, f64)>, max: f64) -> Vec<(f64, f64)> {
    pts.filter(|p| p.0 <= max).collect()
}

/// A short decimal (up to 4 significant digits, no trailing zeros).
fn fmt_g(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice block [x0, x1] x [0, d] at spacing dx, centres at (i + 1/2) dx.
    fn block(x0: f64, x1: f64, d: f64, dx: f64) -> (Vec<f64>, Vec<f64>) {
        let (nx, ny) = (((x1 - x0) / dx).round() as usize, (d / dx).round() as usize);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                x.push(x0 + (i as f64 + 0.5) * dx);
                y.push((j as f64 + 0.5) * dx);
            }
        }
        (x, y)
    }

    #[test]
    fn lattice_column_front_and_height() {
        let dx = 0.02;
        let (x, y) = block(0.0, 1.0, 2.0, dx);
        assert!((surge_front(&x, &y, dx).unwrap() - 1.0).abs() < 1e-12);
        assert!((wall_height(&x, &y, dx).unwrap() - 2.0).abs() < 1e-12);
        // A probe on the initial column gives Z = H = 1.
        let mut p = DamBreakProbe::new(1.0, 2.0, 9.81, dx);
        p.sample(0.0, &x, &y);
        assert!((p.big_z()[0] - 1.0).abs() < 1e-12 && (p.big_h()[0] - 1.0).abs() < 1e-12);
        // A spread tongue: a thin layer (2 rows) out to x = 2.3 m in front of the column.
        let (mut x2, mut y2) = block(1.0, 2.3, 2.0 * dx, dx);
        x2.extend(&x);
        y2.extend(&y);
        assert!((surge_front(&x2, &y2, dx).unwrap() - 2.3).abs() < 1e-12);
        // Particles high above the bed do not count for the front.
        x2.push(3.5);
        y2.push(0.5);
        x2.push(3.5 + dx);
        y2.push(0.5);
        assert!((surge_front(&x2, &y2, dx).unwrap() - 2.3).abs() < 1e-12);
        assert!(surge_front(&[], &[], dx).is_none());
    }

    #[test]
    fn the_sheet_front_ignores_a_tongue_thinner_than_the_minimum() {
        // a = 1 m, dx = 0.02: the minimum depth 0.05 m is 2.5 rows.
        let dx = 0.02;
        let (mut x, mut y) = block(0.0, 1.0, 1.0, dx);
        let p = DamBreakProbe::new(1.0, 1.0, 9.81, dx);
        let d = p.sheet_min_depth();
        let sheet = |x: &[f64], y: &[f64]| sheet_front(x, y, dx, d).unwrap();
        assert!((sheet(&x, &y) - 1.0).abs() < 1e-12);
        // A tongue two rows thick out to 2 m: the detected front runs to its tip, the sheet
        // front stays at the column.
        let (tx, ty) = block(1.0, 2.0, 2.0 * dx, dx);
        x.extend(&tx);
        y.extend(&ty);
        assert!((surge_front(&x, &y, dx).unwrap() - 2.0).abs() < 1e-12);
        assert!((sheet(&x, &y) - 1.0).abs() < 1e-12);
        // Three rows (0.06 m >= 0.05 m) out to 1.5 m: the sheet front follows them.
        let (tx, ty) = block(1.0, 1.5, 3.0 * dx, dx);
        x.extend(&tx);
        y.extend(&ty);
        assert!((sheet(&x, &y) - 1.5).abs() < 1e-12);
        // Spray high above the bed does not count, nor does anything when nothing is deep.
        x.extend([3.0; 10]);
        y.extend([0.5; 10]);
        assert!((sheet(&x, &y) - 1.5).abs() < 1e-12);
        assert!(sheet_front(&[0.1], &[0.01], dx, d).is_none());
        // The host keeps the points the sheet needs (up to twice the minimum depth).
        assert!(p.reach() >= 2.0 * d);
    }

    #[test]
    fn the_reference_follows_the_aspect_ratio() {
        // A square column whose front and height are the square column's data: zero error;
        // against the n^2 = 2 tables (what was reported before) it would not be.
        let (a, g) = (1.0, 9.81);
        let mut p = DamBreakProbe::new(a, 1.0, g, 0.02).in_tank(6.0);
        assert_eq!(p.column(), Some(Column::Square));
        let s = (g / a).sqrt();
        let (ft, fz): (Vec<f64>, Vec<f64>) = MM_N2SQ1_FRONT.iter().copied().unzip();
        let (ht, hh): (Vec<f64>, Vec<f64>) = MM_N2SQ1_HEIGHT.iter().copied().unzip();
        for k in 0..=340 {
            let tt = k as f64 * 0.01;
            let z = interpolate(&ft, &fz, tt.clamp(ft[0], 3.32)).unwrap();
            let h = interpolate(&ht, &hh, tt).unwrap();
            p.push_raw(tt / s, z * a, h * a, z * a);
        }
        assert!(metric(&p, "front_rms_error") < 1e-9);
        assert!(metric(&p, "front_sheet_rms_error") < 1e-9);
        assert!(metric(&p, "height_rms_error") < 1e-9);
        assert_eq!(metric(&p, "front_points"), 16.0); // T <= 3
        let on_tall: Vec<(f64, f64)> = MM_FRONT_TABLE2
            .iter()
            .copied()
            .filter(|d| d.0 <= FRONT_T_MAX)
            .collect();
        let (e, _) = rms_error(&p.big_t(), &p.big_z(), &on_tall).unwrap();
        assert!(
            e > 0.3,
            "the n^2 = 2 table differs from the square column's: {e}"
        );
        let svg = p.svg();
        assert!(svg.contains("n^2 = 1 (a = 2.25 in)") && !svg.contains("Table 2"));
        // In a 4 m tank the points within a/4 of the far wall are left out.
        let q = p.clone().in_tank(4.0);
        assert_eq!(metric(&q, "front_points"), 13.0);
        // Another shape has no data: nan, and the picture says so.
        let mut r = DamBreakProbe::new(a, 1.5, g, 0.02);
        r.push_raw(0.0, 1.0, 1.5, 1.0);
        r.push_raw(0.5, 2.0, 1.0, 2.0);
        assert_eq!(r.column(), None);
        assert!(metric(&r, "front_rms_error").is_nan() && metric(&r, "height_rms_error").is_nan());
        assert!(r.svg().contains("no data for this n^2"));
    }

    #[test]
    fn spray_is_ignored() {
        let dx = 0.02;
        let (mut x, mut y) = block(0.0, 1.0, 2.0, dx);
        // Lone droplets on the bed ahead of the front and high on the wall.
        x.extend([1.5, 2.5]);
        y.extend([0.5 * dx, dx]);
        x.push(0.5 * dx);
        y.push(2.6);
        assert!((surge_front(&x, &y, dx).unwrap() - 1.0).abs() < 1e-12);
        assert!((wall_height(&x, &y, dx).unwrap() - 2.0).abs() < 1e-12);
        // A droplet just detached (within 1.5 dx of the front particle) is still water.
        x.push(1.0 - 0.5 * dx + 1.4 * dx);
        y.push(0.5 * dx);
        let f = surge_front(&x, &y, dx).unwrap();
        assert!((f - (1.0 + 1.4 * dx)).abs() < 1e-12, "{f}");
        // Only isolated particles: nothing is found.
        assert!(surge_front(&[0.1, 0.5], &[0.01, 0.01], dx).is_none());
    }

    #[test]
    fn interpolation_and_rms() {
        let t = [0.0, 1.0, 2.0];
        let v = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&t, &v, 0.5), Some(5.0));
        assert_eq!(interpolate(&t, &v, 2.0), Some(30.0));
        assert_eq!(interpolate(&t, &v, 0.0), Some(0.0));
        assert_eq!(interpolate(&t, &v, 2.5), None);
        assert_eq!(interpolate(&t, &v, -0.1), None);
        assert_eq!(interpolate(&[], &[], 0.0), None);
        assert_eq!(interpolate(&t, &[0.0, f64::NAN, 1.0], 0.5), None);
        let (e, n) = rms_error(&t, &v, &[(0.5, 6.0), (1.5, 18.0), (9.0, 0.0)]).unwrap();
        assert_eq!(n, 2);
        assert!((e - (2.5f64).sqrt()).abs() < 1e-12);
        assert!(rms_error(&t, &v, &[(5.0, 1.0)]).is_none());
    }

    /// A probe whose series are exactly the reference data, in dimensional form.
    fn probe_on_reference(dz: f64, dh: f64) -> DamBreakProbe {
        // a = 2 m, n^2 = 2, g = 9.81: T = 2.215 t, tau = 1.566 t.
        let mut p = DamBreakProbe::new(2.0, 2.0, 9.81, 0.02);
        let (st, stau) = ((2.0 * 9.81 / 2.0f64).sqrt(), (9.81 / 2.0f64).sqrt());
        // Sample times: the union of the data times, converted to t.
        let mut ts: Vec<f64> = MM_FRONT_TABLE2
            .iter()
            .map(|d| d.0 / st)
            .chain(MM_HEIGHT_TABLE6.iter().map(|d| d.0 / stau))
            .collect();
        ts.sort_by(f64::total_cmp);
        // Piecewise-linear interpolants of the data are exact at the data points.
        let front_t: Vec<f64> = MM_FRONT_TABLE2.iter().map(|d| d.0).collect();
        let front_z: Vec<f64> = MM_FRONT_TABLE2.iter().map(|d| d.1).collect();
        let h_t: Vec<f64> = MM_HEIGHT_TABLE6.iter().map(|d| d.0).collect();
        let h_h: Vec<f64> = MM_HEIGHT_TABLE6.iter().map(|d| d.1).collect();
        let clamp = |t: &[f64], v: &[f64], at: f64| {
            interpolate(t, v, at.clamp(t[0], *t.last().unwrap())).unwrap()
        };
        for &t in &ts {
            p.t.push(t);
            p.front.push(p.a * (clamp(&front_t, &front_z, t * st) + dz));
            p.height
                .push(p.n2 * p.a * (clamp(&h_t, &h_h, t * stau) + dh));
            p.sheet
                .push(p.a * (clamp(&front_t, &front_z, t * st) + 2.0 * dz));
        }
        p
    }

    fn metric(p: &DamBreakProbe, key: &str) -> f64 {
        let m = p.metrics();
        let v = &m.iter().find(|(k, _)| k == key).unwrap().1;
        v.parse().unwrap_or(f64::NAN)
    }

    #[test]
    fn rms_metric_is_zero_on_the_reference_and_positive_off_it() {
        let p = probe_on_reference(0.0, 0.0);
        assert!(metric(&p, "front_rms_error").abs() < 1e-9);
        assert!(metric(&p, "height_rms_error").abs() < 1e-9);
        assert_eq!(metric(&p, "front_points"), 13.0); // T <= 3
        assert_eq!(metric(&p, "height_points"), 17.0);
        assert_eq!(metric(&p, "front_shift_T_best"), 0.0);
        let q = probe_on_reference(0.1, -0.05);
        assert!((metric(&q, "front_rms_error") - 0.1).abs() < 1e-6);
        assert!((metric(&q, "height_rms_error") - 0.05).abs() < 1e-6);
        // An empty probe reports nan, not a panic.
        let e = DamBreakProbe::new(1.0, 2.0, 9.81, 0.02);
        assert!(metric(&e, "front_rms_error").is_nan());
        assert_eq!(metric(&e, "front_points"), 0.0);
    }

    #[test]
    fn outputs_are_written() {
        let dx = 0.05;
        let mut p = DamBreakProbe::new(1.0, 2.0, 9.81, dx);
        for k in 0..20 {
            let t = k as f64 * 0.04;
            let w = 1.0 + 2.0 * t; // a spreading rectangle of constant area
            let (x, y) = block(0.0, (w / dx).round() * dx, 2.0 / w, dx);
            p.sample(t, &x, &y);
        }
        p.sample(0.0, &[], &[]); // out of order: ignored
        assert_eq!(p.times().len(), 20);
        // A copy rebuilt from the recorded series (a checkpoint) reports the same metrics.
        let mut q = DamBreakProbe::new(p.a, p.n2, p.g, p.dx);
        for k in 0..p.times().len() {
            q.push_raw(
                p.times()[k],
                p.fronts()[k],
                p.heights()[k],
                p.sheet_fronts()[k],
            );
        }
        assert_eq!(q.metrics(), p.metrics());
        assert_eq!(q.csv(), p.csv());
        let dir = tempfile::tempdir().unwrap();
        p.write_outputs(dir.path()).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("dam_break.csv")).unwrap();
        assert!(csv.starts_with("t,T,front_m,Z,height_m,H,front_sheet_m,Z_sheet\n"));
        assert_eq!(csv.lines().count(), 21);
        let svg = std::fs::read_to_string(dir.path().join("dam_break.svg")).unwrap();
        assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
        assert!(svg.contains("Martin") && !svg.contains("NaN"));
    }

    /// Rows of a refdata CSV (comment lines and the header skipped), as numbers.
    fn read_refdata(name: &str) -> Option<Vec<Vec<Option<f64>>>> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/refdata/dambreak");
        let text = std::fs::read_to_string(dir.join(name)).ok()?;
        let rows = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').map(|c| c.trim().parse().ok()).collect())
            .collect();
        Some(rows)
    }

    #[test]
    fn embedded_arrays_equal_the_refdata_files() {
        let front = read_refdata("MM1952_n2sq2_a2.25in_front_table2.csv")
            .expect("docs/refdata/dambreak/ holds the reference files");
        let pairs = |rows: &[Vec<Option<f64>>]| -> Vec<(f64, f64)> {
            rows.iter()
                .map(|r| (r[0].unwrap(), r[1].unwrap()))
                .collect()
        };
        assert_eq!(pairs(&front), MM_FRONT_TABLE2.to_vec());
        let height = read_refdata("MM1952_n2sq2_a2.25in_height_table6.csv").unwrap();
        assert_eq!(pairs(&height), MM_HEIGHT_TABLE6.to_vec());
        let dsph = read_refdata("DualSPHysics_front_L1m_n2sq2.csv").unwrap();
        assert_eq!(pairs(&dsph), DSPH_FRONT_L1M.to_vec());
        // The file's own T, Z columns agree with the conversion used for the picture.
        let s = (2.0 * DSPH_GRAVITY / DSPH_COLUMN_WIDTH).sqrt();
        for r in &dsph {
            assert!((r[0].unwrap() * s - r[2].unwrap()).abs() < 1e-4);
        }
        let fig3 = read_refdata("MM1952_n2sq2_front_fig3_pysph.csv").unwrap();
        let triples: Vec<(f64, f64, f64)> = fig3
            .iter()
            .map(|r| (r[0].unwrap(), r[1].unwrap(), r[2].unwrap()))
            .collect();
        assert_eq!(triples, MM_FRONT_FIG3.to_vec());
        let sq = read_refdata("MM1952_n2sq1_front_jaxsph.csv").unwrap();
        assert_eq!(pairs(&sq), MM_N2SQ1_FRONT.to_vec());
        let sq = read_refdata("MM1952_n2sq1_height_jaxsph.csv").unwrap();
        assert_eq!(pairs(&sq), MM_N2SQ1_HEIGHT.to_vec());
        let sq = read_refdata("MM1952_n2sq1_front_trixiparticles.csv").unwrap();
        assert_eq!(pairs(&sq), TRIXI_N2SQ1_FRONT.to_vec());
    }
}
