//! Target `ghosts`: `Walls::region`, `Walls::ghosts` (and `floor`, `contain`) against the rules
//! of SPEC 2.1-2.2, for arbitrary particles and an arbitrary plate.

use crate::ensure;
use crate::num::{non_finite, range, small_ulps, special_or, ulps};
use arbitrary::Arbitrary;
use sph_kernel::boundary::{mirror, region, Ghost, Walls};
use sph_kernel::dummies::Ramp;
use sph_kernel::motion::PlateState;

/// The fuzzer's raw input.
#[derive(Arbitrary, Debug, Clone)]
pub struct Input {
    /// Tank length selector and value.
    pub length: (u8, u32),
    /// Reach (2h) selector and value.
    pub reach: (u8, u32),
    /// Plate, if any.
    pub plate: Option<PlateIn>,
    /// Ramp, if any (used only for `floor`/`contain`: a ramp requires dummy walls, so the ghost
    /// checks run on the same walls without it).
    pub ramp: Option<(u8, u32, u32, u32)>,
    /// Particles.
    pub particles: Vec<ParticleIn>,
}

/// Raw plate.
#[derive(Arbitrary, Debug, Clone)]
pub struct PlateIn {
    /// x0: selector, value.
    pub x0: (u8, u32),
    /// x1: selector, value.
    pub x1: (u8, u32),
    /// top: selector, value.
    pub top: (u8, u32),
    /// velocity: selector, value.
    pub v: (u8, u32),
}

/// A raw coordinate: an anchor (wall, border, edge...) plus an offset.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Coord {
    /// Which anchor.
    pub anchor: u8,
    /// Which kind of offset.
    pub kind: u8,
    /// Offset value.
    pub off: u32,
}

/// A raw particle.
#[derive(Arbitrary, Debug, Clone)]
pub struct ParticleIn {
    /// x.
    pub x: Coord,
    /// y.
    pub y: Coord,
    /// Velocity x (selector, value).
    pub vx: (u8, u32),
    /// Velocity y (selector, value).
    pub vy: (u8, u32),
    /// A displacement for the `contain` check (a fraction of the reach in each direction).
    pub step: Option<(u32, u32)>,
}

/// A decoded particle: x, y, vx, vy, and a displacement for the `contain` check.
pub type Particle = (f64, f64, f64, f64, Option<(f64, f64)>);

/// Decoded walls and particles.
#[derive(Debug, Clone)]
pub struct Case {
    /// Walls (ramp always `None`).
    pub walls: Walls<f64>,
    /// The ramp for the `contain` check.
    pub ramp: Option<Ramp<f64>>,
    /// (x, y, vx, vy, displacement).
    pub particles: Vec<Particle>,
}

fn offset(c: Coord, r: f64, anchor: f64) -> f64 {
    let sign = if c.off & 1 == 0 { 1.0 } else { -1.0 };
    match c.kind % 8 {
        0 | 1 => anchor,
        2 => ulps(anchor, small_ulps(c.off as u8)),
        3 => anchor + range(c.off, -r, r),
        4 => anchor + range(c.off, -2.0 * r, 2.0 * r),
        5 => anchor + sign * range(c.off >> 1, 0.0, 1e-6) * r,
        // Exactly at the reach, give or take a few ulps.
        6 => anchor + sign * ulps(r, small_ulps((c.off >> 1) as u8)),
        _ => anchor + sign * r * range(c.off >> 1, 0.999, 1.001),
    }
}

