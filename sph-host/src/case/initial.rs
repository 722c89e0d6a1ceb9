//! Initial conditions other than water at rest (`[initial]` in a case file): a solitary wave.
//!
//! The kernel starts every scene as a block of particles at rest on a lattice
//! ([`sph_kernel::Simulation::new`]); a wave is placed over that start by the host
//! ([`sph_kernel::Simulation::set_particle`]), so the kernel and every other scene are
//! unchanged. The wave's particles stand in the still block's columns (`nx` columns `sx` apart,
//! rows `sy` apart from `sy/2`, the spacings the kernel would give the block at rest), each
//! column `m_i` particles high: the still block's rows and the wave's local excess
//! `eta(x_i) / sy`, rounded along x by its running sum (every stretch of columns holds its
//! share of the wave to within half a particle; the far field is the still block exactly). The
//! kernel is given a block of `N = a b` particles with the same spacings (`a` columns, `b`
//! rows, `a sx` wide and `b sy` deep), `N` the nearest such product to the wave's own count
//! (`b` between `ny + 1` and `3 ny` rows), so the particle mass is the still block's. Those
//! particles are then moved to the wave's places.
//!
//! The wave (first-order Boussinesq, the shape KdV and Boussinesq share):
//!
//! - surface `eta(x) = A sech^2(k (x - x0))`, `k = sqrt(3 A / (4 D^3))`;
//! - celerity `c = sqrt(g (D + A))` (Rayleigh 1876);
//! - horizontal velocity uniform over the depth, `u = c eta / (D + eta)` (the mass flux of a
//!   wave of permanent form: `u (D + eta) = c eta`), vertical velocity from continuity
//!   `v = -y du/dx` (zero at the bed);
//! - density hydrostatic below the column's own top, `m s` for a column of `m` particles `s`
//!   apart from `s/2` (the still block's rule: zero pressure half a spacing above the top
//!   particle).
//!
//! The hyperbolic functions are libm's, as the kernel's: std's move with the C library's CPU
//! path, and the start is part of the state whose bits a run promises.
//!
//! The deeper block's vertical spacing `s` is its depth over the nearest whole number of rows,
//! as for any block (within half a spacing over the depth of dx: 3 % at 10 particles per
//! depth for a 15 % wave), so it can differ a little from the still block's.

use crate::error::InputError;
use sph_kernel::eos::Tait;
use sph_kernel::{Real, SceneConfig, Simulation};

/// A solitary wave's parameters (`[initial] wave = "solitary"`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solitary {
    /// Crest amplitude A above the still level \[m\] (`initial.amplitude`).
    pub amplitude: f64,
    /// Crest position x0 at t = 0 \[m\] (`initial.x0`).
    pub x0: f64,
}

impl Solitary {
    /// Wave number k = sqrt(3 A / (4 D^3)) \[1/m\] for still depth `depth`.
    pub fn k(&self, depth: f64) -> f64 {
        (3.0 * self.amplitude / (4.0 * depth * depth * depth)).sqrt()
    }

    /// Celerity c = sqrt(g (D + A)) \[m/s\].
    pub fn celerity(&self, g: f64, depth: f64) -> f64 {
        (g * (depth + self.amplitude)).sqrt()
    }

    /// Surface elevation eta(x) \[m\] and its slope d eta / dx.
    pub fn eta(&self, depth: f64, x: f64) -> (f64, f64) {
        let k = self.k(depth);
        let s = 1.0 / libm::cosh(k * (x - self.x0));
        let eta = self.amplitude * s * s;
        (eta, -2.0 * k * eta * libm::tanh(k * (x - self.x0)))
    }

    /// The wave's volume per unit width over `[a, b]` \[m^2\]: `A/k (tanh k(b-x0) - tanh k(a-x0))`.
    pub fn volume(&self, depth: f64, a: f64, b: f64) -> f64 {
        let k = self.k(depth);
        self.amplitude / k * (libm::tanh(k * (b - self.x0)) - libm::tanh(k * (a - self.x0)))
    }

