//! Minimal, dependency-free SVG plotting for run reports: grids of line and
//! scatter charts ([`panels_svg`]) and particle fields coloured by a value
//! ([`field_svg`]).
//!
//! Why SVG rather than PNG: a rasterised PNG depends on the fonts (and font
//! rendering) of the machine that draws it, so its bytes vary from machine to
//! machine and cannot be compared or hashed. SVG is plain text that only names
//! the generic `sans-serif` family, comes out byte-identical wherever it is
//! produced, stays small, and opens in any web browser: results can be looked
//! at without ParaView or a plotting stack. Everything here is computed in
//! code (ticks, colormap, layout); numbers are written with limited precision
//! and never as NaN or infinity.

#![deny(missing_docs)]

pub mod column;

use crate::column::Column;
use std::fmt::Write as _;

/// One line (or scatter) series of a [`Panel`].
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text; a series with an empty label gets no legend entry.
    pub label: String,
    /// Abscissae; only the first `min(x.len(), y.len())` points are used.
    pub x: Vec<f64>,
    /// Ordinates, paired with `x`. A non-finite value (or one `<= 0` on a log
    /// axis) breaks the line there.
    pub y: Vec<f64>,
    /// Draw the line dashed.
    pub dashed: bool,
    /// Draw a small circle at each point, as for a scatter plot. A series with
    /// markers has no connecting line unless `dashed` is also set, in which
    /// case a dashed line joins the markers.
    pub markers: bool,
    /// Any SVG colour (`"#1f77b4"`, `"black"`); `None` takes the next colour
    /// of a fixed palette of distinguishable colours.
    pub color: Option<String>,
}

/// One chart of a [`panels_svg`] figure: axes, ticks, labels, title, legend.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title drawn above the chart (may be empty).
    pub title: String,
    /// Label of the horizontal axis (may be empty).
    pub x_label: String,
    /// Label of the vertical axis (may be empty).
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Logarithmic horizontal axis: values `<= 0` are skipped.
    pub log_x: bool,
    /// Logarithmic vertical axis: values `<= 0` are skipped.
    pub log_y: bool,
    /// Fixed horizontal range; `None` fits the data with a small margin.
    pub x_range: Option<(f64, f64)>,
    /// Fixed vertical range; `None` fits the data with a small margin.
    pub y_range: Option<(f64, f64)>,
}

/// Default series colours (matplotlib's "tab10").
const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// matplotlib's viridis at 11 evenly spaced stops; interpolated linearly.
const VIRIDIS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

const PANEL_W: f64 = 480.0;
const PANEL_H: f64 = 330.0;
const TICK_FONT: f64 = 11.0;
const LABEL_FONT: f64 = 12.0;
const TITLE_FONT: f64 = 13.0;
const FIG_TITLE_FONT: f64 = 16.0;
const TEXT_COLOR: &str = "#222222";
const AXIS_COLOR: &str = "#444444";
const GRID_COLOR: &str = "#e3e3e3";
const MINOR_GRID_COLOR: &str = "#f1f1f1";
/// Colour of field particles whose value is not finite.
const MISSING_COLOR: &str = "#b0b0b0";
/// Pixel coordinates are clamped to this magnitude before use.
const MAX_PX: f64 = 1e7;

// ---------------------------------------------------------------- helpers

/// A number for the SVG: at most two decimals, trailing zeros trimmed,
/// never NaN or infinite.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".to_string();
    }
    trim_zeros(format!("{v:.2}"))
}

/// Drops trailing zeros of a decimal number (and the point), and "-0".
fn trim_zeros(mut s: String) -> String {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".to_string();
    }
    s
}

/// Escapes text for XML content and attribute values.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' => out.push(' '),
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

/// Estimated rendered width of `s` in a sans-serif font of `size` pixels.
fn text_width(s: &str, size: f64) -> f64 {
    s.chars().count() as f64 * size * 0.6
}

/// `s` cut (with an ellipsis) to fit an estimated `max` pixels at `size`. A trailing unit
/// (`... [m]`) is kept whole: the text before it is cut instead, so that a long axis label
/// still says what it is measured in.
fn fit_text(s: &str, size: f64, max: f64) -> String {
    if text_width(s, size) <= max {
        return s.to_string();
    }
    let keep = ((max / (size * 0.6)) as usize).saturating_sub(1);
    let unit = s
        .rfind(" [")
        .filter(|_| s.ends_with(']'))
        .map(|i| &s[i..])
        .filter(|u| u.chars().count() + 4 <= keep);
    let body = unit.map_or(s, |u| &s[..s.len() - u.len()]);
    let keep = keep - unit.map_or(0, |u| u.chars().count());
    let mut t: String = body.chars().take(keep).collect();
    t.push('\u{2026}');
    t.push_str(unit.unwrap_or(""));
    t
}

/// Clamps a pixel coordinate; `None` if it is not a number.
fn px_ok(v: f64) -> Option<f64> {
    if v.is_nan() {
        None
    } else {
        Some(v.clamp(-MAX_PX, MAX_PX))
    }
}

/// Hash of the inputs for element ids that do not collide when several
/// figures are inlined in one HTML page (FNV-1a).
fn id_hash(parts: &[&str], n: usize) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for b in parts
        .iter()
        .flat_map(|p| p.bytes().chain(std::iter::once(0)))
        .chain(n.to_le_bytes())
    {
        h ^= u32::from(b);
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// ColorBrewer's RdBu at 11 stops, blue (negative) to red (positive), white in the middle: the
/// diverging map of signed fields, centred on zero.
const RDBU: [(u8, u8, u8); 11] = [
    (0x05, 0x30, 0x61),
    (0x21, 0x66, 0xac),
    (0x43, 0x93, 0xc3),
    (0x92, 0xc5, 0xde),
    (0xd1, 0xe5, 0xf0),
    (0xf7, 0xf7, 0xf7),
    (0xfd, 0xdb, 0xc7),
    (0xf4, 0xa5, 0x82),
    (0xd6, 0x60, 0x4d),
    (0xb2, 0x18, 0x2b),
    (0x67, 0x00, 0x1f),
];

/// The colour of `stops` (evenly spaced, interpolated linearly) at `t` in `[0, 1]` (clamped;
/// NaN gives the low end).
fn map_color(stops: &[(u8, u8, u8); 11], t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (stops.len() - 1) as f64;
    let i = (s.floor() as usize).min(stops.len() - 2);
    let f = s - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn svg_open(out: &mut String, w: f64, h: f64) {
    let (w, h) = (num(w), num(h));
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" fill=\"{TEXT_COLOR}\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n"
    );
}

/// Text element; `anchor` is "start", "middle" or "end"; `extra` holds more
/// attributes (with a leading space) and `body` is already-escaped content.
fn text_el(out: &mut String, x: f64, y: f64, size: f64, anchor: &str, extra: &str, body: &str) {
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\"{extra}>{body}</text>",
        num(x),
        num(y),
        num(size)
    );
}

// ---------------------------------------------------------------- ticks

/// The "nice" step (1, 2, 2.5 or 5 times a power of ten) nearest to
/// `span / target`.
fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 2.25 {
        2.0
    } else if f < 3.5 {
        2.5
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Multiples of a nice step inside `[lo, hi]`, with the step.
fn linear_values(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, target);
    let k0 = (lo / step - 1e-9).ceil();
    let k1 = (hi / step + 1e-9).floor();
    if !(k0.is_finite() && k1.is_finite()) || k1 < k0 || k1 - k0 > 1000.0 {
        return (Vec::new(), step);
    }
    let vals = (k0 as i64..=k1 as i64).map(|k| k as f64 * step).collect();
    (vals, step)
}

/// Decimals needed to write multiples of `step` exactly.
fn decimals_for(step: f64) -> usize {
    let mut d = 0;
    while d < 12 {
        let s = step * 10f64.powi(d as i32);
        if (s - s.round()).abs() <= 1e-6 * s.abs() {
            break;
        }
        d += 1;
    }
    d
}

/// Labels for tick values that are multiples of `step`, all with the same
/// number of decimals (scientific notation for very large or small values).
fn format_ticks(vals: &[f64], step: f64) -> Vec<String> {
    let max = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if max >= 1e5 || (max > 0.0 && max < 1e-3) {
        let e = max.log10().floor();
        let p = decimals_for(step / 10f64.powf(e)).min(6);
        vals.iter()
            .map(|&v| if v == 0.0 { "0".to_string() } else { sci(v, p) })
            .collect()
    } else {
        let d = decimals_for(step);
        vals.iter()
            .map(|&v| trim_neg_zero(format!("{v:.d$}")))
            .collect()
    }
}

