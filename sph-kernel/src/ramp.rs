//! The sloped ramp on the bed (SPEC 3.3): a solid triangle from `(x_r, h_r)` down to
//! `(x_r + l_r, 0)` with a vertical left face at `x_r`, its foot rounded by an arc that joins
//! the slope to the bed. Its geometry only: the dummies that wall it are in
//! [`crate::dummies`], its ghosts in [`crate::boundary`].

use crate::real::Real;

/// The fixed ramp on the bed (SPEC 3.3).
#[derive(Clone, Copy, Debug)]
pub struct Ramp<R> {
    /// x of the ramp's top and of its vertical left face \[m\].
    pub x0: R,
    /// Height of the top \[m\].
    pub height: R,
    /// Horizontal length of the slope \[m\].
    pub length: R,
    /// Tangent length \[m\] of the arc that rounds the foot, the concave corner where the slope
    /// meets the bed: the arc touches the slope and the bed this far from the corner (0: a
    /// sharp foot, as the dummy ramp has). The mirrored ramp needs it: across a smooth wall every
    /// particle has one mirror image that moves continuously with it, where the sharp
    /// 165-degree corner can only be tiled by images that appear and vanish in pairs.
    pub foot: R,
}

impl<R: Real> Ramp<R> {
    /// Height of the ramp's straight surface at x \[m\], or `None` outside its span (the rounded
    /// foot not included: [`Ramp::floor`]).
    #[inline]
    pub fn surface(&self, x: R) -> Option<R> {
        if x >= self.x0 && x <= self.x0 + self.length {
            Some(self.height * (R::ONE - (x - self.x0) / self.length))
        } else {
            None
        }
    }

    /// Height of the ramp's solid at x \[m\], the rounded foot included (it reaches
    /// `foot` beyond the slope's end over the bed), or `None` outside that span.
    #[inline]
    pub fn floor(&self, x: R) -> Option<R> {
        if self.foot > R::ZERO {
            let (_, _, len) = self.normal();
            let (cx, cy, radius) = self.foot_arc(len);
            let xa = self.x0 + self.length - self.foot * self.length / len;
            if x >= xa && x <= cx {
                let e = x - cx;
                return Some(cy - (radius * radius - e * e).sqrt());
            }
        }
        self.surface(x)
    }

    /// Where the ramp's solid ends over the bed \[m\]: the slope's end, or the rounded foot's
    /// tangent point on the bed.
    #[inline]
    pub fn end(&self) -> R {
        self.x0 + self.length + self.foot
    }

    /// The rounded foot's arc for the slope length `len` (of [`Ramp::normal`]): centre
    /// `(x_c, y_c)` and radius \[m\]. The centre stands above the arc's tangent point on the
    /// bed ([`Ramp::end`]), at the radius `foot (|slope| + length) / height` (the tangent length
    /// over the tangent of half the corner's angle).
    #[inline]
    pub fn foot_arc(&self, len: R) -> (R, R, R) {
        let radius = self.foot * (len + self.length) / self.height;
        (self.end(), radius, radius)
    }
}

impl<R: Real> Ramp<R> {
    /// The slope's unit normal, pointing into the fluid, and its length:
    /// `(n_x, n_y, |slope|)` with `n = (height, length) / |slope|` (one square root).
    #[inline]
    pub fn normal(&self) -> (R, R, R) {
        let len = (self.length * self.length + self.height * self.height).sqrt();
        (self.height / len, self.length / len, len)
    }

    /// Signed distance \[m\] of (x, y) from the slope's line, positive on the fluid side,
    /// and the position along the slope \[m\] from the top `(x0, height)` (0 at the top,
    /// `|slope|` at the foot), for the normal `(nx, ny)` of [`Ramp::normal`].
    #[inline]
    pub fn slope_coordinates(&self, nx: R, ny: R, x: R, y: R) -> (R, R) {
        let (ex, ey) = (x - self.x0, y - self.height);
        (ex * nx + ey * ny, ex * ny - ey * nx)
    }

    /// The mirror image of a point (x, y) with velocity (vx, vy) across the slope's line, for
    /// the normal `(nx, ny)` of [`Ramp::normal`]: `r - 2 d n` and `u - 2 (u . n) n` (slip: the
    /// tangential velocity kept, the normal one reversed; the ramp is at rest).
    #[inline]
    pub fn reflect(&self, nx: R, ny: R, x: R, y: R, vx: R, vy: R) -> (R, R, R, R) {
        let (d, _) = self.slope_coordinates(nx, ny, x, y);
        let un = vx * nx + vy * ny;
        (
            x - (d + d) * nx,
            y - (d + d) * ny,
            vx - (un + un) * nx,
            vy - (un + un) * ny,
        )
    }
}