impl Input {
    /// Decodes the raw input into finite walls (a plate at least 2 reach = 4h long, as
    /// `Scene::new` requires) and particles (some non-finite).
    pub fn decode(&self) -> Case {
        let length = special_or(
            self.length.0,
            &[1.0, 2.0, 5.5, 0.6],
            range(self.length.1, 0.05, 10.0),
        );
        let reach = special_or(
            self.reach.0,
            &[0.026, 0.039, 0.018, 0.0156],
            range(self.reach.1, 1e-4, 0.2),
        )
        .min(length / 4.0);
        let plate = self.plate.as_ref().map(|p| {
            // As `Scene::new` requires: at least 4h = 2 reach long, and against a wall or at
            // least 2h = reach from it (a narrower gap is refused).
            let span = 2.0 * reach;
            let x0 = if p.x0.0 % 2 == 0 {
                0.0
            } else {
                range(p.x0.1, reach, (length - span).max(reach))
            };
            let x1 = match p.x1.0 % 4 {
                0 => length,
                1 => (0.6f64).max(x0 + span),
                2 => x0 + span,
                _ => range(p.x1.1, x0 + span, (length - reach).max(x0 + span)),
            };
            // Within 2h of the right wall: against it.
            let x1 = if x1 > length - reach { length } else { x1 };
            let top = match p.top.0 % 8 {
                0 => 0.0,
                1 => f64::MIN_POSITIVE,
                2 => 5e-324,
                3 => reach,
                4 => 0.5 * reach,
                5 => 0.06,
                _ => range(p.top.1, 0.0, 0.5),
            };
            let v = special_or(p.v.0, &[0.0, 0.3, -0.3, -0.0], range(p.v.1, -5.0, 5.0));
            (x0, x1, PlateState { top, v })
        });
        let ramp = self.ramp.map(|(sel, a, b, c)| {
            // As `Scene::new` requires: x0 = 0 or at least 2h = reach from the left wall, a
            // slope at least 4h = 2 reach long, inside the tank.
            let x0 = match (sel % 3, plate) {
                (0, Some((_, x1, _))) if x1 <= length - 2.0 * reach => x1,
                (1, _) => 0.0,
                _ => range(a, reach, length - 2.0 * reach),
            };
            let len = range(b, 2.0 * reach, (length - x0).max(2.0 * reach)).min(length - x0);
            Ramp {
                x0,
                height: range(c, 1e-3, 0.3),
                length: len,
                // A sharp foot (the dummy ramp's) or a rounded one (the mirrored ramp's).
                foot: if (sel / 3) % 2 == 1 {
                    (1.5 * reach).min(0.5 * len)
                } else {
                    0.0
                },
            }
        });
        let walls = Walls {
            length,
            reach,
            plate,
            ramp: None,
        };
        let (x0, x1, top) = match plate {
            Some((x0, x1, s)) => (x0, x1, s.top),
            None => (0.6f64.min(length), 0.6f64.min(length), 0.0),
        };
        let particles = self
            .particles
            .iter()
            .take(64)
            .map(|p| {
                let ax = match p.x.anchor % 16 {
                    0 => 0.0,
                    1 => length,
                    2 => x0,
                    3 => x1,
                    4 => reach,
                    5 => length - reach,
                    6 => x1 + reach,
                    7 => x1 - reach,
                    8 => x0 - reach,
                    9 => x0 + reach,
                    10 if p.x.kind >= 250 => non_finite(p.x.kind),
                    _ => range(p.x.off, -0.1 * length, 1.1 * length),
                };
                let ay = match p.y.anchor % 12 {
                    0 => 0.0,
                    1 => top,
                    2 => reach,
                    3 => top + reach,
                    4 => top - reach,
                    5 => 0.5 * top,
                    6 if p.y.kind >= 250 => non_finite(p.y.kind),
                    _ => range(p.y.off, -0.1, top + 3.0 * reach + 0.1),
                };
                let (x, y) = (
                    if ax.is_finite() && p.x.anchor % 16 < 10 {
                        offset(p.x, reach, ax)
                    } else {
                        ax
                    },
                    if ay.is_finite() && p.y.anchor % 12 < 6 {
                        offset(p.y, reach, ay)
                    } else {
                        ay
                    },
                );
                let vel = |(s, u): (u8, u32)| match s {
                    0 => 0.0,
                    1 => -0.0,
                    250..=255 => non_finite(s),
                    _ => range(u, -10.0, 10.0),
                };
                let step = p.step.map(|(a, b)| {
                    (
                        range(a, -0.5 * reach, 0.5 * reach),
                        range(b, -0.5 * reach, 0.5 * reach),
                    )
                });
                (x, y, vel(p.vx), vel(p.vy), step)
            })
            .collect();
        Case {
            walls,
            ramp,
            particles,
        }
    }
}

/// The ghosts of one particle, with its region.
pub fn collect(w: &Walls<f64>, x: f64, y: f64, vx: f64, vy: f64) -> (u8, Vec<Ghost<f64>>) {
    let reg = w.region(x, y);
    let mut g = Vec::new();
    w.ghosts(x, y, vx, vy, reg, |gh| g.push(gh));
    (reg, g)
}

/// A mirror level: `None` = coordinate kept.
type Level = Option<f64>;

/// Whether mirroring `g` back across (`ax`, `ay`) gives the particle, to `tol`.
fn back_to(g: &Ghost<f64>, x: f64, y: f64, ax: Level, ay: Level, tol: f64) -> bool {
    let okx = match ax {
        None => g.x == x,
        Some(l) => (mirror(l, g.x) - x).abs() <= tol,
    };
    let oky = match ay {
        None => g.y == y,
        Some(l) => (mirror(l, g.y) - y).abs() <= tol,
    };
    okx && oky && (ax.is_some() || ay.is_some())
}

