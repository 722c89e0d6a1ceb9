//! One still-water run with a chosen set of effects, for the effects benchmark
//! (`studies/effects_callgrind.sh` counts its instructions under callgrind).
//!
//! Usage: `cargo run --release -p sph-host --example effects -- VARIANT` with VARIANT one of
//! `off`, `laminar`, `artificial`, `xsph`, `shepard`, `hydrostatic`, `gravity`, `all` or
//! `baseline`; or `-- time [ROUNDS]` for wall-time figures of every variant.
//!
//! `off` is the bare scheme: continuity and pressure only, no gravity (the tank is then at
//! uniform pressure), every optional effect absent. `baseline` runs `off` and, after each
//! step, two pair loops over the neighbourhood that step's pair loop read: [`baseline_rates`],
//! written by hand with continuity and pressure, one neighbour at a time in the kernel's order
//! of sums, and no generic terms at all, and [`generic_off_rates`], the kernel's generic loop
//! with its "off" terms on the CPU's widest vector path; it checks that both give the same
//! sums to rounding (1e-12 of the largest rate: the kernel computes each pair once). In `time`, `baseline` times the hand-written loop on the `off` state.
//!
//! `time` runs every variant interleaved over ROUNDS rounds (default 15) and prints, per
//! variant, the median wall time of the whole run (100 steps) and of one pair loop on the
//! state after them (the generic loop with the variant's terms; for `baseline` the
//! hand-written loop on the `off` state), with ratios to `off` from the same run.

use sph_kernel::forces::{rates, Neighbourhood};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::{Buffers, Deriv, Scene, SceneConfig, Sequential, Simulation, Viscosity};
use std::hint::black_box;
use std::time::Instant;

const VARIANTS: [&str; 9] = [
    "off",
    "baseline",
    "laminar",
    "artificial",
    "xsph",
    "shepard",
    "hydrostatic",
    "gravity",
    "all",
];
const STEPS: usize = 100;

fn config(v: &str) -> SceneConfig<'static> {
    let mut c = SceneConfig {
        dx: 0.02,
        h_over_dx: 1.5,
        c_s: Some(17.155),
        g: 0.0,
        viscosity: Viscosity::None,
        xsph_eps: None,
        shepard_period: None,
        hydrostatic_ghosts: false,
        edge_bed_regions: false,
        ..SceneConfig::default()
    };
    let on = |name: &str| v == name || v == "all";
    if on("laminar") {
        c.viscosity = Viscosity::Laminar { nu: 1.0e-6 };
    }
    if on("artificial") && v != "all" {
        c.viscosity = Viscosity::Artificial { alpha: 0.02 };
    }
    if on("xsph") {
        c.xsph_eps = Some(0.5);
    }
    if on("shepard") {
        c.shepard_period = Some(10);
    }
    if on("hydrostatic") {
        c.hydrostatic_ghosts = true;
        c.g = 9.81;
    }
    if on("gravity") {
        c.g = 9.81;
    }
    c
}

/// Heap buffers for a scene.
struct Store {
    r: Vec<f64>,
    u: Vec<u32>,
    b: Vec<u8>,
    d: Vec<Deriv<f64>>,
}

impl Store {
    fn new(scene: &Scene<f64>) -> Self {
        let s = scene.sizes;
        Store {
            r: vec![0.0; s.reals()],
            u: vec![0; s.u32s()],
            b: vec![0; s.u8s()],
            d: vec![Deriv::ZERO; s.derivs()],
        }
    }
    fn simulation(&mut self, scene: Scene<f64>) -> Simulation<'_, f64> {
        let s = scene.sizes;
        let buffers = Buffers::split(&mut self.r, &mut self.u, &mut self.b, &mut self.d, s)
            .expect("buffers sized for the scene");
        Simulation::new(scene, buffers).expect("initial state")
    }
}