    /// Checks the wave against its scene: an amplitude in (0, D/2], a crest inside the block,
    /// a crest below the tank's top, no plate or ramp (the wave is placed on a flat bed).
    pub fn check(&self, source: &str, cfg: &SceneConfig<'_>) -> Result<(), InputError> {
        let err = |key: &str, message: String| InputError {
            file: source.to_string(),
            key: key.to_string(),
            message,
        };
        let (a, d) = (self.amplitude, cfg.depth);
        if !(a.is_finite() && a > 0.0 && a <= 0.5 * d) {
            return Err(err(
                "initial.amplitude",
                format!("{a}: expected an amplitude > 0 m and at most half fluid.depth ({d} m)"),
            ));
        }
        if !(self.x0.is_finite() && self.x0 >= cfg.fluid_x0 && self.x0 <= cfg.fluid_x1) {
            return Err(err(
                "initial.x0",
                format!(
                    "{}: expected a crest inside the water, {} <= x0 <= {} m",
                    self.x0, cfg.fluid_x0, cfg.fluid_x1
                ),
            ));
        }
        if d + a >= cfg.tank_height {
            return Err(err(
                "initial.amplitude",
                format!(
                    "{a}: expected a crest below tank.height ({} m)",
                    cfg.tank_height
                ),
            ));
        }
        if cfg.plate.is_some() || cfg.ramp.is_some() {
            return Err(err(
                "initial.wave",
                "\"solitary\": expected a flat bed (no [plate] or [ramp] table, or enabled = false)"
                    .into(),
            ));
        }
        Ok(())
    }

    /// The still block's lattice: columns `nx`, rows `ny`, spacings `sx`, `sy`
    /// ([`sph_kernel::scene::lattice_counts`]).
    fn lattice(cfg: &SceneConfig<'_>) -> (usize, usize, f64, f64) {
        let width = cfg.fluid_x1 - cfg.fluid_x0;
        let (nx, ny) = sph_kernel::scene::lattice_counts(width, cfg.depth, cfg.dx);
        (nx, ny, width / nx as f64, cfg.depth / ny as f64)
    }

    /// The wave's local depth in rows of the still block, column by column.
    fn rows_wanted(&self, cfg: &SceneConfig<'_>) -> Vec<f64> {
        let (nx, _, sx, sy) = Self::lattice(cfg);
        (0..nx)
            .map(|i| {
                let x = cfg.fluid_x0 + (i as f64 + 0.5) * sx;
                (cfg.depth + self.eta(cfg.depth, x).0) / sy
            })
            .collect()
    }

    /// The kernel's block: `(a, b)` columns and rows, `a b` the nearest product to the wave's
    /// particle count with `b` in `ny + 1 ..= 3 ny` rows that fit under `tank.height` and `a`
    /// columns that fit in the tank (the fewest rows on a tie).
    fn block(&self, cfg: &SceneConfig<'_>) -> (usize, usize) {
        let (nx, ny, sx, sy) = Self::lattice(cfg);
        let total: f64 = self.rows_wanted(cfg).iter().sum();
        let mut best = (nx, ny + 1, f64::INFINITY);
        for b in ny + 1..=3 * ny {
            let a = (total / b as f64).round() as usize;
            let fits = (b as f64 * sy) < cfg.tank_height
                && cfg.fluid_x0 + a as f64 * sx <= cfg.tank_length;
            let off = (a as f64 * b as f64 - total).abs();
            if a >= 1 && fits && off < best.2 {
                best = (a, b, off);
            }
        }
        (best.0, best.1)
    }

