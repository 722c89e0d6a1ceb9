//! The still tank of the `still_drift` and `lattice_mode` examples, built from `KEY=VALUE`
//! arguments (the keys are listed in each example's header).

use sph_kernel::{DensityDiffusion, DensityFilter, Integrator, SceneConfig, Viscosity, WallMethod};
use std::collections::HashMap;

/// The command line's `KEY=VALUE` arguments.
pub struct Args(pub HashMap<String, String>);

impl Args {
    /// The process's arguments.
    pub fn from_env() -> Self {
        Args(
            std::env::args()
                .skip(1)
                .map(|a| {
                    let (k, v) = a.split_once('=').expect("arguments are KEY=VALUE");
                    (k.to_string(), v.to_string())
                })
                .collect(),
        )
    }

    /// The value of `k`, or `d`.
    pub fn get(&self, k: &str, d: &str) -> String {
        self.0.get(k).cloned().unwrap_or_else(|| d.to_string())
    }

    /// The number `k`, or `d`.
    pub fn num(&self, k: &str, d: &str) -> f64 {
        self.get(k, d).parse().expect("a number")
    }
}

/// A still tank `length` long (0.5 m) and `depth` deep (0.2 m), `ppd` particles per depth (40),
/// three gauges at a quarter, half and three quarters of its length sampled every `every`
/// seconds, with the shipped cases' settings unless an argument says otherwise.
pub fn still_tank<'a>(a: &Args, gauges: &'a mut [f64; 3]) -> SceneConfig<'a> {
    let depth = a.num("depth", "0.2");
    let length = a.num("length", "0.5");
    *gauges = [0.25 * length, 0.5 * length, 0.75 * length];
    let mut c = SceneConfig {
        tank_length: length,
        tank_height: 2.0 * depth,
        fluid_x1: length,
        depth,
        dx: depth / a.num("ppd", "40"),
        h_over_dx: a.num("h_over_dx", "1.5"),
        cfl: a.num("cfl", "0.2"),
        gauges: &gauges[..],
        gauge_interval: a.num("every", "0.25"),
        ..SceneConfig::default()
    };
    c.xsph_eps = match a.get("xsph", "0.5").as_str() {
        "off" => None,
        v => Some(v.parse().expect("xsph: eps or off")),
    };
    c.shepard_period = match a.num("shepard", "10") as u32 {
        0 => None,
        n => Some(n),
    };
    c.viscosity = match a.get("visc", "laminar").as_str() {
        "none" => Viscosity::None,
        "laminar" => Viscosity::Laminar { nu: 1.0e-6 },
        "artificial" => Viscosity::Artificial {
            alpha: a.num("alpha", "0.01"),
        },
        v => panic!("visc {v}"),
    };
    c.integrator = match a.get("integ", "verlet").as_str() {
        "verlet" => Integrator::Verlet {
            euler_every: a.num("euler_every", "40") as u32,
        },
        "euler" => Integrator::Euler,
        "symplectic" => Integrator::Symplectic,
        v => panic!("integ {v}"),
    };
    c.walls = match a.get("walls", "ghost").as_str() {
        "ghost" => WallMethod::Ghost,
        "dummy" => WallMethod::Dummy,
        v => panic!("walls {v}"),
    };
    c.density_filter = match a.get("filter", "shepard").as_str() {
        "shepard" => DensityFilter::Shepard,
        "mls" => DensityFilter::Mls,
        v => panic!("filter {v}"),
    };
    let delta = a.num("delta", "0.1");
    c.density_diffusion = match a.get("diffusion", "none").as_str() {
        "none" => DensityDiffusion::None,
        "molteni" => DensityDiffusion::Molteni { delta },
        "fourtakas" => DensityDiffusion::Fourtakas { delta },
        v => panic!("diffusion {v}"),
    };
    c
}