/// The pair loop written by hand: continuity and the pressure gradient (SPEC 1.2, 1.3), the
/// same arithmetic as the kernel's `continuity` and `pressure` terms, one neighbour at a time
/// in eight partial sums (the fluid runs of the three stencil rows, then the boundary runs,
/// each source's k-th neighbour into sum k % 8, combined by a fixed tree), and nothing else: no
/// term types, no lanes, no dispatch.
#[inline(never)]
pub fn baseline_rates(nb: &Neighbourhood<'_, f64>, out: &mut [Deriv<f64>]) {
    let k = &nb.kernel;
    let (f, g) = (&nb.fluid, &nb.bnd);
    let tree = |l: [f64; 8]| ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
    for (s, d) in out.iter_mut().enumerate() {
        let reg = nb.region[s];
        let (xa, ya, vxa, vya) = (f.x[s], f.y[s], f.vx[s], f.vy[s]);
        let (rho_a, p_a) = (f.rho[s], f.p[s]);
        let (mut drho, mut ax, mut ay) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        let cell = nb
            .geo
            .cell(xa, ya)
            .expect("a sorted particle is in the grid");
        for (pts, starts, tags) in [
            (f, nb.cell_start, None),
            (g, nb.bnd_cell_start, Some(nb.bnd_tag)),
        ] {
            let mut l = 0;
            for (lo, hi) in nb.geo.stencil(cell, starts) {
                for b in lo..hi {
                    let rx = xa - pts.x[b];
                    let ry = ya - pts.y[b];
                    let r2 = rx * rx + ry * ry;
                    if r2 < k.support2 {
                        let t = tags.map_or(0, |t| t[b]);
                        if t == 0 || t == reg {
                            let q = r2.sqrt() * k.inv_h();
                            let (_, fk) = k.t_and_f(q);
                            let m_b = nb.m;
                            let (ux, uy) = (vxa - pts.vx[b], vya - pts.vy[b]);
                            drho[l] += m_b * fk * (ux * rx + uy * ry);
                            // 1/(rho_a rho_b) from the pair's one division (terms::Factors).
                            let (sum, prod) = (rho_a + pts.rho[b], rho_a * pts.rho[b]);
                            let d2 = r2 + k.eta2;
                            let inv = 1.0 / ((prod * d2) * sum);
                            let c = m_b * (p_a + pts.p[b]) * ((inv * sum) * d2) * fk;
                            ax[l] -= c * rx;
                            ay[l] -= c * ry;
                            l = (l + 1) % 8;
                        }
                    }
                }
            }
        }
        *d = Deriv {
            drho: tree(drho),
            ax: tree(ax),
            ay: tree(ay),
        };
    }
}

/// The kernel's generic pair loop with no viscosity and no XSPH (the `off` combination).
#[inline(never)]
pub fn generic_off_rates(nb: &Neighbourhood<'_, f64>, out: &mut [Deriv<f64>]) {
    rates(
        nb,
        sph_kernel::VectorPath::best(),
        ViscosityModel::None,
        false,
        out,
        (&mut [], &mut []),
    );
}

/// The variant's pair loop on the current neighbourhood.
fn pair_loop(v: &str, sim: &Simulation<'_, f64>, out: &mut [Deriv<f64>]) {
    let nb = sim.neighbourhood();
    if v == "baseline" {
        baseline_rates(&nb, out);
    } else {
        let sc = sim.scene();
        // XSPH sums are not compared: a scratch pair for the variants with XSPH.
        let mut xs = (vec![0.0; out.len()], vec![0.0; out.len()]);
        let xs = if sc.xsph_eps.is_some() {
            (&mut xs.0[..], &mut xs.1[..])
        } else {
            (&mut [][..], &mut [][..])
        };
        let path = sim.vector_path();
        rates(&nb, path, sc.viscosity, sc.xsph_eps.is_some(), out, xs);
    }
}

fn points(sim: &Simulation<'_, f64>) -> usize {
    sim.n_fluid()
}

