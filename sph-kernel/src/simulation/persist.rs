//! The state as bytes: its hash, and checkpoints written and restored.

use super::Simulation;
use crate::checkpoint;
use crate::checksum::Fnv1a;
use crate::error::{CheckpointError, Error};
use crate::real::Real;

impl<'a, R: Real> Simulation<'a, R> {
    /// Feeds the state's byte stream (see [`crate::checksum`]) to `sink`: step, time,
    /// particle count, then per slot in storage order the particle's number and
    /// `x, y, vx, vy, rho` (the storage order is part of the state: it fixes the order of the
    /// next step's sums).
    pub fn visit_state(&self, mut sink: impl FnMut(&[u8])) {
        let mut b = [0u8; checkpoint::MAX_REAL_BYTES];
        sink(&self.step.to_le_bytes());
        self.t.write_le_bytes(&mut b);
        sink(&b[..R::BYTES]);
        sink(&(self.n as u64).to_le_bytes());
        let f = self.fluid();
        for i in 0..self.n {
            sink(&f.id[i].to_le_bytes());
            for v in [f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i]] {
                v.write_le_bytes(&mut b);
                sink(&b[..R::BYTES]);
            }
        }
    }

    /// FNV-1a digest of the state's byte stream.
    pub fn state_hash_fnv(&self) -> u64 {
        let mut h = Fnv1a::default();
        self.visit_state(|b| h.write(b));
        h.0
    }

    /// Length in bytes of [`Simulation::write_checkpoint`]'s output.
    pub fn checkpoint_len(&self) -> usize {
        checkpoint::header_len::<R>() + checkpoint::record_len::<R>() * self.n
    }

    /// Writes everything the next steps depend on, in the format of [`crate::checkpoint`]: a
    /// header, then per slot in storage order the particle number and `x, y, vx, vy, rho` and
    /// the previous step's `vx, vy, rho` (Verlet; zeros for the other integrators). Before a
    /// filtered step, which is an Euler step, Verlet's previous density is dead and written as
    /// the density (see [`crate::particles`]). Everything else is rebuilt at the start of a
    /// step, so a run restored from a checkpoint continues bit for bit.
    pub fn write_checkpoint(&self, mut sink: impl FnMut(&[u8])) {
        sink(checkpoint::MAGIC);
        sink(&checkpoint::VERSION.to_le_bytes());
        sink(&(R::BYTES as u32).to_le_bytes());
        for v in [self.n as u64, self.step, self.next_sample, self.reflections] {
            sink(&v.to_le_bytes());
        }
        let mut b = [0u8; checkpoint::MAX_REAL_BYTES];
        let mut put = |v: R, sink: &mut dyn FnMut(&[u8])| {
            v.write_le_bytes(&mut b);
            sink(&b[..R::BYTES]);
        };
        put(self.t, &mut sink);
        let (f, sv) = (&self.buf.fluid, &self.buf.saved);
        // Only Verlet's previous step lives across steps (the symplectic copy is scratch).
        let verlet = self.scene.integrator.is_verlet();
        let kept = |a: &[R], i: usize| match a.get(i) {
            Some(&v) if verlet => v,
            _ => R::ZERO,
        };
        // Before a filtered step (an Euler step) the previous density is dead, and a failed
        // filtered step leaves the unfiltered density there: written as the density, so the
        // bytes are the same either way.
        let dead_rho = verlet && self.filters_next();
        let kept_rho = |i: usize| if dead_rho { f.rho[i] } else { kept(sv.rho, i) };
        for i in 0..self.n {
            sink(&self.buf.id[i].to_le_bytes());
            for v in [
                f.x[i],
                f.y[i],
                f.vx[i],
                f.vy[i],
                f.rho[i],
                kept(sv.vx, i),
                kept(sv.vy, i),
                kept_rho(i),
            ] {
                put(v, &mut sink);
            }
        }
    }

    /// Restores a checkpoint written by [`Simulation::write_checkpoint`] for the same scene.
    /// Nothing is changed unless the whole checkpoint is accepted (the particle numbers must
    /// be a permutation of `0..n`).
    pub fn restore_checkpoint(&mut self, bytes: &[u8]) -> Result<(), Error> {
        self.restore_checkpoint_from(|sink| sink(bytes))
    }

    /// [`Simulation::restore_checkpoint`] from a checkpoint that arrives in pieces, so that
    /// nobody holds it whole (17 MB at 250,000 particles). `source(sink)` feeds the
    /// checkpoint's bytes to `sink` in order, in pieces of any size; it is called twice and
    /// must give the same bytes both times (the host reads one open file twice). The first
    /// pass checks everything and changes nothing if the checkpoint is rejected; the second
    /// fills the state. Should the second pass see other bytes than the first (a source that
    /// changed in between), the result is an error ([`CheckpointError::Changed`] if the new
    /// bytes are a valid checkpoint themselves) and the state is unspecified: restore again
    /// before stepping.
    pub fn restore_checkpoint_from(
        &mut self,
        mut source: impl FnMut(&mut dyn FnMut(&[u8])),
    ) -> Result<(), Error> {
        let (n, len) = (self.n, self.checkpoint_len());
        let verlet = self.scene.integrator.is_verlet();
        let mut checked = None;
        for fill in [false, true] {
            let mut items = checkpoint::Items::new(
                checkpoint::header_len::<R>(),
                checkpoint::record_len::<R>(),
            );
            let (mut hash, mut bytes) = (Fnv1a::default(), 0usize);
            let (mut failed, mut head) = (None, None);
            let b = &mut self.buf;
            let seen = &mut b.perm[..n];
            seen.fill(0);
            source(&mut |piece: &[u8]| {
                // Bytes past this scene's length are counted, not read.
                let inside = piece.get(..len.saturating_sub(bytes)).unwrap_or(piece);
                bytes = bytes.saturating_add(piece.len());
                hash.write(piece);
                if failed.is_some() {
                    return;
                }
                items.feed(inside, |k, item| {
                    if failed.is_some() {
                        return;
                    }
                    let Some(i) = k.checked_sub(1) else {
                        match checkpoint::Head::<R>::parse(item, n) {
                            Ok(h) => head = Some(h),
                            Err(e) => failed = Some(e),
                        }
                        return;
                    };
                    // The particle numbers must be a permutation (the sort index as scratch).
                    let id = checkpoint::u32_le(item, 0);
                    match seen.get_mut(id as usize) {
                        Some(v) if *v == 0 => *v = 1,
                        _ => {
                            failed = Some(CheckpointError::Format);
                            return;
                        }
                    }
                    if fill && i < n {
                        let get = |f: usize| {
                            let o = 4 + f * R::BYTES;
                            R::read_le_bytes(&item[o..o + R::BYTES])
                        };
                        b.id[i] = id;
                        let f = &mut b.fluid;
                        (f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i]) =
                            (get(0), get(1), get(2), get(3), get(4));
                        if verlet {
                            let sv = &mut b.saved;
                            (sv.vx[i], sv.vy[i], sv.rho[i]) = (get(5), get(6), get(7));
                        }
                    }
                });
            });
            if let Some(e) = failed {
                return Err(Error::Checkpoint(e));
            }
            let Some(head) = head.filter(|_| bytes == len) else {
                return Err(Error::Checkpoint(CheckpointError::Length));
            };
            if fill && checked != Some(hash.0) {
                return Err(Error::Checkpoint(CheckpointError::Changed));
            }
            checked = Some(hash.0);
            if fill {
                self.step = head.step;
                self.next_sample = head.next_sample;
                self.reflections = head.reflections;
                self.t = head.t;
            }
        }
        let (eos, f) = (self.scene.eos, &mut self.buf.fluid);
        for i in 0..n {
            f.p[i] = eos.pressure(f.rho[i]);
        }
        self.sample = None;
        // Saved in cell order: the next step's sort (stable) keeps that order.
        self.sorted = false;
        Ok(())
    }
}
