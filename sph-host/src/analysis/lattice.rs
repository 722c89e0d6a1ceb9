//! Linear stability of a particle lattice at rest under pressure: which smoothing lengths let a
//! still tank grow a mode of rows (or columns) sliding against each other, and how fast.
//!
//! Take an infinite lattice of particles of mass `m = rho0 dx^2` at rest, all at pressure `p`,
//! and move each particle by `xi e^{i k.x_a}`. Linearising continuity (SPEC 1.2) and the
//! symmetric pressure term (SPEC 1.3) gives `omega^2 xi = M(k) xi` with
//!
//! ```text
//! M(k) = (c^2 - 2p/rho0) dx^4 G G^T  +  2 (p/rho0) dx^2 K,
//! G(k) = sum_r sin(k.r) grad W(r),      K(k) = sum_r (1 - cos(k.r)) grad grad W(r),
//! ```
//!
//! the sums over the lattice vectors `r`. The first term is the sound wave; it acts only on
//! the part of `xi` along `G`. A shear mode (`xi` perpendicular to `k`, `k` along a lattice
//! axis) has `G . xi = 0` exactly, so only the second term is left: the background pressure
//! times the lattice sum of the kernel's second derivatives. In the continuum that sum is
//! positive (a fluid has no shear stiffness, and a uniform pressure none either); on the
//! lattice it is off by a sampling error whose sign changes with `h/dx`. Where it is negative,
//! `omega^2 < 0` and the mode grows as `e^{gamma t}` with
//! `gamma = sqrt(2 (p/rho0) |K_min| s) / dx` ([`Lattice::growth_rate`]), `K_min` the dimensionless sum ([`Lattice::scan`]),
//! `s = 1 - eps dx^2 sum_r W(r) (1 - cos(k.r))` the share of the velocity that XSPH leaves to
//! move the particles. The growth needs only `p > 0`: it is fastest at the bed, where the
//! hydrostatic pressure is largest, and it is the same at every resolution in units of
//! `sqrt(g D)/dx`, so it shows sooner at a finer spacing. A Shepard or MLS filter, the
//! viscosity and the integrator do not enter; the sound speed does not either.
//!
//! docs/reports/validation.md ("Why some h/dx grow a lattice mode") sets these rates beside the
//! measured ones; `sph-host/examples/lattice_mode.rs` measures them.

use sph_kernel::wendland::WendlandC2;
use std::f64::consts::PI;

/// The arrangement of the particles at rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lattice {
    /// The kernel's start: a square lattice of spacing dx (the still block of every scene).
    Square,
    /// Rows dx apart, every other row shifted by dx/2.
    Staggered,
    /// Equilateral triangles of the same area per particle, dx^2 (side 1.0746 dx).
    Triangular,
}

/// The least stable mode of a lattice found by [`Lattice::scan`].
#[derive(Clone, Copy, Debug)]
pub struct Mode {
    /// Wavenumber over pi/dx.
    pub k: [f64; 2],
    /// Direction of the particles' displacement (a unit vector).
    pub polarisation: [f64; 2],
    /// The smallest eigenvalue of `M(k) / (2 (p/rho0) / dx^2)` with `p/(rho0 c^2)` as
    /// given to the scan: `K_min` of the module documentation when the mode is a shear mode.
    /// Negative: the lattice is unstable.
    pub stiffness: f64,
}

impl Lattice {
    /// The lattice vectors within `2h + dx` of the origin (not the origin), dx = 1.
    fn vectors(self, h_over_dx: f64) -> Vec<[f64; 2]> {
        let (ax, ay, shift) = match self {
            Lattice::Square => (1.0, 1.0, 0.0),
            Lattice::Staggered => (1.0, 1.0, 0.5),
            Lattice::Triangular => {
                let a = (2.0 / 3f64.sqrt()).sqrt();
                (a, a * 3f64.sqrt() / 2.0, 0.5)
            }
        };
        let reach = 2.0 * h_over_dx + 1.0;
        let n = (reach / ay.min(ax)).ceil() as i64 + 1;
        let mut v = Vec::new();
        for j in -n..=n {
            for i in -n..=n {
                let x = ax * (i as f64 + shift * j.rem_euclid(2) as f64);
                let y = ay * j as f64;
                let r = (x * x + y * y).sqrt();
                if r > 1e-12 && r < reach {
                    v.push([x, y]);
                }
            }
        }
        v
    }

