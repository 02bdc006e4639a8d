//! SVG rendering of [`Panel`] grids (plotters, SVG backend, no system fonts needed).
//!
//! plotters places everything on integer pixels, which turns a smooth response curve into a
//! visible staircase at the nominal size. Every figure is therefore drawn on a canvas
//! [`SUPERSAMPLE`] times larger (all lengths, fonts and strokes scaled with it) and the SVG
//! keeps the large `viewBox` with the nominal `width`/`height`: coordinates are resolved to
//! 1/[`SUPERSAMPLE`] px while the document still opens at its nominal size.

#[cfg(test)]
use super::Series;
use super::{LegendCorner, Panel};
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// Drawing resolution relative to the nominal SVG size (see the module docs).
pub const SUPERSAMPLE: u32 = 4;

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

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::invalid("plot", e.to_string())
}

fn range_of(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (-1.0, 1.0) };
    }
    if log {
        if hi <= lo {
            return (lo / 10.0, hi * 10.0);
        }
        let r = (hi / lo).powf(0.03);
        (lo / r, hi * r)
    } else {
        if hi <= lo {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            return (lo - d, hi + d);
        }
        let d = (hi - lo) * 0.05;
        (lo - d, hi + d)
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, panel: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = range_of(
        panel.series.iter().flat_map(|s| s.xs.iter().copied()),
        panel.log_x,
    );
    let (y0, y1) = range_of(
        panel.series.iter().flat_map(|s| s.ys.iter().copied()),
        panel.log_y,
    );
    let x_ticks = TickFormat::for_axis(x0, x1, panel.log_x);
    let y_ticks = TickFormat::for_axis(y0, y1, panel.log_y);
    macro_rules! body {
        ($chart:ident) => {{
            $chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style(("sans-serif", px(12)))
                .axis_desc_style(("sans-serif", px(13)))
                .axis_style(BLACK.stroke_width(px(1)))
                .bold_line_style(BLACK.mix(0.2).stroke_width(px(1)))
                .light_line_style(BLACK.mix(0.05).stroke_width(px(1)))
                .set_all_tick_mark_size(pxi(5))
                .x_label_formatter(&|v| fmt_tick(*v, &x_ticks))
                .y_label_formatter(&|v| fmt_tick(*v, &y_ticks))
                .draw()
                .map_err(plot_err)?;
            for (i, s) in panel.series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let ok = |x: f64, y: f64| {
                    x.is_finite() && y.is_finite() && (!panel.log_x || x > 0.0) && (!panel.log_y || y > 0.0)
                };
                if s.markers {
                    let pts: Vec<(f64, f64)> =
                        s.xs.iter()
                            .zip(&s.ys)
                            .filter(|(x, y)| ok(**x, **y))
                            .map(|(x, y)| (*x, *y))
                            .collect();
                    $chart
                        .draw_series(pts.into_iter().map(|p| Circle::new(p, px(2), color.filled())))
                        .map_err(plot_err)?
                        .label(s.name.as_str())
                        .legend(move |(x, y)| Circle::new((x + pxi(10), y), px(3), color.filled()));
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
                let style = color.stroke_width(px(2));
                let mut first = true;
                for seg in segments.into_iter().filter(|s| !s.is_empty()) {
                    let anno = if s.dashed {
                        $chart
                            .draw_series(DashedLineSeries::new(seg, px(6), px(4), style))
                            .map_err(plot_err)?
                    } else {
                        $chart
                            .draw_series(LineSeries::new(seg, style))
                            .map_err(plot_err)?
                    };
                    if first {
                        // The swatch shows the dashes of a dashed curve (two strokes with a gap).
                        let gap = if s.dashed { pxi(4) } else { 0 };
                        anno.label(s.name.as_str()).legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (pxi(8), 0)], color.stroke_width(px(2)))
                                + PathElement::new(
                                    vec![(pxi(8) + gap, 0), (pxi(20), 0)],
                                    color.stroke_width(px(2)),
                                )
                        });
                        first = false;
                    }
                }
            }
            for (k, (x, label)) in panel.vlines.iter().enumerate() {
                // Stagger the labels downwards so that neighbouring markers stay readable.
                let frac = 0.07 * k as f64;
                let y_label = if panel.log_y {
                    y1 * (y0 / y1).powf(frac)
                } else {
                    y1 - (y1 - y0) * frac
                };
                if x.is_finite() && (!panel.log_x || *x > 0.0) {
                    $chart
                        .draw_series(DashedLineSeries::new(
                            vec![(*x, y0), (*x, y1)],
                            px(3),
                            px(3),
                            BLACK.mix(0.4).stroke_width(px(1)),
                        ))
                        .map_err(plot_err)?;
                    $chart
                        .draw_series(std::iter::once(Text::new(
                            format!(" {label}"),
                            (*x, y_label),
                            ("sans-serif", px(11)).into_font(),
                        )))
                        .map_err(plot_err)?;
                }
            }
            if panel.series.len() > 1 {
                $chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK.mix(0.3))
                    .label_font(("sans-serif", px(12)))
                    .margin(px(5))
                    .legend_area_size(px(30))
                    .position(match panel.legend {
                        LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
                        LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
                        LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
                        LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
                    })
                    .draw()
                    .map_err(plot_err)?;
            }
        }};
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(panel.title.as_str(), ("sans-serif", px(15)))
        .margin(px(8))
        .x_label_area_size(px(40))
        .y_label_area_size(px(70));
    match (panel.log_x, panel.log_y) {
        (true, true) => {
            let mut chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(plot_err)?;
            body!(chart)
        }
        (true, false) => {
            let mut chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(plot_err)?;
            body!(chart)
        }
        (false, true) => {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(plot_err)?;
            body!(chart)
        }
        (false, false) => {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(plot_err)?;
            body!(chart)
        }
    }
    Ok(())
}