fn trim_neg_zero(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Scientific notation with `p` mantissa decimals, trailing zeros trimmed:
/// `1.5e-4`.
fn sci(v: f64, p: usize) -> String {
    let s = format!("{v:.p$e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_zeros(m.to_string())),
        None => s,
    }
}

/// A readable label for an arbitrary value, about `sig` significant digits.
fn format_general(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".to_string();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return sci(v, sig.saturating_sub(1));
    }
    let mag = a.log10().floor() as i32;
    let d = (sig as i32 - 1 - mag).clamp(0, 12) as usize;
    trim_neg_zero(trim_zeros(format!("{v:.d$}")))
}

/// A tick label: plain text or a power of ten drawn with a superscript.
#[derive(Clone, Debug, PartialEq)]
enum TickLabel {
    Plain(String),
    Pow10(i32),
}

impl TickLabel {
    fn width(&self, size: f64) -> f64 {
        match self {
            TickLabel::Plain(s) => text_width(s, size),
            TickLabel::Pow10(e) => text_width("10", size) + text_width(&e.to_string(), size * 0.75),
        }
    }

    fn body(&self, size: f64) -> String {
        match self {
            TickLabel::Plain(s) => esc(s),
            TickLabel::Pow10(e) => {
                let exp = if *e < 0 {
                    format!("\u{2212}{}", e.unsigned_abs())
                } else {
                    e.to_string()
                };
                format!(
                    "10<tspan dy=\"-0.45em\" font-size=\"{}\">{exp}</tspan>",
                    num(size * 0.75)
                )
            }
        }
    }
}

/// One axis in transformed units (log10 of the value on a log axis),
/// `lo < hi`, both finite.
#[derive(Clone, Copy, Debug)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
}

/// Major ticks (transformed position, label) and minor grid positions.
#[derive(Debug, Default)]
struct Ticks {
    major: Vec<(f64, TickLabel)>,
    minor: Vec<f64>,
}

impl Axis {
    /// Transformed value, or `None` if it cannot be drawn on this axis.
    fn tf(&self, v: f64) -> Option<f64> {
        tf(v, self.log)
    }

    /// Position in `[0, 1]` over the axis for a transformed value.
    fn frac(&self, t: f64) -> f64 {
        (t - self.lo) / (self.hi - self.lo)
    }

    /// Fits `values`, or takes `explicit` when it is usable.
    fn fit(values: &[f64], log: bool, explicit: Option<(f64, f64)>) -> Axis {
        if let Some((a, b)) = explicit {
            if let (Some(a), Some(b)) = (tf(a, log), tf(b, log)) {
                let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                return Axis::padded(lo, hi, log, 0.0);
            }
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in values.iter().filter_map(|&v| tf(v, log)) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        if lo > hi {
            return Axis {
                lo: 0.0,
                hi: 1.0,
                log,
            };
        }
        Axis::padded(lo, hi, log, 0.04)
    }

    /// `[lo, hi]` widened by `margin` of its span; a degenerate range is
    /// padded around its centre.
    fn padded(lo: f64, hi: f64, log: bool, margin: f64) -> Axis {
        let (mut lo, mut hi) = (lo.clamp(-1e300, 1e300), hi.clamp(-1e300, 1e300));
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= 1e-9 * scale || hi - lo < 1e-300 {
            let c = 0.5 * (lo + hi);
            let d = if log {
                0.5
            } else if c == 0.0 {
                1.0
            } else {
                0.1 * c.abs()
            };
            lo = c - d;
            hi = c + d;
        } else {
            let m = margin * (hi - lo);
            lo -= m;
            hi += m;
        }
        Axis { lo, hi, log }
    }

    /// Ticks for about `target` labelled intervals.
    fn ticks(&self, target: usize) -> Ticks {
        if self.log {
            self.log_ticks(target)
        } else {
            let (vals, step) = linear_values(self.lo, self.hi, target);
            let labels = format_ticks(&vals, step);
            Ticks {
                major: vals
                    .into_iter()
                    .zip(labels)
                    .map(|(v, l)| (v, TickLabel::Plain(l)))
                    .collect(),
                minor: Vec::new(),
            }
        }
    }

    fn log_ticks(&self, target: usize) -> Ticks {
        let (lo, hi) = (self.lo, self.hi);
        let inside = |t: f64| t >= lo - 1e-9 && t <= hi + 1e-9;
        let (d0, d1) = (lo.ceil() as i64, hi.floor() as i64);
        let mut ticks = Ticks::default();
        if d1 - d0 >= 1 {
            // Decade ticks, every `stride` decades when there are many.
            let count = (d1 - d0 + 1) as usize;
            let stride = count.div_ceil(target.max(1)).max(1) as i64;
            for d in d0..=d1 {
                if d.rem_euclid(stride) == 0 {
                    ticks.major.push((d as f64, TickLabel::Pow10(d as i32)));
                } else {
                    ticks.minor.push(d as f64);
                }
            }
            if stride == 1 && hi - lo <= 8.0 {
                for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
                    for m in 2..=9 {
                        let t = d as f64 + f64::from(m).log10();
                        if inside(t) {
                            ticks.minor.push(t);
                        }
                    }
                }
            }
            return ticks;
        }
        // Less than about two decades: 1-2-5 or 1..9 times powers of ten.
        for mults in [
            &[1.0, 2.0, 5.0][..],
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0][..],
        ] {
            let mut vals = Vec::new();
            for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
                for &m in mults {
                    let v = m * 10f64.powi(d as i32);
                    if inside(v.log10()) {
                        vals.push(v);
                    }
                }
            }
            if vals.len() >= 3 && vals.len() <= target + 2 {
                // The other integer multiples of each decade as minor grid.
                for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
                    for m in 1..=9 {
                        let v = f64::from(m) * 10f64.powi(d as i32);
                        if inside(v.log10()) && !vals.contains(&v) {
                            ticks.minor.push(v.log10());
                        }
                    }
                }
                ticks.major = vals
                    .into_iter()
                    .map(|v| (v.log10(), TickLabel::Plain(format_general(v, 3))))
                    .collect();
                return ticks;
            }
        }
        // A narrow range: linear ticks in value space.
        let (vals, step) = linear_values(10f64.powf(lo), 10f64.powf(hi), target);
        let vals: Vec<f64> = vals.into_iter().filter(|&v| v > 0.0).collect();
        let labels = format_ticks(&vals, step);
        ticks.major = vals
            .iter()
            .zip(labels)
            .map(|(&v, l)| (v.log10(), TickLabel::Plain(l)))
            .collect();
        ticks
    }
}

fn tf(v: f64, log: bool) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

/// Horizontal-axis ticks whose labels do not overlap over `width` pixels.
fn x_ticks(axis: &Axis, width: f64) -> Ticks {
    let mut target = ((width / 80.0) as usize).clamp(2, 10);
    loop {
        let mut t = axis.ticks(target);
        if fits(&t, axis, width) {
            return t;
        }
        if target <= 1 {
            // Still too crowded (a very narrow axis): keep every k-th label.
            for k in 2..=t.major.len().max(2) {
                let mut thin = Ticks {
                    major: t.major.iter().step_by(k).cloned().collect(),
                    minor: Vec::new(),
                };
                if fits(&thin, axis, width) || thin.major.len() <= 1 {
                    thin.minor = t.minor;
                    return thin;
                }
            }
            t.major.truncate(1);
            return t;
        }
        target -= 1;
    }
}

fn fits(t: &Ticks, axis: &Axis, width: f64) -> bool {
    let w = t
        .major
        .iter()
        .map(|(_, l)| l.width(TICK_FONT))
        .fold(0.0, f64::max);
    let pos: Vec<f64> = t.major.iter().map(|(p, _)| axis.frac(*p) * width).collect();
    pos.windows(2).all(|p| p[1] - p[0] >= w + 10.0)
}

// ---------------------------------------------------------------- panels

/// Where a panel's plot area lies, in pixels.
#[derive(Clone, Copy, Debug)]
struct Frame {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

impl Frame {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.left - 0.5
            && x <= self.right + 0.5
            && y >= self.top - 0.5
            && y <= self.bottom + 0.5
    }
}

/// A clipped segment: its ends and whether each end was moved.
type Clipped = ((f64, f64), (f64, f64), bool, bool);

