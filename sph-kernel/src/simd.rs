//! Vector paths of the pair loop: the clusters' order of sums, the arithmetic on lanes, and
//! the instruction set chosen once per run.
//!
//! # The order of sums
//! The pair loop ([`crate::forces`]) takes the fluid by clusters of up to [`CLUSTER`] = 4
//! consecutive particles of one cell, each against its candidates one at a time: each member
//! sums its own terms in candidate order, and a candidate's shares from the members are
//! combined by one fixed tree, `(l0 + l1) + (l2 + l3)` ([`tree4`]). `CLUSTER` is a constant
//! of the code, not the CPU's vector width, so the order is a function of the data alone: a
//! cluster is one register of AVX2 f64 (AVX-512 runs the AVX2 lanes for it), the first four
//! lanes of an AVX2 f32 register, or four lanes of one on the scalar reference. A member that
//! is not a candidate's neighbour gets mass 0 in that lane, so its terms are +-0 and leave
//! every sum as the reference, which adds only the neighbours, has it.
//!
//! # Same bits on every path
//! Every path computes the same partial sums with the same `+ - * /` and square roots, lane
//! by lane: IEEE 754 makes each of them correctly rounded in scalar and vector instructions
//! alike, and Rust never fuses a multiply and an add. The pair terms are written once, over
//! the [`Lanes`] trait ([`crate::terms`]), so a path changes only how many lanes one
//! instruction covers:
//!
//! - [`VectorPath::Scalar`]: one lane at a time ([`One`]). The reference, the scalar twin of
//!   the others, and the only path of fixed point, of targets other than x86_64 with SSE2, and
//!   of Miri unless the build enables AVX2 (`-C target-feature=+avx2,+popcnt`).
//! - [`VectorPath::Avx2`]: four f64 lanes per register, two registers a block; eight f32 lanes,
//!   one register a block.
//! - [`VectorPath::Avx512`]: eight f64 lanes, one register a block; f32 as on AVX2 (a block
//!   of eight f32 is one AVX register).
//!
//! # Safety
//! This module holds the pair loop's audited `unsafe`, in `mod x86`. Its intrinsics need AVX2
//! or AVX-512F; their lane types have private fields, are named nowhere outside this module,
//! and are only made inside functions compiled with `#[target_feature]`, which are only called
//! with a [`Checked`] path, made only by [`VectorPath::check`] after the CPU itself said it has
//! every feature those functions enable or imply and the OS saves their registers
//! ([`CpuWords::allow`]), or when the build itself enables every one of them. Memory is
//! touched only through bounds-checked slices of exactly one register's length, or through one
//! bounds-checked `&mut Deriv` (a candidate's shares, `repr(C)`: its three fields at known
//! offsets).

use crate::arith::Arith;
use crate::particles::Deriv;
use core::ops::{Add, Div, Mul, Sub};

/// Lanes of the widest register (eight f64 of AVX-512, eight f32 of AVX2): the size of the
/// scratch arrays a register is stored to.
pub const BLOCK: usize = 8;

/// Members of a cluster: the pair loop takes up to this many consecutive fluid particles of one
/// cell together ([`crate::forces`]); a candidate's shares from them are combined by
/// [`tree4`]. A constant of the code, not the CPU's vector width.
pub const CLUSTER: usize = 4;

/// An instruction set for the pair loop (all give the same bits; see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VectorPath {
    /// One lane at a time: the reference.
    Scalar,
    /// AVX2, four f64 lanes a register (x86_64).
    Avx2,
    /// AVX-512F, eight f64 lanes a register (x86_64).
    Avx512,
}

impl VectorPath {
    /// Every path, from the reference to the widest.
    pub const ALL: [VectorPath; 3] = [VectorPath::Scalar, VectorPath::Avx2, VectorPath::Avx512];

    /// The name used on the command line and in outputs.
    pub const fn name(self) -> &'static str {
        match self {
            VectorPath::Scalar => "scalar",
            VectorPath::Avx2 => "avx2",
            VectorPath::Avx512 => "avx512",
        }
    }

    /// The path named `name` ([`VectorPath::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// This path, if the CPU running the code can execute it: every feature its functions
    /// enable or imply, and the OS saving its registers ([`CpuWords::allow`]), or a build for
    /// a CPU that has them.
    pub fn check(self) -> Option<Checked> {
        runs(self).then_some(Checked(self))
    }

    /// The widest path this CPU can execute (what a run uses unless told otherwise).
    pub fn best() -> Checked {
        [VectorPath::Avx512, VectorPath::Avx2]
            .into_iter()
            .find_map(VectorPath::check)
            .unwrap_or(Checked::SCALAR)
    }
}

