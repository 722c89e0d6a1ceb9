//! The parallel driver: the kernel's [`Executor`] over a rayon thread pool.
//!
//! Determinism: the kernel hands over an output slice whose elements are each computed by one
//! call in a fixed neighbour order; rayon only decides which thread computes which chunk.
//! Partitions are [`sph_kernel::CHUNK`]-sized, fixed by the data, so the result is the same
//! bits for any thread count (tested in `tests/`).

use rayon::prelude::*;
use sph_kernel::parallel::{Chunks, PairChunkFn, Ranges};
use sph_kernel::{Error, Executor, Real, Sequential, Simulation, StepInfo, CHUNK};

/// Runs chunks on the current rayon pool.
#[derive(Clone, Copy, Debug, Default)]
pub struct Rayon;

impl Executor for Rayon {
    fn for_each_chunk<T: Send>(&self, data: &mut [T], f: &(dyn Fn(usize, &mut [T]) + Sync)) {
        data.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(k, c)| f(k * CHUNK, c));
    }

    fn for_each_chunk_pair<A: Send, B: Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: &PairChunkFn<'_, A, B>,
    ) {
        a.par_chunks_mut(CHUNK)
            .zip(b.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(k, (ca, cb))| f(k * CHUNK, ca, cb));
    }

    fn reduce_chunks<T: Copy + Send + Sync>(
        &self,
        n: usize,
        f: &(dyn Fn(usize, usize) -> T + Sync),
        combine: &(dyn Fn(T, T) -> T + Sync),
        empty: T,
    ) -> T {
        // `combine` is exact and order independent (the kernel's contract), so rayon's
        // reduction tree changes no bit.
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|k| f(k * CHUNK, CHUNK.min(n - k * CHUNK)))
            .reduce(|| empty, combine)
    }

    fn for_each_split<C: Chunks>(&self, data: C, f: &(dyn Fn(usize, C) + Sync)) {
        // The same CHUNK-sized partition as the sequential default, handed to the pool.
        let mut pieces = Vec::with_capacity(data.len() / CHUNK + 1);
        let mut rest = data;
        let mut start = 0;
        while !rest.is_empty() {
            let (head, tail) = rest.split_at(CHUNK);
            pieces.push((start, head));
            start += CHUNK;
            rest = tail;
        }
        pieces.into_par_iter().for_each(|(start, c)| f(start, c));
    }

    fn for_each_range<C: Chunks>(
        &self,
        data: C,
        ranges: &Ranges<'_>,
        f: &(dyn Fn(usize, usize, C) + Sync),
    ) {
        // The kernel's cut (disjoint pieces fixed by the data), handed to the pool.
        let mut pieces = Vec::with_capacity(ranges.count);
        ranges.cut(data, |k, lo, piece| pieces.push((k, lo, piece)));
        pieces.into_par_iter().for_each(|(k, lo, c)| f(k, lo, c));
    }
}

/// Sequential, or a rayon pool of N threads.
pub enum Threads {
    /// The calling thread only.
    One,
    /// A pool.
    Pool(rayon::ThreadPool),
}

impl Threads {
    /// `n` threads (0 or 1 = sequential).
    pub fn new(n: usize) -> Result<Self, String> {
        if n <= 1 {
            return Ok(Threads::One);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Threads::Pool)
            .map_err(|e| format!("cannot start {n} threads: {e}"))
    }

    /// One kernel step.
    pub fn step<R: Real>(&self, sim: &mut Simulation<'_, R>) -> Result<StepInfo<R>, Error> {
        match self {
            Threads::One => sim.step(&Sequential),
            Threads::Pool(p) => p.install(|| sim.step(&Rayon)),
        }
    }
}
