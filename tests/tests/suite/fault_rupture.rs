//! The fault-rupture scene (SPEC 3): the plate, its edge regions and ghosts (SPEC 2.2), the
//! wave gauges (SPEC 3.4), and a short coarse run of the paper's scene through the host.

use sph_host::case::{parse_case, DEFAULT_CASE};
use sph_host::run::{run_case, RunOptions};
use sph_kernel::boundary::{mirror, region, Ghost, Walls};
use sph_kernel::motion::PlateState;
use sph_kernel::{PlateConfig, Scene, SceneConfig, Sequential};
use sph_tests::{cases_dir, run, still_water, Heap};

// ---------------------------------------------------------------------------------------------
// 1. A plate at rest is a flat bed, bit for bit.
// ---------------------------------------------------------------------------------------------

/// The coarse tank of these tests: 1.5 m long, 0.3 m deep, dx = 0.02 m, h/dx = 1.5.
fn coarse_tank(plate: Option<PlateConfig<'static>>) -> SceneConfig<'static> {
    SceneConfig {
        tank_length: 1.5,
        fluid_x1: 1.5,
        depth: 0.3,
        dx: 0.02,
        h_over_dx: 1.5,
        gauges: &[0.3, 0.6, 0.9],
        plate,
        ..SceneConfig::default()
    }
}

/// The state byte stream after `steps` steps and every gauge sample taken on the way.
fn state_and_gauges(cfg: &SceneConfig<'_>, steps: u64) -> (Vec<u8>, Vec<(f64, Vec<f64>)>) {
    let mut samples = Vec::new();
    let (n, bytes) = run::<f64, _>(cfg, 1e9, steps, &Sequential, |sim| {
        if let Some(s) = sim.gauge_sample() {
            samples.push((s.t, s.y.to_vec()));
        }
    })
    .expect("the coarse tank runs");
    assert_eq!(n, steps);
    (bytes, samples)
}

#[test]
fn a_plate_at_rest_gives_the_run_of_a_flat_bed_bit_for_bit() {
    const STEPS: u64 = 300;
    let (flat, flat_gauges) = state_and_gauges(&coarse_tank(None), STEPS);
    assert!(
        flat_gauges.len() >= 5,
        "{} gauge samples",
        flat_gauges.len()
    );
    let zeros: &'static [(f64, f64)] = &[(0.0, 0.0), (0.05, 0.0), (10.0, 0.0)];
    let plates = [
        ("empty series, against the left wall", 0.0, 0.6, &[][..]),
        ("all-zero series, against the left wall", 0.0, 0.6, zeros),
        ("all-zero series, away from the walls", 0.5, 1.1, zeros),
    ];
    for (what, x0, x1, motion) in plates {
        let cfg = coarse_tank(Some(PlateConfig { x0, x1, motion }));
        let (bytes, gauges) = state_and_gauges(&cfg, STEPS);
        assert_eq!(bytes.len(), flat.len(), "{what}");
        let first = bytes.iter().zip(&flat).position(|(a, b)| a != b);
        assert!(
            first.is_none(),
            "plate at rest ({what}) differs from the flat bed from byte {first:?} of the state"
        );
        assert_eq!(gauges, flat_gauges, "gauge samples, {what}");
    }
    // The comparison can see a plate that moves: a rise of 5 mm over the first 0.05 s.
    let rising: &'static [(f64, f64)] = &[(0.0, 0.0), (0.05, 0.005)];
    let cfg = coarse_tank(Some(PlateConfig {
        x0: 0.0,
        x1: 0.6,
        motion: rising,
    }));
    let (bytes, _) = state_and_gauges(&cfg, STEPS);
    assert!(bytes != flat, "a rising plate gave the flat-bed state");
}

// ---------------------------------------------------------------------------------------------
// 2. Ghosts at the plate's edge (SPEC 2.1, 2.2).
// ---------------------------------------------------------------------------------------------

const VX: f64 = 0.1;
const VY: f64 = -0.2;
/// Tolerance for "to rounding" on O(1) coordinates.
const TOL: f64 = 1e-12;

fn ghosts_of(w: &Walls<f64>, x: f64, y: f64, vx: f64, vy: f64) -> (u8, Vec<Ghost<f64>>) {
    let reg = w.region(x, y);
    let mut g = Vec::new();
    w.ghosts(x, y, vx, vy, reg, |gh| g.push(gh));
    (reg, g)
}

/// A line a ghost can be mirrored across.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Line {
    /// Not mirrored in this coordinate.
    Keep,
    /// A tank wall (x = 0, x = length) or the bed (y = 0): at rest.
    Tank(f64),
    /// The plate's left face (x = x0), right face (x = x1) or top (y = top, moving at v).
    Plate(f64),
}

