//! The machine's floating-point roof, measured: `cargo run --release -p sph-host --example peak`.
//!
//! Independent chains of `x = x * a + b` (a multiply and an add, 2 flops, never fused: the
//! kernel does not use `mul_add`), enough chains to cover the latency, in f64: 16 chains of
//! one value and 16 chains of eight values. The compiler packs independent chains into SIMD
//! registers (SSE2's 2 lanes in the default build, 4 or 8 with `-C target-cpu=native`), so
//! both are "as compiled"; the kernel's pair loop is a reduction over neighbours and stays
//! scalar. Prints GFLOP/s on one thread, the best of five runs.

use std::hint::black_box;
use std::time::Instant;

const CHAINS: usize = 16;
const ITERS: usize = 50_000_000;

fn scalar() -> f64 {
    let (a, b) = (black_box(0.999_999_9), black_box(1e-9));
    let mut x = [0.5f64; CHAINS];
    for (i, v) in x.iter_mut().enumerate() {
        *v += i as f64 * 1e-3;
    }
    let t0 = Instant::now();
    for _ in 0..ITERS / 1000 {
        for _ in 0..1000 {
            for v in x.iter_mut() {
                *v = *v * a + b;
            }
        }
        x = black_box(x);
    }
    let s = t0.elapsed().as_secs_f64();
    black_box(x);
    (2 * CHAINS * ITERS) as f64 / s / 1e9
}

fn wide() -> f64 {
    const W: usize = 8;
    let (a, b) = (black_box([0.999_999_9f64; W]), black_box([1e-9f64; W]));
    let mut x = [[0.5f64; W]; CHAINS];
    let t0 = Instant::now();
    for _ in 0..ITERS / 1000 {
        for _ in 0..1000 {
            for v in x.iter_mut() {
                for k in 0..W {
                    v[k] = v[k] * a[k] + b[k];
                }
            }
        }
        x = black_box(x);
    }
    let s = t0.elapsed().as_secs_f64();
    black_box(x);
    (2 * CHAINS * W * ITERS) as f64 / s / 1e9
}

fn main() {
    let best = |f: fn() -> f64| (0..5).map(|_| f()).fold(0.0, f64::max);
    println!(
        "scalar f64 (mul + add): {:.1} GFLOP/s per core",
        best(scalar)
    );
    println!(
        "8-wide f64 (mul + add, as compiled): {:.1} GFLOP/s per core",
        best(wide)
    );
}
