//! Wave gauges: the free-surface height on a vertical line, SPEC 3.4.
//!
//! Along the line `x = x_gauge`, points `dx/10` apart are evaluated with the SPH-interpolated
//! density of the fluid, `rho(x) = sum_b m_b W(x - x_b, h)`. The free surface is where this
//! density falls below 850 kg/m^3.
//!
//! Search direction: **from the top of the tank downwards**, for the first point whose density
//! reaches the threshold. (Searching upwards from the bed would stop at once: next to the bed
//! the kernel is cut by the wall and the fluid-only density is about rho0/2.) The surface is
//! then placed by linear interpolation of the density between that point and the one above it.
//! A dry line (no point reaches the threshold) gives the height of the solid under the gauge
//! (the bed or the plate top): a water depth of zero.
//!
//! The 850 kg/m^3 level sits about 0.56 h below the true surface (refdata README section 3),
//! so elevations are measured against the still-water level found by the same detector at
//! t = 0 (the host subtracts it).

use crate::forces::Neighbourhood;
use crate::real::Real;

/// The free-surface threshold of the paper \[kg/m^3\].
pub const SURFACE_DENSITY: f64 = 850.0;

/// Surface height \[m\] on the line `x` between `floor` (solid under the gauge) and `top`,
/// sampling every `dy` \[m\].
pub fn surface_height<R: Real>(
    nb: &Neighbourhood<'_, R>,
    x: R,
    floor: R,
    top: R,
    dy: R,
    threshold: R,
) -> R {
    let mut y_above = top;
    let mut rho_above = R::ZERO;
    let mut k: u32 = 0;
    loop {
        let y = top - dy * R::from_u32(k);
        if y < floor {
            return floor;
        }
        let rho = nb.fluid_density_at(x, y).unwrap_or(R::ZERO);
        if rho >= threshold {
            if k == 0 {
                return y;
            }
            // Linear interpolation between (y, rho) and (y_above, rho_above).
            let w = (rho - threshold) / (rho - rho_above);
            return y + (y_above - y) * w;
        }
        y_above = y;
        rho_above = rho;
        k += 1;
    }
}