/// The lines (x, y) across which `g` is the mirror image of the particle (x, y, VX, VY) with
/// the slip rule for its velocity, or `None`.
fn mirrored_across(
    w: &Walls<f64>,
    (x, y, vx, vy): (f64, f64, f64, f64),
    g: &Ghost<f64>,
) -> Option<(Line, Line)> {
    let (x0, x1, s) = w.plate.unwrap();
    let xs = [
        Line::Keep,
        Line::Tank(0.0),
        Line::Tank(w.length),
        Line::Plate(x0),
        Line::Plate(x1),
    ];
    let ys = [Line::Keep, Line::Tank(0.0), Line::Plate(s.top)];
    let close = |a: f64, b: f64| (a - b).abs() <= TOL;
    for lx in xs {
        let ok_x = match lx {
            Line::Keep => g.x == x && g.vx == vx,
            // Vertical walls are at rest: u_n,ghost = 2 * 0 - u_n.
            Line::Tank(l) | Line::Plate(l) => {
                close(mirror(l, g.x), x) && close(g.vx, 2.0 * 0.0 - vx)
            }
        };
        if !ok_x {
            continue;
        }
        for ly in ys {
            let ok_y = match ly {
                Line::Keep => g.y == y && g.vy == vy,
                Line::Tank(l) => close(mirror(l, g.y), y) && close(g.vy, 2.0 * 0.0 - vy),
                Line::Plate(l) => close(mirror(l, g.y), y) && close(g.vy, 2.0 * s.v - vy),
            };
            if ok_y && (lx, ly) != (Line::Keep, Line::Keep) {
                return Some((lx, ly));
            }
        }
    }
    None
}

/// Checks every ghost of the particle at (x, y): outside the fluid, tagged with the particle's
/// region (or 0 across the tank walls and bed), mirrored back onto the particle across the
/// wall its tag names, with the slip rule for its velocity.
fn check_ghosts(w: &Walls<f64>, x: f64, y: f64) -> (u8, Vec<Ghost<f64>>) {
    let (x0, x1, s) = w.plate.unwrap();
    let (reg, ghosts) = ghosts_of(w, x, y, VX, VY);
    let at = format!("particle ({x:e}, {y:e}) of region {reg}");
    for g in &ghosts {
        let in_plate = x0 <= g.x && g.x <= x1 && g.y <= s.top;
        let below_bed = g.y <= 0.0;
        let beyond_wall = g.x <= 0.0 || g.x >= w.length;
        assert!(
            in_plate || below_bed || beyond_wall,
            "{at}: ghost {g:?} lies in the fluid"
        );
        assert!(
            g.tag == reg || g.tag == region::NONE,
            "{at}: ghost {g:?} has tag {}",
            g.tag
        );
        let lines = mirrored_across(w, (x, y, VX, VY), g)
            .unwrap_or_else(|| panic!("{at}: ghost {g:?} is no slip mirror image of it"));
        let (lx, ly) = lines;
        let tank_only = !matches!(lx, Line::Plate(_)) && !matches!(ly, Line::Plate(_));
        let expected_lines_ok = match g.tag {
            region::NONE => tank_only,
            region::TOP => ly == Line::Plate(s.top) && !matches!(lx, Line::Plate(_)),
            region::RIGHT_FACE => lx == Line::Plate(x1) && ly != Line::Plate(s.top),
            region::LEFT_FACE => lx == Line::Plate(x0) && ly != Line::Plate(s.top),
            region::RIGHT_DIAG => (lx, ly) == (Line::Plate(x1), Line::Plate(s.top)),
            region::LEFT_DIAG => (lx, ly) == (Line::Plate(x0), Line::Plate(s.top)),
            t => panic!("{at}: unknown tag {t}"),
        };
        assert!(
            expected_lines_ok,
            "{at}: ghost {g:?} with tag {} is mirrored across {lines:?}",
            g.tag
        );
    }
    (reg, ghosts)
}

