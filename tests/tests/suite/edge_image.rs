//! The ghost beyond the plate's convex edge (`walls.edge_image`): through the edge point (SPEC
//! 2.2, the paper's) or across the chamfer. The chamfer's images of the lattice beyond the edge
//! are that lattice continued into the plate; a raised plate's edge in still water stays at rest
//! with them and starts a swirl with the point image.

use sph_host::case::{parse_case, DEFAULT_CASE};
use sph_kernel::boundary::{region, EdgeRules, Ghost, Walls};
use sph_kernel::motion::PlateState;
use sph_kernel::{EdgeImage, PlateConfig, SceneConfig, Sequential};
use sph_tests::{cases_dir, run, still_water};

const H: f64 = 0.015;

fn ghosts(w: &Walls<f64>, x: f64, y: f64, vx: f64, vy: f64, image: EdgeImage) -> Vec<Ghost<f64>> {
    let rules = EdgeRules {
        image,
        ..EdgeRules::default()
    };
    let mut g = Vec::new();
    w.ghosts_with(x, y, vx, vy, w.region(x, y), rules, |gh| g.push(gh));
    g
}

#[test]
fn the_chamfer_continues_the_lattice_beyond_either_edge_into_the_plate() {
    // A plate from 0.4 to 1.0 m, its top 0.06 m up and rising at 0.3 m/s; the lattice at
    // dx = 0.01 offset by dx/2 from both walls. Each diagonal-region point within 2h of an edge
    // has one diagonal ghost; across the chamfer it is a lattice point inside the plate, and
    // the images of all those points are all the plate's lattice points within 2h of the edge.
    let (dx, top, v) = (0.01, 0.06, 0.3);
    let w = Walls::<f64> {
        length: 2.0,
        reach: 2.0 * H,
        plate: Some((0.4, 1.0, PlateState { top, v })),
        ramp: None,
    };
    for (edge, diag, side) in [
        (1.0, region::RIGHT_DIAG, 1.0),
        (0.4, region::LEFT_DIAG, -1.0),
    ] {
        // In half spacings from the edge point: lattice points have odd coordinates.
        let half = |x: f64, y: f64| (2.0 * (x - edge) / dx, 2.0 * (y - top) / dx);
        let key = |x: f64, y: f64| {
            let (i, j) = half(x, y);
            (i.round() as i64, j.round() as i64)
        };
        let (mut images, mut inside) = (Vec::new(), Vec::new());
        for i in 0..6 {
            for j in 0..6 {
                let (a, b) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if a * a + b * b >= 4.0 * H * H {
                    continue;
                }
                // The plate's lattice point mirrored to (a, b) through the edge point.
                inside.push(key(edge - side * a, top - b));
                let (x, y) = (edge + side * a, top + b);
                assert_eq!(w.region(x, y), diag);
                let (vx, vy) = (0.2, -0.1);
                let g: Vec<_> = ghosts(&w, x, y, vx, vy, EdgeImage::Chamfer)
                    .into_iter()
                    .filter(|g| g.tag == diag)
                    .collect();
                assert_eq!(g.len(), 1, "({x}, {y}): {g:?}");
                let g = g[0];
                assert!(
                    (g.x - edge) * side < 0.0 && g.y < top,
                    "({x}, {y}): {g:?} not in the plate"
                );
                // On the lattice, as far from the chamfer as the particle.
                let ((i, j), (ki, kj)) = (half(g.x, g.y), key(g.x, g.y));
                assert!(
                    (i - ki as f64).abs() < 1e-9 && (j - kj as f64).abs() < 1e-9,
                    "({x}, {y}): {g:?} off the lattice"
                );
                assert!(
                    ki % 2 != 0 && kj % 2 != 0,
                    "({x}, {y}): {g:?} off the lattice"
                );
                images.push((ki, kj));
                // A slip mirror moving with the plate: the velocity along the chamfer is kept,
                // the one across it reversed about the plate's.
                let (tx, ty, nx, ny) = (side, -1.0, side, 1.0);
                let along = |ux: f64, uy: f64| ux * tx + uy * ty;
                let across = |ux: f64, uy: f64| ux * nx + uy * ny;
                assert!((along(g.vx, g.vy) - along(vx, vy)).abs() < 1e-12, "{g:?}");
                assert!(
                    (across(g.vx, g.vy) - (2.0 * v - across(vx, vy))).abs() < 1e-12,
                    "{g:?}"
                );
            }
        }
        images.sort();
        inside.sort();
        assert_eq!(images, inside, "edge at {edge}");
    }
}

