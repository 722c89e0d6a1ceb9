//! The scene: validated plain data, resolved once before a run.
//!
//! A [`SceneConfig`] holds what a case file says, in f64 and SI units. [`Scene::new`] checks
//! every value (an error names the case-file key and what was expected) and converts it to the
//! run's numeric type. Every option is resolved here, once: the step only reads the result.

use crate::boundary::Plate;
use crate::dummies::{dummy_capacity, DummyLayout, Ramp};
use crate::eos::Tait;
use crate::error::SceneError;
use crate::grid::GridGeometry;
use crate::motion::PlateMotion;
use crate::real::Real;
use crate::wendland::WendlandC2;
use heapless::Vec;

/// The buffer sizes a scene needs live with the buffers; named here too, where a scene gives them.
pub use crate::particles::Sizes;

/// The image beyond the plate's edge is a boundary rule; named here too, where a scene picks it.
pub use crate::boundary::EdgeImage;

/// Most wave gauges a scene can have.
pub const MAX_GAUGES: usize = 16;

/// The viscosity model (SPEC 1.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viscosity {
    /// No viscous term.
    None,
    /// Morris, Fox & Zhu (1997) laminar viscosity with kinematic viscosity `nu` \[m^2/s\].
    Laminar {
        /// Kinematic viscosity \[m^2/s\] (water: 1.0e-6).
        nu: f64,
    },
    /// Monaghan's artificial viscosity with coefficient `alpha` (0.01-0.1).
    Artificial {
        /// Dimensionless coefficient.
        alpha: f64,
    },
}

/// The time integrator (SPEC 1.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Explicit Euler with XSPH, the paper's scheme: `u' = u + dt F`, `rho' = rho + dt D`,
    /// `r' = r + dt u_hat + dt^2 F/2`.
    Euler,
    /// Verlet (leapfrog, SPHysics/DualSPHysics style): `u' = u_prev + 2 dt F`,
    /// `rho' = rho_prev + 2 dt D`, `r' = r + dt u_hat + dt^2 F/2`, with an Euler step every
    /// `euler_every` steps to keep the two leapfrog chains together.
    Verlet {
        /// Period of the Euler step (DualSPHysics uses 40).
        euler_every: u32,
    },
    /// Symplectic position Verlet (DualSPHysics style), second order, predictor-corrector:
    /// `r* = r + dt/2 u_hat`, `u* = u + dt/2 F`, `rho* = rho + dt/2 D` (the half step); the
    /// rates again at the half step (ghosts, grid and pair loop rebuilt there); then
    /// `u' = u + dt F*`, `r' = r* + dt/2 (u' + eps xsph*)`,
    /// `rho' = rho (2 - e)/(2 + e)` with `e = -(D*/rho*) dt`. Two rate evaluations per step,
    /// no state carried between steps.
    Symplectic,
}

impl Integrator {
    /// Verlet, whose previous step's velocity and density live across steps.
    pub fn is_verlet(&self) -> bool {
        matches!(self, Integrator::Verlet { .. })
    }
}

/// The density filter run every `shepard_period` steps (SPEC 1.5): the scene picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DensityFilter {
    /// Shepard's zeroth-order filter of SPEC 1.5 (the paper's):
    /// `rho_a = sum_b m_b W_ab / sum_b (m_b/rho_b) W_ab`. At a free surface it raises the top
    /// rows' density toward that of the rows below, and the level of a still tank falls
    /// (docs/reports/validation.md, "Still water").
    #[default]
    Shepard,
    /// The first-order moving-least-squares filter ([`crate::filter::mls_density`]): keeps
    /// any linear density field, the hydrostatic one at a free surface included.
    Mls,
}

/// The density diffusion term of continuity (delta-SPH): the scene picks; off by default.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum DensityDiffusion {
    /// None (the paper's method).
    #[default]
    None,
    /// Molteni & Colagrossi (2009): the whole density difference diffuses
    /// ([`crate::terms::MolteniDiffusion`]).
    Molteni {
        /// Coefficient delta (0.1 is usual).
        delta: f64,
    },
    /// Fourtakas et al. (2019): the density difference less its hydrostatic part
    /// ([`crate::terms::FourtakasDiffusion`]).
    Fourtakas {
        /// Coefficient delta (0.1 is usual).
        delta: f64,
    },
}

/// Resolved density diffusion with constants in the run's type.
#[derive(Clone, Copy, Debug)]
pub enum DiffusionModel<R> {
    /// Off.
    None,
    /// Molteni & Colagrossi.
    Molteni(crate::terms::MolteniDiffusion<R>),
    /// Fourtakas et al.
    Fourtakas(crate::terms::FourtakasDiffusion<R>),
}

/// How walls are represented (SPEC 2.1, 2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallMethod {
    /// Mirror (ghost) particles rebuilt every step, slip walls (the paper's choice).
    Ghost,
    /// Two lines of fixed dummy particles behind every wall (SPEC 2.3).
    Dummy,
}

/// How the sloped ramp is walled (SPEC 3.3): the scene picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RampWalls {
    /// Fixed dummy particles on the dx lattice inside the ramp (needs `WallMethod::Dummy`).
    #[default]
    Dummy,
    /// Ghost particles mirrored across the slope, the face and through the concave corners,
    /// rebuilt every step like the other ghost walls (needs `WallMethod::Ghost`); see
    /// [`crate::boundary::Walls::ramp_ghosts`].
    Mirror,
}