/// A [`VectorPath`] that the CPU running the code has: made only by [`VectorPath::check`] or
/// [`VectorPath::best`], so holding one is the proof that its instructions can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Checked(VectorPath);

impl Checked {
    /// The reference path, available everywhere.
    pub const SCALAR: Checked = Checked(VectorPath::Scalar);

    /// The path.
    pub const fn path(self) -> VectorPath {
        self.0
    }

    /// The path the pair loop's clusters run on: AVX-512's is AVX2's (a cluster fills one
    /// register of four f64 lanes; the AVX-512 check covers every feature of AVX2).
    pub const fn for_clusters(self) -> Checked {
        match self.0 {
            VectorPath::Avx512 => Checked(VectorPath::Avx2),
            p => Checked(p),
        }
    }
}

/// The first [`CLUSTER`] lanes of `regs` (one register of four or more lanes, or four of one)
/// combined by the fixed tree `(l0 + l1) + (l2 + l3)`.
#[inline(always)]
pub fn tree4<L: Lanes>(regs: &[L]) -> L::R {
    let mut t = [L::R::ZERO; BLOCK];
    for (r, v) in regs.iter().enumerate().take(CLUSTER) {
        if (r + 1) * L::WIDTH <= BLOCK {
            v.store(&mut t[r * L::WIDTH..]);
        }
    }
    (t[0] + t[1]) + (t[2] + t[3])
}

/// The lanes below `k` of `w`, as bits.
#[inline(always)]
fn below(k: usize, w: usize) -> u32 {
    if k >= w {
        (1 << w) - 1
    } else {
        (1 << k) - 1
    }
}

/// `W` lanes of reals, element by element (`W` = [`Lanes::WIDTH`] divides [`BLOCK`]). The pair
/// terms are written once over this trait; each path implements it with its own registers.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// The element type.
    type R: Arith;
    /// The result of a comparison, lane by lane.
    type Mask: Copy;
    /// Lanes per value.
    const WIDTH: usize;
    /// Every lane `v`.
    fn splat(v: Self::R) -> Self;
    /// Correctly rounded square root of each lane.
    fn sqrt(self) -> Self;
    /// `self < o` in each lane (false for NaN).
    fn lt(self, o: Self) -> Self::Mask;
    /// The mask as bits (bit `l` for lane `l`).
    fn bits(m: Self::Mask) -> u32;
    /// The lanes below `n` (`n >= 1`).
    fn first(n: usize) -> Self::Mask;
    /// `if m { a } else { b }`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `s[at..at + WIDTH]`, each lane past the end of `s` +inf.
    fn load(s: &[Self::R], at: usize) -> Self;
    /// The lanes of `s` (`s.len() == WIDTH`; otherwise every lane +inf).
    fn load_exact(s: &[Self::R]) -> Self;
    /// Writes the lanes to `out[..WIDTH]`.
    fn store(self, out: &mut [Self::R]);
    /// Adds a candidate's shares from a cluster's members (the first [`CLUSTER`] lanes of the
    /// registers given) to its slot `o`: `o.drho += tree4(drho)`, `o.ax += tree4(ax)`,
    /// `o.ay += tree4(ay)` ([`tree4`]), one `+` per field. This default is the scalar twin of
    /// the register-wide versions.
    #[inline(always)]
    fn add_shares(o: &mut Deriv<Self::R>, (drho, ax, ay): (&[Self], &[Self], &[Self])) {
        o.drho += tree4(drho);
        o.ax += tree4(ax);
        o.ay += tree4(ay);
    }
}

/// One lane: the scalar reference ([`VectorPath::Scalar`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct One<R>(pub R);

macro_rules! one_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<R: Arith> $tr for One<R> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                One(self.0 $op o.0)
            }
        }
    };
}
one_op!(Add, add, +);
one_op!(Sub, sub, -);
one_op!(Mul, mul, *);
one_op!(Div, div, /);

