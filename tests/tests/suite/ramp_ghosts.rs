//! The mirrored ramp's ghost geometry (SPEC 3.3, `ramp.walls = "mirror"`), through
//! `Walls::ghosts`: mirror of a mirror across the slope, ghosts inside the solid, every particle
//! near the slope with its mirror, and the kernel sum next to the ramp. (Moved out of the
//! no_std kernel crate: these tests collect points in growable vectors.)

use sph_kernel::boundary::{Ghost, Walls};
use sph_kernel::dummies::Ramp;
use sph_kernel::motion::PlateState;
use sph_kernel::wendland::WendlandC2;

const DX: f64 = 0.01;
const H: f64 = 1.5 * DX;

/// The paper's ramp against a plate 0-0.6 m whose top is at `top`, in a 2 m tank, its foot
/// rounded as the scene rounds a mirrored ramp's.
fn walls(top: f64) -> Walls<f64> {
    Walls {
        length: 2.0,
        reach: 2.0 * H,
        plate: Some((0.0, 0.6, PlateState { top, v: 0.0 })),
        ramp: Some(Ramp {
            x0: 0.6,
            height: 0.06,
            length: 0.224,
            // As the scene rounds the mirrored ramp's foot: 3h.
            foot: 3.0 * H,
        }),
    }
}

/// All ghosts of a fluid particle at (x, y).
fn ghosts_of(w: &Walls<f64>, x: f64, y: f64, vx: f64, vy: f64) -> Vec<Ghost<f64>> {
    let mut g = Vec::new();
    w.ghosts(x, y, vx, vy, w.region(x, y), |gh| g.push(gh));
    g
}

/// A lattice of fluid positions at spacing `dx` over the ramp's neighbourhood (0.4-1.0 m),
/// above the floor by at least `dx/2` (as the initial state), jittered by `jitter`.
fn fluid(w: &Walls<f64>, dx: f64, jitter: f64) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    let (nx, ny, _) = w.ramp.unwrap().normal();
    for i in 0..(0.6 / dx) as usize {
        for j in 0..(0.2 / dx) as usize {
            // A deterministic jitter, different for each point.
            let k = (i * 7919 + j * 104_729) % 1000;
            let e = jitter * (k as f64 / 1000.0 - 0.5);
            let (x, y) = (0.4 + (i as f64 + 0.5) * dx + e, (j as f64 + 0.5) * dx - e);
            let r = w.ramp.unwrap();
            let (d, _) = r.slope_coordinates(nx, ny, x, y);
            // Over the straight slope (short of the foot's arc, where the floor is the arc).
            let arc_start = r.x0 + r.length - r.foot * r.length / r.normal().2;
            let over = x >= r.x0 && x < arc_start;
            if y >= w.floor(x) + 0.5 * dx && (!over || d >= 0.5 * dx) {
                v.push((x, y));
            }
        }
    }
    v
}

#[test]
fn a_mirror_across_the_slope_of_a_mirror_is_the_particle() {
    let r = walls(0.0).ramp.unwrap();
    let (nx, ny, _) = r.normal();
    for &(x, y, vx, vy) in &[
        (0.7, 0.05, 0.3, -0.2),
        (0.61, 0.09, -1.0, 0.5),
        (0.83, 0.001, 0.0, 0.0),
        (0.75, 0.04, 2.0, 2.0),
    ] {
        let (gx, gy, gvx, gvy) = r.reflect(nx, ny, x, y, vx, vy);
        let (d, s) = r.slope_coordinates(nx, ny, x, y);
        let (gd, gs) = r.slope_coordinates(nx, ny, gx, gy);
        assert!((gd + d).abs() < 1e-15 && (gs - s).abs() < 1e-15, "{x} {y}");
        // Normal velocity reversed, tangential kept.
        let (un, gun) = (vx * nx + vy * ny, gvx * nx + gvy * ny);
        let (ut, gut) = (vx * ny - vy * nx, gvx * ny - gvy * nx);
        assert!((gun + un).abs() < 1e-14 && (gut - ut).abs() < 1e-14);
        let back = r.reflect(nx, ny, gx, gy, gvx, gvy);
        for (a, b) in [(back.0, x), (back.1, y), (back.2, vx), (back.3, vy)] {
            assert!((a - b).abs() < 1e-14, "{a} != {b}");
        }
    }
}

