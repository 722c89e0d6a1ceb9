//! Target `case_parser`: arbitrary bytes as a case file with `--set` overrides, and as a
//! plate-motion CSV.
//!
//! Input layout: `case text \0 csv text \0 override \0 override ...` (each part decoded as
//! UTF-8, lossily). A shipped case file alone is a valid input (no CSV, no overrides).

use crate::ensure;
use sph_host::case::{parse_case, read_motion_csv};
use sph_kernel::motion::{PlateMotion, MAX_MOTION_POINTS};
use sph_kernel::{Scene, SceneConfig};

/// Splits the raw bytes into (case text, csv text, overrides).
pub fn split(data: &[u8]) -> (String, String, Vec<String>) {
    let mut parts = data.split(|&b| b == 0);
    let text = String::from_utf8_lossy(parts.next().unwrap_or(&[])).into_owned();
    let csv = String::from_utf8_lossy(parts.next().unwrap_or(&[])).into_owned();
    let overrides = parts
        .take(8)
        .map(|p| String::from_utf8_lossy(p).into_owned())
        .collect();
    (text, csv, overrides)
}

/// Whether an input could make `parse_case` read a file outside the working directory (a
/// `plate.motion` path such as `/dev/zero` would hang the fuzzer, not find a bug): any `/` or
/// `\`, and TOML's `\u`/`\U` escapes that could spell one.
fn may_name_a_path(s: &str) -> bool {
    s.contains('/') || s.contains('\\')
}

/// The checks of one input.
pub fn check(data: &[u8]) -> Result<(), String> {
    let (text, csv, overrides) = split(data);

    // The CSV: never panics; on Ok, at least two finite rows with increasing times, which the
    // kernel's PlateMotion accepts (up to its capacity).
    if let Ok(rows) = read_motion_csv("fuzz.csv", &csv) {
        ensure!(rows.len() >= 2, "CSV accepted with {} rows", rows.len());
        for w in rows.windows(2) {
            ensure!(
                w[0].0.is_finite() && w[0].1.is_finite() && w[1].0 > w[0].0,
                "CSV rows accepted but not increasing/finite: {w:?}"
            );
        }
        ensure!(
            rows.iter().all(|r| r.0.is_finite() && r.1.is_finite()),
            "non-finite CSV value accepted"
        );
        if rows.len() <= MAX_MOTION_POINTS {
            ensure!(
                PlateMotion::<f64>::new(&rows).is_ok(),
                "a CSV the host accepts is rejected by PlateMotion::new: {rows:?}"
            );
        }
    }

    if may_name_a_path(&text) || overrides.iter().any(|o| may_name_a_path(o)) {
        return Ok(());
    }
    let case = match parse_case("fuzz.toml", &text, None, &overrides) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.to_string();
            return Ok(());
        }
    };
    ensure!(
        case.t_end.is_finite() && case.t_end > 0.0,
        "case accepted with t_end {}",
        case.t_end
    );
    ensure!(
        case.snapshots.iter().all(|t| t.is_finite() && *t >= 0.0),
        "case accepted with snapshots {:?}",
        case.snapshots
    );
    let _ = case.effects();
    let cfg: SceneConfig<'_> = match case.scene_config() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.to_string();
            return Ok(());
        }
    };
    // Validation must not panic, in either precision.
    let a = Scene::<f64>::new(&cfg);
    let b = Scene::<f32>::new(&cfg);
    if let Ok(s) = &a {
        let _ = (s.sizes.reals(), s.sizes.u32s(), s.sizes.u8s(), s.mass());
    }
    // (f64 and f32 may disagree near a bound: the motion is checked in the run's type.)
    let _ = b;
    Ok(())
}
