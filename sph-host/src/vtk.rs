//! ASCII legacy VTK writer for particle snapshots.
//!
//! The legacy `.vtk` POLYDATA format is plain text, needs no library, and is
//! opened directly by ParaView and VisIt: every particle is a point (z = 0)
//! and a one-point VERTICES cell, so it shows without a Glyph filter, with its
//! fields as POINT_DATA. Floats are written with Rust's `{}` Display, the
//! shortest text that reads back to the same `f64`.

use crate::column::Column;
use std::io::{self, Write};

/// A scalar field with one value per point.
pub struct PointField<'a> {
    /// Field name as ParaView shows it (whitespace becomes `_`).
    pub name: &'a str,
    /// One value per point.
    pub values: &'a dyn Column,
}

/// A 2-D vector field with one vector per point (written with z = 0).
pub struct VectorField<'a> {
    /// Field name as ParaView shows it (whitespace becomes `_`).
    pub name: &'a str,
    /// x components, one per point.
    pub x: &'a dyn Column,
    /// y components, one per point.
    pub y: &'a dyn Column,
}

/// Legacy VTK POLYDATA: POINTS (z = 0), one VERTICES cell per point,
/// POINT_DATA with SCALARS (float64, LOOKUP_TABLE default) for each scalar
/// field, VECTORS (z = 0) for each vector field, and an int SCALARS field
/// "kind" from `kinds`, written to `out` as it is made (a snapshot file streams to disk, no
/// copy of its text is held in memory).
///
/// Format version 3.0, which every ParaView reads; the float64 type is
/// spelled `double` as the legacy format requires. The title is made one line
/// (newlines become spaces) of at most 255 bytes. Field names have whitespace
/// replaced by `_` (the legacy reader splits on it); an empty name becomes
/// `field`. Non-finite values are written `nan`, `inf` and `-inf`. An empty
/// `kinds` with points present omits the "kind" field.
///
/// # Panics
///
/// If `y`, a field, or a non-empty `kinds` has a different length from `x`.
pub fn polydata(
    out: &mut dyn Write,
    title: &str,
    x: &dyn Column,
    y: &dyn Column,
    scalars: &[PointField],
    vectors: &[VectorField],
    kinds: &[u8],
) -> io::Result<()> {
    let n = x.len();
    assert_eq!(y.len(), n, "vtk: y has {} values for {n} points", y.len());
    for s in scalars {
        assert_eq!(
            s.values.len(),
            n,
            "vtk: scalar field {:?} has {} values for {n} points",
            s.name,
            s.values.len()
        );
    }
    for v in vectors {
        assert!(
            v.x.len() == n && v.y.len() == n,
            "vtk: vector field {:?} has {}/{} values for {n} points",
            v.name,
            v.x.len(),
            v.y.len()
        );
    }
    let with_kinds = !kinds.is_empty() || n == 0;
    if with_kinds {
        assert_eq!(
            kinds.len(),
            n,
            "vtk: kinds has {} values for {n} points",
            kinds.len()
        );
    }

    out.write_all(b"# vtk DataFile Version 3.0\n")?;
    out.write_all(title_line(title).as_bytes())?;
    out.write_all(b"\nASCII\nDATASET POLYDATA\n")?;
    writeln!(out, "POINTS {n} double")?;
    for i in 0..n {
        writeln!(out, "{} {} 0", fnum(x.at(i)), fnum(y.at(i)))?;
    }
    writeln!(out, "VERTICES {n} {}", 2 * n)?;
    for i in 0..n {
        writeln!(out, "1 {i}")?;
    }
    writeln!(out, "POINT_DATA {n}")?;
    for s in scalars {
        writeln!(
            out,
            "SCALARS {} double 1\nLOOKUP_TABLE default",
            field_name(s.name)
        )?;
        for i in 0..n {
            writeln!(out, "{}", fnum(s.values.at(i)))?;
        }
    }
    for v in vectors {
        writeln!(out, "VECTORS {} double", field_name(v.name))?;
        for i in 0..n {
            writeln!(out, "{} {} 0", fnum(v.x.at(i)), fnum(v.y.at(i)))?;
        }
    }
    if with_kinds {
        out.write_all(b"SCALARS kind int 1\nLOOKUP_TABLE default\n")?;
        for &k in kinds {
            writeln!(out, "{k}")?;
        }
    }
    Ok(())
}

/// A float as the shortest round-trip text, with non-finite values in the
/// spelling C's `strtod` reads.
fn fnum(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{v}")
    }
}

/// The title on one line of at most 255 bytes (cut at a char boundary).
fn title_line(title: &str) -> String {
    let mut t: String = title
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if t.len() > 255 {
        let mut cut = 255;
        while !t.is_char_boundary(cut) {
            cut -= 1;
        }
        t.truncate(cut);
    }
    t
}