impl<R: Arith> Lanes for One<R> {
    type R = R;
    type Mask = bool;
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(v: R) -> Self {
        One(v)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        One(self.0.sqrt())
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self.0 < o.0
    }
    #[inline(always)]
    fn bits(m: bool) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn first(n: usize) -> bool {
        n >= 1
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn load(s: &[R], at: usize) -> Self {
        One(s.get(at).copied().unwrap_or(R::from_f64(f64::INFINITY)))
    }
    #[inline(always)]
    fn load_exact(s: &[R]) -> Self {
        Self::load(s, 0)
    }
    #[inline(always)]
    fn store(self, out: &mut [R]) {
        out[0] = self.0;
    }
}

/// A computation compiled for each path's lane type ([`run_f64`], [`crate::real::Real::on_lanes`]). `go` and everything it calls in
/// the hot loop must be `#[inline(always)]`, so that it is compiled inside the path's
/// `#[target_feature]` function.
pub trait OnLanes<R: Arith> {
    /// What the computation returns.
    type Output;
    /// Runs it on lanes `L`.
    fn go<L: Lanes<R = R>>(self) -> Self::Output;
}

/// Runs `op` on `path`'s f64 lanes.
#[inline]
pub fn run_f64<Op: OnLanes<f64>>(path: Checked, op: Op) -> Op::Output {
    match path.0 {
        VectorPath::Scalar => op.go::<One<f64>>(),
        VectorPath::Avx2 => x86::avx2_f64(op),
        VectorPath::Avx512 => x86::avx512_f64(op),
    }
}

/// Runs `op` on `path`'s f32 lanes (eight f32 in one AVX register on both vector paths).
#[inline]
pub fn run_f32<Op: OnLanes<f32>>(path: Checked, op: Op) -> Op::Output {
    match path.0 {
        VectorPath::Scalar => op.go::<One<f32>>(),
        VectorPath::Avx2 | VectorPath::Avx512 => x86::avx2_f32(op),
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[allow(unsafe_code)]
mod x86 {
    //! The AVX2 and AVX-512F lanes. Every `unsafe` block here calls intrinsics of the feature
    //! its type is named after; values of these types exist only inside `on_avx2`/`on_avx512`
    //! (their fields are private and nothing outside this module names the types), which run
    //! only on a CPU that has the feature (see `avx2_f64`), so each instruction can execute.
    //! Memory operands are slices of exactly one register, bounds-checked when sliced.

    use super::{Deriv, Lanes, OnLanes, BLOCK};
    use core::arch::x86_64::*;
    use core::ops::{Add, Div, Mul, Sub};

    #[target_feature(enable = "avx2,popcnt")]
    fn on_avx2<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        op.go::<Avx2F64>()
    }

    #[target_feature(enable = "avx512f,popcnt")]
    fn on_avx512<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        op.go::<Avx512F64>()
    }

    #[target_feature(enable = "avx2,popcnt")]
    fn on_avx2_f32<Op: OnLanes<f32>>(op: Op) -> Op::Output {
        op.go::<Avx2F32>()
    }

    /// Runs `op` on AVX2 f32 lanes (also the f32 lanes of the AVX-512 path: eight f32 are one
    /// AVX register). Reached only through a checked AVX2 or AVX-512 path ([`super::run_f32`]).
    #[inline]
    pub fn avx2_f32<Op: OnLanes<f32>>(op: Op) -> Op::Output {
        // SAFETY: a checked AVX2 or AVX-512 path exists only after `VectorPath::check` found
        // every feature of the AVX2 path on this CPU (the AVX-512 path requires them too), so
        // every instruction in `on_avx2_f32` can execute.
        unsafe { on_avx2_f32(op) }
    }

    /// Runs `op` on AVX2 lanes. Reached only through a checked AVX2 path ([`super::run_f64`]).
    #[inline]
    pub fn avx2_f64<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        // SAFETY: a `Checked(VectorPath::Avx2)` exists only after `VectorPath::check` found
        // on this CPU every feature that `avx2,popcnt` enables or implies, and the OS saving
        // the YMM state (its field is private to the parent module and set only in
        // `VectorPath::check`; or the build itself targets such a CPU), so every instruction
        // in `on_avx2` can execute. The function has no other precondition.
        unsafe { on_avx2(op) }
    }