/// Points on, and one ulp and a little either side of, `v`.
fn around(v: f64, step: f64) -> [f64; 7] {
    [
        v - step,
        v - 0.25 * step,
        v.next_down(),
        v,
        v.next_up(),
        v + 0.25 * step,
        v + step,
    ]
}

#[test]
fn ghosts_at_the_plate_edge_are_slip_mirror_images_outside_the_fluid() {
    let (top, v) = (0.05, 0.3);
    let reach = 2.0 * 1.5 * 0.01;
    let cases = [
        // The paper's plate against the left wall (one edge), and one away from the walls.
        (1.5, 0.0, 0.6),
        (2.0, 0.5, 1.1),
    ];
    for (length, x0, x1) in cases {
        let w = Walls {
            length,
            reach,
            plate: Some((x0, x1, PlateState { top, v })),
            ramp: None,
        };
        let mut edges = vec![x1];
        if x0 > 0.0 {
            edges.push(x0);
        }
        for &xe in &edges {
            let right = xe == x1;
            for x in around(xe, 0.01) {
                for y in around(top, 0.01).into_iter().chain([0.004, reach]) {
                    // Regions (SPEC 2.2): borders belong to the outer side.
                    let outside = if right { x >= x1 } else { x <= x0 };
                    if !outside && y < top {
                        continue; // inside the plate: not a fluid position
                    }
                    let (reg, ghosts) = check_ghosts(&w, x, y);
                    let expected = match (outside, y < top, right) {
                        (false, _, _) => region::TOP,
                        (true, true, true) => region::RIGHT_FACE,
                        (true, false, true) => region::RIGHT_DIAG,
                        (true, true, false) => region::LEFT_FACE,
                        (true, false, false) => region::LEFT_DIAG,
                    };
                    assert_eq!(reg, expected, "region of ({x:e}, {y:e})");
                    // A particle near a wall of its region has a ghost across it.
                    let tagged = ghosts.iter().filter(|g| g.tag == reg).count();
                    let near_top = reg == region::TOP && y - top < reach;
                    let near_face = matches!(reg, region::RIGHT_FACE | region::LEFT_FACE)
                        && (x - xe).abs() < reach;
                    let near_edge = matches!(reg, region::RIGHT_DIAG | region::LEFT_DIAG)
                        && (x - xe).powi(2) + (y - top).powi(2) < reach * reach;
                    if near_top || near_face || near_edge {
                        assert!(
                            tagged >= 1,
                            "({x:e}, {y:e}) of region {reg} has no ghost of its region: {ghosts:?}"
                        );
                    }
                }
            }
        }
        if x0 == 0.0 {
            // Where the plate's top meets the left wall: ghosts across the wall, the top and
            // the corner between them.
            for x in [0.0, 0.0_f64.next_up(), 0.005, 0.02] {
                let above = around(top, 0.01).into_iter().filter(|&y| y >= top);
                for y in above.chain([top + 0.04]) {
                    let (reg, g) = check_ghosts(&w, x, y);
                    assert_eq!(reg, region::TOP, "({x:e}, {y:e})");
                    // All these x are within 2h of the wall; the top is within 2h below
                    // all but the last y.
                    let want = if y - top < reach { 3 } else { 1 };
                    assert_eq!(g.len(), want, "({x:e}, {y:e}): {g:?}");
                }
            }
        }
        // Exactly at the edge point: the diagonal region, one ghost through the point, on it.
        let (reg, g) = check_ghosts(&w, x1, top);
        assert_eq!(reg, region::RIGHT_DIAG);
        assert_eq!(g.len(), 1, "{g:?}");
        assert_eq!((g[0].x, g[0].y), (x1, top));
        assert_eq!((g[0].vx, g[0].vy), (-VX, 2.0 * v - VY));
        // Exactly on the face just below the edge: the face region, ghost on the face.
        let (reg, g) = check_ghosts(&w, x1, top.next_down());
        assert_eq!(reg, region::RIGHT_FACE);
        assert_eq!(g.len(), 1, "{g:?}");
        assert_eq!((g[0].x, g[0].tag), (x1, region::RIGHT_FACE));
        // Exactly on the top just left of the edge: above the plate, ghost on the top.
        let (reg, g) = check_ghosts(&w, x1.next_down(), top);
        assert_eq!(reg, region::TOP);
        assert_eq!(g.len(), 1, "{g:?}");
        assert_eq!((g[0].y, g[0].tag), (top, region::TOP));
    }
}

