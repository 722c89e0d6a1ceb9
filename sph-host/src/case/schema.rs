//! The case schema: every key a case file accepts, with its type, default and allowed values,
//! in one list. `sph run --help` prints its key list from it ([`help_text`]), `sph config show`
//! names the defaults a resolved case leaves out ([`unset_defaults`]), and the tests check it
//! against the parser (every key it accepts, no other) and against docs/reference/cases.md's key table.

/// One key of a case file.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// The dotted path (`tank.length`).
    pub key: &'static str,
    /// `number`, `integer`, `boolean`, `text`, `[number, number]`, `[number, ...]` or
    /// `[[x, y], ...]`.
    pub ty: &'static str,
    /// The default, as docs/reference/cases.md states it (`required` when there is none).
    pub default: &'static str,
    /// The allowed values of a text key (empty for any value of its type).
    pub choices: &'static [&'static str],
    /// A value the parser accepts (the tests set each key to it).
    pub sample: &'static str,
}

const fn k(
    key: &'static str,
    ty: &'static str,
    default: &'static str,
    choices: &'static [&'static str],
    sample: &'static str,
) -> Key {
    Key {
        key,
        ty,
        default,
        choices,
        sample,
    }
}

const NUM: &str = "number";
const INT: &str = "integer";
const BOOL: &str = "boolean";
const TEXT: &str = "text";

/// Every key, in the order of docs/reference/cases.md's table.
pub const KEYS: &[Key] = &[
    k("name", TEXT, "required", &[], "\"x\""),
    k(
        "method",
        TEXT,
        "none",
        crate::case::method::NAMES,
        "\"wana2019\"",
    ),
    k(
        "kind",
        TEXT,
        "generic",
        &["still_water", "fault_rupture", "dam_break", "generic"],
        "\"generic\"",
    ),
    k("dx", NUM, "required", &[], "0.012"),
    k("h_over_dx", NUM, "1.3", &[], "1.5"),
    k("cfl", NUM, "0.2", &[], "0.2"),
    k(
        "precision",
        TEXT,
        "f64",
        &["f64", "f32", "fixed"],
        "\"f64\"",
    ),
    k("rho0", NUM, "1000", &[], "1000.0"),
    k("gravity", NUM, "9.81", &[], "9.81"),
    k("c_s", NUM, "10 sqrt(g depth)", &[], "17.0"),
    k(
        "density_bounds",
        "[number, number]",
        "[0.8, 1.25]",
        &[],
        "[0.8, 1.25]",
    ),
    k(
        "integrator.scheme",
        TEXT,
        "verlet",
        &["verlet", "symplectic", "euler"],
        "\"verlet\"",
    ),
    k("integrator.euler_every", INT, "40", &[], "40"),
    k("tank.length", NUM, "required", &[], "3.0"),
    k("tank.height", NUM, "required", &[], "0.6"),
    k("fluid.x0", NUM, "0", &[], "0.0"),
    k("fluid.x1", NUM, "tank.length", &[], "3.0"),
    k("fluid.depth", NUM, "required", &[], "0.3"),
    k(
        "initial.wave",
        TEXT,
        "none (no table)",
        &["none", "solitary"],
        "\"none\"",
    ),
    k(
        "initial.amplitude",
        NUM,
        "required for solitary",
        &[],
        "0.01",
    ),
    k("initial.x0", NUM, "required for solitary", &[], "1.0"),
    k(
        "viscosity.model",
        TEXT,
        "none (no table)",
        &["none", "laminar", "artificial"],
        "\"laminar\"",
    ),
    k("viscosity.nu", NUM, "1e-6", &[], "1e-6"),
    k(
        "viscosity.alpha",
        NUM,
        "required for artificial",
        &[],
        "0.02",
    ),
    k("xsph.eps", NUM, "off (no table)", &[], "0.5"),
    k("shepard.period", INT, "off (no table); 0 = off", &[], "10"),
    k(
        "shepard.method",
        TEXT,
        "shepard",
        &["shepard", "mls"],
        "\"shepard\"",
    ),
    k(
        "density_diffusion.model",
        TEXT,
        "none (no table)",
        &["none", "molteni", "fourtakas"],
        "\"none\"",
    ),
    k("density_diffusion.delta", NUM, "0.1", &[], "0.1"),
    k(
        "walls.method",
        TEXT,
        "ghost",
        &["ghost", "dummy"],
        "\"ghost\"",
    ),
    k("walls.hydrostatic_correction", BOOL, "true", &[], "true"),
    k("walls.edge_bed_regions", BOOL, "false", &[], "false"),
    k(
        "walls.edge_image",
        TEXT,
        "point",
        &["point", "chamfer"],
        "\"point\"",
    ),
    k("plate.enabled", BOOL, "true (with a table)", &[], "true"),
    k("plate.x0", NUM, "required", &[], "0.0"),
    k("plate.x1", NUM, "required", &[], "0.6"),
    k(
        "plate.motion",
        TEXT,
        "at rest (CSV t,displacement)",
        &[],
        "\"plate_displacement.csv\"",
    ),
    k("ramp.enabled", BOOL, "true (with a table)", &[], "false"),
    k("ramp.x0", NUM, "plate.x1", &[], "0.6"),
    k("ramp.height", NUM, "0.06", &[], "0.06"),
    k("ramp.length", NUM, "0.224", &[], "0.224"),
    k(
        "ramp.walls",
        TEXT,
        "dummy",
        &["dummy", "mirror"],
        "\"dummy\"",
    ),
    k("gauges.x", "[number, ...]", "none", &[], "[0.6]"),
    k("gauges.interval", NUM, "0.01", &[], "0.01"),
    k("probes.points", "[[x, y], ...]", "[]", &[], "[[0.5, 0.1]]"),
    k("probes.forces", BOOL, "true", &[], "true"),
    k("probes.interval", NUM, "gauges.interval", &[], "0.01"),
    k(
        "gauges.detector",
        TEXT,
        "density",
        &["density", "particles"],
        "\"density\"",
    ),
    k(
        "gauges.level",
        TEXT,
        "initial",
        &["initial", "depth"],
        "\"initial\"",
    ),
    k("run.t_end", NUM, "required", &[], "0.1"),
    k("run.snapshots", "[number, ...]", "[]", &[], "[0.05]"),
    k("run.snapshot_every", NUM, "none", &[], "0.05"),
    k("run.max_steps", INT, "none", &[], "100"),
    k("run.max_estimated_steps", NUM, "1e7", &[], "1e7"),
];

