//! Target `checkpoint`: a valid checkpoint of a tiny stepped scene, edited by the fuzzer and
//! restored whole and in pieces (`Simulation::restore_checkpoint`, `restore_checkpoint_from`,
//! the format of `sph_kernel::checkpoint`).
//!
//! The scene is the `step` target's (`step::Input`, without its invalid change, 1 to
//! [`MAX_STEPS`] steps). The edits know the format: bytes anywhere, header words, the time,
//! a record's reals or particle number, records swapped or copied, and the length changed.

use crate::ensure;
use crate::num::{range, small_ulps};
use crate::step::{self, check_fluid, first_diff, snapshot, Heap};
use arbitrary::Arbitrary;
use sph_kernel::checkpoint::{header_len, record_len, HEADER};
use sph_kernel::{CheckpointError, Error, Real, Scene, Sequential, Simulation};

/// Most steps before the checkpoint is written.
pub const MAX_STEPS: u8 = 6;
/// Most edits applied to one checkpoint.
pub const MAX_EDITS: usize = 16;

/// The fuzzer's raw input.
#[derive(Arbitrary, Debug, Clone)]
pub struct Input {
    /// Edits of the checkpoint's bytes (at most [`MAX_EDITS`]), in order.
    pub edits: Vec<Edit>,
    /// Then a change of its length, made when the selector is below 64 (a quarter of the
    /// inputs: most edited checkpoints keep their length, and so can be accepted).
    pub resize: (u8, Resize),
    /// Piece sizes of the pieced restore's first pass (cycled; 0 = an empty piece, 255 = the
    /// rest).
    pub pieces: Vec<u8>,
    /// Piece sizes of its second pass (`None`: as the first).
    pub pieces2: Option<Vec<u8>>,
    /// The scene (its `invalid` change is ignored; `steps` is taken modulo [`MAX_STEPS`]).
    /// Last, so that the edits come first out of the fuzzer's bytes.
    pub scene: step::Input,
}

/// One edit of the checkpoint. Record numbers are taken modulo the particle count.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Edit {
    /// XOR one byte (offset modulo the length).
    Xor {
        /// Offset.
        at: u32,
        /// Mask.
        mask: u8,
    },
    /// A header word: 0 magic, 1 version, 2 real size (u32); 3 particle count, 4 step, 5 next
    /// gauge sample, 6 wall reflections (u64).
    Header {
        /// Which word (modulo 7).
        field: u8,
        /// Its new value.
        word: Word,
    },
    /// The time.
    Time(Value),
    /// One real of a record: 0..5 `x, y, vx, vy, rho`, 5..8 Verlet's previous `vx, vy, rho`.
    Real {
        /// Record.
        record: u16,
        /// Field (modulo 8).
        field: u8,
        /// Its new value.
        value: Value,
    },
    /// A record's particle number.
    Id {
        /// Record.
        record: u16,
        /// How it changes (see `new_id`).
        kind: u8,
        /// A value for it.
        bits: u32,
    },
    /// Two whole records swapped (still a permutation, in another storage order).
    Swap(u16, u16),
    /// Two records' particle numbers swapped (another permutation, positions kept).
    SwapIds(u16, u16),
    /// A whole record copied over another (a repeated particle number unless the same).
    Copy {
        /// Source record.
        from: u16,
        /// Destination record.
        to: u16,
    },
}

/// A new value of an integer header word.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Word {
    /// Which kind of value (see `new_word`).
    pub kind: u8,
    /// A value for it.
    pub bits: u64,
}

/// A new value of a real.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Value {
    /// Which kind of value (see `new_real`).
    pub kind: u8,
    /// A value for it.
    pub bits: u64,
}

/// A change of the checkpoint's length, after the edits.
#[derive(Arbitrary, Debug, Clone, Copy, Default)]
pub enum Resize {
    /// As written.
    #[default]
    Keep,
    /// `1 + k` bytes cut off the end (all of them if that many).
    Cut(u16),
    /// Only the header (with the time) kept.
    HeaderOnly,
    /// `1 + len % 4096` bytes of `fill` appended.
    Extend {
        /// Bytes added, less one.
        len: u16,
        /// Their value.
        fill: u8,
    },
    /// A copy of the first record appended (a record too many).
    ExtraRecord,
    /// The last record removed (a record too few).
    DropRecord,
}

