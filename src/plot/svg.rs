//! SVG rendering of [`Panel`] grids (plotters, SVG backend, no system fonts needed), in the one
//! figure style of the project.
//!
//! plotters places everything on integer pixels, which turns a smooth response curve into a
//! visible staircase at the nominal size. Every figure is therefore drawn on a canvas
//! [`SUPERSAMPLE`] times larger (all lengths, fonts and strokes scaled with it) and the SVG
//! keeps the large `viewBox` with the nominal `width`/`height`: coordinates are resolved to
//! 1/[`SUPERSAMPLE`] px while the document still opens at its nominal size.
//!
//! The style, for every figure:
//! - **Ticks** are chosen here, not by plotters: "nice" steps (1, 2, 5 × 10ᵏ) on a linear axis,
//!   decades on a log axis, and 2 and 5 (or 2, 3, 5) within each decade when a log axis spans
//!   less than 2.5 decades; as many as fit without two labels touching. Labels use one notation
//!   per axis (plain within 1e-2 ≤ |v| < 1e5, scientific otherwise) and a tick that is zero to
//!   rounding prints as `0`.
//! - **Legend** in a strip below the axes, never over the data; its frame is drawn in
//!   [`LEGEND_FRAME_HEX`]. A dashed curve's swatch is dashed, a marker curve's a marker. Notes
//!   (such as limits outside the plotted range) go in the same strip.
//! - **Vertical lines** carry their labels in a band above the data (the y range is extended
//!   so that no data reaches it), in as many rows as needed for no two labels to touch.
//! - **Horizontal lines** (limits, references) carry their label next to the line where it
//!   crosses no data and no other label; one far outside the data (beyond 2.5× the data's
//!   span, or beyond a decade on a log axis) does not stretch the axis: it is named in a note.
//! - An incomplete last row of the grid is widened to the full figure width (no empty cell).

use super::{Panel, Series};
use crate::error::{Error, Result};
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Drawing resolution relative to the nominal SVG size (see the module docs).
pub const SUPERSAMPLE: u32 = 4;

/// Stroke colour of every legend frame (`<rect stroke="…">`), used by no other element: a
/// test can find the legend boxes of a figure by it.
pub const LEGEND_FRAME_HEX: &str = "#8C8C8C";
const LEGEND_FRAME: RGBColor = RGBColor(0x8C, 0x8C, 0x8C);

/// A nominal length in drawing pixels.
const fn px(v: u32) -> u32 {
    v * SUPERSAMPLE
}

/// A nominal length in drawing pixels, signed.
const fn pxi(v: i32) -> i32 {
    v * SUPERSAMPLE as i32
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

// Nominal layout (px).
const CELL_W: u32 = 560;
const CELL_H: u32 = 380;
const FIG_TITLE_H: u32 = 36;
const CAPTION_H: u32 = 24;
const MARGIN_TOP: u32 = 8;
const MARGIN_BOTTOM: u32 = 2;
const MARGIN_LEFT: u32 = 4;
const MARGIN_RIGHT: u32 = 26;
const X_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 72;
const LEGEND_ROW_H: u32 = 16;
const LEGEND_PAD: u32 = 5;
const VLABEL_ROW_H: i32 = 14;
const MAX_VLABEL_ROWS: usize = 4;

// Nominal font sizes (plotters writes font-size = size / 1.24 into the SVG).
const FONT_FIG_TITLE: u32 = 18;
const FONT_CAPTION: u32 = 15;
const FONT_TICK: u32 = 12;
const FONT_DESC: u32 = 13;
const FONT_LABEL: u32 = 11;
const FONT_LEGEND: u32 = 12;

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::invalid("plot", e.to_string())
}

/// Font size in drawing pixels as the SVG states it.
fn svg_font(nominal: u32) -> f64 {
    px(nominal) as f64 / 1.24
}

/// Estimated width of a text in drawing pixels (0.6 em per character, a generous average for
/// sans-serif; the overlap test uses the same estimate).
fn text_w(s: &str, nominal_font: u32) -> i32 {
    (s.chars().count() as f64 * 0.6 * svg_font(nominal_font)).ceil() as i32
}

/// Height of a text line in drawing pixels (one em).
fn text_h(nominal_font: u32) -> i32 {
    svg_font(nominal_font).ceil() as i32
}

/// Rectangle in drawing pixels, `[x0, x1] × [y0, y1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn grown(&self, d: i32) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    fn contains_pt(&self, (x, y): (i32, i32)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
    /// Does the segment a–b cross (or lie in) the rectangle? (Liang–Barsky clipping.)
    fn hit_by_segment(&self, a: (i32, i32), b: (i32, i32)) -> bool {
        let (x0, y0) = (a.0 as f64, a.1 as f64);
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, x0 - self.x0 as f64),
            (dx, self.x1 as f64 - x0),
            (-dy, y0 - self.y0 as f64),
            (dy, self.y1 as f64 - y0),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// The plotted data of a panel in drawing pixels: polylines and marker points.
#[derive(Default)]
struct Obstacles {
    lines: Vec<Vec<(i32, i32)>>,
    points: Vec<(i32, i32)>,
}

impl Obstacles {
    /// Number of data elements the rectangle touches.
    fn hits(&self, r: &Rect) -> usize {
        let rr = r.grown(pxi(2));
        let mut n = self.points.iter().filter(|p| rr.contains_pt(**p)).count();
        for l in &self.lines {
            if l.len() == 1 && rr.contains_pt(l[0]) {
                n += 1;
            }
            n += l.windows(2).filter(|w| rr.hit_by_segment(w[0], w[1])).count();
        }
        n
    }
}