/// Left/right swap of a region code.
fn swap(reg: u8) -> u8 {
    match reg {
        region::RIGHT_FACE => region::LEFT_FACE,
        region::LEFT_FACE => region::RIGHT_FACE,
        region::RIGHT_DIAG => region::LEFT_DIAG,
        region::LEFT_DIAG => region::RIGHT_DIAG,
        r => r,
    }
}

#[test]
fn a_mirror_symmetric_plate_has_mirror_symmetric_edge_ghosts() {
    // Plate 0.5..1.1 in a 2 m tank: symmetric about x = 0.8, and the edges are more than
    // 2h from the tank walls, so the two edges must see mirror images of each other.
    let (x0, x1, top, v): (f64, f64, f64, f64) = (0.5, 1.1, 0.05, 0.3);
    let w = Walls {
        length: 2.0,
        reach: 0.03,
        plate: Some((x0, x1, PlateState { top, v })),
        ramp: None,
    };
    let sum = x0 + x1; // mirror about the plate's centre: x -> x0 + x1 - x
    let mut pairs = vec![
        (x1, x0),
        (x1.next_up(), x0.next_down()),
        (x1.next_down(), x0.next_up()),
    ];
    for d in [0.001, 0.005, 0.01, 0.02, 0.029, 0.04] {
        pairs.push((x1 + d, x0 - d));
        pairs.push((x1 - d, x0 + d));
    }
    let mut compared = 0;
    for &(xr, xl) in &pairs {
        for y in around(top, 0.01).into_iter().chain([0.002, 0.01, 0.035]) {
            let (rr, gr) = ghosts_of(&w, xr, y, VX, VY);
            let (rl, gl) = ghosts_of(&w, xl, y, -VX, VY);
            let at = format!("({xr:e}, {y:e}) against ({xl:e}, {y:e})");
            assert_eq!(rl, swap(rr), "regions of {at}");
            assert_eq!(gr.len(), gl.len(), "ghosts of {at}: {gr:?} against {gl:?}");
            for g in &gr {
                let twin = gl.iter().any(|h| {
                    (h.x - (sum - g.x)).abs() <= TOL
                        && h.y == g.y
                        && (h.vx + g.vx).abs() <= TOL
                        && h.vy == g.vy
                        && h.tag == swap(g.tag)
                });
                assert!(twin, "{at}: ghost {g:?} has no mirror twin in {gl:?}");
                compared += 1;
            }
        }
    }
    assert!(compared > 100, "only {compared} ghosts compared");
}

