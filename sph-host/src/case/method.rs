//! Method presets: one key, `method`, picks a known set of numerics, so that a case says
//! "the paper's method" or "the accurate one" instead of a dozen keys, and a reader knows which
//! it ran.
//!
//! A preset only fills keys the case leaves out: a key written in the file or set on the
//! command line wins over it, so every choice stays overridable, and a case that writes all
//! of a preset's keys runs the same with or without it (the paper's cases do, and say
//! `method = "wana2019"`). Without `method` nothing is filled in: the defaults are those of
//! docs/reference/cases.md, as before presets existed.

use crate::error::InputError;

/// One preset: a name and the values it gives, each `(dotted key, TOML value)`.
#[derive(Debug)]
pub struct Preset {
    /// What `method` says (`wana2019`).
    pub name: &'static str,
    /// One line for the docs and `sph run --help`.
    pub summary: &'static str,
    /// The keys it fills, with their values as TOML text.
    pub values: &'static [(&'static str, &'static str)],
    /// The keys a new case copied from a shipped one leaves to the preset (`sph new`), where
    /// the shipped case writes another value.
    pub defining: &'static [&'static str],
}

/// The paper's numerics (Wana et al. 2019 as this solver runs it): Wendland C2 at h = 1.5 dx,
/// laminar viscosity, XSPH 0.5, Shepard's filter every 10 steps, mirror walls with the
/// hydrostatic correction, Verlet with an Euler step every 40.
const WANA2019: &[(&str, &str)] = &[
    ("h_over_dx", "1.5"),
    ("integrator.scheme", "\"verlet\""),
    ("integrator.euler_every", "40"),
    ("viscosity.model", "\"laminar\""),
    ("viscosity.nu", "1.0e-6"),
    ("xsph.eps", "0.5"),
    ("shepard.period", "10"),
    ("shepard.method", "\"shepard\""),
    ("walls.method", "\"ghost\""),
    ("walls.hydrostatic_correction", "true"),
];

/// What was shown to pay for waves that travel, on top of the case's other numerics (the
/// defaults, or what it writes): the first-order (MLS) filter instead of Shepard's, every 10
/// steps, at h = 2 dx (docs/reports/validation.md, "Propagation": the still level holds and
/// crests stay within 2-3 % of linear theory, where the paper's method loses most of them).
const ACCURATE: &[(&str, &str)] = &[
    ("h_over_dx", "2.0"),
    ("shepard.period", "10"),
    ("shepard.method", "\"mls\""),
];

/// Every preset, in the order the docs list them.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "wana2019",
        summary: "the paper's numerics (h = 1.5 dx, Shepard's filter every 10 steps): the paper's cases and figures",
        values: WANA2019,
        defining: &["h_over_dx", "shepard.method"],
    },
    Preset {
        name: "accurate",
        summary: "the MLS filter at h = 2 dx: a still level that holds, waves that keep their height (new cases)",
        values: ACCURATE,
        defining: &["h_over_dx", "shepard.method"],
    },
];

/// The names of the presets, for messages and the schema (`wana2019`, `accurate`).
pub const NAMES: &[&str] = &["wana2019", "accurate"];

/// The preset `name`, if there is one.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The preset a case table asks for (`method = "..."`), `None` without the key; an error
/// naming `source` and `method` for a value that is not text or not a preset's name.
pub fn chosen(source: &str, table: &toml::Table) -> Result<Option<&'static Preset>, InputError> {
    let Some(v) = table.get("method") else {
        return Ok(None);
    };
    let expected = || format!("expected one of {}", NAMES.join(", "));
    let name = v.as_str().ok_or_else(|| InputError {
        file: source.to_string(),
        key: "method".into(),
        message: format!("{} (as text, in quotes)", expected()),
    })?;
    find(name).map(Some).ok_or_else(|| InputError {
        file: source.to_string(),
        key: "method".into(),
        message: format!("`{name}`: {}", expected()),
    })
}

/// The value of the dotted `key` in `table`, if it has one.
pub fn get<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let (head, last) = key.rsplit_once('.').unwrap_or(("", key));
    let inner = head
        .split('.')
        .filter(|p| !p.is_empty())
        .try_fold(table, |t, p| t.get(p)?.as_table())?;
    inner.get(last)
}

/// The keys of `preset` that `table` leaves out, with their values.
pub fn missing(preset: &'static Preset, table: &toml::Table) -> Vec<(&'static str, toml::Value)> {
    preset
        .values
        .iter()
        .filter(|(k, _)| get(table, k).is_none())
        .map(|&(k, v)| (k, parse(v)))
        .collect()
}

/// The keys of `preset` that `table` sets to another value than the preset's, each with the
/// table's value and the preset's (a number written as an integer equals the same float).
pub fn kept(
    preset: &'static Preset,
    table: &toml::Table,
) -> Vec<(&'static str, toml::Value, toml::Value)> {
    preset
        .values
        .iter()
        .filter_map(|&(k, v)| {
            let have = get(table, k)?;
            let want = parse(v);
            (!same(have, &want)).then(|| (k, have.clone(), want))
        })
        .collect()
}

