//! Limits that apply to this process, read before a run allocates its buffers or starts its
//! threads, so that a case too large for them is refused with the numbers (exit status 2)
//! instead of aborting part way.
//!
//! Memory: the least of the memory the system has available (`MemAvailable`), what the
//! address-space and data-segment limits leave (`RLIMIT_AS`, `ulimit -v`; `RLIMIT_DATA`,
//! `ulimit -d`: the soft limit minus what the process already maps) and what the cgroup's
//! `memory.max` leaves above its `memory.current` at every level of the process's cgroup (the
//! way Slurm's `--mem`, systemd and containers limit a job; cgroup v1's
//! `memory.limit_in_bytes` likewise). CPUs: those of the process's affinity mask, and no more
//! than the cgroup's `cpu.max` quota allows (rounded up). Read from `/proc` and `/sys/fs/cgroup`
//! (Linux); elsewhere nothing is known and nothing is refused.

use std::path::{Path, PathBuf};

/// Memory this process may still allocate, and the limit that decides it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Headroom {
    /// Bytes.
    pub bytes: u128,
    /// Which limit, with its value (for messages).
    pub what: String,
}

fn mib(b: u128) -> String {
    format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64)
}

/// A soft limit of `/proc/self/limits` (`None` when unlimited or unknown), bytes.
fn soft_limit(limits: &str, name: &str) -> Option<u128> {
    let rest = limits.lines().find_map(|l| l.strip_prefix(name))?;
    rest.split_whitespace().next()?.parse().ok()
}

/// A `kB` field of `/proc/self/status`, bytes.
fn status_bytes(status: &str, key: &str) -> Option<u128> {
    let rest = status.lines().find_map(|l| l.strip_prefix(key))?;
    Some(rest.split_whitespace().next()?.parse::<u128>().ok()? * 1024)
}

/// The folders of this process's cgroup from the innermost to the hierarchy's root, for the
/// controller files `v2` (cgroup v2) or under `/sys/fs/cgroup/<v1>` (cgroup v1), from the text
/// of `/proc/self/cgroup`.
fn cgroup_dirs(cgroup: &str, root: &Path, v1: &str) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for line in cgroup.lines() {
        let mut f = line.splitn(3, ':');
        let (_, controllers, path) = match (f.next(), f.next(), f.next()) {
            (Some(a), Some(b), Some(c)) => (a, b, c),
            _ => continue,
        };
        let base = if controllers.is_empty() {
            root.to_path_buf()
        } else if controllers.split(',').any(|c| c == v1) {
            root.join(v1)
        } else {
            continue;
        };
        let mut p = base.join(path.trim_start_matches('/'));
        loop {
            dirs.push(p.clone());
            if p == base || !p.pop() {
                break;
            }
        }
    }
    dirs
}

fn read_number(p: &Path) -> Option<u128> {
    std::fs::read_to_string(p).ok()?.trim().parse().ok()
}

/// What the cgroup leaves: the least of `limit - usage` over its levels.
fn cgroup_memory(cgroup: &str, root: &Path) -> Option<Headroom> {
    let mut best: Option<Headroom> = None;
    for d in cgroup_dirs(cgroup, root, "memory") {
        for (max, cur) in [
            ("memory.max", "memory.current"),
            ("memory.limit_in_bytes", "memory.usage_in_bytes"),
        ] {
            let (Some(limit), Some(used)) = (read_number(&d.join(max)), read_number(&d.join(cur)))
            else {
                continue;
            };
            // cgroup v1 writes "no limit" as a huge number.
            if limit >= 1 << 60 {
                continue;
            }
            let left = limit.saturating_sub(used);
            if best.as_ref().is_none_or(|b| left < b.bytes) {
                best = Some(Headroom {
                    bytes: left,
                    what: format!(
                        "the cgroup's {max} ({}: {}, {} in use)",
                        d.display(),
                        mib(limit),
                        mib(used)
                    ),
                });
            }
        }
    }
    best
}