/// The velocity of the solid under `x` (for the bed mirror): the plate's while it is flush with
/// the bed and `x` is over it (`x0 < x < x1`, a border against a tank wall belonging to the
/// plate), else 0.
fn bed_velocity(w: &Walls<f64>, x: f64) -> f64 {
    match w.plate {
        Some((x0, x1, s))
            if s.top <= 0.0 && (x < x1 || x1 >= w.length) && (x > x0 || x0 <= 0.0) =>
        {
            s.v
        }
        _ => 0.0,
    }
}

/// Whether the point is outside the fluid domain (beyond an end wall, at or below the bed, or
/// inside the plate), allowing `tol` of rounding.
pub fn outside_fluid(w: &Walls<f64>, gx: f64, gy: f64, tol: f64) -> bool {
    if gx <= tol || gx >= w.length - tol || gy <= tol {
        return true;
    }
    match w.plate {
        Some((x0, x1, s)) => gx >= x0 - tol && gx <= x1 + tol && gy <= s.top + tol,
        None => false,
    }
}

/// Whether (x, y) is in the fluid domain as the kernel defines it (`contain` and the step's
/// check): inside the tank, not below the solid under it.
pub fn in_domain(w: &Walls<f64>, x: f64, y: f64) -> bool {
    x >= 0.0 && x <= w.length && y >= w.floor(x)
}

/// All invariants of the ghosts of one particle (see the README). Non-finite input: only "no
/// panic".
pub fn check_particle(w: &Walls<f64>, x: f64, y: f64, vx: f64, vy: f64) -> Result<(), String> {
    let (reg, gs) = collect(w, x, y, vx, vy);
    let _ = w.floor(x);
    if !(x.is_finite() && y.is_finite() && vx.is_finite() && vy.is_finite()) {
        return Ok(());
    }
    let (l, r) = (w.length, w.reach);
    let (px0, px1, ps) = match w.plate {
        Some((a, b, s)) => (a, b, s),
        None => (f64::NAN, f64::NAN, PlateState { top: 0.0, v: 0.0 }),
    };
    let top = ps.top;
    let scale = 1f64.max(x.abs()).max(y.abs()).max(l).max(top.abs());
    let tol = 16.0 * f64::EPSILON * scale;
    let vtol = 16.0 * f64::EPSILON * 1f64.max(vx.abs()).max(vy.abs()).max(ps.v.abs());
    let ctx = || {
        format!(
            "particle ({x:e}, {y:e}) v ({vx:e}, {vy:e}) region {reg}, walls {w:?}, ghosts {gs:?}"
        )
    };

    // Every ghost: a mirror image across some wall (or a corner/edge point) whose velocity obeys
    // the slip rule, tagged 0 or with the particle's region.
    let xlevels: [Level; 5] = [None, Some(0.0), Some(l), Some(px0), Some(px1)];
    let ylevels: [Level; 3] = [None, Some(0.0), Some(top)];
    for g in &gs {
        ensure!(
            g.tag == region::NONE || g.tag == reg,
            "ghost tag {} is neither 0 nor the particle's region: {}",
            g.tag,
            ctx()
        );
        let mut found = false;
        for ax in xlevels {
            for ay in ylevels {
                if ax.is_some_and(f64::is_nan) || !back_to(g, x, y, ax, ay, tol) {
                    continue;
                }
                let vx_ok = match ax {
                    None => g.vx == vx,
                    Some(_) => (g.vx - (0.0 - vx)).abs() <= vtol,
                };
                let vy_ok = match ay {
                    None => g.vy == vy,
                    Some(lvl) => {
                        let uw = if lvl == top && top > 0.0 {
                            ps.v
                        } else {
                            bed_velocity(w, x)
                        };
                        (g.vy - (uw + uw - vy)).abs() <= vtol
                    }
                };
                found |= vx_ok && vy_ok;
            }
        }
        ensure!(
            found,
            "ghost {g:?} is no slip mirror image of the particle across any wall: {}",
            ctx()
        );
    }

    let plate_edge = matches!(w.plate, Some((_, _, s)) if s.top > 0.0);
    if !plate_edge {
        ensure!(
            reg == region::NONE,
            "region {reg} without a raised plate: {}",
            ctx()
        );
    }
    if !in_domain(w, x, y) {
        return Ok(());
    }

    // Regions (SPEC 2.2): TOP above the plate, FACE beside it below its top, DIAG beyond the
    // edge above the top.
    match reg {
        region::NONE => ensure!(!plate_edge, "no region next to a raised plate: {}", ctx()),
        region::TOP => ensure!(
            y >= top && (x < px1 || px1 >= l) && (x > px0 || px0 <= 0.0),
            "TOP region but not above the plate: {}",
            ctx()
        ),
        region::RIGHT_FACE => ensure!(x >= px1 && y < top, "RIGHT_FACE misplaced: {}", ctx()),
        region::RIGHT_DIAG => ensure!(x >= px1 && y >= top, "RIGHT_DIAG misplaced: {}", ctx()),
        region::LEFT_FACE => ensure!(x <= px0 && y < top, "LEFT_FACE misplaced: {}", ctx()),
        region::LEFT_DIAG => ensure!(x <= px0 && y >= top, "LEFT_DIAG misplaced: {}", ctx()),
        _ => return Err(format!("unknown region {reg}: {}", ctx())),
    }

    // Every ghost of an in-domain particle lies outside the fluid domain, and within 2 reach of
    // the particle along each axis (the particle is within reach of the wall it mirrors).
    for g in &gs {
        ensure!(
            outside_fluid(w, g.x, g.y, tol),
            "ghost {g:?} lies inside the fluid domain: {}",
            ctx()
        );
        ensure!(
            (g.x - x).abs() <= 2.0 * r + tol && (g.y - y).abs() <= 2.0 * r + tol,
            "ghost {g:?} farther than 2 reach from its particle (wall beyond reach): {}",
            ctx()
        );
    }

    // Coverage: each wall strictly within reach has its ghost.
    let near = |d: f64| d < r * (1.0 - 1e-9);
    let need = |ax: Level, ay: Level, what: &str| -> Result<(), String> {
        ensure!(
            gs.iter().any(|g| back_to(g, x, y, ax, ay, tol)),
            "missing ghost across {what}: {}",
            ctx()
        );
        Ok(())
    };
    let (near_l, near_r) = (near(x), near(l - x));
    if near_l {
        need(Some(0.0), None, "the left wall")?;
    }
    if near_r {
        need(Some(l), None, "the right wall")?;
    }
    let (lvl, what) = if reg == region::TOP {
        (top, "the plate top")
    } else {
        (0.0, "the bed")
    };
    if near(y - lvl) {
        need(None, Some(lvl), what)?;
        if near_l {
            need(Some(0.0), Some(lvl), "the left corner")?;
        }
        if near_r {
            need(Some(l), Some(lvl), "the right corner")?;
        }
    }
    let edge = match reg {
        region::RIGHT_FACE | region::RIGHT_DIAG => Some(px1),
        region::LEFT_FACE | region::LEFT_DIAG => Some(px0),
        _ => None,
    };
    if let Some(e) = edge {
        if reg == region::RIGHT_FACE || reg == region::LEFT_FACE {
            if near((x - e).abs()) {
                need(Some(e), None, "the plate face")?;
                if near(y) {
                    need(Some(e), Some(0.0), "the corner of face and bed")?;
                }
            }
        } else if near(((x - e) * (x - e) + (y - top) * (y - top)).sqrt()) {
            need(Some(e), Some(top), "the plate's edge point")?;
        }
    }
    Ok(())
}