    /// The configuration the kernel is given: a block of the wave's particle count on the still
    /// block's spacings (see the module documentation), and the speed of sound of the still
    /// depth (the case's, or 10 sqrt(g D)).
    pub fn block_config<'a>(&self, cfg: &SceneConfig<'a>) -> SceneConfig<'a> {
        let (_, _, sx, sy) = Self::lattice(cfg);
        let (a, b) = self.block(cfg);
        SceneConfig {
            fluid_x1: cfg.fluid_x0 + a as f64 * sx,
            depth: b as f64 * sy,
            c_s: Some(crate::case::resolved::speed_of_sound(cfg)),
            ..*cfg
        }
    }

    /// Particles per column of the still block, `n` in all (see the module documentation):
    /// the wave's excess over the still block's rows scaled to the particles the block has
    /// beyond them, then rounded along x by its running sum, so that every stretch of columns
    /// holds its own volume to within half a particle.
    pub fn columns(&self, cfg: &SceneConfig<'_>, n: usize) -> Vec<usize> {
        let (_, ny, _, _) = Self::lattice(cfg);
        let want = self.rows_wanted(cfg);
        let still = want.len() * ny;
        let excess: f64 = want.iter().map(|w| w - ny as f64).sum();
        let scale = if excess > 0.0 {
            n.saturating_sub(still) as f64 / excess
        } else {
            0.0
        };
        let mut m = Vec::with_capacity(want.len());
        let (mut sum, mut placed) = (0.0, 0usize);
        for w in &want {
            sum += (w - ny as f64) * scale;
            let upto = (sum + 0.5).floor().max(0.0) as usize;
            m.push(ny + upto.saturating_sub(placed));
            placed = placed.max(upto);
        }
        // The running sum ends at n - still up to rounding: the last column takes the rest.
        let total: usize = m.iter().sum();
        if let Some(last) = m.last_mut() {
            *last = (*last + n).saturating_sub(total);
        }
        m
    }

    /// Places the wave over a simulation built from [`Solitary::block_config`] of `cfg`
    /// (see the module documentation). Returns the particles placed.
    pub fn place<R: Real>(&self, cfg: &SceneConfig<'_>, sim: &mut Simulation<'_, R>) -> usize {
        let (d, g, rho0) = (cfg.depth, cfg.g, cfg.rho0);
        let c_s = crate::case::resolved::speed_of_sound(cfg);
        let (_, _, sx, sy) = Self::lattice(cfg);
        let cols = self.columns(cfg, sim.n_fluid());
        let c = self.celerity(g, d);
        // The particles' numbers in order; the p-th number takes the p-th place.
        let mut ids: Vec<u32> = sim.fluid().id.to_vec();
        ids.sort_unstable();
        let mut p = 0;
        for (i, &m) in cols.iter().enumerate() {
            let x = cfg.fluid_x0 + (i as f64 + 0.5) * sx;
            let (eta, slope) = self.eta(d, x);
            let u = c * eta / (d + eta);
            let du_dx = c * d * slope / ((d + eta) * (d + eta));
            let top = m as f64 * sy;
            for j in 0..m {
                let y = (j as f64 + 0.5) * sy;
                let rho = Tait::<f64>::hydrostatic_density(rho0, c_s, g, top - y);
                sim.set_particle(
                    ids[p] as usize,
                    R::from_f64(x),
                    R::from_f64(y),
                    R::from_f64(u),
                    R::from_f64(-y * du_dx),
                    R::from_f64(rho),
                );
                p += 1;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_hold_every_particle_and_follow_the_surface() {
        let w = Solitary {
            amplitude: 0.015,
            x0: 1.0,
        };
        let (d, dx) = (0.1, 0.01);
        let cfg = SceneConfig {
            tank_length: 3.0,
            tank_height: 0.3,
            fluid_x1: 3.0,
            depth: d,
            dx,
            ..SceneConfig::default()
        };
        let b = w.block_config(&cfg);
        let (a, rows) = sph_kernel::scene::lattice_counts(b.fluid_x1, b.depth, dx);
        // The block's spacings are the still block's: the same particle mass.
        assert!(
            (b.fluid_x1 / a as f64 - 0.01).abs() < 1e-12,
            "{}",
            b.fluid_x1
        );
        assert!((b.depth / rows as f64 - 0.01).abs() < 1e-12, "{}", b.depth);
        let cols = w.columns(&cfg, a * rows);
        assert_eq!(cols.len(), 300);
        assert_eq!(cols.iter().sum::<usize>(), a * rows);
        // The wave's volume, 2 A / k = 8.9e-3 m^2, is 89 particles: the block is within one.
        let extra = (a * rows) as f64 - 3000.0;
        assert!(
            (extra - w.volume(d, 0.0, 3.0) / 1e-4).abs() <= 1.0,
            "{extra}"
        );
        for (i, &m) in cols.iter().enumerate() {
            let x = (i as f64 + 0.5) * 0.01;
            let surface = d + w.eta(d, x).0;
            assert!((m as f64 * 0.01 - surface).abs() < 0.01, "column {i}: {m}");
        }
        // The far field is the still block; the crest column stands A/dx = 1.5 rows higher.
        assert!(cols[..10].iter().chain(&cols[190..]).all(|&m| m == 10));
        assert!(cols[100] == 11 || cols[100] == 12, "{}", cols[100]);
    }
}