/// The largest speed after 0.5 s of a still tank (2 m, 0.3 m deep, dx 0.02) over a plate from
/// 0.6 to 1.2 m raised 0.06 m from the start, where it was (x, y), and the wall reflections.
fn raised_plate_in_still_water(image: EdgeImage) -> (f64, (f64, f64), u64) {
    let motion = [(0.0, 0.06), (100.0, 0.06)];
    let cfg = SceneConfig {
        tank_length: 2.0,
        tank_height: 1.5,
        fluid_x1: 2.0,
        plate: Some(PlateConfig {
            x0: 0.6,
            x1: 1.2,
            motion: &motion,
        }),
        edge_image: image,
        ..still_water(0.02)
    };
    let (mut fastest, mut at, mut reflections) = (0.0, (0.0, 0.0), 0);
    run::<f64, _>(&cfg, 1.5, u64::MAX, &Sequential, |sim| {
        reflections = sim.wall_reflections();
        if sim.time() < 0.5 {
            return;
        }
        let f = sim.fluid();
        for i in 0..sim.n_fluid() {
            let u = f.vx[i].hypot(f.vy[i]);
            if u > fastest {
                (fastest, at) = (u, (f.x[i], f.y[i]));
            }
        }
    })
    .unwrap();
    (fastest, at, reflections)
}

#[test]
fn a_raised_plate_in_still_water_is_at_rest_with_the_chamfer_and_swirls_with_the_point_image() {
    // Measured (2026-12-17): the point image 0.43 m/s by 1.5 s, a swirl round the right edge
    // (1.21, 0.07) from 0.5 s and round the left one after; the chamfer 0.025 m/s, no wall
    // reflection (the flat tank: 0.004 m/s).
    let (chamfer, at, refl) = raised_plate_in_still_water(EdgeImage::Chamfer);
    println!("chamfer: {chamfer:.4} m/s at {at:?}, {refl} wall reflections");
    let (point, at_p, refl_p) = raised_plate_in_still_water(EdgeImage::Point);
    println!("point image: {point:.4} m/s at {at_p:?}, {refl_p} wall reflections");
    assert!(chamfer <= 0.05, "chamfer: {chamfer} m/s at {at:?}");
    assert_eq!(refl, 0, "chamfer: wall reflections");
    // The point image is what moves the edge: the same tank with it is far from rest.
    assert!(point >= 0.1, "point image: {point} m/s at {at_p:?}");
    let near_edge = |(x, y): (f64, f64)| (x - 1.2).abs().min((x - 0.6).abs()) < 0.1 && y < 0.15;
    assert!(
        near_edge(at_p),
        "point image: fastest at {at_p:?}, not at an edge"
    );
}

#[test]
fn the_edge_image_is_a_case_key() {
    let parse = |v: &str| {
        let o = [format!("walls.edge_image={v}")];
        parse_case("fault_rupture", DEFAULT_CASE, Some(&cases_dir()), &o)
            .and_then(|c| c.scene_config().map(|c| c.edge_image))
    };
    assert_eq!(parse("chamfer").unwrap(), EdgeImage::Chamfer);
    assert_eq!(parse("point").unwrap(), EdgeImage::Point);
    let case = parse_case("fault_rupture", DEFAULT_CASE, Some(&cases_dir()), &[]).unwrap();
    assert_eq!(case.scene_config().unwrap().edge_image, EdgeImage::Point);
    let e = parse("round").unwrap_err().to_string();
    assert!(
        e.contains("walls.edge_image") && e.contains("point or chamfer"),
        "{e}"
    );
}