    /// `G(k)`, `K(k)` and `sum_r W(r) (1 - cos(k.r))` for dx = 1, `k` in radians per dx.
    pub fn sums(self, h_over_dx: f64, k: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2], f64) {
        let h = h_over_dx;
        let w = WendlandC2::<f64>::new(h);
        // grad W = F r, F = c t^3 with t = 1 - r/(2h): grad grad W = F I + (F'/r) r r^T,
        // F' = dF/dr = -1.5 c t^2 / h and c = F(0).
        let c = w.f(0.0);
        let (mut g, mut kk, mut xsph) = ([0.0; 2], [[0.0; 2]; 2], 0.0);
        for r in self.vectors(h_over_dx) {
            let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
            if d >= 2.0 * h {
                continue;
            }
            let t = 1.0 - d / (2.0 * h);
            let f = w.f(d);
            let fr = -1.5 * c * t * t / h / d;
            let phase = k[0] * r[0] + k[1] * r[1];
            let (s, one_c) = (phase.sin(), 1.0 - phase.cos());
            for i in 0..2 {
                g[i] += s * f * r[i];
                for j in 0..2 {
                    let delta = if i == j { f } else { 0.0 };
                    kk[i][j] += one_c * (delta + fr * r[i] * r[j]);
                }
            }
            xsph += one_c * w.w(d);
        }
        (g, kk, xsph)
    }

    /// The smallest eigenvalue of `M(k) / (2 (p/rho0) / dx^2)` and its eigenvector, for
    /// `p/(rho0 c^2) = lambda` (> 0) and `k` in radians per dx.
    pub fn stiffness(self, h_over_dx: f64, lambda: f64, k: [f64; 2]) -> (f64, [f64; 2]) {
        let (g, kk, _) = self.sums(h_over_dx, k);
        smallest_mode(g, kk, lambda)
    }

    /// The least stable mode over wavenumbers up to 2 pi/dx in each direction on an `n`-point
    /// grid per pi/dx (of equivalent ones, the shortest), for `p/(rho0 c^2) = lambda` (in a still tank `g D / c^2` at the bed, 0.01
    /// with the default sound speed).
    pub fn scan(self, h_over_dx: f64, lambda: f64, n: usize) -> Mode {
        let mut best = Mode {
            k: [0.0; 2],
            polarisation: [1.0, 0.0],
            stiffness: f64::INFINITY,
        };
        let n = n.max(1) as i64;
        for i in -2 * n..=2 * n {
            for j in 0..=2 * n {
                if i == 0 && j == 0 {
                    continue;
                }
                let k = [i as f64 / n as f64, j as f64 / n as f64];
                let kr = [k[0] * PI, k[1] * PI];
                let (g, kk, _) = self.sums(h_over_dx, kr);
                if g.iter().chain(kk.iter().flatten()).all(|v| v.abs() < 1e-12) {
                    continue; // a reciprocal lattice vector: the same as k = 0
                }
                let (e, v) = smallest_mode(g, kk, lambda);
                // Equivalent wavenumbers (k and k + 2 pi/dx) tie: keep the shortest, then the
                // one with the larger k_x.
                let tol = 1e-12 * e.abs().max(1e-6);
                let (len, best_len) = (
                    k[0] * k[0] + k[1] * k[1],
                    best.k[0] * best.k[0] + best.k[1] * best.k[1],
                );
                let shorter =
                    len < best_len - 1e-12 || (len <= best_len + 1e-12 && k[0] > best.k[0]);
                if e < best.stiffness - tol || (e <= best.stiffness + tol && shorter) {
                    best = Mode {
                        k,
                        polarisation: v,
                        stiffness: e,
                    };
                }
            }
        }
        best
    }

    /// The e-folding rate \[1/s\] of `mode` at pressure `p_over_rho` = p/rho0 \[m^2/s^2\] and
    /// spacing `dx` \[m\], with XSPH's `eps` (0 without XSPH): zero if the mode is stable.
    pub fn growth_rate(
        self,
        h_over_dx: f64,
        mode: &Mode,
        p_over_rho: f64,
        dx: f64,
        xsph_eps: f64,
    ) -> f64 {
        if mode.stiffness >= 0.0 {
            return 0.0;
        }
        let (_, _, w) = self.sums(h_over_dx, [mode.k[0] * PI, mode.k[1] * PI]);
        let s = (1.0 - xsph_eps * w).max(0.0);
        (2.0 * p_over_rho * -mode.stiffness * s).sqrt() / dx
    }
}