/// A field name the legacy reader takes as one token.
fn field_name(name: &str) -> String {
    let s: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_whitespace() || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if s.is_empty() {
        "field".to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `write` writes, as text.
    fn text(write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> String {
        let mut out = Vec::new();
        write(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    fn sample() -> String {
        let x = [0.0, 0.1 + 0.2, -1.5e-7];
        let y = [1.0, 2.0, 1e300];
        let p = [101325.0, f64::NAN, -0.0];
        let rho = [1000.0, 999.5, 1000.25];
        let vx = [0.5, -0.25, 0.0];
        let vy = [1.0 / 3.0, 0.0, f64::INFINITY];
        text(|w| {
            polydata(
                w,
                "dam break\nt = 0.5 s",
                &x,
                &y,
                &[
                    PointField {
                        name: "pressure",
                        values: &p,
                    },
                    PointField {
                        name: "density rho",
                        values: &rho,
                    },
                ],
                &[VectorField {
                    name: "velocity",
                    x: &vx,
                    y: &vy,
                }],
                &[0, 1, 2],
            )
        })
    }

    /// The lines after the header line that starts with `key`.
    fn section<'a>(text: &'a str, key: &str, count: usize) -> (Vec<&'a str>, Vec<&'a str>) {
        let lines: Vec<&str> = text.lines().collect();
        let at = lines
            .iter()
            .position(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("no {key}"));
        let header = lines[at].split_whitespace().collect();
        (header, lines[at + 1..at + 1 + count].to_vec())
    }

    #[test]
    fn header_counts_match() {
        let t = sample();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[0], "# vtk DataFile Version 3.0");
        assert_eq!(lines[1], "dam break t = 0.5 s");
        assert_eq!(lines[2], "ASCII");
        assert_eq!(lines[3], "DATASET POLYDATA");
        let (h, pts) = section(&t, "POINTS", 3);
        assert_eq!(h, ["POINTS", "3", "double"]);
        assert!(pts
            .iter()
            .all(|l| l.split_whitespace().count() == 3 && l.ends_with(" 0")));
        let (h, cells) = section(&t, "VERTICES", 3);
        assert_eq!(h, ["VERTICES", "3", "6"]);
        assert_eq!(cells, ["1 0", "1 1", "1 2"]);
        assert!(t.contains("POINT_DATA 3\n"));
        assert!(t.contains("SCALARS pressure double 1\nLOOKUP_TABLE default\n"));
        assert!(t.contains("SCALARS density_rho double 1\n"));
        assert!(t.contains("VECTORS velocity double\n"));
        let (_, kinds) = section(&t, "SCALARS kind int 1", 4);
        assert_eq!(kinds, ["LOOKUP_TABLE default", "0", "1", "2"]);
        // Every data line after the header is accounted for.
        assert_eq!(
            lines.len(),
            4 + 1 + 3 + 1 + 3 + 1 + 2 * (2 + 3) + (1 + 3) + (2 + 3)
        );
        assert!(t.ends_with("2\n"));
    }

    #[test]
    fn values_round_trip() {
        let t = sample();
        let (_, pts) = section(&t, "POINTS", 3);
        let read: Vec<Vec<f64>> = pts
            .iter()
            .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
            .collect();
        assert_eq!(read[1][0], 0.1 + 0.2);
        assert_eq!(read[2][0], -1.5e-7);
        assert_eq!(read[2][1], 1e300);
        let (_, p) = section(&t, "SCALARS pressure", 4);
        assert_eq!(p[1].parse::<f64>().unwrap(), 101325.0);
        assert_eq!(p[2], "nan");
        assert!(p[3].parse::<f64>().unwrap() == 0.0);
        let (_, v) = section(&t, "VECTORS velocity", 3);
        assert_eq!(v[0], format!("0.5 {} 0", 1.0 / 3.0));
        assert_eq!(
            v[0].split(' ').nth(1).unwrap().parse::<f64>().unwrap(),
            1.0 / 3.0
        );
        assert_eq!(v[2], "0 inf 0");
    }

    #[test]
    fn title_is_one_bounded_line() {
        let long = "é".repeat(300);
        let t = text(|w| polydata(w, &format!("a\r\n{long}"), &[], &[], &[], &[], &[]));
        let title = t.lines().nth(1).unwrap();
        assert!(title.len() <= 255 && title.starts_with("a  é"));
        assert!(t.contains("POINTS 0 double\nVERTICES 0 0\nPOINT_DATA 0\n"));
    }

    #[test]
    fn kinds_may_be_omitted() {
        let t = text(|w| {
            polydata(
                w,
                "",
                &[1.0],
                &[2.0],
                &[PointField {
                    name: "",
                    values: &[3.0],
                }],
                &[],
                &[],
            )
        });
        assert!(t.contains("SCALARS field double 1"));
        assert!(!t.contains("kind"));
    }

    #[test]
    #[should_panic(expected = "scalar field")]
    fn length_mismatch_panics() {
        text(|w| {
            polydata(
                w,
                "",
                &[1.0, 2.0],
                &[1.0, 2.0],
                &[PointField {
                    name: "p",
                    values: &[1.0],
                }],
                &[],
                &[0, 0],
            )
        });
    }
}
