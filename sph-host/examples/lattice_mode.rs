//! The lattice modes of a still tank as they grow: `cargo run --release -p sph-host --example
//! lattice_mode -- [KEY=VALUE ...]`, with the keys of `still_drift` (`ppd`, `depth`, `length`,
//! `h_over_dx`, `xsph`, `shepard`, `visc`, `alpha`, `integ`, `walls`, `filter`, `diffusion`,
//! `delta`, `cfl`), `t_end` \[3\] s and `every` \[0.02\] s between rows.
//!
//! The shear modes of the square lattice that a pressure can drive (`sph_host::analysis::lattice`):
//! rows sliding horizontally against each other and columns sliding vertically. Each row: t
//! \[s\]; the RMS over the initial lattice rows of each row's mean horizontal velocity (mm/s)
//! and the vertical wavenumber over pi/dx of the largest Fourier component of those means; the
//! same for the columns' mean vertical velocity (less the tank's mean) along x; the fastest
//! particle (mm/s). Then each amplitude's measured e-folding rate (1/s, while it grows from a
//! millionth to a hundredth of its largest value) beside the analysis's: the least stable mode
//! of the infinite lattice at the bed's hydrostatic pressure and at half of it (the depth's
//! mean), with XSPH's share. `map=1` prints only the analysis: the least stable mode of the
//! square, staggered and triangular lattices for h/dx from 1.2 to 3.

mod common;

use sph_host::analysis::lattice::{self, Lattice, ShearModes};
use sph_host::run::HostStore;
use sph_kernel::{Scene, Sequential};

/// The analysis alone: the least stable mode of each lattice for h/dx from 1.2 to 3.
fn map() {
    println!("| h/dx | square: stiffness | k dx/pi | staggered | triangular |");
    println!("|---|---|---|---|---|");
    for i in 0..=36 {
        let h = 1.2 + 0.05 * i as f64;
        let m = |l: Lattice| l.scan(h, 0.01, 30);
        let (s, st, t) = (
            m(Lattice::Square),
            m(Lattice::Staggered),
            m(Lattice::Triangular),
        );
        println!(
            "| {h:.2} | {:+.5} | ({:.2}, {:.2}) | {:+.5} | {:+.5} |",
            s.stiffness, s.k[0], s.k[1], st.stiffness, t.stiffness
        );
    }
}

fn main() {
    let args = common::Args::from_env();
    if args.get("map", "0") == "1" {
        return map();
    }
    let mut gauges = [0.0; 3];
    let mut c = common::still_tank(&args, &mut gauges);
    c.gauge_interval = args.num("every", "0.02");
    let t_end = args.num("t_end", "3");
    let scene = Scene::<f64>::new(&c).expect("a valid scene");
    let mut store = HostStore::for_scene(&scene);
    let mut sim = store
        .simulation(scene)
        .expect("buffers sized for the scene");
    let modes = {
        let f = sim.fluid();
        ShearModes::new(f.id, f.x, f.y, c.dx)
    };
    println!("# ppd {} dx {} {:?}", c.depth / c.dx, c.dx, args.0);
    println!("#   t_s  rows_mm_s rows_k  cols_mm_s cols_k  umax_mm_s");
    let (mut ts, mut ar, mut ac) = (Vec::new(), Vec::new(), Vec::new());
    loop {
        if let Err(e) = sim.step(&Sequential) {
            println!("# failed: {e}");
            break;
        }
        let Some(s) = sim.gauge_sample() else {
            continue;
        };
        let t = s.t;
        let f = sim.fluid();
        let m = modes.sample(f.id, f.vx, f.vy);
        let umax = (0..f.id.len())
            .map(|s| (f.vx[s] * f.vx[s] + f.vy[s] * f.vy[s]).sqrt())
            .fold(0.0, f64::max);
        println!(
            "{t:7.3} {:10.4e} {:5.2}  {:10.4e} {:5.2}  {:9.3}",
            m.rows * 1e3,
            m.rows_k,
            m.cols * 1e3,
            m.cols_k,
            umax * 1e3
        );
        ts.push(t);
        ar.push(m.rows);
        ac.push(m.cols);
        if t >= t_end - 1e-9 {
            break;
        }
    }
    let c_s = sph_host::case::resolved::speed_of_sound(&c);
    let lambda = c.g * c.depth / (c_s * c_s);
    let mode = Lattice::Square.scan(c.h_over_dx, lambda, 40);
    let eps = c.xsph_eps.unwrap_or(0.0);
    let bed = Lattice::Square.growth_rate(c.h_over_dx, &mode, c.g * c.depth, c.dx, eps);
    println!(
        "# least_stable k/pi {:?} polarisation {:?} stiffness {:.5}",
        mode.k, mode.polarisation, mode.stiffness
    );
    println!(
        "# predicted_per_s bed {bed:.2} depth_mean {:.2}",
        bed / 2f64.sqrt()
    );
    println!(
        "# growth_rows_per_s {:.2}",
        lattice::e_folding_rate(&ts, &ar)
    );
    println!(
        "# growth_cols_per_s {:.2}",
        lattice::e_folding_rate(&ts, &ac)
    );
}