/// How the ticks of one axis are labelled: one notation for the whole axis (plain when the
/// axis lies within 1e-2 ≤ |v| < 1e5, scientific otherwise — no `10000` next to `1.0e5`), and
/// `0` for a tick that is zero to rounding (|v| < 1e-9 of the span: no `-2.2e-16`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct TickFormat {
    scientific: bool,
    zero_below: f64,
    /// Decimals: of the mantissa (scientific) or at most (plain, trailing zeros trimmed).
    decimals: usize,
}

impl TickFormat {
    fn for_axis(lo: f64, hi: f64, log: bool) -> Self {
        let big = lo.abs().max(hi.abs());
        // A linear axis is judged by its largest magnitude (ticks near 0 are labelled 0 or in
        // its notation); a log axis by both ends.
        let small = if log { lo.abs().min(hi.abs()) } else { big };
        let scientific = big >= 1e5 || small < 1e-2;
        TickFormat {
            scientific,
            zero_below: if log { 0.0 } else { (hi - lo).abs() * 1e-9 },
            decimals: if scientific { 1 } else { 3 },
        }
    }
    /// The same notation with the decimals that tell ticks `step` apart (1.055e7 beside
    /// 1.060e7, not 1.1e7 twice).
    fn with_step(mut self, step: f64, big: f64) -> Self {
        let e_step = step.abs().log10().floor() as i32;
        self.decimals = if self.scientific {
            (big.abs().log10().floor() as i32 - e_step).clamp(1, 6) as usize
        } else {
            (-e_step).clamp(0, 6) as usize
        };
        self
    }
}

/// Compact tick label in the axis's notation ([`TickFormat`]).
fn fmt_tick(v: f64, f: &TickFormat) -> String {
    if v == 0.0 || v.abs() < f.zero_below {
        "0".into()
    } else if f.scientific {
        format!("{v:.*e}", f.decimals)
    } else if f.decimals == 0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.*}", f.decimals);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A number in a note: plain within 1e-2 ≤ |v| < 1e5, else scientific, four digits.
fn fmt_value(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&v.abs()) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// One axis of a panel: range, tick positions (labelled) and light grid positions.
#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<f64>,
    light: Vec<f64>,
    fmt: TickFormat,
}