/// A decoded case.
#[derive(Debug, Clone)]
pub struct Case {
    /// The scene and its number of steps.
    pub scene: step::Case,
    /// The edits.
    pub edits: Vec<Edit>,
    /// The length change.
    pub resize: Resize,
    /// First-pass piece sizes.
    pub pieces: Vec<u8>,
    /// Second-pass piece sizes.
    pub pieces2: Vec<u8>,
}

impl Input {
    /// A valid scene (`step`'s decoder without its invalid change), 1 to [`MAX_STEPS`]
    /// steps, at most [`MAX_EDITS`] edits.
    pub fn decode(&self) -> Case {
        let raw = step::Input {
            invalid: None,
            ..self.scene.clone()
        };
        let mut scene = raw.decode();
        scene.steps = 1 + (self.scene.steps % MAX_STEPS) as u32;
        Case {
            scene,
            edits: self.edits.iter().take(MAX_EDITS).copied().collect(),
            resize: if self.resize.0 < 64 {
                self.resize.1
            } else {
                Resize::Keep
            },
            pieces: self.pieces.clone(),
            pieces2: self.pieces2.clone().unwrap_or_else(|| self.pieces.clone()),
        }
    }
}

/// What happened (for reproductions).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The scene was refused (nothing checked).
    pub rejected_scene: bool,
    /// Whether the edited checkpoint differed from the written one.
    pub edited: bool,
    /// The restore of the edited checkpoint.
    pub restore: Option<Result<(), Error>>,
    /// The step after an accepted restore (its error, `None` if it succeeded or did not run).
    pub step_error: Option<Error>,
}

/// The byte offsets of the header words (u32: magic, version, real size; then u64s).
const WORDS: [(usize, usize); 7] = [(0, 4), (4, 4), (8, 4), (12, 8), (20, 8), (28, 8), (36, 8)];

fn read_uint(b: &[u8], at: usize, len: usize) -> u64 {
    let mut a = [0u8; 8];
    a[..len].copy_from_slice(&b[at..at + len]);
    u64::from_le_bytes(a)
}

fn write_uint(b: &mut [u8], at: usize, len: usize, v: u64) {
    b[at..at + len].copy_from_slice(&v.to_le_bytes()[..len]);
}

fn new_word(w: Word, old: u64, n: usize) -> u64 {
    match w.kind % 14 {
        0 => 0,
        1 => 1,
        2 => u64::MAX,
        3 => u64::MAX - 1,
        4 => old.wrapping_add(1),
        5 => old.wrapping_sub(1),
        6 => n as u64,
        7 => 1 << 32,
        8 => 1 << 63,
        // The first integer an f64 cannot hold (`next_sample as f64`).
        9 => (1 << 53) | 1,
        10 => old ^ (1 << (w.bits % 64)),
        11 => u32::MAX as u64,
        12 => old.wrapping_add(w.bits % 1024),
        _ => w.bits,
    }
}

/// The bytes of a new real (of `R::BYTES` bytes) in place of `old`.
fn new_real<R: Real>(v: Value, old: &[u8]) -> [u8; 8] {
    let nb = R::BYTES;
    let x = R::read_le_bytes(old).to_f64();
    let mut out = [0u8; 8];
    let real = match v.kind % 18 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 0.0,
        4 => -0.0,
        5 => 1e300,
        6 => -1e300,
        7 => 5e-324,
        8 => 1e9,
        9 => -1.0,
        10 => 1e-30,
        11 => x * range(v.bits as u32, -2.0, 2.0),
        12 => x + range(v.bits as u32, -1.0, 1.0),
        // A few units in the last place of the stored type, or raw bits.
        13 | 14 => {
            let raw = if v.kind % 18 == 13 {
                read_uint(old, 0, nb).wrapping_add(small_ulps(v.bits as u8) as i64 as u64)
            } else {
                v.bits
            };
            out[..nb].copy_from_slice(&raw.to_le_bytes()[..nb]);
            return out;
        }
        15 => f64::MAX,
        16 => x * 1e6,
        _ => 1e20,
    };
    R::from_f64(real).write_le_bytes(&mut out);
    out
}

