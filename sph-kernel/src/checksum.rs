//! The state hash: the exact bits of the particle state, in a documented order.
//!
//! Byte stream (all little endian): the step count (u64), the time t (the run's real type),
//! the number of fluid particles (u64), then for each fluid particle in index order
//! `x, y, vx, vy, rho` (the run's real type, [`crate::Arith::write_le_bytes`]). Pressures are
//! not included: they are a function of rho. Any hash of this stream identifies the state; the
//! `sph` command prints its SHA-256, and [`Fnv1a`] gives a dependency-free 64-bit digest for
//! embedded programs.

/// 64-bit FNV-1a, a small non-cryptographic hash for regression checks on targets without
/// an allocator.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Feeds bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