/// The optional sloped ramp (SPEC 3.3), walled by dummy or mirror particles
/// ([`SceneConfig::ramp_walls`]).
#[derive(Clone, Copy, Debug)]
pub struct RampConfig {
    /// x of the ramp's top and vertical left face \[m\] (the paper: the plate's edge, 0.6 m).
    pub x0: f64,
    /// Height \[m\] (the paper: 0.06).
    pub height: f64,
    /// Horizontal length of the slope \[m\] (the paper: 0.224).
    pub length: f64,
}

/// The moving bed plate as a case file gives it.
#[derive(Clone, Copy, Debug)]
pub struct PlateConfig<'a> {
    /// Left end of the plate \[m\] (0 = against the left wall).
    pub x0: f64,
    /// Right end of the plate \[m\] (the edge of SPEC 2.2).
    pub x1: f64,
    /// Displacement series `(t [s], d [m])`, or empty for a plate at rest.
    pub motion: &'a [(f64, f64)],
}

/// A scene as the case file gives it (f64, SI units).
#[derive(Clone, Copy, Debug)]
pub struct SceneConfig<'a> {
    /// Tank length \[m\] (left wall at x = 0, right wall at x = length).
    pub tank_length: f64,
    /// Tank height \[m\]: a particle above it has left the domain.
    pub tank_height: f64,
    /// Left end of the initial water block \[m\].
    pub fluid_x0: f64,
    /// Right end of the initial water block \[m\].
    pub fluid_x1: f64,
    /// Initial water depth \[m\] (the block spans y = 0 to this height).
    pub depth: f64,
    /// Particle spacing \[m\].
    pub dx: f64,
    /// Smoothing length over spacing (SPEC 1.1; default 1.3).
    pub h_over_dx: f64,
    /// Reference density \[kg/m^3\].
    pub rho0: f64,
    /// Gravity \[m/s^2\] (0 turns gravity off).
    pub g: f64,
    /// Speed of sound \[m/s\]; `None` gives 10 sqrt(g depth) (SPEC 1.4).
    pub c_s: Option<f64>,
    /// Viscosity model.
    pub viscosity: Viscosity,
    /// XSPH coefficient eps (SPEC 1.6), `None` for no XSPH.
    pub xsph_eps: Option<f64>,
    /// Shepard filter period in steps (SPEC 1.5), `None` for no filter.
    pub shepard_period: Option<u32>,
    /// Which filter runs every `shepard_period` steps (default: Shepard, SPEC 1.5).
    pub density_filter: DensityFilter,
    /// Density diffusion in continuity (default: none).
    pub density_diffusion: DensityDiffusion,
    /// Courant number C of the time step (SPEC 1.6).
    pub cfl: f64,
    /// Time integrator.
    pub integrator: Integrator,
    /// Hydrostatic correction of ghosts below the bed and the plate (SPEC 2.1).
    pub hydrostatic_ghosts: bool,
    /// SPEC 2.2 to the letter at the plate's edges (default off): while the plate's top is less
    /// than 2h above the bed, the bed ghosts of the fluid beside the plate (regions 4 and 5)
    /// are seen by those two regions only, not by the fluid over the plate (region 3) across
    /// the edge. Off, they are untagged and every particle sees them.
    pub edge_bed_regions: bool,
    /// The ghost beyond the plate's convex edge (default: through the edge point, SPEC 2.2).
    pub edge_image: EdgeImage,
    /// Wall method.
    pub walls: WallMethod,
    /// The moving plate, if any.
    pub plate: Option<PlateConfig<'a>>,
    /// The ramp, if any.
    pub ramp: Option<RampConfig>,
    /// How the ramp is walled (default: dummies).
    pub ramp_walls: RampWalls,
    /// Wave-gauge positions x \[m\] (SPEC 3.4).
    pub gauges: &'a [f64],
    /// Interval between gauge samples \[s\] (default 0.01: 100 Hz).
    pub gauge_interval: f64,
    /// Density bounds relative to rho0, outside which the run stops (blow-up detection).
    pub density_bounds: (f64, f64),
}

impl Default for SceneConfig<'_> {
    /// The still-water tank of `cases/still_water.toml`.
    fn default() -> Self {
        SceneConfig {
            tank_length: 1.0,
            tank_height: 0.6,
            fluid_x0: 0.0,
            fluid_x1: 1.0,
            depth: 0.3,
            dx: 0.01,
            h_over_dx: 1.3,
            rho0: 1000.0,
            g: 9.81,
            c_s: None,
            viscosity: Viscosity::Laminar { nu: 1.0e-6 },
            xsph_eps: Some(0.5),
            shepard_period: Some(10),
            density_filter: DensityFilter::Shepard,
            density_diffusion: DensityDiffusion::None,
            cfl: 0.2,
            integrator: Integrator::Verlet { euler_every: 40 },
            hydrostatic_ghosts: true,
            edge_bed_regions: false,
            edge_image: EdgeImage::Point,
            walls: WallMethod::Ghost,
            plate: None,
            ramp: None,
            ramp_walls: RampWalls::Dummy,
            gauges: &[],
            gauge_interval: 0.01,
            density_bounds: (0.8, 1.25),
        }
    }
}

