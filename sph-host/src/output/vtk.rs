//! ParaView-native particle snapshots: VTK XML PolyData (`.vtp`) and a `.pvd` collection.
//!
//! A snapshot is two files, like DualSPHysics's PartFluid and PartBound: `STEM_fluid.vtp`
//! (the fluid particles) and `STEM_boundary.vtp` (the ghost and dummy points of the step).
//! Every point is also a one-point vertex cell, so ParaView shows the particles without a
//! Glyph filter. Arrays are binary: each one base64-encoded with its `UInt32` byte-count
//! header in front, inline (`format="binary"`), little-endian, which is valid XML (readers that
//! parse the file as XML accept it, unlike appended raw data). The time and the step are in
//! the file's `FieldData` (`TimeValue`, `step`); `snapshots.pvd` lists every snapshot of the
//! run with its simulated time, so ParaView plays the run as a time series.
//!
//! Files stream to their writer as they are made: no copy of a field is held in memory.

use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;
use sph_plot::column::Column;
use std::io::{self, Write};

/// A scalar field with one value per point (written as `Float64`).
pub struct PointField<'a> {
    /// Array name as ParaView shows it.
    pub name: &'a str,
    /// One value per point.
    pub values: &'a dyn Column,
}

/// A 2-D vector field with one vector per point (written with three components, z = 0).
pub struct VectorField<'a> {
    /// Array name as ParaView shows it.
    pub name: &'a str,
    /// x components, one per point.
    pub x: &'a dyn Column,
    /// y components, one per point.
    pub y: &'a dyn Column,
}

/// An integer field with one value per point (written as `Int32`).
pub struct IdField<'a> {
    /// Array name as ParaView shows it.
    pub name: &'a str,
    /// Value of point `i`.
    pub values: &'a dyn Fn(usize) -> i32,
}

/// One binary array: the byte count as a little-endian `u32`, then the values, base64-encoded
/// as one stream.
fn binary_array(
    out: &mut dyn Write,
    head: &str,
    bytes: usize,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let count = u32::try_from(bytes).map_err(|_| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            "vtp: an array of more than 4 GiB",
        )
    })?;
    write!(out, "        <DataArray {head} format=\"binary\">")?;
    {
        let mut enc = EncoderWriter::new(&mut *out, &STANDARD);
        enc.write_all(&count.to_le_bytes())?;
        fill(&mut enc)?;
        enc.finish()?;
    }
    writeln!(out, "</DataArray>")
}

/// Escapes text for an XML attribute value.
fn attr(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            c if c.is_control() => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// Writes VTK XML PolyData to `out`: points (x, y, 0), one vertex cell per point, the integer
/// fields, the scalar fields and the vector fields as point data, and the simulated time `t`
/// \[s\] and `step` as field data (`TimeValue`, `step`).
///
/// # Panics
///
/// If `y` or a field has a different length from `x`.
#[allow(clippy::too_many_arguments)]
pub fn polydata(
    out: &mut dyn Write,
    t: f64,
    step: u64,
    x: &dyn Column,
    y: &dyn Column,
    ids: &[IdField],
    scalars: &[PointField],
    vectors: &[VectorField],
) -> io::Result<()> {
    let n = x.len();
    assert_eq!(y.len(), n, "vtp: y has {} values for {n} points", y.len());
    for s in scalars {
        assert_eq!(
            s.values.len(),
            n,
            "vtp: field {:?} has {} values",
            s.name,
            s.values.len()
        );
    }
    for v in vectors {
        assert!(
            v.x.len() == n && v.y.len() == n,
            "vtp: vector field {:?} has {}/{} values for {n} points",
            v.name,
            v.x.len(),
            v.y.len()
        );
    }
    let n32 = i32::try_from(n)
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "vtp: more than 2^31 points"))?;
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt32\">"
    )?;
    writeln!(out, "  <PolyData>")?;
    writeln!(out, "    <FieldData>")?;
    writeln!(
        out,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{t:?}</DataArray>"
    )?;
    writeln!(
        out,
        "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{step}</DataArray>"
    )?;
    writeln!(out, "    </FieldData>")?;
    writeln!(
        out,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    )?;
    let scalars_attr = scalars
        .first()
        .map(|s| format!(" Scalars=\"{}\"", attr(s.name)))
        .unwrap_or_default();
    let vectors_attr = vectors
        .first()
        .map(|v| format!(" Vectors=\"{}\"", attr(v.name)))
        .unwrap_or_default();
    writeln!(out, "      <PointData{scalars_attr}{vectors_attr}>")?;
    for f in ids {
        binary_array(
            out,
            &format!("type=\"Int32\" Name=\"{}\"", attr(f.name)),
            4 * n,
            |w| (0..n).try_for_each(|i| w.write_all(&(f.values)(i).to_le_bytes())),
        )?;
    }
    for s in scalars {
        binary_array(
            out,
            &format!("type=\"Float64\" Name=\"{}\"", attr(s.name)),
            8 * n,
            |w| (0..n).try_for_each(|i| w.write_all(&s.values.at(i).to_le_bytes())),
        )?;
    }
    for v in vectors {
        binary_array(
            out,
            &format!(
                "type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\"",
                attr(v.name)
            ),
            24 * n,
            |w| {
                (0..n).try_for_each(|i| {
                    w.write_all(&v.x.at(i).to_le_bytes())?;
                    w.write_all(&v.y.at(i).to_le_bytes())?;
                    w.write_all(&0f64.to_le_bytes())
                })
            },
        )?;
    }
    writeln!(out, "      </PointData>")?;
    writeln!(out, "      <Points>")?;
    binary_array(
        out,
        "type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"",
        24 * n,
        |w| {
            (0..n).try_for_each(|i| {
                w.write_all(&x.at(i).to_le_bytes())?;
                w.write_all(&y.at(i).to_le_bytes())?;
                w.write_all(&0f64.to_le_bytes())
            })
        },
    )?;
    writeln!(out, "      </Points>")?;
    writeln!(out, "      <Verts>")?;
    binary_array(out, "type=\"Int32\" Name=\"connectivity\"", 4 * n, |w| {
        (0..n32).try_for_each(|i| w.write_all(&i.to_le_bytes()))
    })?;
    binary_array(out, "type=\"Int32\" Name=\"offsets\"", 4 * n, |w| {
        (1..=n32).try_for_each(|i| w.write_all(&i.to_le_bytes()))
    })?;
    writeln!(out, "      </Verts>")?;
    writeln!(out, "    </Piece>")?;
    writeln!(out, "  </PolyData>")?;
    writeln!(out, "</VTKFile>")
}