/// Whether two values are the same, numbers compared by value (`2` and `2.0`).
fn same(a: &toml::Value, b: &toml::Value) -> bool {
    let number = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    match (number(a), number(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The note for a case that names `preset` and keeps its own values of some of its keys
/// ([`kept`]); `None` when it keeps none.
pub fn kept_note(
    preset: &'static Preset,
    kept: &[(&'static str, toml::Value, toml::Value)],
) -> Option<String> {
    if kept.is_empty() {
        return None;
    }
    let keys: Vec<String> = kept
        .iter()
        .map(|(k, have, want)| format!("{k} = {have} (the preset's {want})"))
        .collect();
    Some(format!(
        "note: method \"{}\" fills only the keys the case leaves out: the case keeps its own {}; \
         --set them (or remove them from the case) to take the preset's",
        preset.name,
        keys.join(", ")
    ))
}

/// A preset's value as TOML (the values above are valid TOML; the tests parse each).
fn parse(v: &str) -> toml::Value {
    let t: toml::Table = format!("v = {v}").parse().unwrap_or_default();
    t.get("v").cloned().unwrap_or(toml::Value::Boolean(false))
}

/// Fills the keys of the preset `table` asks for that it leaves out; returns the preset, the
/// keys it filled (for the origins of the values) and the note on those the table keeps at
/// another value ([`kept_note`]).
pub fn apply(source: &str, table: &mut toml::Table) -> Result<Option<Applied>, InputError> {
    let Some(preset) = chosen(source, table)? else {
        return Ok(None);
    };
    let note = kept_note(preset, &kept(preset, table));
    let fill = missing(preset, table);
    let mut keys = Vec::with_capacity(fill.len());
    for (k, v) in fill {
        super::apply_override(table, k, v).map_err(|e| InputError {
            file: source.to_string(),
            ..e
        })?;
        keys.push(k);
    }
    Ok(Some(Applied {
        preset,
        filled: keys,
        note,
    }))
}

/// What [`apply`] did.
#[derive(Debug)]
pub struct Applied {
    /// The preset the table names.
    pub preset: &'static Preset,
    /// The keys it filled.
    pub filled: Vec<&'static str>,
    /// The note on the keys the table keeps at another value than the preset's, if any.
    pub note: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_value_is_toml_and_a_schema_key() {
        for p in PRESETS {
            assert!(NAMES.contains(&p.name));
            for (k, v) in p.values {
                let t: Result<toml::Table, _> = format!("v = {v}").parse();
                assert!(t.is_ok(), "{}: {k} = {v}", p.name);
                assert!(
                    crate::case::schema::KEYS.iter().any(|s| s.key == *k),
                    "{}: {k} is not a case key",
                    p.name
                );
            }
        }
        assert_eq!(NAMES.len(), PRESETS.len());
    }

    #[test]
    fn a_preset_fills_only_what_the_case_leaves_out() {
        let mut t: toml::Table = "method = \"accurate\"\nh_over_dx = 1.7\n[shepard]\nperiod = 5\n"
            .parse()
            .unwrap();
        let a = apply("c.toml", &mut t).unwrap().unwrap();
        let (p, keys) = (a.preset, a.filled);
        assert_eq!(p.name, "accurate");
        assert_eq!(t["h_over_dx"].as_float(), Some(1.7));
        assert_eq!(t["shepard"]["period"].as_integer(), Some(5));
        assert_eq!(t["shepard"]["method"].as_str(), Some("mls"));
        assert!(keys.contains(&"shepard.method") && !keys.contains(&"h_over_dx"));
    }

    #[test]
    fn the_note_lists_the_keys_kept_at_another_value() {
        let mut t: toml::Table =
            "method = \"accurate\"\nh_over_dx = 1.5\n[shepard]\nperiod = 10\nmethod = \"mls\"\n"
                .parse()
                .unwrap();
        let note = apply("c.toml", &mut t).unwrap().unwrap().note.unwrap();
        assert!(
            note.contains("h_over_dx = 1.5 (the preset's 2.0)"),
            "{note}"
        );
        assert!(!note.contains("shepard"), "{note}");
        let mut same: toml::Table = "method = \"accurate\"\nh_over_dx = 2\n".parse().unwrap();
        assert!(apply("c.toml", &mut same).unwrap().unwrap().note.is_none());
    }

    #[test]
    fn an_unknown_method_names_the_key_and_the_choices() {
        let mut t: toml::Table = "method = \"fast\"".parse().unwrap();
        let e = apply("c.toml", &mut t).unwrap_err();
        assert_eq!(e.key, "method");
        assert!(e.message.contains("wana2019") && e.message.contains("accurate"));
    }
}