/// The smallest eigenvalue of `M / (2 (p/rho0) / dx^2)` built from the sums `g` and `kk` of
/// [`Lattice::sums`], and its eigenvector.
fn smallest_mode(g: [f64; 2], kk: [[f64; 2]; 2], lambda: f64) -> (f64, [f64; 2]) {
    let a = (1.0 - 2.0 * lambda) / (2.0 * lambda);
    let m = [
        [a * g[0] * g[0] + kk[0][0], a * g[0] * g[1] + kk[0][1]],
        [a * g[1] * g[0] + kk[1][0], a * g[1] * g[1] + kk[1][1]],
    ];
    // The smaller eigenvalue of a symmetric 2 x 2 matrix and its eigenvector.
    let (mean, half) = (0.5 * (m[0][0] + m[1][1]), 0.5 * (m[0][0] - m[1][1]));
    let rad = (half * half + m[0][1] * m[0][1]).sqrt();
    let e = mean - rad;
    let v = if m[0][1].abs() > 1e-14 * rad.max(1e-300) {
        [e - m[1][1], m[0][1]]
    } else if m[0][0] <= m[1][1] {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
    let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
    (e, [v[0] / n, v[1] / n])
}

/// The two shear modes' amplitudes in a tank that started on the square lattice: the rows'
/// mean horizontal velocities and the columns' mean vertical velocities.
pub struct ShearModes {
    /// Initial (row, column) of each particle number; row 0 at the bed, column 0 at the left.
    cell: Vec<(usize, usize)>,
    rows: usize,
    cols: usize,
}

/// One sample of [`ShearModes`].
#[derive(Clone, Copy, Debug)]
pub struct ShearSample {
    /// RMS over the rows of each row's mean horizontal velocity \[m/s\].
    pub rows: f64,
    /// The vertical wavenumber (over pi/dx, 0.05 ... 1) of the largest Fourier component of
    /// the rows' mean velocities.
    pub rows_k: f64,
    /// RMS over the columns of each column's mean vertical velocity less the tank's \[m/s\].
    pub cols: f64,
    /// The horizontal wavenumber of the largest component of the columns' mean velocities.
    pub cols_k: f64,
}

impl ShearModes {
    /// The lattice cells of the particles at `x`, `y` (numbered by `id`), spacing `dx`, with
    /// the tank's left wall at x = 0 and its bed at y = 0.
    pub fn new(id: &[u32], x: &[f64], y: &[f64], dx: f64) -> Self {
        let mut cell = vec![(0, 0); id.len()];
        let (mut rows, mut cols) = (0, 0);
        for s in 0..id.len() {
            let (r, c) = ((y[s] / dx) as usize, (x[s] / dx) as usize);
            cell[id[s] as usize] = (r, c);
            rows = rows.max(r + 1);
            cols = cols.max(c + 1);
        }
        ShearModes { cell, rows, cols }
    }

    /// The modes' amplitudes for velocities `vx`, `vy` of the particles numbered `id`.
    pub fn sample(&self, id: &[u32], vx: &[f64], vy: &[f64]) -> ShearSample {
        let (mut rv, mut rn) = (vec![0.0; self.rows], vec![0.0; self.rows]);
        let (mut cv, mut cn) = (vec![0.0; self.cols], vec![0.0; self.cols]);
        for s in 0..id.len() {
            let (r, c) = self.cell[id[s] as usize];
            rv[r] += vx[s];
            rn[r] += 1.0;
            cv[c] += vy[s];
            cn[c] += 1.0;
        }
        let means =
            |v: &mut [f64], n: &[f64]| v.iter_mut().zip(n).for_each(|(a, &b)| *a /= b.max(1.0));
        means(&mut rv, &rn);
        means(&mut cv, &cn);
        let (rows, rows_k) = spectrum(&rv, false);
        let (cols, cols_k) = spectrum(&cv, true);
        ShearSample {
            rows,
            rows_k,
            cols,
            cols_k,
        }
    }
}

/// RMS of `v` (less its mean if `centre`) and the wavenumber over pi (0.05 ... 1 in steps of
/// 0.05) of `v`'s largest Fourier component along its index.
fn spectrum(v: &[f64], centre: bool) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = if centre {
        v.iter().sum::<f64>() / n
    } else {
        0.0
    };
    let rms = (v.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n).sqrt();
    let mut best = (0.0, 0.0);
    for j in 1..=20 {
        let k = 0.05 * j as f64 * PI;
        let (mut c, mut s) = (0.0, 0.0);
        for (i, a) in v.iter().enumerate() {
            c += (a - mean) * (k * i as f64).cos();
            s += (a - mean) * (k * i as f64).sin();
        }
        if c * c + s * s > best.0 {
            best = (c * c + s * s, 0.05 * j as f64);
        }
    }
    (rms, best.1)
}