#[test]
fn ramp_ghosts_lie_inside_the_solid() {
    for top in [0.0, 0.02, 0.045, 0.06] {
        let w = walls(top);
        for &(x, y) in &fluid(&w, 0.004, 0.003) {
            for g in ghosts_of(&w, x, y, 0.1, -0.3) {
                assert!(
                    g.y < w.floor(g.x) || g.x <= 0.0,
                    "top {top}: ghost {g:?} of ({x}, {y}) is in the fluid"
                );
            }
        }
    }
}

#[test]
fn every_particle_near_the_slope_has_its_mirror() {
    for top in [0.0, 0.03, 0.06] {
        let w = walls(top);
        let r = w.ramp.unwrap();
        let (nx, ny, len) = r.normal();
        let mut checked = 0;
        for &(x, y) in &fluid(&w, 0.005, 0.004) {
            let (d, s) = r.slope_coordinates(nx, ny, x, y);
            // The straight slope, short of the rounded foot (its own test below).
            if !(d >= 0.0 && d < w.reach && (0.0..=len - r.foot).contains(&s)) {
                continue;
            }
            let (gx, gy, gvx, gvy) = r.reflect(nx, ny, x, y, 0.1, -0.3);
            // Under the top the slope's ghosts share the solid with the face's, down to the
            // face's line: a slope ghost right of it carries some of a particle's mass.
            if gx <= r.x0 {
                continue;
            }
            checked += 1;
            let g = ghosts_of(&w, x, y, 0.1, -0.3);
            assert!(
                g.iter()
                    .any(|g| (g.x, g.y, g.vx, g.vy) == (gx, gy, gvx, gvy) && g.w > 0.0),
                "top {top}: ({x}, {y}) has no slope ghost: {g:?}"
            );
        }
        assert!(checked > 100, "{checked}");
    }
}

#[test]
fn the_ghosts_fill_the_ramp_without_holes_or_overlaps() {
    // The kernel sum sum_b (ds^2) W_ab over fluid and ghosts is about 1 for a particle in the
    // bulk; next to the ramp a hole would make it smaller and an overlap larger. The fluid
    // is a lattice four times finer than the kernel's dx, so that the staircase of a lattice
    // along the slope does not hide the result; checked for every particle within 2h of the
    // ramp, with the plate's top at the bed, half way up and at the ramp's top.
    let (dx, ds) = (0.01, 0.0025);
    let k = WendlandC2::<f64>::new(1.5 * dx);
    let reach = 3.0 * dx;
    for top in [0.0, 0.03, 0.06] {
        let w = Walls {
            reach,
            ..walls(top)
        };
        let f = fluid(&w, ds, 0.0);
        // Each point with its share of a particle's mass (a ghost under the ramp's top may
        // carry less than all of it).
        let mut pts: Vec<(f64, f64, f64)> = f.iter().map(|&(x, y)| (x, y, 1.0)).collect();
        for &(x, y) in &f {
            for g in ghosts_of(&w, x, y, 0.0, 0.0) {
                pts.push((g.x, g.y, g.w));
            }
        }
        let (mut lo, mut hi) = (f64::MAX, 0.0_f64);
        let r = w.ramp.unwrap();
        let (nx, ny, _) = r.normal();
        for &(x, y) in f.iter().step_by(3) {
            let (d, _) = r.slope_coordinates(nx, ny, x, y);
            let foot_end = 0.824 + r.foot;
            let near = (x > 0.6 && x < foot_end + reach && (d < reach || y < w.floor(x) + reach))
                || (x <= 0.6 && x > 0.6 - reach && y < 0.06 + reach);
            // Away from the free surface of this block (y < 0.2) and the flat bed beyond the
            // foot's arc.
            if !near || y > 0.15 || (x > foot_end && y < reach) {
                continue;
            }
            let sum: f64 = pts
                .iter()
                .filter(|&&(px, py, _)| (px - x).abs() < reach && (py - y).abs() < reach)
                .map(|&(px, py, m)| m * k.w(((px - x) * (px - x) + (py - y) * (py - y)).sqrt()))
                .sum::<f64>()
                * ds
                * ds;
            lo = lo.min(sum);
            hi = hi.max(sum);
        }
        println!("top {top}: kernel sum next to the ramp in [{lo:.3}, {hi:.3}]");
        // The lattice's staircase along the slope leaves gaps up to 3 ds wide next to it
        // (measured: the sum dips to 0.87 there, and to 0.82 over the foot's arc, where the
        // lattice's rows meet the arc rising from the bed); a missing or doubled wall is far
        // outside this band (measured: 0.51 without the slope's ghosts, 1.41 with every
        // ghost under the top carrying a whole particle's mass instead of its share).
        assert!(lo > 0.8 && hi < 1.1, "top {top}: [{lo}, {hi}]");
    }
}