/// Resolved viscosity with constants in the run's type.
#[derive(Clone, Copy, Debug)]
pub enum ViscosityModel<R> {
    /// Off.
    None,
    /// Morris laminar: `nu` \[m^2/s\] (the regularisation `eta^2` is the kernel's,
    /// [`WendlandC2::eta2`]).
    Laminar {
        /// Kinematic viscosity.
        nu: R,
    },
    /// Monaghan artificial: `alpha c_s h` \[m^2/s\] (`eta^2` as for laminar).
    Artificial {
        /// alpha c_s h.
        alpha_c_h: R,
    },
}

/// A validated scene in the run's numeric type.
#[derive(Clone, Debug)]
pub struct Scene<R> {
    /// Tank length \[m\].
    pub length: R,
    /// Tank height \[m\].
    pub height: R,
    /// Particle spacing \[m\].
    pub dx: R,
    /// The kernel.
    pub kernel: WendlandC2<R>,
    /// The equation of state.
    pub eos: Tait<R>,
    /// Gravity \[m/s^2\], `None` when off.
    pub g: Option<R>,
    /// Viscosity.
    pub viscosity: ViscosityModel<R>,
    /// XSPH eps.
    pub xsph_eps: Option<R>,
    /// Shepard period (steps).
    pub shepard_period: Option<u32>,
    /// The density filter run every `shepard_period` steps.
    pub density_filter: DensityFilter,
    /// Density diffusion.
    pub density_diffusion: DiffusionModel<R>,
    /// Courant number.
    pub cfl: R,
    /// Time integrator.
    pub integrator: Integrator,
    /// Hydrostatic ghost correction on.
    pub hydrostatic_ghosts: bool,
    /// The choices at the plate's edges ([`SceneConfig::edge_bed_regions`],
    /// [`SceneConfig::edge_image`]).
    pub edge: crate::boundary::EdgeRules,
    /// Wall method.
    pub walls: WallMethod,
    /// Where dummy particles go.
    pub dummies: DummyLayout<R>,
    /// The plate.
    pub plate: Option<Plate<R>>,
    /// The ramp, if any (however it is walled).
    pub ramp: Option<Ramp<R>>,
    /// How the ramp is walled.
    pub ramp_walls: RampWalls,
    /// Gauge positions \[m\].
    pub gauges: Vec<R, MAX_GAUGES>,
    /// Interval between gauge samples \[s\].
    pub gauge_interval: R,
    /// Density bounds \[kg/m^3\].
    pub rho_min: R,
    /// Density bounds \[kg/m^3\].
    pub rho_max: R,
    /// Grid geometry.
    pub grid: GridGeometry<R>,
    /// Buffer sizes.
    pub sizes: Sizes,
    /// The configuration as given (f64), kept for the initial state.
    pub(crate) init: InitBlock,
}

/// The initial water block, kept in f64 for the hydrostatic start.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InitBlock {
    pub x0: f64,
    pub x1: f64,
    pub depth: f64,
    pub dx: f64,
    pub rho0: f64,
    pub g: f64,
    pub c_s: f64,
    pub plate_top0: f64,
    pub plate_x0: f64,
    pub plate_x1: f64,
    pub ramp: Option<Ramp<f64>>,
}

fn check(ok: bool, key: &'static str, expected: &'static str) -> Result<(), SceneError> {
    if ok {
        Ok(())
    } else {
        Err(SceneError { key, expected })
    }
}

fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl<R: Real> Scene<R> {
    /// Validates a configuration. Each error names the case-file key.
    ///
    /// The checks run in a fixed order and the first that fails is returned: the tank and the
    /// water block, the speed of sound, the numerical options, the plate and its motion, the
    /// ramp, the walls, the gauges, then the sizes of the grid and the buffers. Every value is
    /// then converted to the run's type.
    pub fn new(c: &SceneConfig<'_>) -> Result<Self, SceneError> {
        let h = check_tank_and_fluid(c)?;
        let c_s = sound_speed(c)?;
        let viscosity = viscosity_model(c, h, c_s)?;
        check_xsph_and_filter(c)?;
        let density_diffusion = diffusion_model(c, h, c_s)?;
        check_step_and_bounds(c)?;
        let (plate, start) = resolve_plate(c, h)?;
        check_ramp(c, h)?;
        check_walls(c, h)?;
        let gauges = resolve_gauges(c)?;
        check_counts(c, h)?;
        check_precision::<R>(c, h, c_s)?;
        let (grid, sizes) = grid_and_sizes(c, h, &start)?;
        Ok(Self::resolve(
            c,
            Parts {
                h,
                c_s,
                viscosity,
                density_diffusion,
                plate,
                start,
                gauges,
                grid,
                sizes,
            },
        ))
    }

    /// Puts the validated parts together, every value in the run's type.
    fn resolve(c: &SceneConfig<'_>, p: Parts<R>) -> Self {
        let (h, c_s) = (p.h, p.c_s);
        let (lo, hi) = c.density_bounds;
        let (ramp_f64, ramp) = resolve_ramp::<R>(c, h);
        Scene {
            length: R::from_f64(c.tank_length),
            height: R::from_f64(c.tank_height),
            dx: R::from_f64(c.dx),
            kernel: WendlandC2::new(h),
            eos: Tait::new(c.rho0, c_s),
            g: if c.g > 0.0 {
                Some(R::from_f64(c.g))
            } else {
                None
            },
            viscosity: p.viscosity,
            xsph_eps: c.xsph_eps.map(R::from_f64),
            shepard_period: c.shepard_period,
            density_filter: c.density_filter,
            density_diffusion: p.density_diffusion,
            cfl: R::from_f64(c.cfl),
            integrator: c.integrator,
            hydrostatic_ghosts: c.hydrostatic_ghosts,
            edge: crate::boundary::EdgeRules {
                bed_regions: c.edge_bed_regions,
                image: c.edge_image,
            },
            walls: c.walls,
            dummies: DummyLayout {
                dx: R::from_f64(c.dx),
                height: R::from_f64(c.tank_height),
                walls: c.walls == WallMethod::Dummy,
                depth: R::from_f64(2.0 * h + 0.5 * c.dx),
                ramp: ramp.filter(|_| c.ramp_walls == RampWalls::Dummy),
            },
            plate: p.plate,
            ramp,
            ramp_walls: c.ramp_walls,
            gauges: p.gauges,
            gauge_interval: R::from_f64(c.gauge_interval),
            rho_min: R::from_f64(lo * c.rho0),
            rho_max: R::from_f64(hi * c.rho0),
            grid: p.grid,
            sizes: p.sizes,
            init: InitBlock {
                x0: c.fluid_x0,
                x1: c.fluid_x1,
                depth: c.depth,
                dx: c.dx,
                rho0: c.rho0,
                g: c.g,
                c_s,
                plate_top0: p.start.top0,
                plate_x0: p.start.x0,
                plate_x1: p.start.x1,
                ramp: ramp_f64,
            },
        }
    }

    /// Particle mass m = rho0 dx_x dy \[kg/m\] (2D: per metre of width), with the lattice
    /// spacings of [`lattice_counts`].
    pub fn mass(&self) -> R {
        let ib = &self.init;
        let (nx, ny) = lattice_counts(ib.x1 - ib.x0, ib.depth, ib.dx);
        R::from_f64(ib.rho0 * ((ib.x1 - ib.x0) / nx as f64) * (ib.depth / ny as f64))
    }
}

