//! `summary.json`: the rows of `summary.csv` with typed values, for readers that want numbers
//! as numbers (`json.load`, `pandas.read_json(..., typ="series")`) rather than the CSV's
//! `key,value` table of text.
//!
//! Each value is a number when it reads as one (an integer when it has no fraction or
//! exponent), `true`/`false` a boolean, `nan` and infinities `null` (JSON has no NaN), and
//! text otherwise; the keys that hold names (the case, the status, the hash, ...) stay text
//! whatever they look like. `effects` is a table of its `name=value` pairs, each typed the
//! same way. The keys keep the order of `summary.csv`.

use serde_json::{Map, Number, Value};

/// The file name in an output folder.
pub const JSON: &str = "summary.json";

/// Keys whose values are names, never numbers (a case named `0001` stays `"0001"`).
const TEXT_KEYS: [&str; 8] = [
    "case",
    "status",
    "precision",
    "vector_path",
    "state_hash",
    "gauge_level",
    "gauge_detector",
    "gauge_eta",
];

/// A summary value as JSON (see the module documentation).
pub fn typed(v: &str) -> Value {
    match v {
        "true" => return Value::Bool(true),
        "false" => return Value::Bool(false),
        _ => {}
    }
    if let Ok(i) = v.parse::<i64>() {
        return Value::Number(i.into());
    }
    match v.parse::<f64>() {
        Ok(x) => Number::from_f64(x).map_or(Value::Null, Value::Number),
        Err(_) => Value::String(v.to_string()),
    }
}

/// The `effects` value (`name=value` pairs joined by `;`) as a table.
pub fn effects_table(effects: &str) -> Value {
    let mut m = Map::new();
    for pair in effects.split(';').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        m.insert(k.to_string(), typed(v));
    }
    Value::Object(m)
}

/// The text of `summary.json` for the rows of `summary.csv`.
pub fn json(rows: &[(String, String)]) -> String {
    let mut m = Map::new();
    for (k, v) in rows {
        let value = if k == "effects" {
            effects_table(v)
        } else if TEXT_KEYS.contains(&k.as_str()) {
            Value::String(v.clone())
        } else {
            typed(v)
        };
        m.insert(k.clone(), value);
    }
    let mut s = serde_json::to_string_pretty(&Value::Object(m)).expect("a JSON value");
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_typed_and_names_stay_text() {
        let rows: Vec<(String, String)> = [
            ("case", "0001"),
            ("steps", "120"),
            ("dx", "0.012"),
            ("amplitude_wg1", "nan"),
            (
                "effects",
                "precision=f64;xsph=0.5;gauges=8;hydrostatic_ghosts=true",
            ),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
        let v: Value = serde_json::from_str(&json(&rows)).unwrap();
        assert_eq!(v["case"], "0001");
        assert_eq!(v["steps"], 120);
        assert_eq!(v["dx"], 0.012);
        assert!(v["amplitude_wg1"].is_null());
        assert_eq!(v["effects"]["xsph"], 0.5);
        assert_eq!(v["effects"]["gauges"], 8);
        assert_eq!(v["effects"]["precision"], "f64");
        assert_eq!(v["effects"]["hydrostatic_ghosts"], true);
    }
}
