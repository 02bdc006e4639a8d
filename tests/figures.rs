//! Every figure the project makes, rendered from small real runs of the CLI (`paper` for Fig. 7,
//! 8, 10 and every command's `--plot`), read back as SVG and checked as a reader would look at
//! it: no two texts overlap, no text leaves the canvas, no legend box covers plotted data, no
//! label sits on a curve; plus the specific defects of issue 16 part 3 (A₀/φ₀ given, crossover
//! reference lines, sub-decade labels, no marker clutter, model named in the title, …).
//!
//! Text boxes are estimated from the SVG as a browser lays them out: width = characters × 0.6 ×
//! font-size (generous for sans-serif), height = font-size, placed by `text-anchor` and the
//! vertical offset `dy`, rotated by a `rotate(…)` transform.

mod common;

use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy)]
struct Box2 {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Box2 {
    fn overlaps(&self, o: &Box2) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn grown(&self, d: f64) -> Box2 {
        Box2 {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
    /// Liang–Barsky: does segment a–b touch the box?
    fn hit(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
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

#[derive(Debug)]
struct TextEl {
    s: String,
    b: Box2,
}

struct Svg {
    w: f64,
    h: f64,
    texts: Vec<TextEl>,
    /// Polylines with their stroke colour.
    lines: Vec<(String, Vec<(f64, f64)>)>,
    circles: Vec<(f64, f64)>,
    legends: Vec<Box2>,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(&tag[i..j])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{name} in {tag}"))
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

fn parse(svg: &str) -> Svg {
    let vb = attr(svg, "viewBox").expect("viewBox");
    let v: Vec<f64> = vb.split_whitespace().map(|x| x.parse().unwrap()).collect();
    let (w, h) = (v[2], v[3]);
    let mut texts = Vec::new();
    let mut lines = Vec::new();
    let mut circles = Vec::new();
    let mut legends = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        let end = rest.find('>').expect("tag end");
        let tag = &rest[..=end];
        if tag.starts_with("<text") {
            let close = rest.find("</text>").expect("</text>");
            let content = unescape(rest[end + 1..close].trim());
            let n = content.chars().count() as f64;
            let fs = num(tag, "font-size");
            let (x, y) = (num(tag, "x"), num(tag, "y"));
            let tw = n * 0.6 * fs;
            let (a0, a1) = match attr(tag, "text-anchor").unwrap_or("start") {
                "middle" => (x - tw / 2.0, x + tw / 2.0),
                "end" => (x - tw, x),
                _ => (x, x + tw),
            };
            let (b0, b1) = match attr(tag, "dy").unwrap_or("") {
                "0.76em" => (y, y + fs),
                "0.5ex" => (y - fs / 2.0, y + fs / 2.0),
                "-0.5ex" => (y - fs, y),
                _ => (y - 0.8 * fs, y + 0.2 * fs),
            };
            let mut corners = vec![(a0, b0), (a1, b0), (a0, b1), (a1, b1)];
            if let Some(t) = attr(tag, "transform") {
                let args: Vec<f64> = t
                    .trim_start_matches("rotate(")
                    .trim_end_matches(')')
                    .split(',')
                    .map(|v| v.trim().parse().unwrap())
                    .collect();
                let (c, s) = (args[0].to_radians().cos(), args[0].to_radians().sin());
                let (cx, cy) = (args[1], args[2]);
                corners = corners
                    .into_iter()
                    .map(|(px, py)| {
                        let (dx, dy) = (px - cx, py - cy);
                        (cx + c * dx - s * dy, cy + s * dx + c * dy)
                    })
                    .collect();
            }
            let b = Box2 {
                x0: corners.iter().map(|c| c.0).fold(f64::INFINITY, f64::min),
                x1: corners.iter().map(|c| c.0).fold(f64::NEG_INFINITY, f64::max),
                y0: corners.iter().map(|c| c.1).fold(f64::INFINITY, f64::min),
                y1: corners.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max),
            };
            if !content.trim().is_empty() {
                texts.push(TextEl { s: content, b });
            }
            rest = &rest[close + 7..];
            continue;
        }
        if tag.starts_with("<polyline") {
            let pts: Vec<(f64, f64)> = attr(tag, "points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            lines.push((attr(tag, "stroke").unwrap_or("").to_string(), pts));
        } else if tag.starts_with("<circle") {
            circles.push((num(tag, "cx"), num(tag, "cy")));
        } else if tag.starts_with("<rect")
            && attr(tag, "stroke") == Some(hydrorotor::plot::svg::LEGEND_FRAME_HEX)
        {
            let (x, y) = (num(tag, "x"), num(tag, "y"));
            legends.push(Box2 {
                x0: x,
                y0: y,
                x1: x + num(tag, "width"),
                y1: y + num(tag, "height"),
            });
        }
        rest = &rest[end + 1..];
    }
    Svg {
        w,
        h,
        texts,
        lines,
        circles,
        legends,
    }
}

/// The style checks every figure must pass; the problems found, one line each.
fn problems(name: &str, svg: &Svg) -> Vec<String> {
    let mut out = Vec::new();
    let tol = 1.0; // drawing px (1/4 nominal px)
    for t in &svg.texts {
        if t.b.x0 < -tol || t.b.y0 < -tol || t.b.x1 > svg.w + tol || t.b.y1 > svg.h + tol {
            out.push(format!("{name}: text {:?} leaves the canvas: {:?}", t.s, t.b));
        }
    }
    for i in 0..svg.texts.len() {
        for j in i + 1..svg.texts.len() {
            let (a, b) = (&svg.texts[i], &svg.texts[j]);
            // At least 3 nominal px (12 drawing px) between two texts: closer reads as touching.
            if a.b.grown(6.0).overlaps(&b.b.grown(6.0)) {
                out.push(format!(
                    "{name}: texts {:?} and {:?} overlap ({:?} / {:?})",
                    a.s, b.s, a.b, b.b
                ));
            }
        }
    }
    // Legend boxes: no plotted line crosses them (their own swatches lie wholly inside), at
    // most one marker per entry inside.
    for l in &svg.legends {
        for (stroke, pts) in &svg.lines {
            if pts.iter().all(|p| l.contains(*p)) {
                continue; // a swatch
            }
            if pts.windows(2).any(|w| l.hit(w[0], w[1])) || pts.iter().any(|p| l.contains(*p)) {
                out.push(format!(
                    "{name}: a {stroke} polyline crosses the legend box {l:?}"
                ));
            }
        }
        let entries = svg
            .texts
            .iter()
            .filter(|t| l.contains((t.b.x0 + 1.0, t.b.y0 + 1.0)))
            .count();
        let markers = svg.circles.iter().filter(|c| l.contains(**c)).count();
        if markers > entries {
            out.push(format!(
                "{name}: {markers} markers inside a legend box of {entries} entries {l:?}"
            ));
        }
    }
    // No text sits on plotted data (curves of three or more points, markers).
    for t in &svg.texts {
        for (stroke, pts) in svg.lines.iter().filter(|l| l.1.len() >= 3) {
            if pts.windows(2).any(|w| t.b.hit(w[0], w[1])) {
                out.push(format!("{name}: text {:?} lies on a {stroke} curve", t.s));
                break;
            }
        }
        if svg.circles.iter().any(|c| t.b.contains(*c)) {
            out.push(format!("{name}: text {:?} lies on data markers", t.s));
        }
    }
    // No rounding noise as a tick (`-2.2e-16`), no `-0`.
    for t in &svg.texts {
        let s = t.s.trim();
        let tiny = s
            .split_once("e-")
            .and_then(|(_, e)| e.parse::<i32>().ok())
            .is_some_and(|e| e >= 15);
        if s == "-0" || tiny {
            out.push(format!("{name}: noise tick {s:?}"));
        }
    }
    out
}

fn run_ok(args: &[&str]) {
    let (code, out, err) = common::run(args);
    assert_eq!(code, 0, "{args:?}\n{out}\n{err}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Render every figure kind into `d`.
fn render_all(d: &Path) -> Vec<PathBuf> {
    let f = |n: &str| d.join(n);
    run_ok(&["paper", "--out", s(d)]);
    let friswell = "examples/rotor-friswell-5-9-1.toml";
    run_ok(&[
        "rotor",
        "campbell",
        "--model",
        friswell,
        "--speeds-hz",
        "0:100",
        "--speed-points",
        "41",
        "--out",
        s(&f("campbell.csv")),
        "--plot",
        s(&f("campbell.svg")),
    ]);
    run_ok(&[
        "rotor",
        "unbalance",
        "--model",
        friswell,
        "--node",
        "4",
        "--speeds-hz",
        "0:100",
        "--speed-points",
        "1000",
        "--out",
        s(&f("unbalance.csv")),
        "--plot",
        s(&f("unbalance.svg")),
    ]);
    run_ok(&[
        "rotor",
        "unbalance",
        "--model",
        friswell,
        "--node",
        "4",
        "--speeds-hz",
        "5:60",
        "--speed-points",
        "30",
        "--out",
        s(&f("unbalance30.csv")),
        "--plot",
        s(&f("unbalance30.svg")),
    ]);
    run_ok(&[
        "actuator",
        "simulate",
        "--input",
        "sine",
        "--freq-hz",
        "50",
        "--amplitude-v",
        "1",
        "--duration-s",
        "0.2",
        "--out",
        s(&f("run.csv")),
        "--plot",
        s(&f("run.svg")),
    ]);
    run_ok(&[
        "actuator",
        "simulate",
        "--model",
        "linear",
        "--input",
        "step",
        "--duration-s",
        "0.1",
        "--out",
        s(&f("runlin.csv")),
        "--plot",
        s(&f("runlin.svg")),
    ]);
    run_ok(&[
        "actuator",
        "bode",
        "--fmin-hz",
        "1",
        "--fmax-hz",
        "1000",
        "--points",
        "200",
        "--out",
        s(&f("bode.csv")),
        "--plot",
        s(&f("bode.svg")),
    ]);
    run_ok(&[
        "system",
        "design",
        "--speed-hz",
        "100",
        "--out",
        s(&f("gain.toml")),
    ]);
    let gain = f("gain.toml");
    run_ok(&[
        "system",
        "stability",
        "--gain",
        s(&gain),
        "--speeds-hz",
        "0:250",
        "--speed-points",
        "26",
        "--modes-out",
        s(&f("modes.csv")),
        "--plot",
        s(&f("eig.svg")),
    ]);
    run_ok(&[
        "system",
        "runup",
        "--gain",
        s(&gain),
        "--to-hz",
        "100",
        "--duration-s",
        "0.5",
        "--node",
        "2",
        "--out",
        s(&f("runup.csv")),
        "--plot",
        s(&f("runup.svg")),
    ]);
    run_ok(&[
        "system",
        "support",
        "--gain",
        s(&gain),
        "--points",
        "100",
        "--out",
        s(&f("support.csv")),
        "--plot",
        s(&f("support.svg")),
    ]);
    run_ok(&[
        "system",
        "margins",
        "--gain",
        s(&gain),
        "--speed-hz",
        "100",
        "--plot",
        s(&f("loop.svg")),
    ]);
    run_ok(&[
        "identify",
        "--data",
        "examples/rig.csv",
        "--columns",
        "t_s,u_v,x_m,p_pa",
        "--free",
        "c_l,k_pq,k_v,k_star",
        "--fmin-hz",
        "2",
        "--fmax-hz",
        "450",
        "--segment",
        "512",
        "--zoh-input",
        "--out",
        s(&f("fitted.toml")),
        "--report",
        s(&f("fit.json")),
        "--plot",
        s(&f("fit.svg")),
        "--residual-plot",
        s(&f("residuals.svg")),
    ]);
    run_ok(&[
        "membrane",
        "--design",
        "examples/membrane-design.toml",
        "--check",
        s(&f("run.csv")),
        "--csv",
        s(&f("margin.csv")),
        "--plot",
        s(&f("margin.svg")),
    ]);
    run_ok(&[
        "system",
        "uncertainty",
        "--gain",
        s(&gain),
        "--report",
        s(&f("fit.json")),
        "--samples",
        "12",
        "--speeds-hz",
        "5:250",
        "--speed-points",
        "20",
        "--margin-speeds-hz",
        "100",
        "--node",
        "2",
        "--out",
        s(&f("samples.csv")),
        "--summary",
        s(&f("summary.json")),
        "--plot",
        s(&f("uncertainty.svg")),
    ]);
    let mut all: Vec<PathBuf> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    all.sort();
    all
}

#[test]
fn every_figure_is_readable() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let files = render_all(&dir);
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "fig7.svg",
        "fig8.svg",
        "fig10.svg",
        "campbell.svg",
        "unbalance.svg",
        "run.svg",
        "bode.svg",
        "eig.svg",
        "runup.svg",
        "support.svg",
        "loop.svg",
        "fit.svg",
        "residuals.svg",
        "margin.svg",
        "uncertainty.svg",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not rendered: {names:?}");
    }
    let mut all_problems = Vec::new();
    let mut parsed = std::collections::BTreeMap::new();
    for (p, n) in files.iter().zip(&names) {
        let svg = parse(&std::fs::read_to_string(p).unwrap());
        assert!(svg.texts.len() > 5, "{n}: {} texts", svg.texts.len());
        all_problems.extend(problems(n, &svg));
        parsed.insert(n.clone(), svg);
    }
    let has = |n: &str, pred: &dyn Fn(&str) -> bool| parsed[n].texts.iter().any(|t| pred(&t.s));
    // Fig. 10: the scales are given; Fig. 8: the 3–800 Hz axis has sub-decade labels.
    if !(has("fig10.svg", &|s| s.contains("A₀ = ")) && has("fig10.svg", &|s| s.contains("φ₀ = "))) {
        all_problems.push("fig10.svg: A₀, φ₀ not given".into());
    }
    for l in ["20", "50", "200", "500"] {
        if !has("fig8.svg", &|s| s == l) {
            all_problems.push(format!("fig8.svg: no tick label {l} on the 3–800 Hz axis"));
        }
    }
    // Campbell: the synchronous line is named as such.
    if !has("campbell.svg", &|s| s == "1× (synchronous)") {
        all_problems.push("campbell.svg: no '1× (synchronous)' entry".into());
    }
    // Loop plot: the crossover references.
    for l in ["|l| = 1", "-180°"] {
        if !has("loop.svg", &|s| s == l) {
            all_problems.push(format!("loop.svg: no {l:?} reference line"));
        }
    }
    // Bode: the model is named in the title.
    if !has("bode.svg", &|s| s.contains("full (eq. 13) model")) {
        all_problems.push("bode.svg: no model named in the title".into());
    }
    // run.svg: the supply limits are noted, not drawn 30× beyond the data.
    if !has("run.svg", &|s| s.contains("outside the plotted range")) {
        all_problems.push("run.svg: the far limits are neither drawn nor noted".into());
    }
    // Unbalance: 1000 speeds drawn as lines, a 30-speed sweep marked.
    if !parsed["unbalance.svg"].circles.is_empty() {
        all_problems.push(format!(
            "unbalance.svg: {} markers on a 1000-point sweep",
            parsed["unbalance.svg"].circles.len()
        ));
    }
    if parsed["unbalance30.svg"].circles.len() < 30 {
        all_problems.push("unbalance30.svg: a 30-point sweep without markers".into());
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        all_problems.is_empty(),
        "{} problems:\n{}",
        all_problems.len(),
        all_problems.join("\n")
    );
}

#[test]
fn the_checks_catch_the_old_defects() {
    // A legend box over a curve, two texts on top of each other, a text off the canvas.
    let svg = format!(
        r##"<svg width="100" height="100" viewBox="0 0 400 400">
<polyline fill="none" stroke="#1F77B4" points="0,10 100,50 200,10 300,50"/>
<rect x="150" y="0" width="100" height="60" stroke="{}"/>
<text x="10" y="100" dy="0.76em" text-anchor="start" font-size="20">ω_β 110.0 Hz</text>
<text x="60" y="105" dy="0.76em" text-anchor="start" font-size="20">ω_α 294.6 Hz</text>
<text x="390" y="300" dy="0.76em" text-anchor="start" font-size="20">-2.2e-16</text>
</svg>"##,
        hydrorotor::plot::svg::LEGEND_FRAME_HEX
    );
    let p = problems("t", &parse(&svg));
    assert!(p.iter().any(|l| l.contains("crosses the legend")), "{p:?}");
    assert!(p.iter().any(|l| l.contains("overlap")), "{p:?}");
    assert!(p.iter().any(|l| l.contains("leaves the canvas")), "{p:?}");
    assert!(p.iter().any(|l| l.contains("noise tick")), "{p:?}");
    // A rotated y-axis label (rotate(270)) is tall, not wide.
    let svg = r#"<svg viewBox="0 0 400 400"><text x="32" y="200" dy="0.76em" text-anchor="middle" font-size="10" transform="rotate(270, 32, 200)">a long axis label</text></svg>"#;
    let t = &parse(svg).texts[0];
    assert!(t.b.y1 - t.b.y0 > 90.0 && t.b.x1 - t.b.x0 < 11.0, "{:?}", t.b);
}