/// What [`Scene::new`] has checked and resolved, before [`Scene::resolve`] puts it together.
struct Parts<R> {
    /// Smoothing length h \[m\].
    h: f64,
    /// Speed of sound \[m/s\].
    c_s: f64,
    viscosity: ViscosityModel<R>,
    density_diffusion: DiffusionModel<R>,
    plate: Option<Plate<R>>,
    start: PlateStart,
    gauges: Vec<R, MAX_GAUGES>,
    grid: GridGeometry<R>,
    sizes: Sizes,
}

/// The plate at the start, in f64 for the initial state (all 0 without a plate).
#[derive(Clone, Copy, Debug, Default)]
struct PlateStart {
    /// Height of the plate's top at t = 0 \[m\] (negative in a pit).
    top0: f64,
    /// Left end \[m\].
    x0: f64,
    /// Right end \[m\].
    x1: f64,
}

/// Checks the tank, the spacing, the fluid's constants and the initial water block; returns
/// the smoothing length h = `h_over_dx` dx \[m\].
fn check_tank_and_fluid(c: &SceneConfig<'_>) -> Result<f64, SceneError> {
    check(
        positive(c.tank_length),
        "tank.length",
        "a finite length > 0 m",
    )?;
    check(
        positive(c.tank_height),
        "tank.height",
        "a finite height > 0 m",
    )?;
    check(positive(c.dx), "dx", "a finite spacing > 0 m")?;
    check(
        c.h_over_dx.is_finite() && (1.0..=3.0).contains(&c.h_over_dx),
        "h_over_dx",
        "a value in [1, 3]",
    )?;
    check(positive(c.rho0), "rho0", "a finite density > 0 kg/m^3")?;
    check(
        c.g.is_finite() && c.g >= 0.0,
        "gravity",
        "a finite value >= 0 m/s^2",
    )?;
    check(positive(c.depth), "fluid.depth", "a finite depth > 0 m")?;
    check(
        c.depth < c.tank_height,
        "fluid.depth",
        "a depth below tank.height",
    )?;
    check(
        c.fluid_x0.is_finite() && c.fluid_x0 >= 0.0 && c.fluid_x0 < c.tank_length,
        "fluid.x0",
        "a value in [0, tank.length)",
    )?;
    check(
        c.fluid_x1.is_finite() && c.fluid_x1 > c.fluid_x0 && c.fluid_x1 <= c.tank_length,
        "fluid.x1",
        "a value in (fluid.x0, tank.length]",
    )?;
    let h = c.h_over_dx * c.dx;
    check(
        c.tank_length >= 8.0 * h && c.tank_height >= 8.0 * h,
        "dx",
        "a spacing small enough that the tank spans at least 8 smoothing lengths",
    )?;
    check(
        c.depth >= 2.0 * c.dx,
        "fluid.depth",
        "at least two particle layers (>= 2 dx)",
    )?;
    Ok(h)
}

/// The speed of sound \[m/s\]: the case's, or 10 sqrt(g depth) (SPEC 1.4), which needs gravity.
fn sound_speed(c: &SceneConfig<'_>) -> Result<f64, SceneError> {
    Ok(match c.c_s {
        Some(v) => {
            check(positive(v), "c_s", "a finite speed of sound > 0 m/s")?;
            v
        }
        None => {
            check(c.g > 0.0, "c_s", "a value (required when gravity is 0)")?;
            10.0 * libm::sqrt(c.g * c.depth)
        }
    })
}