/// Clips the segment `a`-`b` to the frame (Liang–Barsky).
fn clip(a: (f64, f64), b: (f64, f64), f: &Frame) -> Option<Clipped> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if !(dx.is_finite() && dy.is_finite()) {
        return None;
    }
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - f.left),
        (dx, f.right - a.0),
        (-dy, a.1 - f.top),
        (dy, f.bottom - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                if r > t1 {
                    return None;
                }
                t0 = t0.max(r);
            } else {
                if r < t0 {
                    return None;
                }
                t1 = t1.min(r);
            }
        }
    }
    let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
    let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
    Some((pa, pb, t0 > 0.0, t1 < 1.0))
}

/// Path data of a polyline through `pts` (`None` breaks it), clipped to the
/// frame.
fn line_path(pts: &[Option<(f64, f64)>], f: &Frame) -> String {
    let mut d = String::new();
    let mut pen_at_end = false;
    for w in pts.windows(2) {
        let (Some(a), Some(b)) = (w[0], w[1]) else {
            pen_at_end = false;
            continue;
        };
        match clip(a, b, f) {
            Some((pa, pb, moved_a, moved_b)) => {
                if !pen_at_end || moved_a {
                    let _ = write!(d, "M{} {}", num(pa.0), num(pa.1));
                }
                let _ = write!(d, "L{} {}", num(pb.0), num(pb.1));
                pen_at_end = !moved_b;
            }
            None => pen_at_end = false,
        }
    }
    d
}

/// Legend entry drawing style.
struct Entry<'a> {
    label: &'a str,
    color: String,
    line: bool,
    dashed: bool,
    markers: bool,
}

fn series_color(s: &Series, i: usize) -> String {
    match &s.color {
        Some(c) if !c.trim().is_empty() => esc(c.trim()),
        _ => PALETTE[i % PALETTE.len()].to_string(),
    }
}

fn draws_line(s: &Series) -> bool {
    !s.markers || s.dashed
}

/// The grid lines across `f` and the tick marks outside it at the major ticks, as path data;
/// `px` and `py` place a tick on the picture.
fn major_grid(
    f: &Frame,
    x_ticks: &Ticks,
    y_ticks: &Ticks,
    px: impl Fn(f64) -> f64,
    py: impl Fn(f64) -> f64,
) -> (String, String) {
    let mut grid = String::new();
    let mut marks = String::new();
    for (t, _) in &x_ticks.major {
        let x = num(px(*t));
        let _ = write!(grid, "M{x} {}V{}", num(f.top), num(f.bottom));
        let _ = write!(marks, "M{x} {}v4", num(f.bottom));
    }
    for (t, _) in &y_ticks.major {
        let y = num(py(*t));
        let _ = write!(grid, "M{} {y}H{}", num(f.left), num(f.right));
        let _ = write!(marks, "M{} {y}h-4", num(f.left));
    }
    (grid, marks)
}

/// Grid lines (path data `d`) in `color`; nothing for none.
fn grid_path(out: &mut String, d: &str, color: &str) {
    if !d.is_empty() {
        let _ = writeln!(
            out,
            "<path d=\"{d}\" stroke=\"{color}\" stroke-width=\"1\" fill=\"none\"/>"
        );
    }
}

/// The frame (`size`: its width and height as the caller computes them), the tick marks
/// (`marks`, from [`major_grid`]) and the labels of the major ticks.
fn frame_and_ticks(
    out: &mut String,
    f: &Frame,
    size: (f64, f64),
    marks: &str,
    (x_ticks, y_ticks): (&Ticks, &Ticks),
    px: impl Fn(f64) -> f64,
    py: impl Fn(f64) -> f64,
) {
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"{AXIS_COLOR}\" stroke-width=\"1\"/>",
        num(f.left),
        num(f.top),
        num(size.0),
        num(size.1)
    );
    grid_path(out, marks, AXIS_COLOR);
    for (t, l) in &x_ticks.major {
        text_el(
            out,
            px(*t),
            f.bottom + 17.0,
            TICK_FONT,
            "middle",
            "",
            &l.body(TICK_FONT),
        );
    }
    for (t, l) in &y_ticks.major {
        text_el(
            out,
            f.left - 7.0,
            py(*t) + 4.0,
            TICK_FONT,
            "end",
            "",
            &l.body(TICK_FONT),
        );
    }
}

/// A panel's axis labels (a logarithmic axis says so) and its title.
fn panel_labels(out: &mut String, p: &Panel, f: &Frame, ox: f64, oy: f64) {
    let (left, right, top, bottom) = (f.left, f.right, f.top, f.bottom);
    let cx = 0.5 * (left + right);
    // A logarithmic axis says so in its label.
    let marked = |label: &str, log: bool| {
        if log && !label.is_empty() {
            format!("{label} (log scale)")
        } else {
            label.to_string()
        }
    };
    let (x_label, y_label) = (marked(&p.x_label, p.log_x), marked(&p.y_label, p.log_y));
    if !p.x_label.is_empty() {
        text_el(
            out,
            cx,
            bottom + 36.0,
            LABEL_FONT,
            "middle",
            "",
            &esc(&fit_text(&x_label, LABEL_FONT, right - left)),
        );
    }
    if !p.y_label.is_empty() {
        let (x, y) = (ox + 16.0, 0.5 * (top + bottom));
        let rot = format!(" transform=\"rotate(-90 {} {})\"", num(x), num(y));
        text_el(
            out,
            x,
            y,
            LABEL_FONT,
            "middle",
            &rot,
            &esc(&fit_text(&y_label, LABEL_FONT, bottom - top)),
        );
    }
    if !p.title.is_empty() {
        text_el(
            out,
            cx,
            oy + 22.0,
            TITLE_FONT,
            "middle",
            " font-weight=\"bold\"",
            &esc(&fit_text(&p.title, TITLE_FONT * 1.1, PANEL_W - 16.0)),
        );
    }
}

/// Draws one panel with its top-left corner at (`ox`, `oy`).
fn render_panel(out: &mut String, p: &Panel, ox: f64, oy: f64) {
    // Points drawable on both axes decide the automatic ranges.
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for s in &p.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if tf(x, p.log_x).is_some() && tf(y, p.log_y).is_some() {
                xs.push(x);
                ys.push(y);
            }
        }
    }
    let ax = Axis::fit(&xs, p.log_x, p.x_range);
    let ay = Axis::fit(&ys, p.log_y, p.y_range);

    let top = oy + if p.title.is_empty() { 14.0 } else { 34.0 };
    let bottom = oy + PANEL_H - if p.x_label.is_empty() { 28.0 } else { 46.0 };
    let y_ticks = ay.ticks((((bottom - top) / 45.0) as usize).clamp(2, 8));
    let ytw = y_ticks
        .major
        .iter()
        .map(|(_, l)| l.width(TICK_FONT))
        .fold(0.0, f64::max);
    let ylab_w = if p.y_label.is_empty() { 0.0 } else { 20.0 };
    let left = ox + 12.0 + ylab_w + ytw + 8.0;
    let right = ox + PANEL_W - 22.0;
    let f = Frame {
        left,
        right,
        top,
        bottom,
    };
    let x_ticks = x_ticks(&ax, right - left);
    let px = |t: f64| left + ax.frac(t) * (right - left);
    let py = |t: f64| bottom - ay.frac(t) * (bottom - top);

    out.push_str("<g>\n");
    // Grid: minor, then major lines.
    let mut minor = String::new();
    for &t in &x_ticks.minor {
        let _ = write!(minor, "M{} {}V{}", num(px(t)), num(top), num(bottom));
    }
    for &t in &y_ticks.minor {
        let _ = write!(minor, "M{} {}H{}", num(left), num(py(t)), num(right));
    }
    grid_path(out, &minor, MINOR_GRID_COLOR);
    let (grid, marks) = major_grid(&f, &x_ticks, &y_ticks, px, py);
    grid_path(out, &grid, GRID_COLOR);

    // Data.
    let mut entries = Vec::new();
    let mut occupied: Vec<(f64, f64)> = Vec::new();
    for (i, s) in p.series.iter().enumerate() {
        let color = series_color(s, i);
        let pts: Vec<Option<(f64, f64)>> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| match (ax.tf(x), ay.tf(y)) {
                    (Some(tx), Some(ty)) => Some((px_ok(px(tx))?, px_ok(py(ty))?)),
                    _ => None,
                })
                .collect();
        let line = draws_line(s);
        if line {
            let d = line_path(&pts, &f);
            if !d.is_empty() {
                sample_path(&pts, &f, &mut occupied);
                let dash = if s.dashed {
                    " stroke-dasharray=\"6 4\""
                } else {
                    ""
                };
                let _ = writeln!(
                    out,
                    "<path d=\"{d}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"1.6\" \
                     stroke-linejoin=\"round\" stroke-linecap=\"round\"{dash}/>"
                );
            }
        }
        if s.markers {
            let inside: Vec<(f64, f64)> = pts
                .iter()
                .flatten()
                .copied()
                .filter(|&q| f.contains(q))
                .collect();
            if !inside.is_empty() {
                let _ = writeln!(
                    out,
                    "<g fill=\"{color}\" stroke=\"#ffffff\" stroke-width=\"0.6\">"
                );
                for &(x, y) in &inside {
                    let _ = writeln!(out, "<circle cx=\"{}\" cy=\"{}\" r=\"3\"/>", num(x), num(y));
                }
                out.push_str("</g>\n");
                occupied.extend(inside);
            }
        }
        if !s.label.trim().is_empty() {
            entries.push(Entry {
                label: &s.label,
                color,
                line,
                dashed: s.dashed,
                markers: s.markers,
            });
        }
    }

    // Frame, tick marks and labels.
    let size = (right - left, bottom - top);
    frame_and_ticks(out, &f, size, &marks, (&x_ticks, &y_ticks), px, py);
    panel_labels(out, p, &f, ox, oy);
    legend(out, &entries, &f, &occupied);
    out.push_str("</g>\n");
}

