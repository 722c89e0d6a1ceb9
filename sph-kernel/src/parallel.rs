//! The interface through which a host runs the per-particle phases on many cores.
//!
//! The kernel is sequential and `no_std`. Its per-particle phases (the Shepard filter, the
//! update, ...) write each particle's result to its own slot of one output slice and read only
//! shared, immutable data, so any split of the output into chunks gives the same bits: each
//! particle's sums are still computed by one thread in the fixed neighbour order. The pair
//! loop, which computes each fluid pair once for both particles, hands out disjoint pieces
//! fixed by the data instead ([`Executor::for_each_range`]: strips of cell rows), each run by
//! one thread in slot order. A host
//! implements [`Executor`] with a thread pool (the `sph` command uses rayon); [`Sequential`]
//! runs everything on the calling thread.

/// Number of sorted points per chunk handed to an executor (a data-derived partition).
pub const CHUNK: usize = 512;

/// The work on one chunk of two slices: `f(start, a_chunk, b_chunk)`.
pub type PairChunkFn<'f, A, B> = dyn Fn(usize, &mut [A], &mut [B]) + Sync + 'f;

/// Several output slices of one length, cut into chunks alike (a tuple of slices, or a
/// struct of them): what [`Executor::for_each_split`] hands out. An empty slice stands for
/// an array a scene does not use and stays empty in every chunk.
pub trait Chunks: Send + Sized {
    /// Elements (of the first slice).
    fn len(&self) -> usize;
    /// Whether there are no elements.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The first `mid` elements of every slice, and the rest.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<T: Send> Chunks for &mut [T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let mid = mid.min(<[T]>::len(self));
        self.split_at_mut(mid)
    }
}

impl<A: Chunks, B: Chunks> Chunks for (A, B) {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        ((a0, b0), (a1, b1))
    }
}

/// Runs `f(start, chunk)` over consecutive chunks of `data` (`start` = index of the chunk's
/// first element). Chunks may run in any order and concurrently.
pub trait Executor {
    /// Calls `f` for every chunk of [`CHUNK`] elements (the last may be shorter).
    fn for_each_chunk<T: Send>(&self, data: &mut [T], f: &(dyn Fn(usize, &mut [T]) + Sync));

    /// Calls `f(start, a_chunk, b_chunk)` over the chunks of two slices of one length, cut
    /// alike (for a phase with two outputs per particle). The default runs the chunks in order
    /// on the calling thread; a parallel host overrides it.
    fn for_each_chunk_pair<A: Send, B: Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: &PairChunkFn<'_, A, B>,
    ) {
        for (k, (ca, cb)) in a.chunks_mut(CHUNK).zip(b.chunks_mut(CHUNK)).enumerate() {
            f(k * CHUNK, ca, cb);
        }
    }

    /// `f(start, len)` for each [`CHUNK`]-sized chunk of `0..n`, combined by `combine`, which
    /// must be exact, associative and commutative (a maximum, a logical and), so that any
    /// schedule gives the same answer; `empty` is its identity. The default runs the chunks
    /// in order on the calling thread.
    fn reduce_chunks<T: Copy + Send + Sync>(
        &self,
        n: usize,
        f: &(dyn Fn(usize, usize) -> T + Sync),
        combine: &(dyn Fn(T, T) -> T + Sync),
        empty: T,
    ) -> T {
        (0..n).step_by(CHUNK).fold(empty, |acc, start| {
            combine(acc, f(start, CHUNK.min(n - start)))
        })
    }

    /// Calls `f(start, chunk)` over the [`CHUNK`]-sized chunks of several slices cut alike
    /// ([`Chunks`]). The default runs them in order on the calling thread.
    fn for_each_split<C: Chunks>(&self, data: C, f: &(dyn Fn(usize, C) + Sync)) {
        let mut rest = data;
        let mut start = 0;
        while !rest.is_empty() {
            let (head, tail) = rest.split_at(CHUNK);
            f(start, head);
            start += CHUNK;
            rest = tail;
        }
    }

    /// Calls `f(k, lo, piece)` for the pieces of `data` in `ranges` (a range `(lo, hi)` is
    /// `piece`, the elements `lo..hi`), which are disjoint: pieces may run in any order and
    /// concurrently (the pair loop's strips of cell rows, [`crate::forces::rates_on`]). The
    /// default runs them in order on the calling thread.
    fn for_each_range<C: Chunks>(
        &self,
        data: C,
        ranges: &Ranges<'_>,
        f: &(dyn Fn(usize, usize, C) + Sync),
    ) {
        ranges.cut(data, f);
    }
}

/// Where [`Executor::for_each_range`] cuts its data: `count` ranges, the `k`-th
/// `range(k) = (lo, hi)`, increasing and disjoint (`hi` of one at most `lo` of the next),
/// each within the data.
pub struct Ranges<'f> {
    /// Number of ranges.
    pub count: usize,
    /// The `k`-th range.
    pub range: &'f (dyn Fn(usize) -> (usize, usize) + Sync),
}

impl Ranges<'_> {
    /// Cuts `data` into the ranges, in order: `(k, lo, piece)` for each (the elements between
    /// ranges are left out; a range out of order or past the end gives an empty piece).
    pub fn cut<C: Chunks>(&self, data: C, mut each: impl FnMut(usize, usize, C)) {
        let mut rest = data;
        let mut at = 0;
        for k in 0..self.count {
            let (lo, hi) = (self.range)(k);
            let lo = lo.max(at);
            let hi = hi.max(lo);
            let (_, tail) = rest.split_at(lo - at);
            let (piece, tail) = tail.split_at(hi - lo);
            each(k, lo, piece);
            rest = tail;
            at = hi;
        }
    }
}

/// Everything on the calling thread, chunks in order.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sequential;

impl Executor for Sequential {
    fn for_each_chunk<T: Send>(&self, data: &mut [T], f: &(dyn Fn(usize, &mut [T]) + Sync)) {
        for (k, chunk) in data.chunks_mut(CHUNK).enumerate() {
            f(k * CHUNK, chunk);
        }
    }
}