impl Axis {
    /// Position of `v` along the axis as a fraction 0…1 of its length.
    fn frac(&self, v: f64) -> f64 {
        if self.log {
            (v / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }
}

/// Raw extent of the finite values (positive ones on a log axis).
fn extent(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    lo.is_finite().then_some((lo, hi))
}

/// The axis range around an extent: `bottom` and `top` are the fractions of the axis left free
/// below and above the data.
fn padded(ext: Option<(f64, f64)>, log: bool, bottom: f64, top: f64) -> (f64, f64) {
    let Some((mut lo, mut hi)) = ext else {
        return if log { (0.1, 10.0) } else { (-1.0, 1.0) };
    };
    if hi <= lo {
        if log {
            lo /= 10.0;
            hi *= 10.0;
        } else {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            lo -= d;
            hi += d;
        }
    }
    let (u0, u1) = if log { (lo.log10(), hi.log10()) } else { (lo, hi) };
    let span = (u1 - u0) / (1.0 - bottom - top).max(0.2);
    let (a, b) = (u0 - bottom * span, u1 + top * span);
    if log {
        (10f64.powf(a), 10f64.powf(b))
    } else {
        (a, b)
    }
}

/// Ticks of an axis of `len` drawing pixels: the densest candidate set whose labels keep
/// apart (horizontal axis: label widths; vertical: label heights).
fn make_axis(lo: f64, hi: f64, log: bool, len: i32, horizontal: bool) -> Axis {
    let fmt = TickFormat::for_axis(lo, hi, log);
    let fits = |ticks: &[f64], ax: &Axis| -> bool {
        let fmt = ax.fmt;
        if ticks.len() < 2 {
            return true;
        }
        let pos: Vec<f64> = ticks.iter().map(|t| ax.frac(*t) * len as f64).collect();
        let need: Vec<f64> = ticks
            .iter()
            .map(|t| {
                if horizontal {
                    text_w(&fmt_tick(*t, &fmt), FONT_TICK) as f64 + pxi(10) as f64
                } else {
                    text_h(FONT_TICK) as f64 + pxi(16) as f64
                }
            })
            .collect();
        pos.windows(2)
            .zip(need.windows(2))
            .all(|(p, w)| (p[1] - p[0]).abs() >= 0.5 * (w[0] + w[1]))
    };
    let mut ax = Axis {
        lo,
        hi,
        log,
        ticks: Vec::new(),
        light: Vec::new(),
        fmt,
    };
    let inside = |v: f64| v >= lo.min(hi) * (1.0 - 1e-12) && v <= hi.max(lo) * (1.0 + 1e-12);
    if log {
        let d0 = lo.log10().floor() as i32;
        let d1 = hi.log10().ceil() as i32;
        let decades = (hi / lo).log10();
        let mut candidates: Vec<(Vec<f64>, i32)> = Vec::new();
        if decades < 0.8 {
            candidates.push(((1..=9).map(f64::from).collect(), 1));
        }
        if decades < 1.3 {
            candidates.push((vec![1.0, 2.0, 3.0, 5.0], 1));
        }
        if decades < 2.7 {
            candidates.push((vec![1.0, 2.0, 5.0], 1));
        }
        for stride in [1, 2, 3, 5, 10, 20] {
            candidates.push((vec![1.0], stride));
        }
        let set = |m: &[f64], stride: i32| -> Vec<f64> {
            let mut v = Vec::new();
            for d in d0..=d1 {
                if d.rem_euclid(stride) != 0 {
                    continue;
                }
                for mm in m {
                    let t = mm * 10f64.powi(d);
                    if inside(t) {
                        v.push(t);
                    }
                }
            }
            v
        };
        for (m, stride) in &candidates {
            let t = set(m, *stride);
            if fits(&t, &ax) {
                ax.ticks = t;
                break;
            }
        }
        ax.light = if decades <= 6.0 {
            set(&(1..=9).map(f64::from).collect::<Vec<_>>(), 1)
        } else {
            set(&[1.0], 1)
        };
    } else {
        let span = hi - lo;
        let mag = 10f64.powf((span / 12.0).log10().floor());
        let mut found = false;
        'outer: for e in 0..4 {
            for m in [1.0, 2.0, 5.0] {
                let step = m * mag * 10f64.powi(e);
                // A span near the smallest doubles (fuzz: a 5e-324 V amplitude) makes the step
                // 0 or subnormal and the tick count unbounded: no ticks rather than a panic.
                let count = (hi / step).floor() - (lo / step).ceil();
                if !(step.is_normal() && count.is_finite() && (0.0..=1000.0).contains(&count)) {
                    continue;
                }
                let (k0, k1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
                let t: Vec<f64> = (k0..=k1)
                    .map(|k| {
                        let v = k as f64 * step;
                        if v.abs() < step * 1e-9 {
                            0.0
                        } else {
                            v
                        }
                    })
                    .collect();
                ax.fmt = fmt.with_step(step, lo.abs().max(hi.abs()));
                if t.len() <= 12 && fits(&t, &ax) {
                    found = true;
                    let sub = if m == 2.0 { step / 4.0 } else { step / 5.0 };
                    let (j0, j1) = ((lo / sub).ceil() as i64, (hi / sub).floor() as i64);
                    if sub.is_normal() && j1.saturating_sub(j0) <= 10_000 {
                        ax.light = (j0..=j1).map(|j| j as f64 * sub).collect();
                    }
                    ax.ticks = t;
                    break 'outer;
                }
            }
        }
        if !found {
            ax.fmt = fmt;
        }
    }
    ax
}

/// The drawing style of each series: colour, stroke width (drawing px).
fn series_colors(panel: &Panel) -> Vec<RGBColor> {
    let mut k = 0;
    panel
        .series
        .iter()
        .map(|s| {
            if s.reference {
                BLACK
            } else {
                let c = PALETTE[k % PALETTE.len()];
                k += 1;
                c
            }
        })
        .collect()
}

fn stroke_of(s: &Series) -> u32 {
    if s.reference {
        6
    } else if s.halo {
        px(7)
    } else {
        px(2)
    }
}

/// One legend entry: a swatch of series `series` (or none: a note) and its text.
#[derive(Debug, Clone)]
struct LegendItem {
    series: Option<usize>,
    text: String,
}

/// Legend entries: every named series when two or more are named, then the notes (wrapped to
/// `width` drawing px).
fn legend_items(panel: &Panel, notes: &[String], width: i32) -> Vec<LegendItem> {
    let named: Vec<usize> = (0..panel.series.len())
        .filter(|&i| !panel.series[i].name.is_empty())
        .collect();
    let mut out = Vec::new();
    if named.len() >= 2 {
        out.extend(named.into_iter().map(|i| LegendItem {
            series: Some(i),
            text: panel.series[i].name.clone(),
        }));
    }
    for n in notes {
        let mut line = String::new();
        for word in n.split(' ') {
            let cand = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if !line.is_empty() && text_w(&cand, FONT_LEGEND) > width - pxi(8) {
                out.push(LegendItem {
                    series: None,
                    text: std::mem::take(&mut line),
                });
                line = word.to_string();
            } else {
                line = cand;
            }
        }
        if !line.is_empty() {
            out.push(LegendItem {
                series: None,
                text: line,
            });
        }
    }
    out
}

const SWATCH_W: i32 = 26;

fn item_w(it: &LegendItem) -> i32 {
    text_w(&it.text, FONT_LEGEND) + if it.series.is_some() { pxi(SWATCH_W) } else { 0 }
}

/// Rows of legend entries (entry index, x offset) within `width` drawing px.
fn legend_rows(items: &[LegendItem], width: i32) -> Vec<Vec<(usize, i32)>> {
    let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
    let mut x = 0;
    for (i, it) in items.iter().enumerate() {
        let w = item_w(it);
        if rows.is_empty() || (x > 0 && x + w > width - pxi(8)) {
            rows.push(Vec::new());
            x = 0;
        }
        rows.last_mut().unwrap().push((i, x + pxi(6)));
        x += w + pxi(18);
    }
    rows
}

/// Everything about a panel that is decided before drawing.
struct Plan {
    x: Axis,
    y: Axis,
    /// Row of each vline label (`None`: no label).
    vrows: Vec<Option<usize>>,
    /// hlines drawn (inside the range).
    hlines: Vec<usize>,
    legend: Vec<LegendItem>,
    rows: Vec<Vec<(usize, i32)>>,
}

/// Drawing-pixel geometry of the plot area of a cell `cell_w` wide.
fn plot_size(cell_w: u32) -> (i32, i32) {
    let w = cell_w as i32 - pxi((MARGIN_LEFT + MARGIN_RIGHT + Y_LABEL_AREA) as i32);
    let h = pxi((CELL_H - CAPTION_H - MARGIN_TOP - MARGIN_BOTTOM - X_LABEL_AREA) as i32);
    (w, h)
}

/// Box of a vline label, relative to the plot area's left edge: right of the line, or left of
/// it where the right side leaves the plot.
fn vlabel_span(xp: i32, label: &str, plot_w: i32) -> (i32, i32) {
    let w = text_w(label, FONT_LABEL);
    if xp + pxi(3) + w <= plot_w {
        (xp + pxi(3), xp + pxi(3) + w)
    } else {
        ((xp - pxi(3) - w).max(0), (xp - pxi(3)).max(w))
    }
}

/// Rows for the vline labels so that no two in a row come closer than 4 px.
fn vlabel_rows(spans: &[Option<(i32, i32)>]) -> Vec<Option<usize>> {
    let mut order: Vec<usize> = (0..spans.len()).filter(|&i| spans[i].is_some()).collect();
    order.sort_by_key(|&i| spans[i].unwrap().0);
    let mut placed: Vec<Vec<(i32, i32)>> = vec![Vec::new(); MAX_VLABEL_ROWS];
    let mut out = vec![None; spans.len()];
    for i in order {
        let (a, b) = spans[i].unwrap();
        let free = |r: &Vec<(i32, i32)>| r.iter().all(|&(c, d)| b + pxi(4) <= c || d + pxi(4) <= a);
        let row = (0..MAX_VLABEL_ROWS)
            .find(|&r| free(&placed[r]))
            .unwrap_or(MAX_VLABEL_ROWS - 1);
        placed[row].push((a, b));
        out[i] = Some(row);
    }
    out
}

fn plan(panel: &Panel, cell_w: u32) -> Plan {
    let (pw, ph) = plot_size(cell_w);
    let xe = extent(
        panel.series.iter().flat_map(|s| s.xs.iter().copied()),
        panel.log_x,
    );
    let (x0, x1) = if panel.log_x {
        padded(xe, true, 0.03, 0.03)
    } else {
        padded(xe, false, 0.05, 0.05)
    };
    let x = make_axis(x0, x1, panel.log_x, pw, true);
    // vline labels: rows in a band at the top.
    let spans: Vec<Option<(i32, i32)>> = panel
        .vlines
        .iter()
        .map(|(v, l)| {
            let ok = v.is_finite() && (!panel.log_x || *v > 0.0) && !l.is_empty();
            let f = x.frac(*v);
            (ok && (0.0..=1.0).contains(&f)).then(|| vlabel_span((f * pw as f64) as i32, l, pw))
        })
        .collect();
    let vrows = vlabel_rows(&spans);
    let nrows = vrows.iter().flatten().map(|r| r + 1).max().unwrap_or(0);
    let band = if nrows > 0 {
        pxi(VLABEL_ROW_H) * nrows as i32 + pxi(6)
    } else {
        0
    };
    // y extent: the data, and each hline that lies within a sensible factor of it.
    let ye = extent(
        panel.series.iter().flat_map(|s| s.ys.iter().copied()),
        panel.log_y,
    );
    let mut hlines = Vec::new();
    let mut outside = Vec::new();
    let mut ext = ye;
    for (i, (v, label)) in panel.hlines.iter().enumerate() {
        if !v.is_finite() || (panel.log_y && *v <= 0.0) {
            continue;
        }
        let within = match ye {
            None => true,
            Some((lo, hi)) if panel.log_y => *v >= lo / 10.0 && *v <= hi * 10.0,
            Some((lo, hi)) => {
                let span = hi - lo;
                span == 0.0 || (hi.max(*v) - lo.min(*v)) <= 2.5 * span
            }
        };
        if within {
            hlines.push(i);
            ext = Some(match ext {
                None => (*v, *v),
                Some((a, b)) => (a.min(*v), b.max(*v)),
            });
        } else {
            let side = match ye {
                Some((_, hi)) if *v > hi => "above",
                _ => "below",
            };
            outside.push(format!("{label} = {} ({side})", fmt_value(*v)));
        }
    }
    let top = 0.05 + band as f64 / ph as f64;
    let (y0, y1) = padded(ext, panel.log_y, 0.05, top);
    let y = make_axis(y0, y1, panel.log_y, ph, false);
    let mut notes = Vec::new();
    if !outside.is_empty() {
        notes.push(format!("outside the plotted range: {}", outside.join(", ")));
    }
    notes.extend(panel.notes.iter().cloned());
    let legend = legend_items(panel, &notes, pw);
    let rows = legend_rows(&legend, pw);
    Plan {
        x,
        y,
        vrows,
        hlines,
        legend,
        rows,
    }
}

/// Height of the legend strip for `rows` rows, drawing px.
fn legend_h(rows: usize) -> u32 {
    if rows == 0 {
        0
    } else {
        px(LEGEND_ROW_H) * rows as u32 + px(2 * LEGEND_PAD)
    }
}

/// Draw a text with its top-left corner (or top-centre) at `pos`.
fn text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &str,
    pos: (i32, i32),
    font: u32,
    h: HPos,
) -> Result<()> {
    let style = ("sans-serif", px(font))
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(h, VPos::Top));
    root.draw(&Text::new(s.to_string(), pos, style))
        .map_err(|e| plot_err(format!("{e:?}")))
}