/// Points along the drawn polyline, every few pixels, for legend placement.
fn sample_path(pts: &[Option<(f64, f64)>], f: &Frame, acc: &mut Vec<(f64, f64)>) {
    for w in pts.windows(2) {
        if let (Some(a), Some(b)) = (w[0], w[1]) {
            if let Some((pa, pb, _, _)) = clip(a, b, f) {
                let len = ((pb.0 - pa.0).hypot(pb.1 - pa.1) / 4.0).ceil().min(1000.0) as usize;
                for k in 0..=len.max(1) {
                    let t = k as f64 / len.max(1) as f64;
                    acc.push((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)));
                }
            }
        }
    }
    // Isolated points still occupy space.
    for (i, p) in pts.iter().enumerate() {
        if let Some(q) = p {
            let prev = i > 0 && pts[i - 1].is_some();
            let next = pts.get(i + 1).is_some_and(Option::is_some);
            if !prev && !next && f.contains(*q) {
                acc.push(*q);
            }
        }
    }
}

/// Draws the legend in the corner of the plot area that covers the fewest
/// data points.
fn legend(out: &mut String, entries: &[Entry], f: &Frame, occupied: &[(f64, f64)]) {
    if entries.is_empty() {
        return;
    }
    let max_label = (f.right - f.left) * 0.7 - 50.0;
    let labels: Vec<String> = entries
        .iter()
        .map(|e| fit_text(e.label, TICK_FONT, max_label))
        .collect();
    let row = 16.0;
    let pad = 6.0;
    let sample = 24.0;
    let tw = labels
        .iter()
        .map(|l| text_width(l, TICK_FONT) * 0.95)
        .fold(0.0, f64::max);
    let w = pad + sample + 6.0 + tw + pad;
    let h = pad * 2.0 + row * entries.len() as f64 - 4.0;
    let inset = 8.0;
    let corners = [
        (f.right - inset - w, f.top + inset),
        (f.left + inset, f.top + inset),
        (f.left + inset, f.bottom - inset - h),
        (f.right - inset - w, f.bottom - inset - h),
    ];
    let cost = |&(x, y): &(f64, f64)| {
        occupied
            .iter()
            .filter(|p| {
                p.0 >= x - 2.0 && p.0 <= x + w + 2.0 && p.1 >= y - 2.0 && p.1 <= y + h + 2.0
            })
            .count()
    };
    let mut best = corners[0];
    let mut best_cost = cost(&best);
    for c in &corners[1..] {
        let k = cost(c);
        if k < best_cost {
            best = *c;
            best_cost = k;
        }
    }
    let (x, y) = best;
    let _ = writeln!(
        out,
        "<g>\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" rx=\"3\" fill=\"#ffffff\" \
         fill-opacity=\"0.88\" stroke=\"#cccccc\" stroke-width=\"0.8\"/>",
        num(x),
        num(y),
        num(w),
        num(h)
    );
    for (i, e) in entries.iter().enumerate() {
        let cy = y + pad + 6.0 + row * i as f64;
        let (x0, x1) = (x + pad, x + pad + sample);
        if e.line {
            let dash = if e.dashed {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            };
            let _ = writeln!(
                out,
                "<path d=\"M{} {}H{}\" stroke=\"{}\" stroke-width=\"1.6\"{dash}/>",
                num(x0),
                num(cy),
                num(x1),
                e.color
            );
        }
        if e.markers {
            let _ = writeln!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"0.6\"/>",
                num(0.5 * (x0 + x1)),
                num(cy),
                e.color
            );
        }
        text_el(
            out,
            x1 + 6.0,
            cy + 4.0,
            TICK_FONT,
            "start",
            "",
            &esc(&labels[i]),
        );
    }
    out.push_str("</g>\n");
}

/// A grid of line-chart panels (`columns` per row), each with axes, "nice"
/// ticks with numeric labels, axis labels, a title, and a legend. Returns the
/// SVG document text.
///
/// Non-finite points break a line; on a log axis values `<= 0` do too, and a
/// log axis spanning a decade or more gets decade ticks (`10^n`). Empty or
/// constant data gets a padded range. The legend goes in the corner of the
/// plot area that hides the fewest data points. `columns == 0` counts as 1.
pub fn panels_svg(title: &str, panels: &[Panel], columns: usize) -> String {
    let cols = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let head = if title.is_empty() { 0.0 } else { 36.0 };
    let w = cols as f64 * PANEL_W;
    let h = head + rows as f64 * PANEL_H + 6.0;
    let mut out = String::new();
    svg_open(&mut out, w, h);
    if !title.is_empty() {
        let t = fit_text(title, FIG_TITLE_FONT * 1.1, w - 20.0);
        text_el(
            &mut out,
            w / 2.0,
            25.0,
            FIG_TITLE_FONT,
            "middle",
            " font-weight=\"bold\"",
            &esc(&t),
        );
    }
    if panels.is_empty() {
        text_el(
            &mut out,
            w / 2.0,
            head + PANEL_H / 2.0,
            LABEL_FONT,
            "middle",
            " fill=\"#888888\"",
            "no data",
        );
    }
    for (i, p) in panels.iter().enumerate() {
        let ox = (i % cols) as f64 * PANEL_W;
        let oy = head + (i / cols) as f64 * PANEL_H;
        render_panel(&mut out, p, ox, oy);
    }
    out.push_str("</svg>");
    out
}

/// Width of a [`stacked_svg`] figure and height of each of its strips, in pixels.
const STACK_W: f64 = 760.0;
const STACK_STRIP_H: f64 = 78.0;