/// Checks the viscosity's coefficient and resolves the model, with the smoothing length h
/// \[m\] and the speed of sound `c_s` \[m/s\] in the artificial one.
fn viscosity_model<R: Real>(
    c: &SceneConfig<'_>,
    h: f64,
    c_s: f64,
) -> Result<ViscosityModel<R>, SceneError> {
    Ok(match c.viscosity {
        Viscosity::None => ViscosityModel::None,
        Viscosity::Laminar { nu } => {
            check(positive(nu), "viscosity.nu", "a finite value > 0 m^2/s")?;
            ViscosityModel::Laminar {
                nu: R::from_f64(nu),
            }
        }
        Viscosity::Artificial { alpha } => {
            check(
                positive(alpha) && alpha <= 1.0,
                "viscosity.alpha",
                "a value in (0, 1]",
            )?;
            ViscosityModel::Artificial {
                alpha_c_h: R::from_f64(alpha * c_s * h),
            }
        }
    })
}

/// Checks the XSPH coefficient and the density filter's period.
fn check_xsph_and_filter(c: &SceneConfig<'_>) -> Result<(), SceneError> {
    if let Some(eps) = c.xsph_eps {
        check(
            eps.is_finite() && eps > 0.0 && eps <= 1.0,
            "xsph.eps",
            "a value in (0, 1]",
        )?;
    }
    if let Some(n) = c.shepard_period {
        check(n >= 1, "shepard.period", "a period >= 1 step")?;
    }
    Ok(())
}

/// Checks the density diffusion's coefficient and resolves the term's constants (smoothing
/// length h \[m\], speed of sound `c_s` \[m/s\]).
fn diffusion_model<R: Real>(
    c: &SceneConfig<'_>,
    h: f64,
    c_s: f64,
) -> Result<DiffusionModel<R>, SceneError> {
    Ok(match c.density_diffusion {
        DensityDiffusion::None => DiffusionModel::None,
        DensityDiffusion::Molteni { delta } | DensityDiffusion::Fourtakas { delta } => {
            check(
                delta.is_finite() && delta > 0.0 && delta <= 1.0,
                "density_diffusion.delta",
                "a value in (0, 1]",
            )?;
            let coef = R::from_f64(2.0 * delta * h * c_s);
            if let DensityDiffusion::Molteni { .. } = c.density_diffusion {
                DiffusionModel::Molteni(crate::terms::MolteniDiffusion { coef })
            } else {
                let b = c_s * c_s * c.rho0 / crate::eos::GAMMA as f64;
                DiffusionModel::Fourtakas(crate::terms::FourtakasDiffusion {
                    coef,
                    x_per_m: R::from_f64(c.rho0 * c.g / b),
                    k1: R::from_f64(c.rho0 / 7.0),
                    k2: R::from_f64(3.0 * c.rho0 / 49.0),
                })
            }
        }
    })
}

/// Checks the Courant number, the Verlet integrator's Euler period and the density bounds
/// that stop a run.
fn check_step_and_bounds(c: &SceneConfig<'_>) -> Result<(), SceneError> {
    check(
        c.cfl.is_finite() && c.cfl > 0.0 && c.cfl <= 1.0,
        "cfl",
        "a value in (0, 1]",
    )?;
    if let Integrator::Verlet { euler_every } = c.integrator {
        check(
            euler_every >= 2,
            "integrator.euler_every",
            "a period >= 2 steps",
        )?;
    }
    let (lo, hi) = c.density_bounds;
    check(
        lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < 1.0 && hi > 1.0,
        "density_bounds",
        "bounds relative to rho0 with 0 < min < 1 < max",
    )
}

/// Checks the plate's extent (h: the smoothing length \[m\]) and its motion against the water
/// depth and the ramp; resolves the plate and where it starts.
fn resolve_plate<R: Real>(
    c: &SceneConfig<'_>,
    h: f64,
) -> Result<(Option<Plate<R>>, PlateStart), SceneError> {
    let Some(p) = &c.plate else {
        return Ok((None, PlateStart::default()));
    };
    check(
        p.x0.is_finite() && p.x0 >= 0.0 && p.x0 < c.tank_length,
        "plate.x0",
        "a value in [0, tank.length)",
    )?;
    check(
        p.x1.is_finite() && p.x1 > p.x0 && p.x1 <= c.tank_length,
        "plate.x1",
        "a value in (plate.x0, tank.length]",
    )?;
    check(
        p.x1 - p.x0 >= 4.0 * h,
        "plate.x1",
        "a plate at least 4 h long",
    )?;
    // A gap narrower than 2h between a wall and the plate is a slot no particle
    // row fits in; the wall safety net cannot reflect out of it (found by fuzzing).
    check(
        p.x0 == 0.0 || p.x0 >= 2.0 * h,
        "plate.x0",
        "0, or at least 2h from the left wall",
    )?;
    check(
        p.x1 == c.tank_length || c.tank_length - p.x1 >= 2.0 * h,
        "plate.x1",
        "tank.length, or at least 2h from the right wall",
    )?;
    let motion: PlateMotion<R> = if p.motion.is_empty() {
        PlateMotion::at_rest()
    } else {
        PlateMotion::new(p.motion)?
    };
    let (dmin, dmax) = (motion.min_displacement(), motion.max_displacement());
    // A negative displacement sinks the plate into a pit in the bed (SPEC 2.2
    // mirrored: the pit's rims are convex corners of the bed, its floor's corners
    // concave; `boundary`).
    check(
        dmin.to_f64() > -c.depth,
        "plate.motion",
        "displacements > -fluid.depth (a pit floor less than the still-water depth below the bed)",
    )?;
    check(
        dmin.to_f64() >= 0.0 || c.ramp.is_none(),
        "plate.motion",
        "displacements >= 0 m with a ramp (a subsiding plate beside a ramp is not modelled)",
    )?;
    check(
        dmax.to_f64() < c.depth - 2.0 * c.dx,
        "plate.motion",
        "a top that stays at least 2 dx below the still-water depth",
    )?;
    let start = PlateStart {
        top0: motion.state(R::ZERO).top.to_f64(),
        x0: p.x0,
        x1: p.x1,
    };
    let plate = Plate {
        x0: R::from_f64(p.x0),
        x1: R::from_f64(p.x1),
        motion,
    };
    Ok((Some(plate), start))
}