/// The least of the memory limits of the module documentation, or `None` when none is known.
pub fn memory_headroom() -> Option<Headroom> {
    let read = |p: &str| std::fs::read_to_string(p).unwrap_or_default();
    let (limits, status) = (read("/proc/self/limits"), read("/proc/self/status"));
    let mut all = Vec::new();
    if let Some(avail) = status_bytes(&read("/proc/meminfo"), "MemAvailable:") {
        all.push(Headroom {
            bytes: avail,
            what: format!("the {} the system has available", mib(avail)),
        });
    }
    for (name, key, shell) in [
        ("Max address space", "VmSize:", "RLIMIT_AS, ulimit -v"),
        ("Max data size", "VmData:", "RLIMIT_DATA, ulimit -d"),
    ] {
        if let Some(limit) = soft_limit(&limits, name) {
            let used = status_bytes(&status, key).unwrap_or(0);
            all.push(Headroom {
                bytes: limit.saturating_sub(used),
                what: format!(
                    "the {} limit ({shell}) of {}, {} in use",
                    name.to_lowercase(),
                    mib(limit),
                    mib(used)
                ),
            });
        }
    }
    all.extend(cgroup_memory(
        &read("/proc/self/cgroup"),
        Path::new("/sys/fs/cgroup"),
    ));
    all.into_iter().min_by_key(|h| h.bytes)
}

/// The message of a case whose buffers do not fit: `need` bytes against `room`.
pub fn too_large(particles: usize, need: u128, room: &Headroom) -> String {
    format!(
        "{particles} particles need {} of buffers, more than the {} this process may still \
         allocate under {}: choose a larger dx (or raise the limit)",
        mib(need),
        mib(room.bytes),
        room.what
    )
}

/// The CPUs in a list such as `0-3,8,10-11` (`Cpus_allowed_list`).
fn count_cpu_list(list: &str) -> Option<usize> {
    let mut n = 0;
    for part in list.trim().split(',').filter(|p| !p.is_empty()) {
        n += match part.split_once('-') {
            Some((a, b)) => b.trim().parse::<usize>().ok()? + 1 - a.trim().parse::<usize>().ok()?,
            None => {
                part.trim().parse::<usize>().ok()?;
                1
            }
        };
    }
    (n > 0).then_some(n)
}

/// The CPUs the cgroup's quota allows (`cpu.max` "QUOTA PERIOD", or cgroup v1's
/// `cpu.cfs_quota_us` / `cpu.cfs_period_us`), rounded up; the least over its levels.
fn cgroup_cpus(cgroup: &str, root: &Path) -> Option<(usize, PathBuf)> {
    let mut best: Option<(usize, PathBuf)> = None;
    for d in cgroup_dirs(cgroup, root, "cpu") {
        let quota = std::fs::read_to_string(d.join("cpu.max"))
            .ok()
            .and_then(|t| {
                let mut w = t.split_whitespace();
                Some((
                    w.next()?.parse::<f64>().ok()?,
                    w.next()?.parse::<f64>().ok()?,
                ))
            })
            .or_else(|| {
                let q = std::fs::read_to_string(d.join("cpu.cfs_quota_us")).ok()?;
                let p = std::fs::read_to_string(d.join("cpu.cfs_period_us")).ok()?;
                Some((q.trim().parse().ok()?, p.trim().parse().ok()?))
            });
        if let Some((q, p)) = quota.filter(|&(q, p)| q > 0.0 && p > 0.0) {
            let n = ((q / p).ceil() as usize).max(1);
            if best.as_ref().is_none_or(|b| n < b.0) {
                best = Some((n, d));
            }
        }
    }
    best
}

/// The CPUs this process may use and where that number comes from.
pub fn usable_cpus() -> (usize, String) {
    let read = |p: &str| std::fs::read_to_string(p).unwrap_or_default();
    let status = read("/proc/self/status");
    let affinity = status
        .lines()
        .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
        .and_then(count_cpu_list);
    let quota = cgroup_cpus(&read("/proc/self/cgroup"), Path::new("/sys/fs/cgroup"));
    match (affinity, quota) {
        (a, Some((q, d))) if a.is_none_or(|a| q < a) => {
            (q, format!("the cgroup's CPU quota ({})", d.display()))
        }
        (Some(a), _) => (a, "its CPU affinity".into()),
        _ => (
            std::thread::available_parallelism().map_or(1, |n| n.get()),
            "the system".into(),
        ),
    }
}

