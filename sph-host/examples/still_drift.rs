//! The still tank's free surface over time, with each suspect of a drifting level switched on
//! or off: `cargo run --release -p sph-host --example still_drift -- [KEY=VALUE ...]`.
//!
//! Keys (defaults in brackets): `ppd` particles per depth \[40\], `depth` \[0.2\] m, `length`
//! \[0.5\] m, `t_end` \[3\] s, `every` \[0.25\] s between printed rows, `h_over_dx` \[1.5\],
//! `xsph` eps or `off` \[0.5\], `shepard` period or `0` \[10\], `visc` `none` | `laminar` |
//! `artificial` \[laminar\], `alpha` \[0.01\], `integ` `verlet` | `euler` | `symplectic`
//! \[verlet\], `euler_every` \[40\], `walls` `ghost` | `dummy` \[ghost\], `filter`
//! `shepard` | `mls` \[shepard\] (the filter run every `shepard` steps), `cfl` \[0.2\],
//! `diffusion` `none` | `molteni` | `fourtakas` \[none\], `delta` \[0.1\].
//!
//! Each row: t \[s\]; the gauges' level (three gauges at a quarter, half and three quarters of
//! the tank) against the still-water depth D (SPEC 3.4) and against their own level at t = 0
//! (mean, min and max over the gauges, mm); the top and second particle rows' mean height
//! change (mm), their mean gap over dx; the top row's mean pressure over rho0 g dx; the fastest
//! particle (mm/s) and where it is (m). The last line: the drift rate of the t = 0 referenced level (mm/s, a least
//! squares line through all rows).

mod common;

use sph_host::run::HostStore;
use sph_kernel::{Arith, Scene, Sequential};

fn main() {
    let args = common::Args::from_env();
    let mut gauges = [0.0; 3];
    let c = common::still_tank(&args, &mut gauges);
    let (depth, length, dx) = (c.depth, c.tank_length, c.dx);
    let (t_end, every) = (args.num("t_end", "3"), c.gauge_interval);
    let scene = Scene::<f64>::new(&c).expect("a valid scene");
    let mut store = HostStore::for_scene(&scene);
    let mut sim = store
        .simulation(scene)
        .expect("buffers sized for the scene");
    // Rows of the initial lattice by particle number: height of each particle at t = 0.
    let n = sim.n_fluid();
    let mut y0 = vec![0.0; n];
    {
        let f = sim.fluid();
        for s in 0..n {
            y0[f.id[s] as usize] = f.y[s];
        }
    }
    let top = y0.iter().cloned().fold(f64::MIN, f64::max);
    let row = |y: f64| ((top - y) / dx + 0.5) as usize; // 0 = top row
    let (rho0, g) = (c.rho0, c.g);
    let mut level0: Option<Vec<f64>> = None;
    let (mut ts, mut ds) = (Vec::new(), Vec::new());
    println!(
        "# ppd {} dx {dx} depth {depth} length {length} {:?}",
        depth / dx,
        args.0
    );
    println!(
        "#   t_s  lvD_mean lvD_min lvD_max  lv0_mean lv0_min lv0_max  top_mm row2_mm gap_dx \
         p_top  umax_mm_s at_x at_y"
    );
    loop {
        let stepped = sim.step(&Sequential);
        if let Err(e) = stepped {
            println!("# failed: {e}");
            break;
        }
        let Some(s) = sim.gauge_sample() else {
            if sim.time().to_f64() > t_end + every {
                break;
            }
            continue;
        };
        let t = s.t;
        let y: Vec<f64> = s.y.iter().map(|v| v.to_f64()).collect();
        let l0 = level0.get_or_insert_with(|| y.clone()).clone();
        let vs_d: Vec<f64> = y.iter().map(|v| (v - depth) * 1e3).collect();
        let vs_0: Vec<f64> = y.iter().zip(&l0).map(|(v, a)| (v - a) * 1e3).collect();
        let stats = |v: &[f64]| {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let min = v.iter().cloned().fold(f64::MAX, f64::min);
            let max = v.iter().cloned().fold(f64::MIN, f64::max);
            (mean, min, max)
        };
        let f = sim.fluid();
        let (mut s0, mut s1, mut n0, mut n1, mut p0, mut umax) = (0.0, 0.0, 0, 0, 0.0, 0.0f64);
        let mut at = (0.0, 0.0);
        for k in 0..n {
            let id = f.id[k] as usize;
            let r = row(y0[id]);
            if r == 0 {
                s0 += f.y[k] - y0[id];
                p0 += f.p[k];
                n0 += 1;
            } else if r == 1 {
                s1 += f.y[k] - y0[id];
                n1 += 1;
            }
            let u = (f.vx[k] * f.vx[k] + f.vy[k] * f.vy[k]).sqrt();
            if u > umax {
                (umax, at) = (u, (f.x[k], f.y[k]));
            }
        }
        let (d0, d1) = (s0 / n0 as f64, s1 / n1 as f64);
        let (a, b) = (stats(&vs_d), stats(&vs_0));
        println!(
            "{t:7.3} {:8.3} {:7.3} {:7.3}  {:8.3} {:7.3} {:7.3}  {:6.3} {:7.3} {:6.4} {:6.3} {:8.3} {:.3} {:.3}",
            a.0,
            a.1,
            a.2,
            b.0,
            b.1,
            b.2,
            d0 * 1e3,
            d1 * 1e3,
            1.0 + (d0 - d1) / dx,
            p0 / n0 as f64 / (rho0 * g * dx),
            umax * 1e3,
            at.0,
            at.1
        );
        ts.push(t);
        ds.push(b.0);
        if t >= t_end - 1e-9 {
            break;
        }
    }
    // Least-squares slope of the t = 0 referenced mean level.
    let m = ts.len() as f64;
    let (st, sd) = (ts.iter().sum::<f64>() / m, ds.iter().sum::<f64>() / m);
    let (mut num_, mut den) = (0.0, 0.0);
    for (t, d) in ts.iter().zip(&ds) {
        num_ += (t - st) * (d - sd);
        den += (t - st) * (t - st);
    }
    println!("# drift_rate_mm_per_s {:.4}", num_ / den);
}