/// Checks the ramp's height, length and place in the tank (h: the smoothing length \[m\]).
fn check_ramp(c: &SceneConfig<'_>, h: f64) -> Result<(), SceneError> {
    let Some(r) = &c.ramp else {
        return Ok(());
    };
    check(
        positive(r.height) && r.height < c.depth,
        "ramp.height",
        "a height > 0 m below fluid.depth",
    )?;
    check(positive(r.length), "ramp.length", "a length > 0 m")?;
    check(
        r.length >= 4.0 * h,
        "ramp.length",
        "a slope at least 4 h long",
    )?;
    check(
        r.x0 >= 2.0 * h || r.x0 == 0.0,
        "ramp.x0",
        "0, or at least 2h from the left wall",
    )?;
    check(
        r.x0.is_finite() && r.x0 >= 0.0 && r.x0 + r.length <= c.tank_length,
        "ramp.x0",
        "a ramp inside the tank (0 <= x0, x0 + length <= tank.length)",
    )
}

/// Checks that the plate's edge rules and the ramp's walls go with the wall method
/// (h: the smoothing length \[m\]).
fn check_walls(c: &SceneConfig<'_>, h: f64) -> Result<(), SceneError> {
    check(
        !c.edge_bed_regions || c.walls == WallMethod::Ghost,
        "walls.edge_bed_regions",
        "false with walls.method = \"dummy\" (the edge regions are those of the ghost walls)",
    )?;
    check(
        c.edge_image == EdgeImage::Point || c.walls == WallMethod::Ghost,
        "walls.edge_image",
        "\"point\" with walls.method = \"dummy\" (the edge's images are ghosts)",
    )?;
    match &c.ramp {
        Some(r) => check_ramp_walls(c, r, h),
        None => Ok(()),
    }
}

/// Checks the ramp's walls against the wall method, and the mirrored ramp's room beside the
/// walls and the plate (h: the smoothing length \[m\]).
fn check_ramp_walls(c: &SceneConfig<'_>, r: &RampConfig, h: f64) -> Result<(), SceneError> {
    match (c.walls, c.ramp_walls) {
        (WallMethod::Dummy, RampWalls::Dummy) => {}
        (WallMethod::Ghost, RampWalls::Dummy) => check(
            false,
            "ramp.walls",
            "walls.method = \"dummy\" with a dummy ramp (mixed with ghost walls the fluid sinks into the corner at the ramp's face, measured); ramp.walls = \"mirror\" is refused too (see its message)",
        )?,
        (WallMethod::Dummy, RampWalls::Mirror) => check(
            false,
            "ramp.walls",
            "\"dummy\" with walls.method = \"dummy\" (the mirrored ramp joins ghost walls: walls.method = \"ghost\")",
        )?,
        (WallMethod::Ghost, RampWalls::Mirror) => {
            check(
                r.x0 >= 2.0 * h,
                "ramp.x0",
                "at least 2h from the left wall with ramp.walls = \"mirror\"",
            )?;
            check(
                c.tank_length - (r.x0 + r.length) >= 2.0 * h,
                "ramp.length",
                "a foot at least 2h from the right wall with ramp.walls = \"mirror\"",
            )?;
            if let Some(p) = &c.plate {
                let dmax = p.motion.iter().fold(0.0_f64, |a, &(_, d)| a.max(d));
                let abuts = p.x1 == r.x0;
                let clear = p.x1 + 2.0 * h <= r.x0 || p.x0 >= r.x0 + r.length + 2.0 * h;
                check(
                    abuts || clear,
                    "ramp.x0",
                    "plate.x1 (the ramp against the plate's edge), or a ramp at least 2h clear of the plate, with ramp.walls = \"mirror\"",
                )?;
                check(
                    !abuts || dmax <= r.height,
                    "plate.motion",
                    "a plate top that stays at or below ramp.height when the mirrored ramp stands against its edge",
                )?;
            }
            // Allowed, though it reproduces the paper's unstable case (SPEC 3.3;
            // README, Boundary treatment; tests/tests/suite/ramp_mirror.rs): the free surface
            // matches the dummy ramp's, the pressure along the slope is noisier, and
            // still water is not at rest at the slope's foot. `sph run` warns.
        }
    }
    Ok(())
}

/// Checks the gauges' number and positions \[m\] and the sampling interval \[s\]; returns the
/// positions in the run's type.
fn resolve_gauges<R: Real>(c: &SceneConfig<'_>) -> Result<Vec<R, MAX_GAUGES>, SceneError> {
    check(c.gauges.len() <= MAX_GAUGES, "gauges", "at most 16 gauges")?;
    let mut gauges = Vec::new();
    for &x in c.gauges {
        check(
            x.is_finite() && x >= 0.0 && x <= c.tank_length,
            "gauges",
            "positions inside the tank (0 <= x <= tank.length)",
        )?;
        let _ = gauges.push(R::from_f64(x));
    }
    check(
        c.gauge_interval.is_finite() && c.gauge_interval >= 1e-6,
        "gauges.interval",
        "a finite interval >= 1e-6 s",
    )?;
    Ok(gauges)
}