/// Both loops gave the same sums to rounding: the hand-written loop sums each particle's
/// pairs in gather order, the kernel computes each fluid pair once for both particles
/// (`sph_kernel::forces::rates_on`), so the last bits differ.
fn check(a: &[Deriv<f64>], b: &[Deriv<f64>]) {
    let scale = a
        .iter()
        .map(|x| x.drho.abs().max(x.ax.abs()).max(x.ay.abs()))
        .fold(1.0, f64::max);
    let same = a.iter().zip(b).all(|(x, y)| {
        [x.drho, x.ax, x.ay]
            .iter()
            .zip([y.drho, y.ax, y.ay])
            .all(|(p, q)| (p - q).abs() <= 1e-12 * scale)
    });
    assert!(same, "a hand-written loop differs from the generic one");
}

fn run(v: &str) {
    let scene = Scene::<f64>::new(&config(v)).expect("scene");
    let mut store = Store::new(&scene);
    let mut sim = store.simulation(scene);
    let mut a = Vec::new();
    let mut b = Vec::new();
    for _ in 0..STEPS {
        sim.step(&Sequential).unwrap();
        if v == "baseline" {
            let nb = sim.neighbourhood();
            let n = points(&sim);
            a.resize(n, Deriv::ZERO);
            b.resize(n, Deriv::ZERO);
            baseline_rates(&nb, &mut a);
            generic_off_rates(&nb, &mut b);
            check(&a, &b);
        }
    }
    println!(
        "{v}: {} particles, {STEPS} steps, fnv {:016x}",
        sim.n_fluid(),
        sim.state_hash_fnv()
    );
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(rounds: usize) {
    const LOOPS: usize = 50;
    let mut whole = vec![Vec::new(); VARIANTS.len()];
    let mut pair = vec![Vec::new(); VARIANTS.len()];
    let mut out = Vec::new();
    for _ in 0..rounds {
        for (i, v) in VARIANTS.iter().enumerate() {
            let scene = Scene::<f64>::new(&config(v)).expect("scene");
            let mut store = Store::new(&scene);
            let t0 = Instant::now();
            let mut sim = store.simulation(scene);
            for _ in 0..STEPS {
                sim.step(&Sequential).unwrap();
            }
            whole[i].push(t0.elapsed().as_secs_f64());
            out.resize(points(&sim), Deriv::ZERO);
            let t0 = Instant::now();
            for _ in 0..LOOPS {
                pair_loop(v, black_box(&sim), &mut out);
                black_box(&out);
            }
            pair[i].push(t0.elapsed().as_secs_f64() / LOOPS as f64);
        }
    }
    let w: Vec<f64> = whole.iter_mut().map(|x| median(x)).collect();
    let p: Vec<f64> = pair.iter_mut().map(|x| median(x)).collect();
    println!(
        "| variant | whole run (median of {rounds}) | vs off | one pair loop (median) | vs off |"
    );
    println!("|---|---|---|---|---|");
    for (i, v) in VARIANTS.iter().enumerate() {
        let hand = *v == "baseline";
        let whole = if hand {
            "(= off)".to_string()
        } else {
            format!("{:.2} ms", w[i] * 1e3)
        };
        let wr = if hand {
            String::new()
        } else {
            format!("{:.3}", w[i] / w[0])
        };
        println!(
            "| {v} | {whole} | {wr} | {:.1} us | {:.3} |",
            p[i] * 1e6,
            p[i] / p[0]
        );
    }
}

fn main() {
    let v = std::env::args().nth(1).unwrap_or_else(|| "off".into());
    if v == "time" {
        let rounds = std::env::args()
            .nth(2)
            .and_then(|r| r.parse().ok())
            .unwrap_or(15);
        time(rounds);
        return;
    }
    assert!(
        VARIANTS.contains(&v.as_str()),
        "unknown variant {v}: expected one of {VARIANTS:?} or time"
    );
    run(&v);
}