fn new_id(kind: u8, bits: u32, old: u32, ids: &[u32]) -> u32 {
    let n = ids.len() as u32;
    match kind % 8 {
        0 => n,
        1 => n.wrapping_sub(1),
        2 => u32::MAX,
        // Another record's number (a repeat unless it is this record's).
        3 => ids[(bits % n.max(1)) as usize % ids.len()],
        4 => old ^ 1,
        5 => 0,
        6 => bits,
        _ => old ^ (1 << (bits % 32)),
    }
}

/// The checkpoint `ckpt` (of `n` records, real type `R`) with the edits and the length change.
pub fn mutate<R: Real>(ckpt: &[u8], n: usize, edits: &[Edit], resize: Resize) -> Vec<u8> {
    let (hl, rl, nb) = (header_len::<R>(), record_len::<R>(), R::BYTES);
    let mut b = ckpt.to_vec();
    let rec = |r: u16| hl + (r as usize % n.max(1)) * rl;
    for &e in edits {
        match e {
            Edit::Xor { at, mask } if !b.is_empty() => {
                let len = b.len();
                b[at as usize % len] ^= mask;
            }
            Edit::Xor { .. } => {}
            Edit::Header { field, word } => {
                let (at, len) = WORDS[field as usize % WORDS.len()];
                let v = new_word(word, read_uint(&b, at, len), n);
                write_uint(&mut b, at, len, v);
            }
            Edit::Time(v) => {
                let new = new_real::<R>(v, &b[HEADER..HEADER + nb]);
                b[HEADER..HEADER + nb].copy_from_slice(&new[..nb]);
            }
            _ if n == 0 => {}
            Edit::Real {
                record,
                field,
                value,
            } => {
                let at = rec(record) + 4 + (field as usize % 8) * nb;
                let new = new_real::<R>(value, &b[at..at + nb]);
                b[at..at + nb].copy_from_slice(&new[..nb]);
            }
            Edit::Id { record, kind, bits } => {
                let ids: Vec<u32> = (0..n)
                    .map(|i| read_uint(&b, hl + i * rl, 4) as u32)
                    .collect();
                let at = rec(record);
                let v = new_id(kind, bits, read_uint(&b, at, 4) as u32, &ids);
                write_uint(&mut b, at, 4, v as u64);
            }
            Edit::Swap(x, y) => {
                let (p, q) = (rec(x), rec(y));
                let tmp = b[p..p + rl].to_vec();
                b.copy_within(q..q + rl, p);
                b[q..q + rl].copy_from_slice(&tmp);
            }
            Edit::SwapIds(x, y) => {
                let (p, q) = (rec(x), rec(y));
                let (u, v) = (read_uint(&b, p, 4), read_uint(&b, q, 4));
                write_uint(&mut b, p, 4, v);
                write_uint(&mut b, q, 4, u);
            }
            Edit::Copy { from, to } => {
                let (p, q) = (rec(from), rec(to));
                b.copy_within(p..p + rl, q);
            }
        }
    }
    match resize {
        Resize::Keep => {}
        Resize::Cut(k) => b.truncate(b.len().saturating_sub(1 + k as usize)),
        Resize::HeaderOnly => b.truncate(hl),
        Resize::Extend { len, fill } => b.resize(b.len() + 1 + len as usize % 4096, fill),
        Resize::ExtraRecord if n > 0 => b.extend_from_slice(&ckpt[hl..hl + rl]),
        Resize::DropRecord if n > 0 => b.truncate(b.len() - rl),
        Resize::ExtraRecord | Resize::DropRecord => {}
    }
    b
}

/// Feeds `bytes` to `sink` cut into pieces of the sizes `sizes` (cycled; 0 = an empty piece,
/// 255 = all the rest); whatever a cycle of only empty pieces leaves is fed whole.
pub fn feed(bytes: &[u8], sizes: &[u8], sink: &mut dyn FnMut(&[u8])) {
    let mut rest = bytes;
    let mut empty_run = 0;
    for &s in sizes.iter().cycle() {
        if rest.is_empty() || empty_run > sizes.len() {
            break;
        }
        let k = if s == u8::MAX { rest.len() } else { s as usize }.min(rest.len());
        empty_run = if k == 0 { empty_run + 1 } else { 0 };
        let (piece, tail) = rest.split_at(k);
        sink(piece);
        rest = tail;
    }
    if !rest.is_empty() || sizes.is_empty() {
        sink(rest);
    }
}