/// Checks the grid's cells and the particles in f64 first (h: the smoothing length \[m\]), so
/// that a tiny dx cannot overflow the integer conversions of [`grid_and_sizes`].
fn check_counts(c: &SceneConfig<'_>, h: f64) -> Result<(), SceneError> {
    let cells_f = (c.tank_length / (2.0 * h) + 8.0) * (c.tank_height / (2.0 * h) + 8.0);
    let fluid_f = ((c.fluid_x1 - c.fluid_x0) / c.dx + 1.0) * (c.depth / c.dx + 1.0);
    check(
        cells_f <= 5.0e7,
        "dx",
        "a spacing giving a grid of at most 5e7 cells",
    )?;
    check(
        fluid_f <= 1.0e8,
        "dx",
        "a spacing giving at most 1e8 particles",
    )
}

/// Checks that the numeric backend holds the scene's constants (a fixed-point type has a
/// limited range and resolution): each within 0.1 % after conversion (h: the smoothing length
/// \[m\], `c_s`: the speed of sound \[m/s\]).
fn check_precision<R: Real>(c: &SceneConfig<'_>, h: f64, c_s: f64) -> Result<(), SceneError> {
    let a_d = 7.0 / (4.0 * core::f64::consts::PI * h * h);
    let b = c_s * c_s * c.rho0 / 7.0;
    let nu = match c.viscosity {
        Viscosity::Laminar { nu } => nu,
        _ => 1.0,
    };
    for v in [
        5.0 * a_d / (h * h),
        a_d,
        b,
        1.0 / b,
        c.rho0 * c.dx * c.dx,
        0.01 * h * h,
        nu,
        c.dx / 10.0,
    ] {
        let back = R::from_f64(v).to_f64();
        check(
            (back - v).abs() <= 1e-3 * v.abs(),
            "precision",
            "a numeric backend that holds the scene's constants to 0.1 % (fixed point: dx >= ~5 mm; see sph_kernel::fixed_point)",
        )?;
    }
    Ok(())
}

/// The grid (reaching down into the plate's pit) and the buffer sizes: the fluid particles,
/// the ghost or dummy particles and what each integrator and option keeps (h: the smoothing
/// length \[m\]).
fn grid_and_sizes<R: Real>(
    c: &SceneConfig<'_>,
    h: f64,
    start: &PlateStart,
) -> Result<(GridGeometry<R>, Sizes), SceneError> {
    let grid = GridGeometry::with_floor(c.tank_length, c.tank_height, pit_depth(c), h, c.dx);
    check(
        grid.cells() <= 50_000_000,
        "dx",
        "a grid of at most 5e7 cells",
    )?;
    let (nx, ny) = lattice_counts(c.fluid_x1 - c.fluid_x0, c.depth, c.dx);
    let fluid = nx * ny + pit_particles(c, start.top0, start.x0, start.x1);
    check(fluid >= 1, "dx", "at least one fluid particle")?;
    check(fluid <= 100_000_000, "dx", "at most 1e8 particles")?;
    let boundary = match c.walls {
        WallMethod::Ghost => boundary_capacity(c, h, fluid),
        WallMethod::Dummy => 0,
    } + dummy_capacity(
        c.tank_length,
        c.tank_height,
        c.dx,
        c.walls == WallMethod::Dummy,
        c.plate.map(|p| {
            (
                p.x0,
                p.x1,
                p.motion.iter().fold(0.0_f64, |a, &(_, d)| a.max(d.abs())),
            )
        }),
        c.ramp
            .filter(|_| c.ramp_walls == RampWalls::Dummy)
            .map(|r| (r.height, r.length)),
    );
    let mirror_ramp =
        c.walls == WallMethod::Ghost && c.ramp.is_some() && c.ramp_walls == RampWalls::Mirror;
    let sizes = Sizes {
        fluid,
        boundary,
        weighted: if mirror_ramp { boundary } else { 0 },
        cells: grid.cells(),
        saved_positions: match c.integrator {
            Integrator::Symplectic => fluid,
            Integrator::Euler | Integrator::Verlet { .. } => 0,
        },
        saved_velocities: match c.integrator {
            Integrator::Symplectic | Integrator::Verlet { .. } => fluid,
            Integrator::Euler => 0,
        },
        // Verlet keeps it in its previous density, dead on a filtered (Euler) step.
        unfiltered: match (c.shepard_period, c.integrator) {
            (None, _) | (Some(_), Integrator::Verlet { .. }) => 0,
            (Some(_), Integrator::Euler | Integrator::Symplectic) => fluid,
        },
        xsph: if c.xsph_eps.is_some() { fluid } else { 0 },
        spare: if c.xsph_eps.is_some() { 0 } else { fluid },
    };
    Ok((grid, sizes))
}