/// Traces stacked on one shared horizontal axis, as papers show gauge records: one strip per
/// series from top to bottom, every strip on the same vertical scale (so heights compare
/// directly), the series' label at its left, its vertical ticks at its right, and the
/// horizontal ticks and `x_label` only under the bottom strip. Non-finite values break a trace.
pub fn stacked_svg(title: &str, x_label: &str, y_label: &str, rows: &[Series]) -> String {
    let head = if title.is_empty() { 12.0 } else { 40.0 };
    let left = 130.0;
    let right = STACK_W - 70.0;
    let n = rows.len().max(1);
    let bottom_all = head + n as f64 * STACK_STRIP_H;
    let h = bottom_all + 52.0;
    let mut out = String::new();
    svg_open(&mut out, STACK_W, h);
    if !title.is_empty() {
        let t = fit_text(title, FIG_TITLE_FONT * 1.1, STACK_W - 20.0);
        let attr = " font-weight=\"bold\"";
        text_el(
            &mut out,
            STACK_W / 2.0,
            25.0,
            FIG_TITLE_FONT,
            "middle",
            attr,
            &esc(&t),
        );
    }
    let finite = |v: &[f64]| {
        v.iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect::<Vec<_>>()
    };
    let xs: Vec<f64> = rows.iter().flat_map(|r| finite(&r.x)).collect();
    let ys: Vec<f64> = rows.iter().flat_map(|r| finite(&r.y)).collect();
    let ax = Axis::fit(&xs, false, None);
    let ay = Axis::fit(&ys, false, None);
    let x_ticks = x_ticks(&ax, right - left);
    let y_ticks = ay.ticks(2);
    let px = |t: f64| left + ax.frac(t) * (right - left);

    // The shared vertical grid across every strip, drawn under the traces (`body`).
    let mut grid = String::new();
    let mut body = String::new();
    for (t, _) in &x_ticks.major {
        let _ = write!(grid, "M{} {}V{}", num(px(*t)), num(head), num(bottom_all));
    }
    for (k, r) in rows.iter().enumerate() {
        let top = head + k as f64 * STACK_STRIP_H + 4.0;
        let bottom = head + (k + 1) as f64 * STACK_STRIP_H - 4.0;
        let py = |t: f64| bottom - ay.frac(t) * (bottom - top);
        for (t, _) in &y_ticks.major {
            let _ = write!(grid, "M{} {}H{}", num(left), num(py(*t)), num(right));
        }
        let f = Frame {
            left,
            right,
            top,
            bottom,
        };
        let pts: Vec<Option<(f64, f64)>> =
            r.x.iter()
                .zip(&r.y)
                .map(|(&x, &y)| {
                    (x.is_finite() && y.is_finite()).then(|| (px(x), py(y)))?;
                    Some((px_ok(px(x))?, px_ok(py(y))?))
                })
                .collect();
        let d = line_path(&pts, &f);
        let color = series_color(r, 0);
        if !d.is_empty() {
            let _ = writeln!(
                body,
                "<path d=\"{d}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"1.4\" \
                 stroke-linejoin=\"round\" stroke-linecap=\"round\"/>"
            );
        }
        let _ = writeln!(
            body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"{AXIS_COLOR}\" stroke-width=\"1\"/>",
            num(left),
            num(top),
            num(right - left),
            num(bottom - top)
        );
        let label = esc(&fit_text(&r.label, LABEL_FONT, left - 16.0));
        let mid = 0.5 * (top + bottom) + 4.0;
        text_el(&mut body, left - 10.0, mid, LABEL_FONT, "end", "", &label);
        for (t, l) in &y_ticks.major {
            text_el(
                &mut body,
                right + 6.0,
                py(*t) + 4.0,
                TICK_FONT,
                "start",
                "",
                &l.body(TICK_FONT),
            );
        }
    }
    if !grid.is_empty() {
        let _ = writeln!(
            out,
            "<path d=\"{grid}\" stroke=\"{GRID_COLOR}\" stroke-width=\"1\" fill=\"none\"/>"
        );
    }
    out.push_str(&body);
    for (t, l) in &x_ticks.major {
        text_el(
            &mut out,
            px(*t),
            bottom_all + 14.0,
            TICK_FONT,
            "middle",
            "",
            &l.body(TICK_FONT),
        );
    }
    if !x_label.is_empty() {
        let cx = 0.5 * (left + right);
        text_el(
            &mut out,
            cx,
            bottom_all + 36.0,
            LABEL_FONT,
            "middle",
            "",
            &esc(x_label),
        );
    }
    if !y_label.is_empty() {
        let (x, y) = (STACK_W - 14.0, 0.5 * (head + bottom_all));
        let rot = format!(" transform=\"rotate(-90 {} {})\"", num(x), num(y));
        text_el(&mut out, x, y, LABEL_FONT, "middle", &rot, &esc(y_label));
    }
    out.push_str("</svg>");
    out
}

// ---------------------------------------------------------------- fields

/// Particles as small filled circles coloured by `value` (a perceptual
/// colormap such as viridis, computed in code), with a colorbar labelled
/// `value_label` and min/max ticks, axes in metres with equal aspect ratio
/// over `bounds = (x0, x1, y0, y1)`; points outside bounds are skipped.
/// `radius` is the circle radius in metres. Optional `range` fixes the colour
/// scale, else min/max of the plotted values.
///
/// The colormap is viridis. Values outside a fixed `range` take the end
/// colours; particles whose value is not finite are drawn grey, and those
/// with a non-finite position are skipped. Only the first
/// `min(x.len(), y.len(), value.len())` particles are used.
///
/// The SVG is written to `w` as it is made: a snapshot's picture holds one circle per particle
/// in the window (about 2 MB of text at 250,000 particles), which is never held whole.
#[allow(clippy::too_many_arguments)]
pub fn field_svg(
    w: &mut dyn std::io::Write,
    title: &str,
    x: &dyn Column,
    y: &dyn Column,
    value: &dyn Column,
    value_label: &str,
    bounds: (f64, f64, f64, f64),
    radius: f64,
    range: Option<(f64, f64)>,
) -> std::io::Result<()> {
    let f = Field {
        x,
        y,
        value,
        value_label,
    };
    field_map(w, title, &f, bounds, radius, range, &VIRIDIS)
}

/// [`field_svg`] for a signed field (a velocity component): a diverging map (ColorBrewer's RdBu),
/// white at zero, over a range symmetric about zero (the largest magnitude, widened to the
/// colour bar's tick step).
#[allow(clippy::too_many_arguments)]
pub fn field_svg_signed(
    w: &mut dyn std::io::Write,
    title: &str,
    x: &dyn Column,
    y: &dyn Column,
    value: &dyn Column,
    value_label: &str,
    bounds: (f64, f64, f64, f64),
    radius: f64,
) -> std::io::Result<()> {
    let n = x.len().min(y.len()).min(value.len());
    let m = (0..n)
        .map(|i| value.at(i).abs())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let m = if m > 0.0 { m } else { 1.0 };
    let f = Field {
        x,
        y,
        value,
        value_label,
    };
    field_map(w, title, &f, bounds, radius, Some((-m, m)), &RDBU)
}

/// The columns of a field picture.
struct Field<'a> {
    x: &'a dyn Column,
    y: &'a dyn Column,
    value: &'a dyn Column,
    value_label: &'a str,
}

/// A field picture's definitions: the frame `(left, top, width, height)` as the clip path
/// `id`c, the colour map as the gradient `id`g.
fn field_defs(
    out: &mut String,
    id: &str,
    (left, top, pw, ph): (f64, f64, f64, f64),
    stops: &[(u8, u8, u8); 11],
) {
    let _ = writeln!(
        out,
        "<defs>\n<clipPath id=\"{id}c\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
        num(left),
        num(top),
        num(pw),
        num(ph)
    );
    let _ = writeln!(
        out,
        "<linearGradient id=\"{id}g\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">"
    );
    for (i, c) in stops.iter().enumerate() {
        let _ = writeln!(
            out,
            "<stop offset=\"{}\" stop-color=\"{}\"/>",
            num(i as f64 / (stops.len() - 1) as f64),
            hex(*c)
        );
    }
    out.push_str("</linearGradient>\n</defs>\n");
}