#[test]
fn the_left_edge_border_belongs_to_the_fluid_as_the_right_one_does() {
    // SPEC 2.2 / boundary.rs: region borders belong to the outer side. At the right edge
    // x == x1 is beside the plate (face region, floor = bed); by symmetry x == x0 at the left
    // edge must be too: region() says so, floor() and contain() must agree with it.
    let (x0, x1, top) = (0.5, 1.1, 0.05);
    let w = Walls {
        length: 2.0,
        reach: 0.03,
        plate: Some((x0, x1, PlateState { top, v: 0.0 })),
        ramp: None,
    };
    let y = 0.02;
    assert_eq!(w.region(x1, y), region::RIGHT_FACE);
    assert_eq!(w.region(x0, y), region::LEFT_FACE);
    assert_eq!(w.floor(x1), 0.0, "floor on the right face");
    assert_eq!(w.floor(x0), 0.0, "floor on the left face");
    // A particle on each face, moving up along it, stays where the step put it.
    for xf in [x1, x0] {
        let mut p = (xf, y, 0.0, 0.1);
        let hit = w.contain(xf, &mut p);
        assert!(
            !hit && p == (xf, y, 0.0, 0.1),
            "particle on the face x = {xf} moved to {p:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Gauges (SPEC 3.4).
// ---------------------------------------------------------------------------------------------

/// The gauge sample taken by the first step (t = 0) of `cfg`.
fn first_sample(cfg: &SceneConfig<'_>) -> Vec<f64> {
    let scene = Scene::<f64>::new(cfg).expect("valid scene");
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let info = sim.step(&Sequential).expect("one step");
    assert!(info.sampled, "the first step samples the gauges");
    let s = sim.gauge_sample().expect("a sample at t = 0");
    assert_eq!(s.t, 0.0);
    s.y.to_vec()
}

#[test]
fn a_gauge_on_a_hydrostatic_column_finds_the_detector_level() {
    // The 850 kg/m^3 level sits 0.56 h below the surface of a flat column (refdata README 3);
    // the weakly compressible equilibrium surface is 1.46 mm below D for c_s = 10 sqrt(g D).
    for dx in [0.02, 0.01, 0.005] {
        let cfg = SceneConfig {
            gauges: &[0.5],
            ..still_water(dx)
        };
        let (d, h) = (cfg.depth, cfg.h_over_dx * dx);
        let y = first_sample(&cfg)[0];
        let expected = d - 0.56 * h;
        let expected_wc = d - 1.46e-3 - 0.56 * h;
        println!(
            "dx = {dx}: detected surface {y:.5} m, D - 0.56 h = {expected:.5} m, \
             (D - 1.46 mm) - 0.56 h = {expected_wc:.5} m, difference {:+.2} mm",
            (y - expected) * 1e3
        );
        // The effect checked is the 0.84 dx (0.56 h at h = 1.5 dx) between the surface and the
        // 850 kg/m^3 level. The detector searches in steps of dx/10, and the lattice's top row
        // sits at D - dx/2 rather than under a continuous surface: measured +0.05 dx at dx =
        // 0.02, 0.01 and 0.005 (2026-12-17). 0.15 dx is one search step plus that offset; a
        // detector off by a search step or two, or one that missed the 0.56 h, fails.
        assert!(
            (y - expected).abs() < 0.15 * dx,
            "dx = {dx}: surface at {y} m, expected {expected} m within 0.15 dx"
        );
    }
}

#[test]
fn a_dry_gauge_line_gives_the_floor_height() {
    // Water only in 0.8..1.5 m; gauges over the dry bed and over the dry, raised plate.
    let raised: &'static [(f64, f64)] = &[(0.0, 0.04), (1.0, 0.04)];
    let cfg = SceneConfig {
        tank_length: 1.5,
        fluid_x0: 0.8,
        fluid_x1: 1.5,
        depth: 0.3,
        dx: 0.02,
        h_over_dx: 1.5,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.3,
            motion: raised,
        }),
        gauges: &[0.15, 0.5, 1.2],
        ..SceneConfig::default()
    };
    let y = first_sample(&cfg);
    println!(
        "dry over the plate {}, dry bed {}, wet {}",
        y[0], y[1], y[2]
    );
    assert_eq!(y[0], 0.04, "dry line over the raised plate: its top");
    assert_eq!(y[1], 0.0, "dry line over the bed: the bed");
    assert!(y[2] > 0.25, "wet line: surface at {} m", y[2]);
}

// ---------------------------------------------------------------------------------------------
// 4. The paper's scene, coarse, through the host (SPEC 3, 3.5).
// ---------------------------------------------------------------------------------------------

#[test]
fn coarse_fault_rupture_run_sends_a_wave_past_the_gauges() {
    let overrides: Vec<String> = ["tank.length=3.0", "dx=0.015", "run.t_end=2.3"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let cases = cases_dir();
    let case = parse_case("fault_rupture", DEFAULT_CASE, Some(&cases), &overrides)
        .expect("the shipped case parses");
    assert!(case.motion.len() >= 2, "motion read from {cases:?}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let opts = RunOptions {
        threads: 2,
        force: true,
        ..RunOptions::quiet(out.clone())
    };
    let o = run_case(&case, &opts).expect("the coarse run succeeds");
    let num = |k: &str| -> f64 {
        let v = o.get(k).unwrap_or_else(|| panic!("summary has no {k}"));
        v.parse()
            .unwrap_or_else(|_| panic!("{k} = {v} is not a number"))
    };
    println!(
        "dx 0.015, 3 m tank to 2.3 s: {} particles, {} steps, {} s wall",
        o.get("particles").unwrap(),
        o.get("steps").unwrap(),
        o.get("wall_s").unwrap()
    );
    for k in 1..=8 {
        println!(
            "WG{k}: amplitude {:.4} m, crest at {:.3} s",
            num(&format!("amplitude_wg{k}")),
            num(&format!("crest_time_wg{k}"))
        );
    }
    let speed = num("wave_speed_peaks");
    println!(
        "wave_speed_peaks {speed:.3} m/s, phase_speed_wg4 {} m/s (paper: SPH 1.74, lab 1.67)",
        o.get("phase_speed_wg4").unwrap_or("-")
    );
    assert_eq!(o.get("status"), Some("ok"));
    let (t1, t4, t8) = (
        num("crest_time_wg1"),
        num("crest_time_wg4"),
        num("crest_time_wg8"),
    );
    assert!(t8 > t4, "crest at WG8 ({t8} s) not after WG4 ({t4} s)");
    assert!(t4 > t1, "crest at WG4 ({t4} s) not after WG1 ({t1} s)");
    assert!(t1 > 1.09, "crest at WG1 ({t1} s) before the plate moves");
    // Bands from the same scene at finer spacing (3 m tank to 2.3 s, `sph run
    // cases/fault_rupture.toml --dx DX --set tank.length=3.0 --set run.t_end=2.3`, 2026-12-17):
    //
    // | dx [m] | speed from peaks | WG4 crest time | WG1 crest | WG4 crest | WG8 crest |
    // |--------|------------------|----------------|-----------|-----------|-----------|
    // | 0.015  | 1.824 m/s        | 1.7189 s       | 0.02893 m | 0.02194 m | 0.02125 m |
    // | 0.0075 | 1.798 m/s        | 1.7186 s       | 0.02983 m | 0.02439 m | 0.02432 m |
    // | 0.006  | (1.364: a later, higher crest at WG8) | 1.7183 s | 0.02999 m | 0.02509 m | 0.02580 m |
    //
    // Speed: 1.80 m/s at dx = 0.0075 and sqrt(g (D + A_WG4)) = 1.78 m/s (SPEC 3.5, the paper's
    // SPH 1.74-1.78); the crest times are read to about 1 ms, so over WG4-WG8 (0.22 s) the
    // method is good to 1 %: 1.80 m/s within 4 %. A kernel 10 % too strong gives 1.52 m/s.
    assert!(
        (speed / 1.80 - 1.0).abs() <= 0.04,
        "wave speed from peaks {speed} m/s, expected 1.80 m/s within 4 %"
    );
    // Arrival: WG4's crest time agrees to 0.6 ms from dx = 0.015 to 0.006; 10 ms (one gauge
    // interval) is the band. A wave 15 % slower arrives 30 ms late.
    assert!(
        (t4 - 1.7186).abs() <= 0.01,
        "crest at WG4 at {t4} s, expected 1.7186 s within 0.01 s"
    );
    // Crests: the coarse wave is the converged one less a numerical damping that grows with
    // the distance travelled in particle spacings (measured at dx = 0.015 against 0.006: WG1
    // -3.5 %, WG4 -12.5 %, WG8 -18 %, shrinking with dx as the table shows). Each band is
    // that coarse value within 5 % of the fine crest; the hydrostatic ghost correction with
    // the wrong sign brings WG4 to 0.0190 m.
    for (k, fine, coarse) in [
        (1, 0.02999, 0.02893),
        (4, 0.02509, 0.02194),
        (8, 0.02580, 0.02125),
    ] {
        let a = num(&format!("amplitude_wg{k}"));
        assert!(
            (a - coarse).abs() <= 0.05 * fine,
            "crest at WG{k}: {a} m, expected {coarse} m within 5 % of the fine-resolution {fine} m"
        );
    }
    for k in 1..=8 {
        let a = num(&format!("amplitude_wg{k}"));
        assert!(a > 0.015 && a < 0.035, "amplitude at WG{k}: {a} m");
    }
    let gauges = std::fs::read_to_string(out.join("gauges.csv")).expect("gauges.csv written");
    let mut lines = gauges.lines();
    assert_eq!(
        lines.next(),
        Some("t,WG1,WG2,WG3,WG4,WG5,WG6,WG7,WG8"),
        "gauges.csv starts with its header"
    );
    assert_eq!(
        o.get("gauge_eta"),
        Some("eta = y_surface(t) - y_surface(0)"),
        "the summary names the reference level"
    );
    // The still-water drift before the plate moves (1.09 s), at every gauge: the level falls
    // (the Shepard filter at the free surface, docs/reports/validation.md "Still water"), by about a
    // millimetre at this spacing; the detector's level at t = 0 is about half of h below D.
    assert_eq!(o.get("gauge_level"), Some("initial"));
    let t_still = num("gauge_still_drift_t");
    assert!(
        (1.075..=1.09).contains(&t_still),
        "last still sample at {t_still} s"
    );
    for k in 1..=8 {
        let d = num(&format!("gauge_still_drift_wg{k}"));
        assert!((-3e-3..0.0).contains(&d), "still drift at WG{k}: {d} m");
        let off = num(&format!("gauge_offset_wg{k}"));
        let h = 1.5 * 0.015;
        assert!(
            (-0.8 * h..-0.3 * h).contains(&off),
            "detector offset at WG{k}: {off} m"
        );
    }
    // Elevations are measured from the first sample (t = 0): a row of zeros.
    let first: Vec<f64> = lines
        .next()
        .expect("a first row")
        .split(',')
        .map(|c| c.parse().expect("a number"))
        .collect();
    assert_eq!(first, vec![0.0; 9], "first gauges.csv row");
    // 100 Hz from t = 0 to 2.3 s.
    let rows = 1 + lines.count();
    assert!((229..=232).contains(&rows), "{rows} gauge rows");
}