/// The ramp, if any, in f64 (for the initial state) and in the run's type, with the mirrored
/// ramp's rounded foot (h: the smoothing length \[m\]).
fn resolve_ramp<R: Real>(c: &SceneConfig<'_>, h: f64) -> (Option<Ramp<f64>>, Option<Ramp<R>>) {
    let ramp_f64 = c.ramp.map(|r| Ramp {
        x0: r.x0,
        height: r.height,
        length: r.length,
        foot: match c.ramp_walls {
            RampWalls::Mirror => mirrored_foot(c, &r, h),
            RampWalls::Dummy => 0.0,
        },
    });
    let ramp = ramp_f64.map(|r| Ramp {
        x0: R::from_f64(r.x0),
        height: R::from_f64(r.height),
        length: R::from_f64(r.length),
        foot: R::from_f64(r.foot),
    });
    (ramp_f64, ramp)
}

/// Particles along x and y of the initial block: the nearest whole numbers of spacings, so the
/// block fills its extent exactly (the lattice spacings `width/nx` and `depth/ny` then differ
/// from dx by less than half a spacing over the block; no gap is left at a wall).
pub fn lattice_counts(width: f64, depth: f64, dx: f64) -> (usize, usize) {
    let n = |len: f64| ((len / dx + 0.5) as usize).max(1);
    (n(width), n(depth))
}

/// How far below the bed the plate's top can go \[m\] (0 for a plate that never sinks): the
/// grid reaches that much further down.
fn pit_depth(c: &SceneConfig<'_>) -> f64 {
    c.plate.map_or(0.0, |p| {
        p.motion.iter().fold(0.0_f64, |a, &(_, d)| a.max(-d))
    })
}

/// The rows of the starting lattice continued below the bed into a pit (a plate whose top
/// starts at `top0 < 0`): the nearest whole number of spacings `sy` in the pit's depth
/// (0 for a plate at or above the bed).
pub(crate) fn pit_rows(top0: f64, sy: f64) -> usize {
    if top0 < 0.0 {
        libm::round(-top0 / sy) as usize
    } else {
        0
    }
}

/// Whether the lattice column at x lies over the plate `[x0, x1)` (the starting state's rule).
pub(crate) fn over_plate_start(x: f64, x0: f64, x1: f64) -> bool {
    x >= x0 && x < x1
}

/// The fluid particles in the pit at the start ([`pit_rows`] under each lattice column over the
/// plate), counted as the starting state places them.
fn pit_particles(c: &SceneConfig<'_>, top0: f64, px0: f64, px1: f64) -> usize {
    let (nx, ny) = lattice_counts(c.fluid_x1 - c.fluid_x0, c.depth, c.dx);
    let (sx, sy) = ((c.fluid_x1 - c.fluid_x0) / nx as f64, c.depth / ny as f64);
    let rows = pit_rows(top0, sy);
    if rows == 0 {
        return 0;
    }
    let columns = (0..nx)
        .filter(|&i| over_plate_start(c.fluid_x0 + (i as f64 + 0.5) * sx, px0, px1))
        .count();
    columns * rows
}

/// The tangent length \[m\] of the mirrored ramp's rounded foot ([`Ramp::foot`]): 3h, at most
/// half the slope, and short enough that the arc ends 2h clear of the right wall and of a plate
/// beyond the foot (the scene's checks keep the foot itself that clear). The arc then stands at
/// most `t^2 / (2 R)`, about 0.2 h, above the sharp corner (R about 23 h for the paper's ramp).
fn mirrored_foot(c: &SceneConfig<'_>, r: &RampConfig, h: f64) -> f64 {
    let slope = libm::sqrt(r.length * r.length + r.height * r.height);
    let foot = r.x0 + r.length;
    let mut room = c.tank_length - foot - 2.0 * h;
    if let Some(p) = &c.plate {
        if p.x0 >= foot {
            room = room.min(p.x0 - foot - 2.0 * h);
        }
    }
    (3.0 * h).min(0.5 * slope).min(room).max(0.0)
}

/// An upper bound on the ghost points: every fluid particle within 2h of a wall has at most
/// three ghosts, and particles pack at most about twice as densely as the initial lattice, so
/// the bound is three times the particles that fit in the 2h bands along the walls, the plate's
/// edges and the corners, never more than three per fluid particle.
fn boundary_capacity(c: &SceneConfig<'_>, h: f64, fluid: usize) -> usize {
    let band = 2.0 * h + c.dx;
    let mut perimeter = 2.0 * c.tank_height + c.tank_length;
    if let Some(p) = &c.plate {
        let dmax = p.motion.iter().fold(0.0_f64, |a, &(_, d)| a.max(d.abs()));
        perimeter += 2.0 * dmax + 2.0 * (p.x1 - p.x0) + 8.0 * band;
    }
    if let (Some(r), RampWalls::Mirror) = (&c.ramp, c.ramp_walls) {
        // The face, the slope and the two concave corners.
        perimeter += r.height + libm::sqrt(r.length * r.length + r.height * r.height) + 8.0 * band;
    }
    let per_area = 2.0 / (c.dx * c.dx);
    let est = 3.0 * (perimeter * band + 8.0 * band * band) * per_area;
    let est = if est.is_finite() {
        est as usize + 64
    } else {
        usize::MAX
    };
    // Five ghosts at most per particle: next to a tank wall, the bed and the mirrored ramp's face.
    // Two more with edge_bed_regions (a bed ghost and a bed corner ghost emitted twice).
    let per = if c.ramp.is_some() && c.ramp_walls == RampWalls::Mirror {
        5
    } else {
        3
    } + if c.edge_bed_regions { 2 } else { 0 };
    est.min(per * fluid + 64)
}
