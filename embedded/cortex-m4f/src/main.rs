//! The tiny scene of `sph-kernel/tests/tiny_scene.rs` on a Cortex-M4F: no allocator, the
//! storage a `static` sized for the scene, the state hash compared with the pinned one and
//! reported by semihosting (exit status 0 when equal).
//!
//! ```sh
//! cd embedded/cortex-m4f
//! cargo build --release && size target/thumbv7em-none-eabihf/release/sph-cortex-m4f
//! cargo run --release        # under qemu-system-arm (Debian package qemu-system-arm)
//! ```

#![no_std]
#![no_main]
#![deny(unsafe_code)]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use sph_kernel::{Scene, Sequential, Simulation, Storage};

#[path = "../../../sph-kernel/tests/common/tiny.rs"]
mod tiny;

/// The pinned hash of the tiny scene (f64, every path and architecture).
const GOLDEN: &str = include_str!("../../../tests/golden/tiny_scene.fnv");

/// Exactly the buffers the tiny scene needs (`Scene::sizes`: 2,645 reals, 1,114 u32s, 475 u8s,
/// 45 derivatives); a smaller store is refused at run time, never overrun.
type Store = Storage<f64, 2645, 1114, 475, 45>;

#[entry]
fn main() -> ! {
    // cortex-m-rt turns this into a `&'static mut` taken once, in `.bss`: no `unsafe` here.
    static mut STORE: Store = Store::new();
    let ok = match run(STORE) {
        Ok(hash) => {
            let pinned = u64::from_str_radix(GOLDEN.trim(), 16).unwrap_or(0);
            hprintln!(
                "tiny scene on a Cortex-M4F: state hash {:016x} (pinned {:016x})",
                hash,
                pinned
            );
            hash == pinned
        }
        Err(e) => {
            hprintln!("tiny scene on a Cortex-M4F failed: {}", e);
            false
        }
    };
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {}
}

fn run(store: &'static mut Store) -> Result<u64, sph_kernel::Error> {
    let config = tiny::config(&tiny::MOTION);
    let scene = Scene::<f64>::new(&config)?;
    let sizes = scene.sizes;
    let mut sim = Simulation::new(scene, store.buffers(sizes)?)?;
    for _ in 0..tiny::STEPS {
        sim.step(&Sequential)?;
    }
    if sim.n_fluid() != tiny::PARTICLES {
        hprintln!(
            "{} fluid particles, expected {}",
            sim.n_fluid(),
            tiny::PARTICLES
        );
        return Ok(0);
    }
    Ok(sim.state_hash_fnv())
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    // The kernel never panics (every failure is an `Error`); reaching here is a bug.
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}