/// How the ticks of one axis are labelled: one notation for the whole axis (plain when the
/// axis lies within 1e-2 ≤ |v| < 1e5, scientific otherwise — no `10000` next to `1.0e5`), and
/// `0` for a tick that is zero to rounding (|v| < 1e-9 of the span: no `-2.2e-16`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct TickFormat {
    scientific: bool,
    zero_below: f64,
}

impl TickFormat {
    fn for_axis(lo: f64, hi: f64, log: bool) -> Self {
        let big = lo.abs().max(hi.abs());
        // A linear axis is judged by its largest magnitude (ticks near 0 are labelled 0 or in
        // its notation); a log axis by both ends.
        let small = if log { lo.abs().min(hi.abs()) } else { big };
        TickFormat {
            scientific: big >= 1e5 || small < 1e-2,
            zero_below: if log { 0.0 } else { (hi - lo).abs() * 1e-9 },
        }
    }
}

/// Compact tick label in the axis's notation ([`TickFormat`]).
fn fmt_tick(v: f64, f: &TickFormat) -> String {
    if v == 0.0 || v.abs() < f.zero_below {
        "0".into()
    } else if f.scientific {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Render panels on a grid of `cols` columns into an SVG document.
pub fn render_svg(title: &str, panels: &[Panel], cols: usize) -> Result<String> {
    if panels.is_empty() {
        return Err(Error::invalid("plot", "no panels to draw"));
    }
    let cols = cols.clamp(1, panels.len());
    let rows = panels.len().div_ceil(cols);
    let (w, h) = (560 * cols as u32, 380 * rows as u32 + 40);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(w), px(h))).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(title, ("sans-serif", px(18))).map_err(plot_err)?;
        let areas = root.split_evenly((rows, cols));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel)?;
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
    fn dashed_curve_has_a_dashed_swatch() {
        let p = Panel::new("p", "x", "y")
            .with(Series::line("solid", vec![0.0, 1.0], vec![0.0, 1.0]))
            .with(Series::line("dashed", vec![0.0, 1.0], vec![1.0, 0.0]).dashed());
        let svg = render_svg("t", &[p], 1).unwrap();
        // The legend swatches are the horizontal two-point strokes (the curves are diagonal):
        // per colour, the gap between the end of the first and the start of the second.
        let gap = |color: &str| -> i64 {
            let segs: Vec<(i64, i64)> = svg
                .lines()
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
                .collect();
            assert_eq!(segs.len(), 2, "{color}: {segs:?}");
            segs[1].0 - segs[0].1
        };
        let hex = |c: RGBColor| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        let (solid, dashed) = (hex(PALETTE[0]), hex(PALETTE[1]));
        assert_eq!(gap(&solid), 0);
        assert!(gap(&dashed) > 0);
    }

    #[test]
    fn svg_has_nominal_size_and_subpixel_coordinates() {
        // A slow ramp over 1000 points next to a flat line at 0: the ramp covers ≈ 0.05/1.16 of
        // a ≈ 330 px plot height, ≈ 14 nominal px — a staircase of ≤ 15 levels on integer
        // nominal pixels, ≈ 57 levels at 4× supersampling.
        let xs: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 1.0 + 0.05 * x / 1000.0).collect();
        let ramp = Panel::new("ramp", "x", "y")
            .with(Series::line("ramp", xs, ys))
            .with(Series::line("flat", vec![0.0, 999.0], vec![0.0, 0.0]));
        let svg = render_svg("t", &[ramp], 1).unwrap();
        let (w, h) = (560, 420);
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
            .find(|l| l.contains("<polyline") && l.contains("#1F77B4"))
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
