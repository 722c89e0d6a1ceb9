//! Steps a case a given number of times, for callgrind and side-by-side timing:
//! `steps CASE WARMUP STEPS THREADS [PATH] [KEY=VALUE]...` (`precision=f32` for f32); prints
//! the time of the measured steps, particle-steps per second and the state hash.
use sph_host::case::{parse_case, Precision};
use sph_host::run::exec::Threads;
use sph_host::run::HostStore;
use sph_kernel::{Real, Scene, SceneConfig, VectorPath};
use std::path::Path;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let case_path = Path::new(&a[1]);
    let warm: usize = a[2].parse().unwrap();
    let steps: usize = a[3].parse().unwrap();
    let threads: usize = a[4].parse().unwrap();
    let mut sets: Vec<String> = a[5..].to_vec();
    let path = if !sets.is_empty() && !sets[0].contains('=') {
        Some(sets.remove(0))
    } else {
        None
    };
    let text = std::fs::read_to_string(case_path).unwrap();
    let name = case_path.file_stem().unwrap().to_str().unwrap();
    let case = parse_case(name, &text, case_path.parent(), &sets).unwrap();
    let cfg = case.scene_config().unwrap();
    match case.precision {
        Precision::F32 => run::<f32>(&cfg, path.as_deref(), warm, steps, threads),
        _ => run::<f64>(&cfg, path.as_deref(), warm, steps, threads),
    }
}

fn run<R: Real>(
    cfg: &SceneConfig<'_>,
    path: Option<&str>,
    warm: usize,
    steps: usize,
    threads: usize,
) {
    let scene: Scene<R> = Scene::new(cfg).unwrap();
    let mut heap = HostStore::for_scene(&scene);
    let mut sim = heap.simulation(scene).unwrap();
    if let Some(p) = path {
        let p = VectorPath::from_name(p).expect("path name");
        sim.set_vector_path(p.check().expect("path not on this CPU"));
    }
    eprintln!(
        "vector path {} {}",
        sim.vector_path().path().name(),
        R::NAME
    );
    let exec = Threads::new(threads).unwrap();
    for _ in 0..warm {
        exec.step(&mut sim).unwrap();
    }
    let t0 = Instant::now();
    for _ in 0..steps {
        exec.step(&mut sim).unwrap();
    }
    let dt = t0.elapsed().as_secs_f64();
    let n = sim.fluid().x.len();
    println!(
        "particles {n} steps {steps} wall {dt:.3} s  {:.3} M particle-steps/s  hash {:016x}",
        (n * steps) as f64 / dt / 1e6,
        sim.state_hash_fnv()
    );
}