/// `contain`: a particle in the domain is left alone; a particle moved by less than h (half the
/// reach: a step moves a particle by less than `cfl h`) from an in-domain position is put back
/// in the domain.
pub fn check_contain(
    w: &Walls<f64>,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    step: Option<(f64, f64)>,
) -> Result<(), String> {
    let mut q = (x, y, vx, vy);
    let hit = w.contain(x, &mut q);
    if !(x.is_finite() && y.is_finite() && vx.is_finite() && vy.is_finite()) {
        return Ok(());
    }
    if !in_domain(w, x, y) {
        return Ok(());
    }
    ensure!(
        !hit && q == (x, y, vx, vy),
        "contain moved an in-domain particle ({x:e}, {y:e}) to {q:?}: {w:?}"
    );
    if let Some((sx, sy)) = step {
        let mut q = (x + sx, y + sy, vx, vy);
        w.contain(x, &mut q);
        ensure!(
            in_domain(w, q.0, q.1),
            "contain left a particle outside: from ({x:e}, {y:e}) moved by ({sx:e}, {sy:e}) to ({:e}, {:e}), walls {w:?}",
            q.0,
            q.1
        );
    }
    Ok(())
}

/// Runs every check on a decoded case.
pub fn check_case(c: &Case) -> Result<(), String> {
    let with_ramp = Walls {
        ramp: c.ramp,
        ..c.walls
    };
    for &(x, y, vx, vy, step) in &c.particles {
        check_particle(&c.walls, x, y, vx, vy)?;
        check_contain(&c.walls, x, y, vx, vy, step)?;
        // With a ramp (dummy walls): no panic, and contain as above.
        let _ = with_ramp.region(x, y);
        check_contain(&with_ramp, x, y, vx, vy, step)?;
    }
    Ok(())
}
