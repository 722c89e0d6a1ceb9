//! The shipped cases, built into the binary: `sph cases` lists them, `sph run NAME` runs one
//! by name from any folder, `sph new DIR --from NAME` writes an editable copy (with the plate
//! record it names) into a folder. A case argument is a file when one exists at that path;
//! otherwise a shipped case's name (`fault_rupture`, or `cases/fault_rupture.toml` as the
//! README spells it) runs the built-in copy.

use crate::case::{load_case, parse_case, Case};

use crate::error::{InputError, IoContext};
use crate::output::io::write_atomic;
use std::path::{Path, PathBuf};

/// A shipped case.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// Its name (the file stem in `cases/`).
    pub name: &'static str,
    /// What it is, in one line.
    pub about: &'static str,
    /// The case file's text.
    pub text: &'static str,
}

/// The shipped cases, as `cases/` holds them.
pub const CASES: &[Builtin] = &[
    Builtin {
        name: "fault_rupture",
        about: "the paper's scene: 5.5 m tank, 0.3 m of water, the plate rising 0.06 m, gauges WG1-WG8, dx 0.006, 3.5 s",
        text: include_str!("../../../cases/fault_rupture.toml"),
    },
    Builtin {
        name: "fault_rupture_ramp_dummy",
        about: "the paper's scene with the sloped ramp, dummy walls and a dummy ramp",
        text: include_str!("../../../cases/fault_rupture_ramp_dummy.toml"),
    },
    Builtin {
        name: "still_water",
        about: "a 1 m hydrostatic tank, 0.3 m of water, dx 0.01, 2 s: the pressure error at rest",
        text: include_str!("../../../cases/still_water.toml"),
    },
    Builtin {
        name: "dam_break",
        about: "Martin & Moyce's n^2 = 2 dam break (1 m x 2 m column), 0.8 s: front and wall height against their data",
        text: include_str!("../../../cases/dam_break.toml"),
    },
    Builtin {
        name: "dam_break_square",
        about: "Martin & Moyce's square column (1 m x 1 m), 1.1 s",
        text: include_str!("../../../cases/dam_break_square.toml"),
    },
    Builtin {
        name: "solitary",
        about: "a solitary wave (A = 0.15 D) over 20 depths of a flat channel, 2.25 s",
        text: include_str!("../../../cases/solitary.toml"),
    },
    Builtin {
        name: "propagation",
        about: "a small uplift in a long shallow tank, against linear theory",
        text: include_str!("../../../cases/propagation.toml"),
    },
    Builtin {
        name: "subsidence",
        about: "the propagation case's plate sinking 0.008 m into a pit, 1.5 s: the leading trough against linear theory",
        text: include_str!("../../../cases/subsidence.toml"),
    },
];

/// The plate records the shipped cases name (`plate.motion`), by file name.
pub const MOTIONS: &[(&str, &str)] = &[
    (
        "plate_displacement.csv",
        include_str!("../../../cases/plate_displacement.csv"),
    ),
    (
        "plate_displacement_propagation.csv",
        include_str!("../../../cases/plate_displacement_propagation.csv"),
    ),
    (
        "plate_displacement_subsidence.csv",
        include_str!("../../../cases/plate_displacement_subsidence.csv"),
    ),
    (
        "plate_displacement_rise0.03.csv",
        include_str!("../../../cases/plate_displacement_rise0.03.csv"),
    ),
    (
        "plate_displacement_rise0.09.csv",
        include_str!("../../../cases/plate_displacement_rise0.09.csv"),
    ),
];

/// The built-in plate record of this file name, if one is shipped.
pub fn motion(file: &str) -> Option<&'static str> {
    MOTIONS.iter().find(|(n, _)| *n == file).map(|(_, t)| *t)
}

/// The shipped case `arg` names: `NAME`, `NAME.toml` or `cases/NAME.toml`.
pub fn find(arg: &str) -> Option<&'static Builtin> {
    let stem = arg.strip_prefix("cases/").unwrap_or(arg);
    let stem = stem.strip_suffix(".toml").unwrap_or(stem);
    CASES.iter().find(|c| c.name == stem)
}

/// The overrides of `sph run` without a case: the paper's scene at a coarse default.
pub const DEFAULT_RUN: [&str; 2] = ["tank.length=3.0", "dx=0.012"];

fn names() -> String {
    CASES.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
}

/// The case `arg` names, with `overrides`: a case file when one exists there, else a shipped
/// case by name; without `arg` the paper's scene at the coarse default ([`DEFAULT_RUN`]).
pub fn load(arg: Option<&Path>, overrides: &[String]) -> Result<Case, InputError> {
    let Some(path) = arg else {
        let mut o: Vec<String> = DEFAULT_RUN.iter().map(|s| s.to_string()).collect();
        o.extend(overrides.iter().cloned());
        let c = parse_case(
            "cases/fault_rupture.toml (built in)",
            crate::case::DEFAULT_CASE,
            None,
            &o,
        )?;
        return Ok(c.with_defaults_from("the default run (sph run without a case)", &DEFAULT_RUN));
    };
    if path.exists() {
        return load_case(path, overrides);
    }
    match path.to_str().and_then(find) {
        Some(b) => parse_case(
            &format!("cases/{}.toml (built in)", b.name),
            b.text,
            None,
            overrides,
        ),
        None => Err(InputError {
            file: path.display().to_string(),
            key: String::new(),
            message: format!(
                "no such file, and not the name of a shipped case: expected a case file or one \
                 of {} (`sph cases` lists them)",
                names()
            ),
        }),
    }
}