/// One snapshot in a collection: its simulated time \[s\] and the files of its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct CollectionEntry {
    /// Simulated time \[s\].
    pub t: f64,
    /// File names relative to the collection, one per part (fluid, boundary).
    pub files: Vec<String>,
}

/// Writes a `.pvd` collection: every entry's files as parts (part 0, 1, ...) at its time.
pub fn collection(out: &mut dyn Write, entries: &[CollectionEntry]) -> io::Result<()> {
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(out, "  <Collection>")?;
    for e in entries {
        for (part, f) in e.files.iter().enumerate() {
            writeln!(
                out,
                "    <DataSet timestep=\"{:?}\" group=\"\" part=\"{part}\" file=\"{}\"/>",
                e.t,
                attr(f)
            )?;
        }
    }
    writeln!(out, "  </Collection>")?;
    writeln!(out, "</VTKFile>")
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine;

    fn sample() -> String {
        let x = [0.5, 1.5];
        let y = [0.25, -0.125];
        let p = [100.0, 200.0];
        let id = |i: usize| 10 + i as i32;
        let mut v = Vec::new();
        polydata(
            &mut v,
            1.25,
            7,
            &x,
            &y,
            &[IdField {
                name: "id",
                values: &id,
            }],
            &[PointField {
                name: "pressure",
                values: &p,
            }],
            &[VectorField {
                name: "velocity",
                x: &p,
                y: &x,
            }],
        )
        .unwrap();
        String::from_utf8(v).unwrap()
    }

    fn array<'a>(text: &'a str, name: &str) -> &'a str {
        let key = format!("Name=\"{name}\"");
        let line = text.lines().find(|l| l.contains(&key)).unwrap();
        let start = line.find('>').unwrap() + 1;
        let end = line.rfind("</DataArray>").unwrap();
        &line[start..end]
    }

    #[test]
    fn arrays_decode_to_their_values_with_a_byte_count() {
        let text = sample();
        let b = STANDARD.decode(array(&text, "pressure")).unwrap();
        assert_eq!(u32::from_le_bytes(b[..4].try_into().unwrap()), 16);
        let v: Vec<f64> = b[4..]
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(v, [100.0, 200.0]);
        let b = STANDARD.decode(array(&text, "id")).unwrap();
        assert_eq!(&b[4..], [10, 0, 0, 0, 11, 0, 0, 0]);
        let b = STANDARD.decode(array(&text, "Points")).unwrap();
        let v: Vec<f64> = b[4..]
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(v, [0.5, 0.25, 0.0, 1.5, -0.125, 0.0]);
        assert_eq!(array(&text, "TimeValue"), "1.25");
        assert_eq!(array(&text, "step"), "7");
    }

    #[test]
    fn collection_lists_every_part_at_its_time() {
        let mut v = Vec::new();
        let e = CollectionEntry {
            t: 0.5,
            files: vec!["a_fluid.vtp".into(), "a_boundary.vtp".into()],
        };
        collection(&mut v, &[e]).unwrap();
        let s = String::from_utf8(v).unwrap();
        assert!(s.contains("timestep=\"0.5\" group=\"\" part=\"1\" file=\"a_boundary.vtp\""));
    }

    #[test]
    #[should_panic(expected = "vtp: y has")]
    fn length_mismatch_panics() {
        let mut v = Vec::new();
        let _ = polydata(&mut v, 0.0, 0, &[1.0, 2.0], &[1.0], &[], &[], &[]);
    }
}