/// The swatch of series `s` with its left end at `(x, yc)`.
fn swatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Series,
    color: RGBColor,
    x: i32,
    yc: i32,
) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| plot_err(format!("{e:?}"));
    let w = pxi(SWATCH_W - 6);
    if s.markers {
        return root
            .draw(&Circle::new((x + w / 2, yc), px(3), color.filled()))
            .map_err(e);
    }
    if s.halo {
        return root
            .draw(&PathElement::new(
                vec![(x, yc), (x + w, yc)],
                color.mix(0.35).stroke_width(px(6)),
            ))
            .map_err(e);
    }
    let style = color.stroke_width(stroke_of(s));
    if s.dashed {
        // The dashes of the curve: 6 on, 4 off.
        for (a, b) in [(0, 6), (10, 16), (20, 20)] {
            if b > a {
                root.draw(&PathElement::new(vec![(x + pxi(a), yc), (x + pxi(b), yc)], style))
                    .map_err(e)?;
            }
        }
    } else {
        root.draw(&PathElement::new(vec![(x, yc), (x + w, yc)], style))
            .map_err(e)?;
    }
    if s.marked {
        root.draw(&Circle::new((x + w / 2, yc), px(3), color.filled()))
            .map_err(e)?;
    }
    Ok(())
}

/// A linear or logarithmic axis with the ticks of an [`Axis`] (plotters' own key points
/// replaced; one type for both scales, so one chart type for every panel).
struct Ticked {
    log: Option<LogCoord<f64>>,
    lin: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ticked {
    fn new(a: &Axis) -> Self {
        Ticked {
            log: a.log.then(|| (a.lo..a.hi).log_scale().into()),
            lin: (a.lo..a.hi).into(),
            bold: a.ticks.clone(),
            light: a.light.clone(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        match &self.log {
            Some(l) => l.map(value, limit),
            None => self.lin.map(value, limit),
        }
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.lin.range()
    }
}

fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    cell: &DrawingArea<DB, Shift>,
    panel: &Panel,
    plan: &Plan,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (cx, cy) = cell.get_base_pixel();
    let (cw, _) = cell.dim_in_pixel();
    // Caption, shrunk to fit the cell.
    let mut cap_font = FONT_CAPTION;
    while cap_font > 9 && text_w(&panel.title, cap_font) > cw as i32 - pxi(12) {
        cap_font -= 1;
    }
    text(
        root,
        &panel.title,
        (cx + cw as i32 / 2, cy + pxi(4)),
        cap_font,
        HPos::Center,
    )?;
    let (chart_area, _) = cell.split_vertically(px(CELL_H));
    let chart_area = chart_area.margin(px(CAPTION_H), 0, 0, 0);
    let colors = series_colors(panel);
    let (xa, ya) = (&plan.x, &plan.y);
    let mut obstacles = Obstacles::default();
    let mut labels: Vec<Rect> = Vec::new();
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin_top(px(MARGIN_TOP))
        .margin_bottom(px(MARGIN_BOTTOM))
        .margin_left(px(MARGIN_LEFT))
        .margin_right(px(MARGIN_RIGHT))
        .x_label_area_size(px(X_LABEL_AREA))
        .y_label_area_size(px(Y_LABEL_AREA));
    let mut chart = builder
        .build_cartesian_2d(Ticked::new(xa), Ticked::new(ya))
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", px(FONT_TICK)))
        .axis_desc_style(("sans-serif", px(FONT_DESC)))
        .axis_style(BLACK.stroke_width(px(1)))
        .bold_line_style(BLACK.mix(0.2).stroke_width(px(1)))
        .light_line_style(BLACK.mix(0.05).stroke_width(px(1)))
        .set_all_tick_mark_size(pxi(5))
        .x_label_formatter(&|v| fmt_tick(*v, &xa.fmt))
        .y_label_formatter(&|v| fmt_tick(*v, &ya.fmt))
        .draw()
        .map_err(plot_err)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let plot_rect = Rect {
        x0: xr.start,
        y0: yr.start,
        x1: xr.end,
        y1: yr.end,
    };
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!panel.log_x || x > 0.0) && (!panel.log_y || y > 0.0)
    };
    // Halos first (beneath), then the rest in order.
    let mut order: Vec<usize> = (0..panel.series.len())
        .filter(|&i| panel.series[i].halo)
        .collect();
    order.extend((0..panel.series.len()).filter(|&i| !panel.series[i].halo));
    for i in order {
        let s = &panel.series[i];
        let color = colors[i];
        if s.markers {
            let pts: Vec<(f64, f64)> =
                s.xs.iter()
                    .zip(&s.ys)
                    .filter(|(x, y)| ok(**x, **y))
                    .map(|(x, y)| (*x, *y))
                    .collect();
            obstacles
                .points
                .extend(pts.iter().map(|p| chart.backend_coord(p)));
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, px(2), color.filled())))
                .map_err(plot_err)?;
            continue;
        }
        // Split at non-finite points so gaps stay gaps.
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (x, y) in s.xs.iter().zip(&s.ys) {
            if ok(*x, *y) {
                segments.last_mut().unwrap().push((*x, *y));
            } else if !segments.last().unwrap().is_empty() {
                segments.push(Vec::new());
            }
        }
        let style = if s.halo {
            color.mix(0.35).stroke_width(stroke_of(s))
        } else {
            color.stroke_width(stroke_of(s))
        };
        for seg in segments.into_iter().filter(|s| !s.is_empty()) {
            obstacles
                .lines
                .push(seg.iter().map(|p| chart.backend_coord(p)).collect());
            if s.marked {
                chart
                    .draw_series(seg.iter().map(|p| Circle::new(*p, px(2), color.filled())))
                    .map_err(plot_err)?;
            }
            if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(seg, px(6), px(4), style))
                    .map_err(plot_err)?;
            } else {
                chart.draw_series(LineSeries::new(seg, style)).map_err(plot_err)?;
            }
        }
    }
    // Reference lines: dashed grey, vertical over the whole height.
    let guide = BLACK.mix(0.45).stroke_width(px(1));
    for (x, _) in &panel.vlines {
        if x.is_finite() && (!panel.log_x || *x > 0.0) && (xa.frac(*x) >= 0.0 && xa.frac(*x) <= 1.0) {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(*x, ya.lo), (*x, ya.hi)],
                    px(3),
                    px(3),
                    guide,
                ))
                .map_err(plot_err)?;
        }
    }
    for &i in &plan.hlines {
        let y = panel.hlines[i].0;
        chart
            .draw_series(DashedLineSeries::new(
                vec![(xa.lo, y), (xa.hi, y)],
                px(5),
                px(3),
                BLACK.mix(0.7).stroke_width(px(1)),
            ))
            .map_err(plot_err)?;
    }
    // vline labels in the band at the top.
    for (k, (x, label)) in panel.vlines.iter().enumerate() {
        let Some(row) = plan.vrows[k] else { continue };
        let xp = chart.backend_coord(&(*x, ya.lo)).0 - plot_rect.x0;
        let (a, b) = vlabel_span(xp, label, plot_rect.x1 - plot_rect.x0);
        let top = plot_rect.y0 + pxi(3) + pxi(VLABEL_ROW_H) * row as i32;
        labels.push(Rect {
            x0: plot_rect.x0 + a,
            y0: top,
            x1: plot_rect.x0 + b,
            y1: top + text_h(FONT_LABEL),
        });
        text(root, label, (plot_rect.x0 + a, top), FONT_LABEL, HPos::Left)?;
    }
    // hline labels: beside the line where they touch no data and no other label.
    for &i in &plan.hlines {
        let (y, label) = (&panel.hlines[i].0, &panel.hlines[i].1);
        if label.is_empty() {
            continue;
        }
        let yp = chart.backend_coord(&(xa.lo, *y)).1;
        let (w, h) = (text_w(label, FONT_LABEL), text_h(FONT_LABEL));
        let inner = plot_rect.x1 - plot_rect.x0 - w - pxi(8);
        let mut best: Option<(usize, Rect)> = None;
        for f in [
            0.98, 0.02, 0.5, 0.75, 0.25, 0.9, 0.1, 0.6, 0.4, 0.85, 0.15, 0.65, 0.35,
        ] {
            for above in [true, false] {
                let x0 = plot_rect.x0 + pxi(4) + (f * inner.max(0) as f64) as i32;
                let y0 = if above { yp - pxi(3) - h } else { yp + pxi(3) };
                let r = Rect {
                    x0,
                    y0,
                    x1: x0 + w,
                    y1: y0 + h,
                };
                if r.y0 < plot_rect.y0 || r.y1 > plot_rect.y1 {
                    continue;
                }
                let cost = obstacles.hits(&r)
                    + 1000 * labels.iter().filter(|l| l.grown(pxi(2)).overlaps(&r)).count();
                if best.as_ref().is_none_or(|b| cost < b.0) {
                    best = Some((cost, r));
                }
                if cost == 0 {
                    break;
                }
            }
            if best.as_ref().is_some_and(|b| b.0 == 0) {
                break;
            }
        }
        if let Some((_, r)) = best {
            root.draw(&Rectangle::new(
                [(r.x0 - pxi(1), r.y0), (r.x1 + pxi(1), r.y1)],
                WHITE.mix(0.8).filled(),
            ))
            .map_err(|e| plot_err(format!("{e:?}")))?;
            text(root, label, (r.x0, r.y0), FONT_LABEL, HPos::Left)?;
            labels.push(r);
        }
    }
    // Legend strip below the axes, aligned with the plot area.
    if !plan.rows.is_empty() {
        let top = cy + pxi(CELL_H as i32);
        let bottom = top + legend_h(plan.rows.len()) as i32;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| plot_err(format!("{e:?}"));
        root.draw(&Rectangle::new(
            [(plot_rect.x0, top), (plot_rect.x1, bottom - pxi(2))],
            LEGEND_FRAME.stroke_width(px(1)),
        ))
        .map_err(e)?;
        for (r, row) in plan.rows.iter().enumerate() {
            let row_top = top + pxi(LEGEND_PAD as i32) + pxi(LEGEND_ROW_H as i32) * r as i32;
            let yc = row_top + pxi(LEGEND_ROW_H as i32) / 2 - pxi(1);
            for &(i, x) in row {
                let it = &plan.legend[i];
                let mut tx = plot_rect.x0 + x;
                if let Some(si) = it.series {
                    swatch(root, &panel.series[si], colors[si], tx, yc)?;
                    tx += pxi(SWATCH_W);
                }
                text(
                    root,
                    &it.text,
                    (tx, yc - text_h(FONT_LEGEND) / 2),
                    FONT_LEGEND,
                    HPos::Left,
                )?;
            }
        }
    }
    Ok(())
}

