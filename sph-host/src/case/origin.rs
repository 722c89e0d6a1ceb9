//! Where each value of a case came from, so that a message names it: the case file and the
//! line of the key, a `--set KEY=VALUE`, `--dx` or `--t-end`, the default run's own overrides,
//! or the default (the key is in neither). [`Origins::locate`] rewrites an [`InputError`] about
//! a case to name that origin; [`bound`] adds the bound a range check failed against.

use crate::case::Case;

use crate::error::InputError;
use sph_kernel::SceneConfig;

/// The origins of a case's values.
#[derive(Debug, Clone, Default)]
pub struct Origins {
    /// The case's source as its messages name it (a file, or a built-in case).
    source: String,
    /// Each key written in the case file, with its line (1-based).
    lines: Vec<(String, usize)>,
    /// Each key set from the command line (or by the default run), with how.
    set: Vec<(String, String)>,
}

/// The dotted keys of a TOML text with the line each is written on: `key = ...` lines under
/// their `[table]` header (inline tables and multi-line arrays count at their first line).
pub fn key_lines(text: &str) -> Vec<(String, usize)> {
    let mut table = String::new();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if let Some(h) = l.strip_prefix('[').and_then(|h| h.split(']').next()) {
            table = h.trim().to_string();
            continue;
        }
        let Some((k, _)) = l.split_once('=') else {
            continue;
        };
        let k = k.trim().trim_matches('"');
        if k.is_empty() || k.starts_with('#') || k.contains(char::is_whitespace) {
            continue;
        }
        let key = if table.is_empty() {
            k.to_string()
        } else {
            format!("{table}.{k}")
        };
        out.push((key, i + 1));
    }
    out
}

impl Origins {
    /// The origins of a case read from `source` with `text`, then `overrides` (`KEY=VALUE`).
    pub fn new(source: &str, text: &str, overrides: &[String]) -> Self {
        let mut o = Origins {
            source: source.to_string(),
            lines: key_lines(text),
            set: Vec::new(),
        };
        for s in overrides {
            if let Some((k, _)) = s.split_once('=') {
                o.set(k.trim(), format!("--set {s}"));
            }
        }
        o.preset_keys(text, overrides);
        o
    }

    /// The keys a method preset filled in (those neither the file nor an override sets) come
    /// from `method = "NAME"`.
    fn preset_keys(&mut self, text: &str, overrides: &[String]) {
        let mut table: toml::Table = text.parse().unwrap_or_default();
        let mut method = table.remove("method");
        for s in overrides {
            if let Some(("method", v)) = s.split_once('=').map(|(k, v)| (k.trim(), v.trim())) {
                method = Some(toml::Value::String(v.trim_matches('"').to_string()));
            }
        }
        let Some(preset) = method
            .as_ref()
            .and_then(|m| m.as_str())
            .and_then(crate::case::method::find)
        else {
            return;
        };
        for (k, _) in preset.values {
            let written = self.lines.iter().any(|(l, _)| l == k);
            let set = self.set.iter().any(|(l, _)| l == k);
            if !written && !set {
                self.set(k, format!("method = \"{}\"", preset.name));
            }
        }
    }

    /// Records that `key` was set by `how` (replacing an earlier origin).
    pub fn set(&mut self, key: &str, how: String) {
        self.set.retain(|(k, _)| k != key);
        self.set.push((key.to_string(), how));
    }

    /// Where `key`'s value came from: `--dx 0.05`, `--set dx=0.05`, `FILE line 7`, or the
    /// default.
    pub fn of(&self, key: &str) -> String {
        if let Some((_, how)) = self.set.iter().find(|(k, _)| k == key) {
            return how.clone();
        }
        if let Some((_, line)) = self.lines.iter().find(|(k, _)| k == key) {
            return format!("{} line {line}", self.source);
        }
        format!("{} (the default of {key})", self.source)
    }

    /// `e` (an error about this case's key) naming where the value came from: the case and the
    /// option that set it (`CASE (--dx 0.05)`), the file and line, or the default.
    pub fn locate(&self, e: InputError) -> InputError {
        let ours = e.file == self.source || e.file.starts_with(&format!("{} (", self.source));
        // Keys such as `probes.points[2]` are written as `probes.points`.
        let key = e.key.split('[').next().unwrap_or("").to_string();
        if !ours || key.is_empty() || key.starts_with("line ") {
            return e;
        }
        // The case first (a message always starts with it), then the option that set the key.
        let from_cli = self.set.iter().any(|(k, _)| *k == key);
        let file = if from_cli {
            format!("{} ({})", self.source, self.of(&key))
        } else {
            self.of(&key)
        };
        InputError { file, ..e }
    }
}

impl Case {
    /// Marks the values of `overrides` (`KEY=VALUE`) as set by `who` (the default run's own
    /// settings are not the user's `--set`).
    pub fn with_defaults_from(mut self, who: &str, overrides: &[&str]) -> Case {
        for s in overrides {
            if let Some((k, _)) = s.split_once('=') {
                self.origins.set(k, format!("{who}: {s}"));
            }
        }
        self
    }

    /// `e` naming where its key's value came from ([`Origins::locate`]).
    pub fn locate(&self, e: InputError) -> InputError {
        self.origins.locate(e)
    }
}

/// Adds to a refused scene's message the dimension at fault and the bound, for the range
/// checks whose message alone does not say them (the spacing against the tank and the depth).
pub fn bound(cfg: &SceneConfig<'_>, e: &mut InputError) {
    let h = cfg.h_over_dx * cfg.dx;
    if e.key == "dx" && e.message.contains("8 smoothing lengths") {
        let mut parts = Vec::new();
        for (name, v) in [
            ("tank.length", cfg.tank_length),
            ("tank.height", cfg.tank_height),
        ] {
            if v < 8.0 * h {
                parts.push(format!("{name} = {v} m is less than 8 h = {} m", 8.0 * h));
            }
        }
        let smallest = cfg.tank_length.min(cfg.tank_height);
        e.message = format!(
            "{}: {} (h = h_over_dx dx = {} x {} m); expected dx < {} m",
            e.message,
            parts.join(", "),
            cfg.h_over_dx,
            cfg.dx,
            smallest / (8.0 * cfg.h_over_dx)
        );
    } else if e.key == "fluid.depth" && e.message.contains(">= 2 dx") {
        e.message = format!(
            "{}: fluid.depth = {} m, 2 dx = {} m; expected dx <= {} m",
            e.message,
            cfg.depth,
            2.0 * cfg.dx,
            cfg.depth / 2.0
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_found_on_their_lines() {
        let t = "name = \"a\"\ndx = 0.1 # m\n\n[tank]\nlength = 3.0\n# x = 1\n[run]\nt_end = 1\n";
        assert_eq!(
            key_lines(t),
            [
                ("name".to_string(), 1),
                ("dx".to_string(), 2),
                ("tank.length".to_string(), 5),
                ("run.t_end".to_string(), 8)
            ]
        );
        let mut o = Origins::new("c.toml", t, &["cfl=2".into()]);
        assert_eq!(o.of("dx"), "c.toml line 2");
        assert_eq!(o.of("cfl"), "--set cfl=2");
        o.set("dx", "--dx 0.5".into());
        assert_eq!(o.of("dx"), "--dx 0.5");
        assert_eq!(o.of("rho0"), "c.toml (the default of rho0)");
    }
}