/// The e-folding rate \[1/s\] of an amplitude series `a` at times `t`: the slope of a
/// least-squares line through `ln a` while `a` lies between a millionth and a hundredth of its
/// largest value (the linear growth, before it saturates). NaN with fewer than three samples.
pub fn e_folding_rate(t: &[f64], a: &[f64]) -> f64 {
    let top = a.iter().cloned().fold(0.0, f64::max);
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(a)
        .filter(|(_, &v)| v > 1e-6 * top && v < 1e-2 * top)
        .map(|(&t, &v)| (t, v.ln()))
        .collect();
    let m = pts.len() as f64;
    if m < 3.0 {
        return f64::NAN;
    }
    let (st, sl) = pts
        .iter()
        .fold((0.0, 0.0), |(p, q), (t, l)| (p + t / m, q + l / m));
    let (num, den) = pts.iter().fold((0.0, 0.0), |(p, q), (t, l)| {
        (p + (t - st) * (l - sl), q + (t - st) * (t - st))
    });
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_displacement_costs_nothing_and_sound_is_stiff() {
        // k -> 0: every term vanishes; a longitudinal wave has omega^2 ~ c^2 k^2.
        let (e, _) = Lattice::Square.stiffness(1.5, 0.01, [1e-6, 0.0]);
        assert!(e.abs() < 1e-9, "{e}");
        let (g, _, _) = Lattice::Square.sums(1.5, [0.2, 0.0]);
        // Continuity's consistency: sum_r sin(k.r) grad W ~ -k (dx = 1) for small k.
        assert!((g[0] + 0.2).abs() < 0.02, "{g:?}");
        assert!(g[1].abs() < 1e-12);
    }

    #[test]
    fn the_nyquist_shear_mode_sees_no_sound() {
        // k = (pi, 0): sin(k.r) = 0 on every lattice vector, so G = 0 and M is the pressure
        // term alone, for any polarisation.
        let (g, _, _) = Lattice::Square.sums(1.3, [PI, 0.0]);
        assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12, "{g:?}");
    }

    #[test]
    fn growth_rate_fits_an_exponential() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let a: Vec<f64> = t
            .iter()
            .map(|&t| (1e-12 * (20.0 * t).exp()).min(1e-3))
            .collect();
        assert!((e_folding_rate(&t, &a) - 20.0).abs() < 1e-9);
    }
}