/// `sph cases`: one line per shipped case.
pub fn listing() -> String {
    let width = CASES.iter().map(|c| c.name.len()).max().unwrap_or(0);
    let mut s = String::new();
    for c in CASES {
        s.push_str(&format!("{:width$}  {}\n", c.name, c.about));
    }
    s.push_str("Run one with `sph run NAME`; copy one to edit with `sph new DIR --from NAME`.\n");
    s
}

/// `sph new DIR --from NAME`: writes `DIR/NAME.toml` and the plate record it names into a new
/// (or empty) folder `DIR`. Returns the files written.
pub fn new_case(dir: &Path, from: &str) -> Result<Vec<PathBuf>, crate::error::RunError> {
    let b = find(from).ok_or_else(|| InputError {
        file: "command line".into(),
        key: "--from".into(),
        message: format!("`{from}`: expected one of {}", names()),
    })?;
    if dir.exists() {
        let empty = std::fs::read_dir(dir)
            .map(|mut d| d.next().is_none())
            .unwrap_or(false);
        if !empty {
            return Err(InputError {
                file: dir.display().to_string(),
                key: String::new(),
                message: "exists and is not an empty folder: expected a new folder".into(),
            }
            .into());
        }
    }
    std::fs::create_dir_all(dir).at(dir)?;
    let mut written = Vec::new();
    let case = dir.join(format!("{}.toml", b.name));
    let text = as_accurate(b.text);
    write_atomic(&case, text.as_bytes()).at(&case)?;
    written.push(case);
    let table: toml::Table = b.text.parse().expect("a shipped case parses");
    let file = table
        .get("plate")
        .and_then(|p| p.get("motion"))
        .and_then(|m| m.as_str());
    if let Some((name, text)) = file.and_then(|f| motion(f).map(|t| (f, t))) {
        let p = dir.join(name);
        write_atomic(&p, text.as_bytes()).at(&p)?;
        written.push(p);
    }
    Ok(written)
}

/// A shipped case as a new case starts: on the accurate method preset. Its `method` line
/// says `accurate` (one is added after `kind` or `name` where there is none), and the lines
/// that set one of the preset's keys to another value are left out, so the preset gives them
/// (the paper's numerics stay one line away: `method = "wana2019"`).
pub fn as_accurate(text: &str) -> String {
    let Some(preset) = crate::case::method::find("accurate") else {
        return text.to_string();
    };
    let table: toml::Table = text.parse().unwrap_or_default();
    let lines = crate::case::origin::key_lines(text);
    let drop: Vec<usize> = preset
        .values
        .iter()
        .filter(|(k, _)| preset.defining.contains(k))
        .filter_map(|(k, v)| {
            let want: toml::Table = format!("v = {v}").parse().ok()?;
            let differs =
                crate::case::method::get(&table, k).is_some_and(|have| Some(have) != want.get("v"));
            let line = lines.iter().find(|(l, _)| l == k)?.1;
            differs.then_some(line)
        })
        .collect();
    let method_line = lines.iter().find(|(k, _)| k == "method").map(|(_, l)| *l);
    let anchor = lines
        .iter()
        .find(|(k, _)| k == "kind")
        .or_else(|| lines.iter().find(|(k, _)| k == "name"))
        .map(|(_, l)| *l);
    let ours = "method = \"accurate\"    # numerics preset (docs/reference/cases.md); the paper's: \"wana2019\"";
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        if drop.contains(&n) {
            continue;
        }
        if Some(n) == method_line {
            out.push_str(ours);
        } else {
            out.push_str(line);
        }
        out.push('\n');
        if method_line.is_none() && Some(n) == anchor {
            out.push_str(ours);
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_case_starts_on_the_accurate_preset() {
        for c in CASES {
            let text = as_accurate(c.text);
            let case = parse_case(c.name, &text, None, &[])
                .unwrap_or_else(|e| panic!("{}: {e}\n{text}", c.name));
            assert_eq!(case.method, Some("accurate"), "{}", c.name);
            let cfg = case.scene_config().unwrap();
            assert_eq!(cfg.h_over_dx, 2.0, "{}", c.name);
        }
    }

    #[test]
    fn every_shipped_case_is_built_in_and_parses_with_its_record() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter_map(|n| n.strip_suffix(".toml").map(str::to_string))
            .collect();
        on_disk.sort();
        let mut built: Vec<String> = CASES.iter().map(|c| c.name.to_string()).collect();
        built.sort();
        assert_eq!(on_disk, built);
        for c in CASES {
            parse_case(c.name, c.text, None, &[]).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        }
    }
}