fn field_map(
    w: &mut dyn std::io::Write,
    title: &str,
    field: &Field<'_>,
    bounds: (f64, f64, f64, f64),
    radius: f64,
    range: Option<(f64, f64)>,
    stops: &[(u8, u8, u8); 11],
) -> std::io::Result<()> {
    let signed = std::ptr::eq(stops, &RDBU);
    let (x, y, value, value_label) = (field.x, field.y, field.value, field.value_label);
    let ax = Axis::padded_bounds(bounds.0, bounds.1);
    let ay = Axis::padded_bounds(bounds.2, bounds.3);
    let (dx, dy) = (ax.hi - ax.lo, ay.hi - ay.lo);
    let scale = (640.0 / dx).min(520.0 / dy);
    let (pw, ph) = (dx * scale, dy * scale);

    // Plotted particles and the colour range.
    let n = x.len().min(y.len()).min(value.len());
    let pts: Vec<(f64, f64, f64)> = (0..n)
        .filter(|&i| {
            let (px, py) = (x.at(i), y.at(i));
            px.is_finite()
                && py.is_finite()
                && px >= ax.lo
                && px <= ax.hi
                && py >= ay.lo
                && py <= ay.hi
        })
        .map(|i| (x.at(i), y.at(i), value.at(i)))
        .collect();
    let cb_h = ph.max(160.0);
    let (vlo, vhi) = if signed {
        // Symmetric about zero, its ends on the bar's ticks.
        let m = range.map_or(1.0, |r| r.1);
        let (_, step) = linear_values(-m, m, colorbar_target(cb_h));
        let m = (m / step).ceil() * step;
        (-m, m)
    } else {
        color_range(&pts, range, colorbar_target(cb_h))
    };

    let top = if title.is_empty() { 16.0 } else { 44.0 };
    let y_ticks = ay.ticks(((ph / 50.0) as usize).clamp(2, 8));
    let ytw = y_ticks
        .major
        .iter()
        .map(|(_, l)| l.width(TICK_FONT))
        .fold(0.0, f64::max);
    let left = 12.0 + 20.0 + ytw + 8.0;
    let (right, bottom) = (left + pw, top + ph);
    let x_ticks = x_ticks(&ax, pw);
    let px = |t: f64| left + (t - ax.lo) * scale;
    let py = |t: f64| bottom - (t - ay.lo) * scale;

    // Colour bar geometry.
    let cb_x = right + 22.0;
    let cb_w = 16.0;
    let cb_ticks = colorbar_ticks(vlo, vhi, cb_h);
    let cb_tw = cb_ticks
        .iter()
        .map(|(_, s)| text_width(s, TICK_FONT))
        .fold(0.0, f64::max);
    let cb_label_x = cb_x + cb_w + 8.0 + cb_tw + 14.0;
    let width = cb_label_x + 14.0;
    let height = top + ph.max(cb_h) + 50.0;
    let title_w = text_width(title, FIG_TITLE_FONT * 1.1).min(1200.0);
    let width = width.max(title_w + 20.0);

    let mut out = String::new();
    svg_open(&mut out, width, height);
    let id = format!("f{:08x}", id_hash(&[title, value_label], n));
    field_defs(&mut out, &id, (left, top, pw, ph), stops);
    if !title.is_empty() {
        let t = fit_text(title, FIG_TITLE_FONT * 1.1, width - 20.0);
        text_el(
            &mut out,
            width / 2.0,
            27.0,
            FIG_TITLE_FONT,
            "middle",
            " font-weight=\"bold\"",
            &esc(&t),
        );
    }

    // Light grid under the particles.
    let f = Frame {
        left,
        right,
        top,
        bottom,
    };
    let (grid, marks) = major_grid(&f, &x_ticks, &y_ticks, px, py);
    grid_path(&mut out, &grid, MINOR_GRID_COLOR);

    // Particles, grouped by quantised colour (low values first).
    let place = |x: f64, y: f64| (px(x), py(y));
    particles(
        w,
        &mut out,
        &id,
        &pts,
        (vlo, vhi),
        radius * scale,
        stops,
        place,
    )?;

    // Frame, ticks, axis labels.
    frame_and_ticks(&mut out, &f, (pw, ph), &marks, (&x_ticks, &y_ticks), px, py);
    text_el(
        &mut out,
        0.5 * (left + right),
        bottom + 36.0,
        LABEL_FONT,
        "middle",
        "",
        "x [m]",
    );
    let (lx, ly) = (16.0, top + 0.5 * ph);
    let rot = format!(" transform=\"rotate(-90 {} {})\"", num(lx), num(ly));
    text_el(&mut out, lx, ly, LABEL_FONT, "middle", &rot, "y [m]");

    // Colour bar with min, mid and max ticks.
    let bar = ColourBar {
        x: cb_x,
        top,
        w: cb_w,
        h: cb_h,
        label_x: cb_label_x,
    };
    colour_bar(&mut out, &id, &bar, &cb_ticks, value_label);
    out.push_str("</svg>");
    w.write_all(out.as_bytes())
}

/// The particles of a field picture as circles of `radius_px` (clipped to the frame `id`c),
/// grouped by their colour quantised over `(vlo, vhi)` (low values first, missing values
/// apart); `place` puts a particle on the picture. `out` goes to `w` whenever it holds
/// about 64 KB.
#[allow(clippy::too_many_arguments)]
fn particles(
    w: &mut dyn std::io::Write,
    out: &mut String,
    id: &str,
    pts: &[(f64, f64, f64)],
    (vlo, vhi): (f64, f64),
    radius_px: f64,
    stops: &[(u8, u8, u8); 11],
    place: impl Fn(f64, f64) -> (f64, f64),
) -> std::io::Result<()> {
    let r = radius_px;
    let r = num(if r.is_finite() && r > 0.0 {
        r.max(0.4)
    } else {
        1.0
    });
    const LEVELS: usize = 256;
    let mut bins: Vec<Vec<(f64, f64)>> = vec![Vec::new(); LEVELS + 1];
    for &(x, y, v) in pts {
        let b = if v.is_finite() {
            let t = ((v - vlo) / (vhi - vlo)).clamp(0.0, 1.0);
            if t.is_nan() {
                0
            } else {
                1 + (t * (LEVELS - 1) as f64).round() as usize
            }
        } else {
            0
        };
        bins[b].push(place(x, y));
    }
    let _ = writeln!(out, "<g clip-path=\"url(#{id}c)\">");
    for (b, list) in bins.iter().enumerate() {
        if list.is_empty() {
            continue;
        }
        let color = if b == 0 {
            MISSING_COLOR.to_string()
        } else {
            hex(map_color(stops, (b - 1) as f64 / (LEVELS - 1) as f64))
        };
        let _ = writeln!(out, "<g fill=\"{color}\">");
        for &(cx, cy) in list {
            let _ = writeln!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\"/>",
                trim_zeros(format!("{cx:.1}")),
                trim_zeros(format!("{cy:.1}"))
            );
            // The circles go out in pieces of about 64 KB.
            if out.len() >= 1 << 16 {
                w.write_all(out.as_bytes())?;
                out.clear();
            }
        }
        out.push_str("</g>\n");
    }
    out.push_str("</g>\n");
    Ok(())
}

/// Where a field picture's colour bar stands.
struct ColourBar {
    x: f64,
    top: f64,
    w: f64,
    h: f64,
    /// The x of the value's label (rotated).
    label_x: f64,
}

/// The colour bar (its gradient `id`g), its ticks and the value's label.
fn colour_bar(
    out: &mut String,
    id: &str,
    bar: &ColourBar,
    cb_ticks: &[(f64, String)],
    value_label: &str,
) {
    let (cb_x, top, cb_w, cb_h, cb_label_x) = (bar.x, bar.top, bar.w, bar.h, bar.label_x);
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"url(#{id}g)\" stroke=\"{AXIS_COLOR}\" stroke-width=\"0.8\"/>",
        num(cb_x),
        num(top),
        num(cb_w),
        num(cb_h)
    );
    let mut cb_marks = String::new();
    for (f, label) in cb_ticks {
        let yy = top + cb_h * (1.0 - f);
        let _ = write!(cb_marks, "M{} {}h4", num(cb_x + cb_w), num(yy));
        text_el(
            out,
            cb_x + cb_w + 7.0,
            yy + 4.0,
            TICK_FONT,
            "start",
            "",
            &esc(label),
        );
    }
    let _ = writeln!(
        out,
        "<path d=\"{cb_marks}\" stroke=\"{AXIS_COLOR}\" stroke-width=\"1\" fill=\"none\"/>"
    );
    if !value_label.is_empty() {
        let ly = top + 0.5 * cb_h;
        let rot = format!(" transform=\"rotate(-90 {} {})\"", num(cb_label_x), num(ly));
        text_el(
            out,
            cb_label_x,
            ly,
            LABEL_FONT,
            "middle",
            &rot,
            &esc(&fit_text(value_label, LABEL_FONT, cb_h)),
        );
    }
}

impl Axis {
    /// A linear axis over exactly `[a, b]` (ordered; padded if degenerate,
    /// `[0, 1]` if not finite).
    fn padded_bounds(a: f64, b: f64) -> Axis {
        if !(a.is_finite() && b.is_finite()) {
            return Axis {
                lo: 0.0,
                hi: 1.0,
                log: false,
            };
        }
        Axis::padded(a.min(b), a.max(b), false, 0.0)
    }
}

/// The number of labelled intervals of a colour bar `height` pixels high.
fn colorbar_target(height: f64) -> usize {
    ((height / 50.0) as usize).clamp(1, 6)
}

/// Colour bar ticks as (fraction of the bar, label): both ends and nice values between them
/// that keep clear of the ends, all labelled with the decimals of the tick step (an end that is
/// not a multiple of the step, from an explicit range, is rounded to them).
fn colorbar_ticks(lo: f64, hi: f64, height: f64) -> Vec<(f64, String)> {
    let (vals, step) = linear_values(lo, hi, colorbar_target(height));
    let clear = (18.0 / height).max(0.0);
    let inner: Vec<f64> = vals
        .into_iter()
        .filter(|v| {
            let f = (v - lo) / (hi - lo);
            f > clear && f < 1.0 - clear
        })
        .collect();
    let all: Vec<f64> = std::iter::once(lo)
        .chain(inner.iter().copied())
        .chain(std::iter::once(hi))
        .collect();
    let labels = format_ticks(&all, step);
    all.iter()
        .zip(labels)
        .map(|(v, l)| ((v - lo) / (hi - lo), l))
        .collect()
}