    /// Runs `op` on AVX-512F lanes. Reached only through a checked AVX-512 path.
    #[inline]
    pub fn avx512_f64<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        // SAFETY: as for `avx2_f64`, with the features of `avx512f,popcnt` (FMA and F16C
        // included) and the opmask and ZMM state.
        unsafe { on_avx512(op) }
    }

    /// Four f64 lanes in an AVX register (a block is two of them).
    #[derive(Clone, Copy)]
    struct Avx2F64(__m256d);

    /// Eight f64 lanes in an AVX-512 register.
    #[derive(Clone, Copy)]
    struct Avx512F64(__m512d);

    macro_rules! ops {
        ($t:ident, $add:ident, $sub:ident, $mul:ident, $div:ident) => {
            impl Add for $t {
                type Output = Self;
                #[inline(always)]
                fn add(self, o: Self) -> Self {
                    // SAFETY: see the module documentation (register operands only).
                    unsafe { $t($add(self.0, o.0)) }
                }
            }
            impl Sub for $t {
                type Output = Self;
                #[inline(always)]
                fn sub(self, o: Self) -> Self {
                    // SAFETY: see the module documentation (register operands only).
                    unsafe { $t($sub(self.0, o.0)) }
                }
            }
            impl Mul for $t {
                type Output = Self;
                #[inline(always)]
                fn mul(self, o: Self) -> Self {
                    // SAFETY: see the module documentation (register operands only).
                    unsafe { $t($mul(self.0, o.0)) }
                }
            }
            impl Div for $t {
                type Output = Self;
                #[inline(always)]
                fn div(self, o: Self) -> Self {
                    // SAFETY: see the module documentation (register operands only).
                    unsafe { $t($div(self.0, o.0)) }
                }
            }
        };
    }
    ops!(
        Avx2F64,
        _mm256_add_pd,
        _mm256_sub_pd,
        _mm256_mul_pd,
        _mm256_div_pd
    );
    ops!(
        Avx512F64,
        _mm512_add_pd,
        _mm512_sub_pd,
        _mm512_mul_pd,
        _mm512_div_pd
    );

    /// `s[at..at + W]`, each lane past the end of `s` +inf (never in range): lanes past a run
    /// are real points masked off by the caller, so only a source's last register is copied.
    #[inline(always)]
    fn window<T: Copy, const W: usize>(s: &[T], at: usize, inf: T) -> [T; W] {
        match s.get(at..at + W) {
            Some(s) => s.try_into().unwrap_or([inf; W]),
            None => {
                let mut p = [inf; W];
                for (l, p) in p.iter_mut().enumerate() {
                    if let Some(&v) = s.get(at + l) {
                        *p = v;
                    }
                }
                p
            }
        }
    }

    /// The methods of [`Lanes`] that are one intrinsic on a register of `$w` f64.
    macro_rules! register_ops {
        ($t:ident, $w:literal, $set1:ident, $sqrt:ident, $load:ident, $store:ident) => {
            #[inline(always)]
            fn splat(v: f64) -> Self {
                // SAFETY: see the module documentation (register operands only).
                unsafe { $t($set1(v)) }
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                // SAFETY: see the module documentation (register operands only).
                unsafe { $t($sqrt(self.0)) }
            }
            #[inline(always)]
            fn load(s: &[f64], at: usize) -> Self {
                let w = window::<f64, $w>(s, at, f64::INFINITY);
                // SAFETY: `w` is `$w` readable f64 (an unaligned load is allowed).
                unsafe { $t($load(w.as_ptr())) }
            }
            #[inline(always)]
            fn load_exact(s: &[f64]) -> Self {
                let w: &[f64; $w] = s.try_into().unwrap_or(&[f64::INFINITY; $w]);
                // SAFETY: `w` is `$w` readable f64 (an unaligned load is allowed).
                unsafe { $t($load(w.as_ptr())) }
            }
            #[inline(always)]
            fn store(self, out: &mut [f64]) {
                let o: &mut [f64; $w] = (&mut out[..$w]).try_into().expect("one register");
                // SAFETY: `o` is `$w` writable f64.
                unsafe { $store(o.as_mut_ptr(), self.0) }
            }
        };
    }

    /// The low and the high half of `v` added: `[v0 + v2, v1 + v3]`.
    #[inline(always)]
    fn halves(v: __m256d) -> __m128d {
        // SAFETY: called from the AVX2 and AVX-512 lanes only (register operands only).
        unsafe { _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v)) }
    }

    /// `o.drho += d`, `o.ax += a` and `o.ay += y` for `da = [d, a]` and the low lane `y` of
    /// `ys`: the scalar `+` of each field, two of them in one instruction.
    #[inline(always)]
    fn add_lane(o: &mut Deriv<f64>, da: __m128d, ys: __m128d) {
        let p: *mut f64 = (o as *mut Deriv<f64>).cast();
        // SAFETY: `Deriv` is `repr(C)` with three f64 fields, so `p` points to `drho`, `p + 1`
        // to `ax` and `p + 2` to `ay` of the one `Deriv` that `o` borrows exclusively (two
        // readable and writable f64 at `p`, one at `p + 2`; unaligned loads are allowed).
        unsafe {
            _mm_storeu_pd(p, _mm_add_pd(_mm_loadu_pd(p), da));
            let y = p.add(2);
            _mm_store_sd(y, _mm_add_sd(_mm_load_sd(y), ys));
        }
    }

    impl Lanes for Avx2F64 {
        type R = f64;
        type Mask = __m256d;
        const WIDTH: usize = 4;
        register_ops!(
            Avx2F64,
            4,
            _mm256_set1_pd,
            _mm256_sqrt_pd,
            _mm256_loadu_pd,
            _mm256_storeu_pd
        );
        #[inline(always)]
        fn add_shares(o: &mut Deriv<f64>, (d, a, y): (&[Self], &[Self], &[Self])) {
            let (Some(d), Some(a), Some(y)) = (d.first(), a.first(), y.first()) else {
                return;
            };
            // SAFETY: register operands only (AVX2, called from the AVX2 lanes); the slot is
            // written through `add_lane`.
            let (da, ys) = unsafe {
                // drho and ax: [d0 + d1, a0 + a1, d2 + d3, a2 + a3], then
                // [(d0 + d1) + (d2 + d3), (a0 + a1) + (a2 + a3)]; ay the same, beside itself.
                (
                    halves(_mm256_hadd_pd(d.0, a.0)),
                    halves(_mm256_hadd_pd(y.0, y.0)),
                )
            };
            add_lane(o, da, ys);
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __m256d {
            // SAFETY: see the module documentation (register operands only).
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn bits(m: __m256d) -> u32 {
            // SAFETY: see the module documentation (register operands only).
            unsafe { _mm256_movemask_pd(m) as u32 }
        }
        #[inline(always)]
        fn first(n: usize) -> __m256d {
            // SAFETY: see the module documentation (register operands only).
            unsafe {
                let lane = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
                _mm256_cmp_pd::<_CMP_LT_OQ>(lane, _mm256_set1_pd(n as f64))
            }
        }
        #[inline(always)]
        fn select(m: __m256d, a: Self, b: Self) -> Self {
            // SAFETY: see the module documentation (register operands only).
            unsafe { Avx2F64(_mm256_blendv_pd(b.0, a.0, m)) }
        }
    }

    impl Lanes for Avx512F64 {
        type R = f64;
        type Mask = __mmask8;
        const WIDTH: usize = 8;
        register_ops!(
            Avx512F64,
            8,
            _mm512_set1_pd,
            _mm512_sqrt_pd,
            _mm512_loadu_pd,
            _mm512_storeu_pd
        );
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask8 {
            // SAFETY: see the module documentation (register operands only).
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn bits(m: __mmask8) -> u32 {
            m as u32
        }
        #[inline(always)]
        fn first(n: usize) -> __mmask8 {
            super::below(n, BLOCK) as u8
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            // SAFETY: see the module documentation (register operands only).
            unsafe { Avx512F64(_mm512_mask_blend_pd(m, b.0, a.0)) }
        }
    }

    /// Eight f32 lanes in an AVX register (a block is one of them).
    #[derive(Clone, Copy)]
    struct Avx2F32(__m256);

    ops!(
        Avx2F32,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_div_ps
    );

    impl Lanes for Avx2F32 {
        type R = f32;
        type Mask = __m256;
        const WIDTH: usize = 8;
        #[inline(always)]
        fn splat(v: f32) -> Self {
            // SAFETY: see the module documentation (register operands only).
            unsafe { Avx2F32(_mm256_set1_ps(v)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: see the module documentation (register operands only).
            unsafe { Avx2F32(_mm256_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __m256 {
            // SAFETY: see the module documentation (register operands only).
            unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn bits(m: __m256) -> u32 {
            // SAFETY: see the module documentation (register operands only).
            unsafe { _mm256_movemask_ps(m) as u32 }
        }
        #[inline(always)]
        fn first(n: usize) -> __m256 {
            // SAFETY: see the module documentation (register operands only).
            unsafe {
                let lane = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
                _mm256_cmp_ps::<_CMP_LT_OQ>(lane, _mm256_set1_ps(n.min(8) as f32))
            }
        }
        #[inline(always)]
        fn select(m: __m256, a: Self, b: Self) -> Self {
            // SAFETY: see the module documentation (register operands only).
            unsafe { Avx2F32(_mm256_blendv_ps(b.0, a.0, m)) }
        }
        #[inline(always)]
        fn load(s: &[f32], at: usize) -> Self {
            let w = window::<f32, 8>(s, at, f32::INFINITY);
            // SAFETY: `w` is eight readable f32 (an unaligned load is allowed).
            unsafe { Avx2F32(_mm256_loadu_ps(w.as_ptr())) }
        }
        #[inline(always)]
        fn load_exact(s: &[f32]) -> Self {
            let w: &[f32; 8] = s.try_into().unwrap_or(&[f32::INFINITY; 8]);
            // SAFETY: `w` is eight readable f32 (an unaligned load is allowed).
            unsafe { Avx2F32(_mm256_loadu_ps(w.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, out: &mut [f32]) {
            let o: &mut [f32; 8] = (&mut out[..8]).try_into().expect("one register");
            // SAFETY: `o` is eight writable f32.
            unsafe { _mm256_storeu_ps(o.as_mut_ptr(), self.0) }
        }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
mod x86 {
    use super::{OnLanes, One};

    // Never reached: `VectorPath::check` refuses these paths off x86_64 and on x86_64 targets
    // without SSE (soft float); the reference lanes are the safe answer all the same.
    pub fn avx2_f64<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        op.go::<One<f64>>()
    }

    pub fn avx512_f64<Op: OnLanes<f64>>(op: Op) -> Op::Output {
        op.go::<One<f64>>()
    }

    pub fn avx2_f32<Op: OnLanes<f32>>(op: Op) -> Op::Output {
        op.go::<One<f32>>()
    }
}

/// Where a CPU feature's bit is: the register of a CPUID leaf.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CpuidWord {
    /// CPUID leaf 1, ECX.
    Leaf1Ecx,
    /// CPUID leaf 1, EDX.
    Leaf1Edx,
    /// CPUID leaf 7 subleaf 0, EBX (valid only when leaf 0 says leaf 7 exists).
    Leaf7Ebx,
}

/// A target feature as rustc names it (`rustc --print cfg -C target-feature=+NAME`), and the
/// CPUID bit that says the CPU has it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CpuFeature {
    /// rustc's name of the feature.
    pub name: &'static str,
    /// The CPUID register that holds its bit.
    pub word: CpuidWord,
    /// The bit.
    pub bit: u32,
}

const fn feature(name: &'static str, word: CpuidWord, bit: u32) -> CpuFeature {
    CpuFeature { name, word, bit }
}

/// Every feature the AVX2 path's functions enable (`avx2,popcnt`) or imply, as rustc 1.95
/// lists them (`tests/tests/suite/cpu_features.rs` compares the two).
const AVX2_FEATURES: [CpuFeature; 10] = [
    feature("fxsr", CpuidWord::Leaf1Edx, 24),
    feature("sse", CpuidWord::Leaf1Edx, 25),
    feature("sse2", CpuidWord::Leaf1Edx, 26),
    feature("sse3", CpuidWord::Leaf1Ecx, 0),
    feature("ssse3", CpuidWord::Leaf1Ecx, 9),
    feature("sse4.1", CpuidWord::Leaf1Ecx, 19),
    feature("sse4.2", CpuidWord::Leaf1Ecx, 20),
    feature("popcnt", CpuidWord::Leaf1Ecx, 23),
    feature("avx", CpuidWord::Leaf1Ecx, 28),
    feature("avx2", CpuidWord::Leaf7Ebx, 5),
];

/// The AVX-512 path's: its f64 functions enable `avx512f,popcnt`, which implies FMA and F16C
/// beside AVX2 and what AVX2 implies; its f32 functions are the AVX2 path's.
const AVX512_FEATURES: [CpuFeature; 13] = {
    let mut f = [feature("", CpuidWord::Leaf1Ecx, 0); 13];
    let mut k = 0;
    while k < AVX2_FEATURES.len() {
        f[k] = AVX2_FEATURES[k];
        k += 1;
    }
    f[10] = feature("fma", CpuidWord::Leaf1Ecx, 12);
    f[11] = feature("f16c", CpuidWord::Leaf1Ecx, 29);
    f[12] = feature("avx512f", CpuidWord::Leaf7Ebx, 16);
    f
};

/// CPUID.1:ECX bits 26 (XSAVE) and 27 (OSXSAVE: the OS enabled XSAVE and XGETBV).
const XSAVE_OSXSAVE: u32 = (1 << 26) | (1 << 27);

impl VectorPath {
    /// The `#[target_feature(enable = ...)]` strings of the functions this path runs (the
    /// f64 lanes' and the f32 lanes'); none for the reference.
    pub const fn enables(self) -> &'static [&'static str] {
        match self {
            VectorPath::Scalar => &[],
            VectorPath::Avx2 => &["avx2,popcnt"],
            VectorPath::Avx512 => &["avx512f,popcnt", "avx2,popcnt"],
        }
    }

    /// Every target feature those functions enable or imply: the CPU must have each of them
    /// ([`CpuWords::allow`] tests every bit).
    pub const fn requires(self) -> &'static [CpuFeature] {
        match self {
            VectorPath::Scalar => &[],
            VectorPath::Avx2 => &AVX2_FEATURES,
            VectorPath::Avx512 => &AVX512_FEATURES,
        }
    }

    /// The XCR0 bits the OS must have set, i.e. the register state it saves on a context
    /// switch: 1 SSE (XMM), 2 AVX (upper YMM), 5-7 AVX-512 (opmask, upper ZMM, ZMM16-31).
    pub const fn os_state(self) -> u64 {
        match self {
            VectorPath::Scalar => 0,
            VectorPath::Avx2 => 0b110,
            VectorPath::Avx512 => 0b1110_0110,
        }
    }
}

/// What the CPU and the OS say about themselves: the CPUID words and XCR0 that
/// [`VectorPath::check`] reads. A plain value, so the decision is a pure function of it
/// ([`CpuWords::allow`]) and can be tested for any CPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CpuWords {
    /// CPUID leaf 0, EAX: the largest standard leaf.
    pub max_leaf: u32,
    /// CPUID leaf 1, ECX.
    pub leaf1_ecx: u32,
    /// CPUID leaf 1, EDX.
    pub leaf1_edx: u32,
    /// CPUID leaf 7 subleaf 0, EBX (0 when `max_leaf < 7`).
    pub leaf7_ebx: u32,
    /// XCR0 (XGETBV 0): the register state the OS saves; 0 when OSXSAVE is clear.
    pub xcr0: u64,
}

impl CpuWords {
    /// This CPU's words; all zero where CPUID cannot be asked (other architectures, Miri, an
    /// x86_64 target without SSE, whose code must not touch vector registers).
    pub fn read() -> Self {
        cpu::read()
    }

    /// Whether a CPU with these words can run `path`: every feature its functions enable or
    /// imply ([`VectorPath::requires`]), XSAVE enabled by the OS, and XCR0 holding the state
    /// of the registers the path uses ([`VectorPath::os_state`]).
    pub const fn allow(&self, path: VectorPath) -> bool {
        let need = path.requires();
        if need.is_empty() {
            return true;
        }
        let mut k = 0;
        while k < need.len() {
            let f = need[k];
            let word = match f.word {
                CpuidWord::Leaf1Ecx => self.leaf1_ecx,
                CpuidWord::Leaf1Edx => self.leaf1_edx,
                CpuidWord::Leaf7Ebx if self.max_leaf >= 7 => self.leaf7_ebx,
                CpuidWord::Leaf7Ebx => 0,
            };
            if word & (1 << f.bit) == 0 {
                return false;
            }
            k += 1;
        }
        let os = path.os_state();
        self.leaf1_ecx & XSAVE_OSXSAVE == XSAVE_OSXSAVE && self.xcr0 & os == os
    }
}

/// Whether the build itself enables every feature of `path` (`-C target-feature`,
/// `-C target-cpu`): then the whole program already runs only where they exist, and the
/// path needs no CPUID (which Miri cannot execute).
const fn compiled_for(path: VectorPath) -> bool {
    match path {
        VectorPath::Scalar => true,
        VectorPath::Avx2 => cfg!(all(
            target_feature = "fxsr",
            target_feature = "sse",
            target_feature = "sse2",
            target_feature = "sse3",
            target_feature = "ssse3",
            target_feature = "sse4.1",
            target_feature = "sse4.2",
            target_feature = "popcnt",
            target_feature = "avx",
            target_feature = "avx2"
        )),
        VectorPath::Avx512 => {
            compiled_for(VectorPath::Avx2)
                && cfg!(all(
                    target_feature = "fma",
                    target_feature = "f16c",
                    target_feature = "avx512f"
                ))
        }
    }
}

/// Whether this CPU, as the code runs, can execute `path`'s functions.
fn runs(path: VectorPath) -> bool {
    // The vector paths exist only where `mod x86` is compiled (see there).
    if !cfg!(all(target_arch = "x86_64", target_feature = "sse2")) {
        return path == VectorPath::Scalar;
    }
    compiled_for(path) || CpuWords::read().allow(path)
}

#[cfg(all(target_arch = "x86_64", target_feature = "sse2", not(miri)))]
#[allow(unsafe_code)]
mod cpu {
    //! The CPU's own answer (CPUID, and XGETBV for what the OS saves), so that a [`Checked`]
    //! path never depends on what a caller claims.
    //!
    //! [`Checked`]: super::Checked

    use super::CpuWords;
    use core::arch::x86_64::{__cpuid, __cpuid_count, _xgetbv};

    pub fn read() -> CpuWords {
        let max_leaf = __cpuid(0).eax;
        let l1 = __cpuid(1);
        let leaf7_ebx = if max_leaf >= 7 {
            __cpuid_count(7, 0).ebx
        } else {
            0
        };
        let xcr0 = if l1.ecx & (1 << 27) != 0 {
            // SAFETY: `xgetbv` needs XSAVE enabled by the OS, which CPUID.1:ECX.OSXSAVE
            // (tested just above) reports; it only reads a register.
            unsafe { _xgetbv(0) }
        } else {
            0
        };
        CpuWords {
            max_leaf,
            leaf1_ecx: l1.ecx,
            leaf1_edx: l1.edx,
            leaf7_ebx,
            xcr0,
        }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2", not(miri))))]
mod cpu {
    /// No CPUID here (another architecture, a soft-float x86_64 target, or Miri, which
    /// cannot execute it): no feature.
    pub fn read() -> super::CpuWords {
        super::CpuWords::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_the_reference_path_always_exists() {
        for p in VectorPath::ALL {
            assert_eq!(VectorPath::from_name(p.name()), Some(p));
        }
        assert_eq!(VectorPath::Scalar.check(), Some(Checked::SCALAR));
        assert_eq!(VectorPath::from_name("sse9"), None);
    }

    /// A CPU with every feature the widest path needs, and an OS that saves its registers.
    fn everything() -> CpuWords {
        let mut w = CpuWords {
            max_leaf: 0xd,
            leaf1_ecx: XSAVE_OSXSAVE,
            leaf1_edx: 0,
            leaf7_ebx: 0,
            xcr0: 0b1110_0111,
        };
        for f in VectorPath::Avx512.requires() {
            *word(&mut w, f.word) |= 1 << f.bit;
        }
        w
    }

    fn word(w: &mut CpuWords, which: CpuidWord) -> &mut u32 {
        match which {
            CpuidWord::Leaf1Ecx => &mut w.leaf1_ecx,
            CpuidWord::Leaf1Edx => &mut w.leaf1_edx,
            CpuidWord::Leaf7Ebx => &mut w.leaf7_ebx,
        }
    }

    fn allowed(w: &CpuWords) -> [bool; 3] {
        VectorPath::ALL.map(|p| w.allow(p))
    }

    #[test]
    fn every_feature_bit_a_path_implies_is_required() {
        assert_eq!(allowed(&everything()), [true; 3]);
        assert_eq!(allowed(&CpuWords::default()), [true, false, false]);
        // One feature missing: the paths that need it are refused, the others still run.
        for f in VectorPath::Avx512.requires() {
            let mut w = everything();
            *word(&mut w, f.word) &= !(1 << f.bit);
            let avx2 = !VectorPath::Avx2.requires().contains(f);
            assert_eq!(allowed(&w), [true, avx2, false], "without {}", f.name);
        }
        // Each of the AVX-512 path's own features, and what AVX2 implies (SSE4.2, POPCNT).
        let names = |p: VectorPath| {
            p.requires()
                .iter()
                .map(|f| f.name)
                .collect::<heapless::Vec<_, 16>>()
        };
        for n in [
            "fma", "f16c", "avx512f", "avx2", "avx", "sse4.2", "sse4.1", "ssse3", "popcnt",
        ] {
            assert!(names(VectorPath::Avx512).contains(&n), "{n}");
        }
        for n in [
            "avx2", "avx", "sse4.2", "sse4.1", "sse3", "ssse3", "popcnt", "sse2",
        ] {
            assert!(names(VectorPath::Avx2).contains(&n), "{n}");
        }
    }

    #[test]
    fn the_os_must_save_the_registers() {
        for bit in [26, 27] {
            let mut w = everything();
            w.leaf1_ecx &= !(1 << bit);
            assert_eq!(allowed(&w), [true, false, false], "CPUID.1:ECX bit {bit}");
        }
        for bit in 0..8 {
            let mut w = everything();
            w.xcr0 &= !(1 << bit);
            let avx2 = VectorPath::Avx2.os_state() & (1 << bit) == 0;
            let avx512 = VectorPath::Avx512.os_state() & (1 << bit) == 0;
            assert_eq!(allowed(&w), [true, avx2, avx512], "XCR0 bit {bit}");
        }
        // AVX-512 registers not saved (an OS without AVX-512 support): AVX2 only.
        let mut w = everything();
        w.xcr0 = 0b111;
        assert_eq!(allowed(&w), [true, true, false]);
    }

    #[test]
    fn leaf_7_counts_only_where_it_exists() {
        let mut w = everything();
        w.max_leaf = 6;
        assert_eq!(allowed(&w), [true, false, false]);
    }

    #[test]
    fn every_required_feature_has_its_own_bit() {
        let all = VectorPath::Avx512.requires();
        for (i, a) in all.iter().enumerate() {
            assert!(!a.name.is_empty() && a.bit < 32, "{a:?}");
            for b in &all[i + 1..] {
                assert!(
                    a.name != b.name && (a.word, a.bit) != (b.word, b.bit),
                    "{a:?} {b:?}"
                );
            }
        }
        for f in VectorPath::Avx2.requires() {
            assert!(
                all.contains(f),
                "the AVX-512 path runs the AVX2 f32 lanes: {f:?}"
            );
        }
    }

    #[test]
    fn the_tree_is_the_documented_order() {
        // Shares chosen so that any other order rounds differently.
        let s = [1.0e16, 1.0, -1.0e16, 1.0];
        let lanes = [One(s[0]), One(s[1]), One(s[2]), One(s[3])];
        assert_eq!(tree4(&lanes), (s[0] + s[1]) + (s[2] + s[3]));
        assert_ne!(tree4(&lanes), s.iter().sum::<f64>());
    }
}