/// Threads per usable CPU above which `--threads` is refused: more only wait for each other.
pub const THREADS_PER_CPU: usize = 4;

/// Refuses a thread count above [`THREADS_PER_CPU`] times the usable CPUs (the message).
pub fn check_threads(threads: usize) -> Result<(), String> {
    let (cpus, from) = usable_cpus();
    let bound = THREADS_PER_CPU * cpus;
    if threads <= bound {
        return Ok(());
    }
    Err(format!(
        "{threads} threads is more than {bound} ({THREADS_PER_CPU} per CPU this process may use: \
         {cpus}, from {from}): expected at most {bound} (the results are the same bits for any \
         count)"
    ))
}

/// The signals of `sigs` that were ignored when the program started (`nohup` ignores
/// SIGHUP), from the `SigIgn` mask of `/proc/self/status`: a handler must leave them alone.
pub fn ignored_signals(sigs: &[i32]) -> Vec<i32> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    ignored_in(&status, sigs)
}

fn ignored_in(status: &str, sigs: &[i32]) -> Vec<i32> {
    let Some(mask) = status
        .lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
    else {
        return Vec::new();
    };
    sigs.iter()
        .copied()
        .filter(|&s| (1..=64).contains(&s) && mask & (1 << (s - 1)) != 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_and_masks_are_read_from_proc_texts() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max data size             unlimited            unlimited            bytes\n\
                      Max address space         307200000            unlimited            bytes\n";
        assert_eq!(soft_limit(limits, "Max address space"), Some(307_200_000));
        assert_eq!(soft_limit(limits, "Max data size"), None);
        assert_eq!(
            status_bytes("VmSize:\t  1024 kB\n", "VmSize:"),
            Some(1 << 20)
        );
        assert_eq!(count_cpu_list("0-3,8,10-11"), Some(7));
        assert_eq!(count_cpu_list("5"), Some(1));
        // SIGHUP (1) ignored, SIGINT (2) and SIGTERM (15) not.
        assert_eq!(
            ignored_in("SigIgn:\t0000000000000001\n", &[1, 2, 15]),
            vec![1]
        );
        assert!(ignored_in("SigIgn:\t0000000000000000\n", &[1, 2, 15]).is_empty());
    }

    #[test]
    fn cgroup_memory_and_cpu_quotas_are_the_least_over_the_levels() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path();
        let job = root.join("slurm/job_7");
        std::fs::create_dir_all(&job).unwrap();
        let put = |d: &Path, f: &str, v: &str| std::fs::write(d.join(f), v).unwrap();
        put(&job, "memory.max", "1073741824\n");
        put(&job, "memory.current", "73741824\n");
        put(&root.join("slurm"), "memory.max", "max\n");
        put(&root.join("slurm"), "memory.current", "5\n");
        put(&job, "cpu.max", "150000 100000\n");
        put(&root.join("slurm"), "cpu.max", "max 100000\n");
        let cg = "0::/slurm/job_7\n";
        let m = cgroup_memory(cg, root).unwrap();
        assert_eq!(m.bytes, 1_000_000_000);
        assert!(m.what.contains("memory.max"), "{}", m.what);
        assert_eq!(cgroup_cpus(cg, root).map(|c| c.0), Some(2));
        // cgroup v1.
        let v1 = root.join("memory/job");
        std::fs::create_dir_all(&v1).unwrap();
        put(&v1, "memory.limit_in_bytes", "2000\n");
        put(&v1, "memory.usage_in_bytes", "500\n");
        let m = cgroup_memory("4:memory:/job\n", root).unwrap();
        assert_eq!(m.bytes, 1500);
    }
}
