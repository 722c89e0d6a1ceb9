//! The checkpoint's byte format, shared by [`crate::simulation::Simulation::write_checkpoint`]
//! and its restore.
//!
//! Little endian: a header (magic `SPHK`, format version, size of the real type, particle
//! count, step, next gauge sample, wall reflections, the time), then per slot in storage
//! order a record: the particle number (u32) and [`FIELDS`] reals. A restore reads the bytes
//! in pieces of any size ([`Items`] cuts them into the header and the records), so the
//! checkpoint never has to be held whole.

use crate::error::CheckpointError;
use crate::real::Real;

/// The header's first bytes.
pub const MAGIC: &[u8; 4] = b"SPHK";
/// Format version (2: records carry Verlet's previous step).
pub const VERSION: u32 = 2;
/// Header bytes before the time.
pub const HEADER: usize = 4 + 4 + 4 + 4 * 8;
/// Reals per record: `x, y, vx, vy, rho` and the previous step's `vx, vy, rho`.
pub const FIELDS: usize = 8;
/// The widest real type the format carries (bytes).
pub const MAX_REAL_BYTES: usize = 16;

/// Bytes of the header with the time, for real type `R`.
pub const fn header_len<R: Real>() -> usize {
    HEADER + R::BYTES
}

/// Bytes of one record for real type `R`.
pub const fn record_len<R: Real>() -> usize {
    4 + R::BYTES * FIELDS
}

/// Reads a little-endian u32 at `o`; 0 past the end (callers pass whole items).
pub fn u32_le(b: &[u8], o: usize) -> u32 {
    match b.get(o..o + 4) {
        Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

fn u64_le(b: &[u8], o: usize) -> u64 {
    let mut a = [0u8; 8];
    if let Some(s) = b.get(o..o + 8) {
        a.copy_from_slice(s);
    }
    u64::from_le_bytes(a)
}

/// What the header says.
#[derive(Clone, Copy, Debug)]
pub struct Head<R> {
    /// Steps taken.
    pub step: u64,
    /// Index of the next gauge sample.
    pub next_sample: u64,
    /// Wall reflections so far.
    pub reflections: u64,
    /// Time \[s\].
    pub t: R,
}

impl<R: Real> Head<R> {
    /// Parses a whole header written for `n` particles of real type `R`.
    pub fn parse(b: &[u8], n: usize) -> Result<Self, CheckpointError> {
        if b.len() != header_len::<R>() {
            return Err(CheckpointError::Length);
        }
        if &b[..4] != MAGIC || u32_le(b, 4) != VERSION {
            return Err(CheckpointError::Format);
        }
        if u32_le(b, 8) as usize != R::BYTES {
            return Err(CheckpointError::Precision);
        }
        if u64_le(b, 12) != n as u64 {
            return Err(CheckpointError::Particles);
        }
        let t = R::read_le_bytes(&b[HEADER..]);
        if !t.is_finite() || t < R::ZERO {
            return Err(CheckpointError::Time);
        }
        Ok(Head {
            step: u64_le(b, 20),
            next_sample: u64_le(b, 28),
            reflections: u64_le(b, 36),
            t,
        })
    }
}

/// Cuts a byte stream that arrives in pieces of any size into items: a header of
/// `header` bytes, then records of `record` bytes. An item split across pieces is put
/// together in a small buffer; whole items are handed over from the piece itself.
pub struct Items {
    buf: [u8; 4 + MAX_REAL_BYTES * FIELDS],
    have: usize,
    count: usize,
    header: usize,
    record: usize,
}

impl Items {
    /// A cutter for this header and record size (both at most a record of the widest real
    /// type; larger sizes yield no items).
    pub fn new(header: usize, record: usize) -> Self {
        Items {
            buf: [0; 4 + MAX_REAL_BYTES * FIELDS],
            have: 0,
            count: 0,
            header,
            record,
        }
    }

    /// Feeds a piece: calls `item(k, bytes)` for each item it completes, `k` = 0 for the
    /// header, k >= 1 for the k-th record.
    pub fn feed(&mut self, mut piece: &[u8], mut item: impl FnMut(usize, &[u8])) {
        while !piece.is_empty() {
            let want = if self.count == 0 {
                self.header
            } else {
                self.record
            };
            if want == 0 || want > self.buf.len() {
                return;
            }
            if self.have == 0 && piece.len() >= want {
                let (whole, rest) = piece.split_at(want);
                item(self.count, whole);
                self.count += 1;
                piece = rest;
                continue;
            }
            let take = (want - self.have).min(piece.len());
            let (part, rest) = piece.split_at(take);
            self.buf[self.have..self.have + take].copy_from_slice(part);
            self.have += take;
            piece = rest;
            if self.have == want {
                item(self.count, &self.buf[..want]);
                self.count += 1;
                self.have = 0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Items come out whole and in order whatever the pieces.
    #[test]
    fn items_are_the_same_for_any_piece_size() {
        let stream: [u8; 3 + 5 * 4] = core::array::from_fn(|i| i as u8);
        for size in 1..stream.len() + 1 {
            let mut it = Items::new(3, 5);
            let mut got = [[0u8; 5]; 5];
            let mut lens = [0usize; 5];
            let mut count = 0;
            for piece in stream.chunks(size) {
                it.feed(piece, |k, b| {
                    got[k][..b.len()].copy_from_slice(b);
                    lens[k] = b.len();
                    count += 1;
                });
            }
            assert_eq!(count, 5, "piece size {size}");
            assert_eq!(&got[0][..3], &stream[..3]);
            assert_eq!(lens, [3, 5, 5, 5, 5]);
            for k in 1..5 {
                assert_eq!(
                    &got[k][..],
                    &stream[3 + 5 * (k - 1)..3 + 5 * k],
                    "piece size {size}"
                );
            }
        }
    }
}