/// The points at distance `d` from the wall made of the bed, the foot's arc and the slope of
/// `r`, walked from the bed (`from` beyond the arc's end) up the slope (`from` beyond the arc's
/// other end), `n` per metre of wall: (x, y) and the wall point under each.
fn along_the_foot(r: &Ramp<f64>, d: f64, from: f64, n: f64) -> Vec<((f64, f64), (f64, f64))> {
    let (nx, ny, len) = r.normal();
    let (cx, cy, radius) = r.foot_arc(len);
    let mut v = Vec::new();
    let steps = |l: f64| (l * n).round() as usize;
    // The bed, right to left up to the arc's end at x = cx.
    for i in 0..steps(from) {
        let x = cx + from - i as f64 / n;
        v.push(((x, d), (x, 0.0)));
    }
    // The arc, from straight below its centre to its end normal on the slope, -n.
    let (a0, a1) = (-std::f64::consts::FRAC_PI_2, (-ny).atan2(-nx));
    let k = steps((a1 - a0).abs() * radius);
    for i in 0..k {
        let a = a0 + (a1 - a0) * i as f64 / k as f64;
        let (ex, ey) = (a.cos(), a.sin());
        v.push((
            (cx + (radius - d) * ex, cy + (radius - d) * ey),
            (cx + radius * ex, cy + radius * ey),
        ));
    }
    // The slope, from the arc's end up the slope.
    let (tx, ty) = (-r.length / len, r.height / len);
    let (sx, sy) = (cx + radius * (-nx), cy + radius * (-ny));
    for i in 0..=steps(from) {
        let t = i as f64 / n;
        let (wx, wy) = (sx + t * tx, sy + t * ty);
        v.push(((wx + d * nx, wy + d * ny), (wx, wy)));
    }
    v
}

#[test]
fn past_the_rounded_foot_a_particle_keeps_one_image_that_moves_with_it() {
    // Walked at a fixed distance from the wall from the bed round the foot and up the slope,
    // 1 mm at a time: exactly one ghost, at the particle's distance from the wall (to the
    // area-keeping radius's d^2 / R on the arc), and it never jumps by more than the walk's
    // step and that second-order term. The sharp foot fails this: right of its corner a
    // particle near both walls has a bed ghost, a slope ghost and the corner's point image.
    let w = Walls {
        plate: None,
        ..walls(0.0)
    };
    let r = w.ramp.unwrap();
    let (_, _, len) = r.normal();
    let (_, _, radius) = r.foot_arc(len);
    let step = 1e-3;
    for d in [0.1 * H, 0.5 * H, H, 1.9 * H] {
        let mut last: Option<(f64, f64)> = None;
        let path = along_the_foot(&r, d, 0.05, 1.0 / step);
        assert!(path.len() > 150, "{}", path.len());
        for &((x, y), (wx, wy)) in &path {
            let g = ghosts_of(&w, x, y, 0.0, 0.0);
            assert_eq!(
                g.len(),
                1,
                "d {d}: ({x}, {y}) has {} ghosts: {g:?}",
                g.len()
            );
            let (gx, gy) = (g[0].x, g[0].y);
            let dg = ((gx - wx) * (gx - wx) + (gy - wy) * (gy - wy)).sqrt();
            let second = d * d / radius;
            assert!(
                (dg - d).abs() <= second + 1e-12,
                "d {d}: the ghost of ({x}, {y}) is {dg} from the wall"
            );
            if let Some((px, py)) = last {
                let jump = ((gx - px) * (gx - px) + (gy - py) * (gy - py)).sqrt();
                assert!(
                    jump <= 1.1 * step * (radius + d) / (radius - d) + second + 1e-12,
                    "d {d}: the ghost jumps by {jump} at ({x}, {y})"
                );
            }
            last = Some((gx, gy));
        }
    }
    // The sharp foot: three ghosts right of the corner.
    let sharp = Walls {
        ramp: Some(Ramp { foot: 0.0, ..r }),
        ..w
    };
    let x = 0.824 + 0.2 * H;
    assert_eq!(ghosts_of(&sharp, x, H, 0.0, 0.0).len(), 3);
}