/// The key of this name.
pub fn key(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.key == name)
}

/// One line per key: `  key  type  default ...  (choice|choice)`, for `sph run --help`.
pub fn help_text() -> String {
    let width = KEYS.iter().map(|k| k.key.len()).max().unwrap_or(0);
    let mut s = String::from(
        "Keys for --set KEY=VALUE (dotted paths; every key, its type, default and allowed values; \
         docs/reference/cases.md explains each):\n",
    );
    for k in KEYS {
        let choices = if k.choices.is_empty() {
            String::new()
        } else {
            format!("  ({})", k.choices.join("|"))
        };
        s.push_str(&format!(
            "  {:width$}  {:<16} default {}{choices}\n",
            k.key, k.ty, k.default
        ));
    }
    s.push_str(
        "`sph config show CASE` prints the case with every default filled in.\n\
         Example: sph run cases/fault_rupture.toml --set tank.length=7.5 --dx 0.003",
    );
    s
}

/// The dotted keys of a TOML table (`[a] b = 1` gives `a.b`).
pub fn dotted_keys(t: &toml::Table) -> Vec<String> {
    let mut out = Vec::new();
    for (k, v) in t {
        match v {
            toml::Value::Table(sub) => {
                out.extend(dotted_keys(sub).into_iter().map(|s| format!("{k}.{s}")))
            }
            _ => out.push(k.clone()),
        }
    }
    out
}

/// The keys a resolved case leaves out (effects that are off, options left at a default that
/// has no value to write), each with its default: `# key = default` lines for
/// `sph config show`.
pub fn unset_defaults(resolved: &toml::Table) -> String {
    let set = dotted_keys(resolved);
    let mut s = String::new();
    for k in KEYS {
        if set.iter().any(|x| x == k.key) {
            continue;
        }
        let why = match k.key.split_once('.') {
            Some((t, _)) if !resolved.contains_key(t) => format!("no [{t}] table"),
            _ => "the default".to_string(),
        };
        s.push_str(&format!("# {} = {}   ({why})\n", k.key, k.default));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{parse_case, DEFAULT_CASE};

    /// The fields serde names in its `unknown field` message for `table`.
    fn fields_the_parser_expects(table: &str) -> Vec<String> {
        let key = if table.is_empty() {
            "no_such_key_x".to_string()
        } else {
            format!("{table}.no_such_key_x")
        };
        let e = parse_case("x.toml", DEFAULT_CASE, None, &[format!("{key}=1")]).unwrap_err();
        let m = e.message;
        let list = m.split("expected").nth(1).unwrap_or_else(|| panic!("{m}"));
        let list = list.split('\n').next().unwrap_or("");
        list.split('`')
            .skip(1)
            .step_by(2)
            .map(|f| {
                if table.is_empty() {
                    f.to_string()
                } else {
                    format!("{table}.{f}")
                }
            })
            .collect()
    }

    #[test]
    fn the_schema_holds_every_key_the_parser_accepts_and_no_other() {
        let tables: Vec<&str> = KEYS
            .iter()
            .filter_map(|k| k.key.split_once('.').map(|(t, _)| t))
            .collect();
        for table in std::iter::once("").chain(tables.iter().copied()) {
            for f in fields_the_parser_expects(table) {
                if f == "provenance" || tables.contains(&f.as_str()) {
                    continue;
                }
                assert!(
                    key(&f).is_some(),
                    "the parser accepts `{f}`, the schema lacks it"
                );
            }
        }
        for k in KEYS {
            let r = parse_case(
                "x.toml",
                DEFAULT_CASE,
                None,
                &[format!("{}={}", k.key, k.sample)],
            );
            if let Err(e) = r {
                assert!(
                    !e.message.contains("unknown field"),
                    "the schema's `{}` is not a key of the parser: {e}",
                    k.key
                );
            }
        }
    }

    #[test]
    fn the_help_lists_every_key_with_its_choices() {
        let h = help_text();
        for k in KEYS {
            assert!(h.contains(&format!("  {} ", k.key)), "{}", k.key);
            for c in k.choices {
                assert!(h.contains(c));
            }
        }
    }
}