/// Cell rectangles (x, y, w, h in nominal px) of `n` panels on `cols` columns whose rows have the
/// given heights; a last row with fewer panels shares the full width among them.
fn cells(n: usize, cols: usize, row_h: &[u32]) -> Vec<(u32, u32, u32, u32)> {
    let total_w = CELL_W * cols as u32;
    let mut out = Vec::new();
    let mut y = FIG_TITLE_H;
    for (r, h) in row_h.iter().enumerate() {
        let k = (n - r * cols).min(cols) as u32;
        let w = total_w / k;
        for c in 0..k {
            out.push((c * w, y, w, *h));
        }
        y += h;
    }
    out
}

/// Render panels on a grid of `cols` columns into an SVG document.
pub fn render_svg(title: &str, panels: &[Panel], cols: usize) -> Result<String> {
    if panels.is_empty() {
        return Err(Error::invalid("plot", "no panels to draw"));
    }
    let cols = cols.clamp(1, panels.len());
    let rows = panels.len().div_ceil(cols);
    let total_w = CELL_W * cols as u32;
    // Plans with the cell widths of each row, then each row's height from its tallest legend.
    let mut plans = Vec::new();
    let mut row_h = Vec::new();
    for r in 0..rows {
        let k = (panels.len() - r * cols).min(cols);
        let cw = px(total_w / k as u32);
        let mut legend = 0;
        for p in &panels[r * cols..r * cols + k] {
            let pl = plan(p, cw);
            legend = legend.max(legend_h(pl.rows.len()));
            plans.push(pl);
        }
        row_h.push(CELL_H + legend / SUPERSAMPLE + 4);
    }
    let cells = cells(panels.len(), cols, &row_h);
    let w = total_w;
    let h = FIG_TITLE_H + row_h.iter().sum::<u32>();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(w), px(h))).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut fig_font = FONT_FIG_TITLE;
        while fig_font > 10 && text_w(title, fig_font) > pxi(w as i32 - 16) {
            fig_font -= 1;
        }
        text(&root, title, (pxi(w as i32 / 2), pxi(8)), fig_font, HPos::Center)?;
        for ((panel, pl), (x, y, cw, ch)) in panels.iter().zip(&plans).zip(&cells) {
            let cell = root.clone().shrink((px(*x), px(*y)), (px(*cw), px(*ch)));
            draw_panel(&root, &cell, panel, pl)?;
        }
        root.present().map_err(plot_err)?;
    }
    // Nominal display size, drawing coordinates kept in the viewBox.
    let big = format!(r#"<svg width="{}" height="{}""#, px(w), px(h));
    if !svg.starts_with(&big) {
        return Err(Error::invalid(
            "plot",
            "unexpected SVG header from the plotting backend",
        ));
    }
    Ok(format!(r#"<svg width="{w}" height="{h}""#) + &svg[big.len()..])
}

/// Render and write atomically to `path`.
pub fn write_svg(path: &Path, title: &str, panels: &[Panel], cols: usize) -> Result<()> {
    let svg = render_svg(title, panels, cols)?;
    crate::io::write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spans at the bottom of the doubles (the fuzz found a 5e-324 V amplitude plotted) give an
    /// axis without ticks, not an unbounded tick count (it panicked with "capacity overflow").
    #[test]
    fn subnormal_spans_do_not_panic() {
        for (lo, hi) in [
            (0.0, 5e-324),
            (-5e-324, 5e-324),
            (1.0, 1.0 + 2.3e-16),
            (-1e-310, 1e-310),
        ] {
            let ax = make_axis(lo, hi, false, 400, true);
            assert!(ax.ticks.len() <= 1000 && ax.light.len() <= 10_001, "{lo}..{hi}");
        }
    }

    #[test]
    fn ticks_use_one_notation_per_axis_and_zero_for_rounding() {
        // 0 … 1e6: every tick scientific (was `10000` next to `1.0e6`)
        let f = TickFormat::for_axis(-5e4, 1.05e6, false);
        assert_eq!(fmt_tick(2e5, &f), "2.0e5");
        assert_eq!(fmt_tick(1e4, &f), "1.0e4");
        assert_eq!(fmt_tick(0.0, &f), "0");
        // A tick that is zero to rounding on a −1…1 axis (was `-2.2e-16`)
        let f = TickFormat::for_axis(-1.0, 1.0, false);
        assert_eq!(fmt_tick(-2.2e-16, &f), "0");
        assert_eq!(fmt_tick(0.5, &f), "0.5");
        // A small axis keeps its small ticks (not zero): 0 … 1e-6 m
        let f = TickFormat::for_axis(0.0, 1e-6, false);
        assert_eq!(fmt_tick(2e-7, &f), "2.0e-7");
        // Log axis 3 … 800 Hz: plain; 1e-3 … 1: scientific throughout
        let f = TickFormat::for_axis(3.0, 800.0, true);
        assert_eq!(fmt_tick(100.0, &f), "100");
        let f = TickFormat::for_axis(1e-3, 1.0, true);
        assert_eq!(fmt_tick(0.1, &f), "1.0e-1");
    }

    #[test]
    fn short_log_axes_get_sub_decade_labels() {
        let (pw, ph) = plot_size(px(CELL_W));
        // Fig. 8: 3 … 800 Hz (2.4 decades) was labelled 10 and 100 only.
        let a = make_axis(3.0, 800.0, true, pw, true);
        let labels: Vec<String> = a.ticks.iter().map(|t| fmt_tick(*t, &a.fmt)).collect();
        assert_eq!(labels, ["5", "10", "20", "50", "100", "200", "500"], "{labels:?}");
        // Four decades: decades only.
        let a = make_axis(0.1, 1000.0, true, pw, true);
        assert_eq!(a.ticks.len(), 5, "{:?}", a.ticks);
        // Less than a decade still gets at least three labels.
        let a = make_axis(30.0, 80.0, true, ph, false);
        assert!(a.ticks.len() >= 3, "{:?}", a.ticks);
        // A narrow axis far from 0 keeps its ticks apart (was `1.1e7` on every tick).
        let a = make_axis(1.0435e7, 1.0615e7, false, ph, false);
        let labels: Vec<String> = a.ticks.iter().map(|t| fmt_tick(*t, &a.fmt)).collect();
        let mut d = labels.clone();
        d.dedup();
        assert_eq!(d.len(), labels.len(), "{labels:?}");
        // Linear: nice steps, 0 exactly.
        let a = make_axis(-0.05, 1.05, false, ph, false);
        assert!(a.ticks.contains(&0.0) && a.ticks.len() >= 5, "{:?}", a.ticks);
        // No two x labels touch, even on a crowded scientific axis.
        let a = make_axis(-1.1e7, 1.1e7, false, pw, true);
        let pos: Vec<f64> = a.ticks.iter().map(|t| a.frac(*t) * pw as f64).collect();
        let w = text_w("-1.0e7", FONT_TICK) as f64;
        assert!(pos.windows(2).all(|p| p[1] - p[0] >= w), "{:?}", a.ticks);
    }

    #[test]
    fn far_limits_become_notes_near_ones_set_the_scale() {
        // ΔP_V of ±3e5 Pa with the ±1.05e7 supply limits (run.svg plotted the data flat).
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| 3e5 * (300.0 * t).sin()).collect();
        let p = Panel::new("p", "t", "y")
            .with(Series::line("ΔP_V", t.clone(), y.clone()))
            .hline(1.05e7, "+ΔP_S/2")
            .hline(-1.05e7, "−ΔP_S/2");
        let pl = plan(&p, px(CELL_W));
        assert!(pl.y.hi < 4e5 && pl.y.lo > -4e5, "{:?}", (pl.y.lo, pl.y.hi));
        assert!(pl.hlines.is_empty());
        let note = pl.legend.iter().find(|i| i.series.is_none()).expect("note");
        assert!(note.text.contains("+ΔP_S/2 = 1.050e7 (above)"), "{}", note.text);
        // A limit within the data's scale is drawn and included.
        let p = Panel::new("p", "t", "y")
            .with(Series::line("σ", t, y.iter().map(|v| 5e8 + v * 1000.0).collect()))
            .hline(9e8, "permitted");
        let pl = plan(&p, px(CELL_W));
        assert_eq!(pl.hlines, [0]);
        assert!(pl.y.hi > 9e8);
    }

    #[test]
    fn vline_labels_get_rows_and_a_band_above_the_data() {
        let f: Vec<f64> = (0..200).map(|i| 0.1 * 1.05f64.powi(i)).collect();
        let p = Panel::new("p", "f", "y")
            .log(true, true)
            .with(Series::line("a", f.clone(), f.iter().map(|x| 1.0 / x).collect()))
            .vline(110.0, "ω_β 110.0 Hz")
            .vline(294.6, "ω_α 294.6 Hz")
            .vline(2.21, "c_L/d_L 2.21 Hz");
        let pl = plan(&p, px(CELL_W));
        // ω_β and ω_α are 0.43 decade apart, closer than a label: two rows.
        assert_ne!(pl.vrows[0], pl.vrows[1]);
        // The data's maximum lies below the band of two label rows.
        let (_, ph) = plot_size(px(CELL_W));
        let top_of_data = pl.y.frac(1.0 / f[0]) * ph as f64;
        assert!(ph as f64 - top_of_data >= (2 * pxi(VLABEL_ROW_H)) as f64);
    }

    #[test]
    fn incomplete_last_row_fills_the_width() {
        let c = cells(5, 2, &[380, 380, 380]);
        assert_eq!(c.len(), 5);
        assert_eq!(c[4], (0, FIG_TITLE_H + 760, 1120, 380));
        assert_eq!(c[3].2, 560);
    }

    #[test]
    fn segment_rectangle_intersection() {
        let r = Rect {
            x0: 0,
            y0: 0,
            x1: 10,
            y1: 10,
        };
        assert!(r.hit_by_segment((-5, 5), (15, 5)));
        assert!(r.hit_by_segment((2, 2), (3, 3)));
        assert!(!r.hit_by_segment((-5, -5), (-1, 20)));
        assert!(!r.hit_by_segment((11, 0), (20, 10)));
    }

    #[test]
    fn dashed_curve_has_a_dashed_swatch() {
        let p = Panel::new("p", "x", "y")
            .with(Series::line("solid", vec![0.0, 1.0], vec![0.0, 1.0]))
            .with(Series::line("dashed", vec![0.0, 1.0], vec![1.0, 0.0]).dashed());
        let svg = render_svg("t", &[p], 1).unwrap();
        // The legend swatches are the horizontal two-point strokes (the curves are diagonal).
        let segs = |color: &str| -> Vec<(i64, i64)> {
            svg.lines()
                .filter(|l| l.contains("<polyline") && l.contains(&format!("stroke=\"{color}\"")))
                .filter_map(|l| {
                    let pts = l.split("points=\"").nth(1)?.split('"').next()?;
                    let p: Vec<(i64, i64)> = pts
                        .split_whitespace()
                        .filter_map(|xy| {
                            let (x, y) = xy.split_once(',')?;
                            Some((x.parse().ok()?, y.parse().ok()?))
                        })
                        .collect();
                    (p.len() == 2 && p[0].1 == p[1].1).then(|| (p[0].0, p[1].0))
                })
                .collect()
        };
        let hex = |c: RGBColor| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        let (solid, dashed) = (segs(&hex(PALETTE[0])), segs(&hex(PALETTE[1])));
        assert_eq!(solid.len(), 1, "{solid:?}");
        assert!(dashed.len() >= 2, "{dashed:?}");
        assert!(dashed[1].0 - dashed[0].1 > 0, "{dashed:?}");
    }

    #[test]
    fn svg_has_nominal_size_and_subpixel_coordinates() {
        // A slow ramp over 1000 points next to a flat line at 0: the ramp covers ≈ 0.05/1.16 of
        // a ≈ 300 px plot height, ≈ 13 nominal px — a staircase of ≤ 14 levels on integer
        // nominal pixels, ≈ 52 levels at 4× supersampling.
        let xs: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 1.0 + 0.05 * x / 1000.0).collect();
        let ramp = Panel::new("ramp", "x", "y")
            .with(Series::line("ramp", xs, ys))
            .with(Series::line("flat", vec![0.0, 999.0], vec![0.0, 0.0]));
        let svg = render_svg("t", &[ramp], 1).unwrap();
        let (w, h) = (560, FIG_TITLE_H + CELL_H + 4 + legend_h(1) / SUPERSAMPLE);
        assert!(
            svg.starts_with(&format!(
                r#"<svg width="{w}" height="{h}" viewBox="0 0 {} {}""#,
                px(w),
                px(h)
            )),
            "{}",
            &svg[..120]
        );
        // The ramp's polyline: distinct y coordinates in drawing pixels.
        let line = svg
            .lines()
            .find(|l| l.contains("<polyline") && l.contains("#1F77B4") && l.matches(',').count() > 100)
            .expect("ramp polyline");
        let pts = line.split("points=\"").nth(1).unwrap();
        let mut ys: Vec<i64> = pts
            .split_whitespace()
            .filter_map(|p| p.split(',').nth(1))
            .filter_map(|y| y.trim_end_matches("\"/>").parse().ok())
            .collect();
        ys.sort();
        ys.dedup();
        assert!(ys.len() > 40, "{} levels", ys.len());
    }
}