/// `sum_g w_g W(|p - g|)` over the ghosts of one particle at (x, y), at each probe point `p`.
fn ghost_field(
    w: &Walls<f64>,
    k: &WendlandC2<f64>,
    (x, y): (f64, f64),
    probes: &[(f64, f64)],
) -> Vec<f64> {
    let g = ghosts_of(w, x, y, 0.0, 0.0);
    probes
        .iter()
        .map(|&(px, py)| {
            g.iter()
                .map(|g| g.w * k.w(((px - g.x) * (px - g.x) + (py - g.y) * (py - g.y)).sqrt()))
                .sum()
        })
        .collect()
}

#[test]
fn under_the_top_a_particle_s_ghosts_change_continuously_as_it_moves() {
    // The face's and the slope's ghosts share the solid under the ramp's convex top: each
    // fades out where it would leave the solid or the other wall's take over. So what a
    // neighbour sees of a particle's ghosts (their kernel sum, weighted by their shares, at
    // probe points in the fluid round the top) changes by O(step) when the particle steps,
    // however it passes the top: no ghost appears or vanishes inside a neighbour's support.
    // (A ghost kept or dropped whole at a line through the solid jumps there by W, about
    // 0.1 / h^2 at q = 1.)
    let w = walls(0.0);
    let k = WendlandC2::<f64>::new(H);
    let r = w.ramp.unwrap();
    let (nx, ny, _) = r.normal();
    let (xr, hr) = (r.x0, r.height);
    let reach = w.reach;
    // Probes in the fluid within 2h of the top.
    let mut probes = Vec::new();
    for i in 0..=24 {
        for j in 0..=24 {
            let (px, py) = (
                xr - reach + i as f64 * reach / 12.0,
                hr - reach + j as f64 * reach / 12.0,
            );
            let (d, _) = r.slope_coordinates(nx, ny, px, py);
            let fluid = px < xr || d > 0.0;
            if fluid && (px - xr).hypot(py - hr) < reach {
                probes.push((px, py));
            }
        }
    }
    // Paths past the top: along the face's side at heights under the top, along the slope
    // at distances from it, and up past the top's level beside the face.
    let step = 1.0e-6;
    type Path = Box<dyn Fn(f64) -> (f64, f64)>;
    let mut paths: Vec<Path> = Vec::new();
    for f in [0.1, 0.3, 0.6, 0.9] {
        paths.push(Box::new(move |t| (xr - 1.0e-4 - reach * t, hr - f * DX)));
        let d = f * DX;
        paths.push(Box::new(move |t| {
            let s = 3.0 * H * t;
            // Slope coordinates back to (x, y): the slope runs from the top along (ny, -nx).
            (xr + s * ny + d * nx, hr - s * nx + d * ny)
        }));
        if f >= 0.3 {
            // (Closer to the face the shares turn steeply round the corner, as 1 / distance.)
            paths.push(Box::new(move |t| {
                (xr - f * DX, hr - reach + 2.0 * reach * t)
            }));
        }
    }
    let inv_h2 = 1.0 / (H * H);
    let mut worst = 0.0_f64;
    let mut images = 0usize;
    for path in &paths {
        let n = (reach / step) as usize;
        let mut prev = ghost_field(&w, &k, path(0.0), &probes);
        for m in 1..=n {
            let p = path(m as f64 / n as f64);
            if (p.0 - xr).hypot(p.1 - hr) < 0.1 * DX {
                // The corner itself: the shares meet there.
                prev = ghost_field(&w, &k, p, &probes);
                continue;
            }
            let now = ghost_field(&w, &k, p, &probes);
            images += ghosts_of(&w, p.0, p.1, 0.0, 0.0).len();
            for (a, b) in now.iter().zip(&prev) {
                worst = worst.max((a - b).abs() / inv_h2);
            }
            prev = now;
        }
    }
    assert!(images > 0);
    println!("largest change of a ghost's kernel sum for a step of {step} m: {worst:.2e} / h^2");
    // Measured 7.3e-4 / h^2, from the shares' slopes near the corner (|grad W| times the step
    // is 8e-5 / h^2); a ghost kept whole on one side of the bisector and dropped on the
    // other instead jumps by 0.54 / h^2.
    assert!(worst < 1.0e-3, "{worst} / h^2");
}