/// `restore_checkpoint_from` with a source that feeds `passes[0]` (bytes, piece sizes) on its
/// first call and `passes[1]` on later ones; also returns how often it was called.
pub fn restore_from<R: Real>(
    sim: &mut Simulation<'_, R>,
    passes: [(&[u8], &[u8]); 2],
) -> (Result<(), Error>, usize) {
    let mut calls = 0;
    let r = sim.restore_checkpoint_from(|sink| {
        let (bytes, sizes) = passes[calls.min(1)];
        calls += 1;
        feed(bytes, sizes, sink);
    });
    (r, calls)
}

/// The `visit_state` bytes of the state the checkpoint `b` (of `n` records) holds: step, time,
/// count, then per record the particle number and `x, y, vx, vy, rho`.
pub fn expected_state<R: Real>(b: &[u8], n: usize) -> Vec<u8> {
    let (hl, rl, nb) = (header_len::<R>(), record_len::<R>(), R::BYTES);
    let mut v = Vec::with_capacity(16 + nb + n * (4 + 5 * nb));
    v.extend_from_slice(&b[20..28]);
    v.extend_from_slice(&b[HEADER..HEADER + nb]);
    v.extend_from_slice(&(n as u64).to_le_bytes());
    for i in 0..n {
        let at = hl + i * rl;
        v.extend_from_slice(&b[at..at + 4 + 5 * nb]);
    }
    v
}

/// The checkpoint a simulation restored from `b` writes back: `b` itself, except that the
/// previous-step reals are zeros unless the integrator is Verlet, and Verlet's previous
/// density is the density when the next step filters (see `write_checkpoint`).
pub fn expected_rewrite<R: Real>(b: &[u8], n: usize, sim: &Simulation<'_, R>) -> Vec<u8> {
    let (hl, rl, nb) = (header_len::<R>(), record_len::<R>(), R::BYTES);
    let scene = sim.scene();
    let verlet = scene.integrator.is_verlet();
    let step = read_uint(b, 20, 8);
    let filters =
        matches!(scene.shepard_period, Some(p) if step > 0 && step.is_multiple_of(p as u64));
    let mut v = b.to_vec();
    for i in 0..n {
        let at = hl + i * rl + 4;
        if !verlet {
            v[at + 5 * nb..at + 8 * nb].fill(0);
        } else if filters {
            v.copy_within(at + 4 * nb..at + 5 * nb, at + 7 * nb);
        }
    }
    v
}

/// The `visit_state` bytes as (step and time, the particles' records sorted by particle
/// number): the state whatever its storage order.
fn by_particle<R: Real>(state: &[u8]) -> (&[u8], Vec<&[u8]>) {
    let nb = R::BYTES;
    let (head, recs) = state.split_at(8 + nb + 8);
    let mut r: Vec<&[u8]> = recs.chunks(4 + 5 * nb).collect();
    r.sort_by_key(|c| read_uint(c, 0, 4));
    (head, r)
}

/// Every invariant of one case (see the README).
pub fn check_case(c: &Case) -> Result<Outcome, String> {
    if c.scene.f32 {
        run::<f32>(c)
    } else {
        run::<f64>(c)
    }
}