/// The colour scale: `range` when usable, else min/max of the finite
/// plotted values; padded when degenerate.
fn color_range(pts: &[(f64, f64, f64)], range: Option<(f64, f64)>, target: usize) -> (f64, f64) {
    let (lo, hi) = match range {
        Some((a, b)) if a.is_finite() && b.is_finite() => (a.min(b), a.max(b)),
        _ => pts
            .iter()
            .map(|p| p.2)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            }),
    };
    if lo > hi {
        return (0.0, 1.0);
    }
    let a = Axis::padded(lo, hi, false, 0.0);
    if range.is_some() {
        return (a.lo, a.hi);
    }
    // A range fitted to the data is widened to multiples of the colour bar's own tick step
    // (the step `colorbar_ticks` takes for this bar), so that both ends are ticks (88.01
    // becomes 90 with a step of 10; never an end of 3500 on ticks every 1000). Widening can
    // change the step: steps from the data's own, coarser and coarser, until the widened
    // range's ends are multiples of the bar's step for it.
    let mut step = nice_step(a.hi - a.lo, target);
    let mut widened = None;
    for _ in 0..12 {
        let (l, h) = ((a.lo / step).floor() * step, (a.hi / step).ceil() * step);
        if !(l.is_finite() && h.is_finite() && h > l) {
            break;
        }
        widened.get_or_insert((l, h));
        // Accepted when both ends are multiples of the step the bar takes for this range.
        let bar = nice_step(h - l, target);
        let on = |v: f64| ((v / bar) - (v / bar).round()).abs() < 1e-9;
        if on(l) && on(h) {
            return (l, h);
        }
        // The next nice step above this one (1, 2, 2.5, 5, 10: 1.6 times lands on it).
        step = nice_step(1.6 * step * target as f64, target);
    }
    widened.unwrap_or((a.lo, a.hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks that tags nest properly (a tiny XML well-formedness check).
    fn assert_well_formed(svg: &str) {
        assert!(svg.starts_with("<svg"), "starts with <svg");
        assert!(svg.ends_with("</svg>"), "ends with </svg>");
        let opens = svg.matches("<g>").count() + svg.matches("<g ").count();
        assert_eq!(opens, svg.matches("</g>").count(), "balanced <g>");
        let mut stack: Vec<String> = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            let j = rest[i..].find('>').expect("unterminated tag") + i;
            let tag = &rest[i + 1..j];
            assert!(!tag.contains('<'), "'<' inside tag: {tag}");
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name), "closing </{name}>");
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().unwrap().to_string();
                stack.push(name);
            }
            rest = &rest[j + 1..];
        }
        assert!(stack.is_empty(), "unclosed: {stack:?}");
        // Quoted attribute values and text hold no raw '&' except entities.
        for (k, _) in svg.match_indices('&') {
            let ent = &svg[k..(k + 6).min(svg.len())];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| ent.starts_with(e)),
                "bare &: {ent}"
            );
        }
    }

    fn assert_clean(svg: &str) {
        assert_well_formed(svg);
        assert!(!svg.contains("NaN"), "NaN in svg");
        assert!(!svg.contains("inf"), "inf in svg");
    }

    fn series(label: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            x,
            y,
            dashed: false,
            markers: false,
            color: None,
        }
    }

    fn sample_panels() -> Vec<Panel> {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
        let a: Vec<f64> = t.iter().map(|t| (6.0 * t).sin() * 2.0).collect();
        let mut b: Vec<f64> = t.iter().map(|t| (6.0 * t).cos()).collect();
        b[50] = f64::NAN;
        b[51] = f64::INFINITY;
        let h: Vec<f64> = vec![0.04, 0.02, 0.01, 0.005, 0.0025];
        let e: Vec<f64> = h.iter().map(|h| 3.0 * h * h).collect();
        let e1: Vec<f64> = h.iter().map(|h| 0.5 * h).collect();
        vec![
            Panel {
                title: "Energy & <stuff>".into(),
                x_label: "time [s]".into(),
                y_label: "E [J]".into(),
                series: vec![
                    series("kinetic", t.clone(), a),
                    Series {
                        dashed: true,
                        ..series("potential", t.clone(), b)
                    },
                ],
                ..Default::default()
            },
            Panel {
                title: "Convergence".into(),
                x_label: "h [m]".into(),
                y_label: "L2 error".into(),
                series: vec![
                    Series {
                        markers: true,
                        dashed: true,
                        ..series("measured", h.clone(), e)
                    },
                    Series {
                        dashed: true,
                        color: Some("#000".into()),
                        ..series("O(h)", h, e1)
                    },
                ],
                log_x: true,
                log_y: true,
                ..Default::default()
            },
            Panel {
                title: "Pareto".into(),
                x_label: "cost [s]".into(),
                y_label: "error".into(),
                series: vec![Series {
                    markers: true,
                    ..series(
                        "runs",
                        vec![1.0, 2.0, 3.5, 10.0, 40.0],
                        vec![0.5, 0.3, 0.31, 0.1, 0.02],
                    )
                }],
                ..Default::default()
            },
            Panel {
                title: "Pressure probe".into(),
                x_label: "time [s]".into(),
                y_label: "p [Pa]".into(),
                series: vec![series(
                    "probe 1",
                    t.clone(),
                    t.iter().map(|t| 1.0e5 + 2.5e4 * t).collect(),
                )],
                y_range: Some((0.0, 2.0e5)),
                ..Default::default()
            },
        ]
    }

    #[test]
    fn panels_are_well_formed_and_clean() {
        let svg = panels_svg("Dam break", &sample_panels(), 2);
        assert_clean(&svg);
        assert!(svg.contains("font-family=\"sans-serif\""));
        assert!(svg.contains("Energy &amp; &lt;stuff&gt;"));
        assert!(svg.contains("<circle"), "markers drawn");
        assert!(svg.contains("stroke-dasharray"));
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let empty = Panel {
            series: vec![series("none", vec![], vec![])],
            ..Default::default()
        };
        let constant = Panel {
            series: vec![series("c", vec![1.0; 5], vec![2.0; 5])],
            ..Default::default()
        };
        let zeros = Panel {
            series: vec![series("0", vec![0.0; 3], vec![0.0; 3])],
            ..Default::default()
        };
        let nans = Panel {
            series: vec![series(
                "n",
                vec![f64::NAN, f64::INFINITY],
                vec![f64::NEG_INFINITY, f64::NAN],
            )],
            ..Default::default()
        };
        let huge = Panel {
            series: vec![series(
                "h",
                vec![-1e308, 0.0, 1e308],
                vec![1e308, -1e308, f64::MAX],
            )],
            ..Default::default()
        };
        let mismatched = Panel {
            series: vec![series("m", vec![1.0, 2.0, 3.0], vec![1.0])],
            ..Default::default()
        };
        let bad_range = Panel {
            series: vec![series("r", vec![1.0, 2.0], vec![1.0, 2.0])],
            x_range: Some((f64::NAN, 1.0)),
            y_range: Some((3.0, 3.0)),
            ..Default::default()
        };
        let tiny = Panel {
            series: vec![series("t", vec![1.0, 1.0 + 1e-14], vec![1e-300, 2e-300])],
            ..Default::default()
        };
        let all = [
            empty, constant, zeros, nans, huge, mismatched, bad_range, tiny,
        ];
        for p in &all {
            assert_clean(&panels_svg("", std::slice::from_ref(p), 1));
            let log = Panel {
                log_x: true,
                log_y: true,
                ..p.clone()
            };
            assert_clean(&panels_svg("", &[log], 1));
        }
        assert_clean(&panels_svg("nothing", &[], 0));
        assert_clean(&panels_svg("", &all, 0));
        assert_clean(&panels_svg("", &all, 100));
    }

    #[test]
    fn log_axes_skip_non_positive_values() {
        let p = Panel {
            series: vec![series(
                "s",
                vec![0.0, -1.0, 1.0, 10.0, 100.0],
                vec![0.0, 5.0, 1e-3, 1e-2, 0.0],
            )],
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let svg = panels_svg("", &[p], 1);
        assert_clean(&svg);
        // Decade ticks with superscript exponents on both axes.
        assert!(svg.contains("10<tspan"), "decade labels");
        assert!(svg.contains(">\u{2212}2</tspan>"), "10^-2 on y");
        assert!(svg.contains(">1</tspan>"), "10^1 on x");
    }

    #[test]
    fn narrow_log_range_still_has_ticks() {
        let a = Axis {
            lo: 2f64.log10(),
            hi: 3f64.log10(),
            log: true,
        };
        assert!(a.ticks(5).major.len() >= 2);
        let b = Axis {
            lo: 0.2,
            hi: 1.3,
            log: true,
        };
        let labels: Vec<_> = b.ticks(6).major.into_iter().map(|t| t.1).collect();
        assert!(labels.len() >= 3, "{labels:?}");
    }

    #[test]
    fn tick_labels_are_exact() {
        let (v, step) = linear_values(0.0, 1.0, 10);
        let labels = format_ticks(&v, step);
        assert!(labels.contains(&"0.3".to_string()), "{labels:?}");
        let (v, step) = linear_values(-2.6e-4, 2.6e-4, 5);
        let labels = format_ticks(&v, step);
        assert!(
            labels.iter().all(|l| l == "0" || l.contains('e')),
            "{labels:?}"
        );
        assert!(!labels.iter().any(|l| l.starts_with("-0")), "{labels:?}");
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(1.0, 4), 0.25);
        assert_eq!(format_general(1234.5678, 4), "1235");
        assert_eq!(format_general(0.000_012_34, 3), "1.23e-5");
    }

    #[test]
    fn x_tick_labels_do_not_overlap() {
        let a = Axis {
            lo: 123_456.0,
            hi: 987_654.0,
            log: false,
        };
        let t = x_ticks(&a, 200.0);
        assert!(fits(&t, &a, 200.0) || t.major.len() <= 2);
    }

    #[test]
    fn clipping_keeps_inside_part() {
        let f = Frame {
            left: 0.0,
            right: 10.0,
            top: 0.0,
            bottom: 10.0,
        };
        let (a, b, ma, mb) = clip((-5.0, 5.0), (5.0, 5.0), &f).unwrap();
        assert_eq!((a, b, ma, mb), ((0.0, 5.0), (5.0, 5.0), true, false));
        assert!(clip((-5.0, -5.0), (-1.0, 20.0), &f).is_none());
    }

    /// What `write` writes, as text.
    fn text(write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>) -> String {
        let mut out = Vec::new();
        write(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn field_colours_span_the_map() {
        let x = [0.1, 0.5, 0.9, 5.0];
        let y = [0.1, 0.5, 0.9, 0.5];
        let v = [0.0, 0.5, 1.0, 100.0];
        let svg = text(|w| {
            field_svg(
                w,
                "Pressure",
                &x,
                &y,
                &v,
                "p [Pa]",
                (0.0, 1.0, 0.0, 1.0),
                0.01,
                None,
            )
        });
        assert_clean(&svg);
        assert!(svg.contains("<g fill=\"#440154\">"), "min is dark purple");
        assert!(svg.contains("<g fill=\"#fde725\">"), "max is yellow");
        assert_ne!(hex(map_color(&VIRIDIS, 0.0)), hex(map_color(&VIRIDIS, 1.0)));
        // The out-of-bounds particle (x = 5) is skipped and not in the scale.
        assert_eq!(svg.matches("<circle").count(), 3);
        // The colour bar's ends, with the decimals of its ticks (a step of 0.2).
        assert!(svg.contains(">1.0</text>") && svg.contains(">0.0</text>"));
        assert!(svg.contains("p [Pa]"));
    }

    #[test]
    fn field_handles_degenerate_input() {
        let nan = f64::NAN;
        type Case = (Vec<f64>, (f64, f64, f64, f64), Option<(f64, f64)>);
        let cases: Vec<Case> = vec![
            (vec![], (0.0, 1.0, 0.0, 1.0), None),
            (vec![2.0, 2.0, 2.0], (0.0, 1.0, 0.0, 0.5), None),
            (vec![nan, f64::INFINITY, 1.0], (1.0, 0.0, 0.0, 0.0), None),
            (
                vec![1.0, 2.0, 3.0],
                (nan, 1.0, 0.0, f64::INFINITY),
                Some((5.0, 5.0)),
            ),
            (vec![1.0, 2.0, 3.0], (0.0, 1.0, 0.0, 1.0), Some((3.0, nan))),
            (
                vec![1.0, 2.0, 3.0],
                (0.0, 100.0, 0.0, 0.01),
                Some((4.0, 0.0)),
            ),
        ];
        for (v, b, r) in cases {
            let n = v.len();
            let xy: Vec<f64> = (0..n).map(|i| 0.2 * i as f64).collect();
            let svg = text(|w| field_svg(w, "t", &xy, &xy, &v, "v", b, f64::NAN, r));
            assert_clean(&svg);
        }
        let svg = text(|w| {
            field_svg(
                w,
                "",
                &[0.5],
                &[0.5],
                &[nan],
                "",
                (0.0, 1.0, 0.0, 1.0),
                0.02,
                None,
            )
        });
        assert_clean(&svg);
        assert!(svg.contains(MISSING_COLOR));
    }

    #[test]
    fn stacked_traces_share_one_axis_and_one_scale() {
        let rows: Vec<Series> = (0..3)
            .map(|k| Series {
                label: format!("WG{}", k + 1),
                x: (0..50).map(|i| i as f64 * 0.1).collect(),
                y: (0..50)
                    .map(|i| (k + 1) as f64 * 0.01 * (i as f64 * 0.2).sin())
                    .collect(),
                dashed: false,
                markers: false,
                color: None,
            })
            .collect();
        let svg = stacked_svg("gauges", "t [s]", "eta [m]", &rows);
        assert_well_formed(&svg);
        // One trace and one frame per strip; the time axis is labelled once.
        assert_eq!(svg.matches("stroke-width=\"1.4\"").count(), 3);
        assert_eq!(svg.matches(">t [s]</text>").count(), 1);
        for k in 1..=3 {
            assert!(svg.contains(&format!(">WG{k}</text>")));
        }
        // The same vertical ticks beside every strip (one scale): each label three times.
        assert_eq!(svg.matches(">0.025</text>").count(), 3, "{svg}");
    }

    #[test]
    fn colour_bar_ends_are_round_and_log_axes_say_so() {
        let (lo, hi) = color_range(
            &[(0.0, 0.0, -0.5012), (1.0, 1.0, 88.01)],
            None,
            colorbar_target(300.0),
        );
        assert_eq!((lo, hi), (-20.0, 100.0));
        // Both ends are ticks of the bar drawn (a fitted pressure range of 0-3400 Pa on a bar
        // 160 px high once ended at 3500 with ticks every 1000).
        for top in [3400.0, 88.01, 0.37, 12345.0, 2950.0] {
            for h in [160.0, 300.0, 520.0] {
                let (lo, hi) = color_range(
                    &[(0.0, 0.0, 0.0), (1.0, 1.0, top)],
                    None,
                    colorbar_target(h),
                );
                let (_, step) = linear_values(lo, hi, colorbar_target(h));
                for end in [lo, hi] {
                    let k = end / step;
                    assert!(
                        (k - k.round()).abs() < 1e-9,
                        "{top} at {h} px: end {end}, step {step}"
                    );
                }
            }
        }
        let labels: Vec<String> = colorbar_ticks(lo, hi, 300.0)
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(labels.first().map(String::as_str), Some("-20"));
        assert_eq!(labels.last().map(String::as_str), Some("100"));
        // An explicit range keeps its ends, labelled with the decimals of the step.
        let labels: Vec<String> = colorbar_ticks(-0.5012, 88.01, 300.0)
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(labels.first().map(String::as_str), Some("-1"), "{labels:?}");
        assert_eq!(labels.last().map(String::as_str), Some("88"), "{labels:?}");
        let svg = panels_svg(
            "",
            &[Panel {
                x_label: "wall time [s]".into(),
                y_label: "error".into(),
                series: vec![Series {
                    label: String::new(),
                    x: vec![1.0, 10.0, 100.0],
                    y: vec![0.1, 0.01, 0.001],
                    dashed: false,
                    markers: true,
                    color: None,
                }],
                log_x: true,
                log_y: true,
                ..Default::default()
            }],
            1,
        );
        assert!(svg.contains(">wall time [s] (log scale)</text>"));
        assert!(svg.contains(">error (log scale)</text>"));
    }
}