fn run<R: Real>(c: &Case) -> Result<Outcome, String> {
    let cfg = c.scene.config();
    let Ok(scene) = Scene::<R>::new(&cfg) else {
        return Ok(Outcome {
            rejected_scene: true,
            edited: false,
            restore: None,
            step_error: None,
        });
    };
    let mut heap_a = Heap::for_scene(&scene);
    let mut heap_b = Heap::for_scene(&scene);
    let mut a = heap_a.simulation(scene.clone())?;
    // A failed step leaves the state as it was (the `step` target checks that): stop there.
    for _ in 0..c.scene.steps {
        if a.step(&Sequential).is_err() {
            break;
        }
    }
    let original = snapshot(&a);
    let (state0, ckpt) = (&original.0, &original.1);
    let n = a.n_fluid();
    ensure!(
        ckpt.len() == a.checkpoint_len(),
        "write_checkpoint wrote {} bytes, checkpoint_len says {}",
        ckpt.len(),
        a.checkpoint_len()
    );
    let mut b = heap_b.simulation(scene)?;
    let (p1, p2) = (&c.pieces[..], &c.pieces2[..]);

    // 5. The written checkpoint: accepted whole and in pieces, on a fresh simulation and on
    // one that already holds it, and it gives back the state and the checkpoint bytes.
    let back = |b: &mut Simulation<'_, R>, how: &str| -> Result<(), String> {
        let (r, calls) = if how == "whole" {
            (b.restore_checkpoint(ckpt), 2)
        } else {
            restore_from(b, [(ckpt, p1), (ckpt, p2)])
        };
        ensure!(
            r.is_ok(),
            "the written checkpoint ({n} particles, {} bytes) is rejected {how}: {r:?}",
            ckpt.len()
        );
        ensure!(
            calls == 2,
            "an accepted restore called its source {calls} times"
        );
        let now = snapshot(b);
        ensure!(
            now.0 == *state0,
            "restoring the written checkpoint {how} gives another state{}",
            first_diff(state0, &now.0)
        );
        ensure!(
            now.1 == *ckpt,
            "restoring the written checkpoint {how} writes another checkpoint{}",
            first_diff(ckpt, &now.1)
        );
        Ok(())
    };
    back(&mut b, "in pieces")?;
    back(&mut b, "whole")?;

    let bad = mutate::<R>(ckpt, n, &c.edits, c.resize);
    let edited = bad != *ckpt;

    // 1-3. The edited bytes whole: no panic; Err leaves the state (and everything the
    // checkpoint holds) as it was, and comes from the first pass.
    let whole = b.restore_checkpoint(&bad);
    let after = snapshot(&b);
    match whole {
        Ok(()) => {}
        Err(Error::Checkpoint(CheckpointError::Changed)) => {
            return Err("restore_checkpoint(bytes) failed with Changed (one slice)".into())
        }
        Err(Error::Checkpoint(_)) => {
            ensure!(
                after == original,
                "rejected restore ({whole:?}) changed the {}{}",
                if after.0 != *state0 {
                    "state"
                } else {
                    "checkpoint bytes"
                },
                if after.0 != *state0 {
                    first_diff(state0, &after.0)
                } else {
                    first_diff(ckpt, &after.1)
                }
            );
        }
        Err(e) => return Err(format!("restore failed with a non-checkpoint error {e:?}")),
    }
    // 2. The same bytes in the fuzzer's pieces (both passes alike, cut differently), from the
    // original state again: the same result and state.
    back(&mut b, "whole (after the edited one)")?;
    let (pieced, calls) = restore_from(&mut b, [(&bad, p1), (&bad, p2)]);
    ensure!(
        pieced == whole,
        "whole restore gives {whole:?}, in pieces {pieced:?}"
    );
    ensure!(
        calls == if whole.is_ok() { 2 } else { 1 },
        "restore ({pieced:?}) called its source {calls} times (a rejection is the first pass's)"
    );
    let after_pieces = snapshot(&b);
    ensure!(
        after_pieces == after,
        "whole and pieced restores ({whole:?}) leave different {}{}",
        if after_pieces.0 != after.0 {
            "states"
        } else {
            "checkpoints"
        },
        if after_pieces.0 != after.0 {
            first_diff(&after.0, &after_pieces.0)
        } else {
            first_diff(&after.1, &after_pieces.1)
        }
    );

    // 4. Accepted: exactly the bytes' state, a permutation of particle numbers, and a step
    // that does not panic (Ok: a valid state; Err: the particles unchanged).
    let mut step_error = None;
    if whole.is_ok() {
        ensure!(
            bad.len() == ckpt.len(),
            "a checkpoint of {} bytes accepted for {n} particles ({} expected)",
            bad.len(),
            ckpt.len()
        );
        let mut ids: Vec<u32> = b.fluid().id.to_vec();
        ids.sort_unstable();
        ensure!(
            ids.iter().enumerate().all(|(i, &id)| id as usize == i),
            "accepted restore: particle numbers are not a permutation of 0..{n}"
        );
        let want = expected_state::<R>(&bad, n);
        ensure!(
            after.0 == want,
            "accepted restore: the state is not the checkpoint's{}",
            first_diff(&want, &after.0)
        );
        let want = expected_rewrite::<R>(&bad, n, &b);
        ensure!(
            after.1 == want,
            "accepted restore: write_checkpoint does not give the restored bytes back{}",
            first_diff(&want, &after.1)
        );
        let (t0, s0) = (b.time(), b.steps());
        match b.step(&Sequential) {
            Ok(info) => {
                ensure!(
                    info.dt.is_finite() && info.dt > R::ZERO,
                    "step after an accepted restore: dt {:?}",
                    info.dt
                );
                // (A restored time may be NaN: then NaN after the step.)
                let t1 = t0 + info.dt;
                ensure!(
                    b.steps() == s0.saturating_add(1)
                        && (b.time() == t1 || (t1.to_f64().is_nan() && b.time().to_f64().is_nan())),
                    "step after an accepted restore: counters not advanced by dt ({s0} -> {}, t {t0:?} -> {:?}, dt {:?})",
                    b.steps(),
                    b.time(),
                    info.dt
                );
                check_fluid(&b, true).map_err(|m| format!("after an accepted restore: {m}"))?;
            }
            Err(e) => {
                ensure!(
                    matches!(
                        e,
                        Error::Numerical { .. } | Error::LeftDomain { .. } | Error::Capacity { .. }
                    ),
                    "step after an accepted restore: unexpected error {e:?}"
                );
                let now = snapshot(&b);
                ensure!(
                    by_particle::<R>(&now.0) == by_particle::<R>(&after.0),
                    "step after an accepted restore failed ({e}) but changed the particles"
                );
                step_error = Some(e);
            }
        }
    }

    // A source whose second pass differs from its first: pass one the written checkpoint,
    // pass two the edited bytes, then the other way round. Never Ok (barring a collision of
    // the pass digests, when the second pass's bytes must be valid themselves); a rejection
    // on the first pass as above; and restoring again always recovers.
    if edited {
        back(&mut b, "whole (before a changing source)")?;
        let (r, calls) = restore_from(&mut b, [(ckpt, p1), (&bad, p2)]);
        ensure!(calls == 2, "changing source called {calls} times ({r:?})");
        ensure!(
            r.is_err() || (whole.is_ok() && snapshot(&b) == after),
            "a source that changed to other bytes on the second pass was accepted (edited bytes: {whole:?})"
        );
        back(&mut b, "whole (after a changing source)")?;
        let (r, calls) = restore_from(&mut b, [(&bad, p1), (ckpt, p2)]);
        if whole.is_err() {
            ensure!(
                r == whole && calls == 1,
                "edited bytes then the checkpoint: {r:?} after {calls} calls, the edited bytes alone give {whole:?}"
            );
            ensure!(
                snapshot(&b) == original,
                "a restore rejected on its first pass changed the state"
            );
        } else {
            ensure!(
                calls == 2
                    && (r == Err(Error::Checkpoint(CheckpointError::Changed))
                        || (r.is_ok() && snapshot(&b).0 == *state0)),
                "edited (valid) bytes, then the checkpoint on the second pass: {r:?} after {calls} calls, not Changed"
            );
        }
        back(&mut b, "whole (after a changing source)")?;
    } else {
        back(&mut b, "whole")?;
    }

    // The restored run continues bit for bit like the one that wrote the checkpoint.
    for k in 0..2 {
        let (ra, rb) = (a.step(&Sequential), b.step(&Sequential));
        let (da, db) = (format!("{ra:?}"), format!("{rb:?}"));
        ensure!(
            da == db,
            "step {k} after the checkpoint: the writer gives {da}, the restored run {db}"
        );
        let (sa, sb) = (snapshot(&a), snapshot(&b));
        ensure!(
            sa == sb,
            "step {k} after the checkpoint: the restored run differs{}",
            first_diff(&sa.0, &sb.0)
        );
        if ra.is_err() {
            break;
        }
    }
    Ok(Outcome {
        rejected_scene: false,
        edited,
        restore: Some(whole),
        step_error,
    })
}
