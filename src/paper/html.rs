//! `report.html` of `hydrorotor paper`: the summary as one self-contained page — every figure
//! inline (the SVG this run wrote), the comparison tables, and a short reading of each figure.
//!
//! Nothing here states a number of its own: the tables come from each [`Section`]'s
//! [`Comparison`]s and its Markdown (the text of `summary.md`, [`crate::report::markdown`]), so
//! the page and `summary.md` cannot disagree.

use super::{Comparison, Section};
use crate::error::Result;
use crate::report::html::{Cell, Mark, Page};
use crate::report::markdown::{self, Block};

/// A computed value within this relative distance of the paper's counts as agreeing.
pub const AGREE_REL: f64 = 0.01;

/// What the figure written as `stem.svg` shows (plain words; the numbers come from the data).
fn what_it_shows(stem: &str) -> Option<&'static str> {
    Some(match stem {
        "fig7" => {
            "Bode diagrams of x_L/U_V and ΔP_V/U_V of the actuator with the Fig. 6 data: the full \
             model (eq. 13, solid) against the simplified one (eq. 14, dashed), with the cut-off \
             c_L/d_L, the notch ω_β and the extremum ω_α marked."
        }
        "fig8" => {
            "The paper's identification (§5.2) on a synthetic record: the H1 estimate of a \
             noise-excited run (markers) with its coherence, the model fitted to it and the \
             Fig. 6 model that generated the data."
        }
        "fig10" => {
            "Runner displacement A and nutation angle φ of the unbalanced default rotor over \
             rotor speed, without and with the constant controller designed at 100 Hz, each \
             scaled by its open-loop peak (A₀, φ₀)."
        }
        _ => return None,
    })
}

fn quantity(v: f64, unit: &str) -> String {
    format!("{v} {unit}")
}

fn agrees(c: &Comparison) -> bool {
    c.rel_diff().abs() <= AGREE_REL
}

/// The reading of one section: what it shows, what agrees and what does not (with numbers).
fn reading(s: &Section, stem: &str, blocks: &[Block]) -> Vec<(String, String, Option<Mark>)> {
    let mut r = Vec::new();
    let first_para = blocks.iter().find_map(|b| match b {
        Block::Paragraph(p) => Some(p.clone()),
        _ => None,
    });
    if let Some(w) = what_it_shows(stem).map(str::to_string).or(first_para) {
        r.push(("What it shows.".to_string(), w, None));
    }
    let line = |c: &Comparison| {
        format!(
            "{}: paper {}, computed {:.4} {} ({:+.2} %)",
            c.quantity,
            quantity(c.paper, &c.unit),
            c.computed,
            c.unit,
            100.0 * c.rel_diff()
        )
    };
    let (ok, off): (Vec<&Comparison>, Vec<&Comparison>) = s.comparisons.iter().partition(|c| agrees(c));
    if !ok.is_empty() {
        let t: Vec<String> = ok.iter().map(|c| line(c)).collect();
        r.push((
            format!("Agrees (within {:.0} %).", 100.0 * AGREE_REL),
            t.join("; ") + ".",
            Some(Mark::Pass),
        ));
    }
    for c in off {
        r.push((
            "Does not agree.".to_string(),
            format!("{} — {}", line(c), c.note),
            Some(Mark::Fail),
        ));
    }
    if s.comparisons.is_empty() {
        r.push((
            "Against the paper.".to_string(),
            "the paper prints no numbers for this figure, so only its qualitative claim is compared:"
                .to_string(),
            None,
        ));
    }
    for b in blocks {
        if let Block::Paragraph(p) = b {
            if p.starts_with("Reading") {
                if let Some((label, text)) = p.split_once(':') {
                    r.push((format!("{label}:"), text.trim().to_string(), None));
                }
            }
            if p.contains("EXCEEDED") || p.contains("FAIL") {
                r.push(("Check failed.".to_string(), p.clone(), Some(Mark::Fail)));
            }
        }
    }
    r
}

/// The page of `hydrorotor paper` from its sections (figures are read back as this run wrote
/// them, [`crate::io::output::read_written`]).
pub fn paper_page(sections: &[Section]) -> Result<String> {
    let mut page = Page::new("hydrorotor — reproduction of Hydraulic actuator system for rotor control");
    page.subtitle(
        "Every number on this page is computed by this build from the paper's Fig. 6 data; the paper's \
         printed value stands beside it with the relative difference. The same numbers are in `summary.md`; \
         the figures are the SVG files written beside this page.",
    );
    page.subtitle(&format!(
        "hydrorotor {}. A computed value within {:.0} % of the paper's is marked as agreeing; every other \
         difference is explained in its row.",
        env!("CARGO_PKG_VERSION"),
        100.0 * AGREE_REL
    ));

    // All comparisons in one table.
    page.section("summary", "Summary: the paper's numbers against this build");
    let mut rows = Vec::new();
    for s in sections {
        let heading = markdown::parse(&s.markdown)
            .into_iter()
            .find_map(|b| match b {
                Block::Heading(_, h) => Some(h),
                _ => None,
            })
            .unwrap_or_default();
        let fig = heading.split(['—', ':']).next().unwrap_or("").trim().to_string();
        for c in &s.comparisons {
            let (word, mark) = if agrees(c) {
                ("agrees", Mark::Pass)
            } else {
                ("differs", Mark::Fail)
            };
            rows.push(vec![
                Cell::Text(fig.clone()),
                Cell::Text(c.quantity.clone()),
                Cell::Num(quantity(c.paper, &c.unit)),
                Cell::Num(format!("{:.4} {}", c.computed, c.unit)),
                Cell::Num(format!("{:+.2} %", 100.0 * c.rel_diff())),
                Cell::Marked(word.into(), mark),
            ]);
        }
    }
    page.table(
        &["figure", "quantity", "paper", "computed", "rel. diff.", "verdict"],
        &rows,
    );
    page.para(
        "The explanation of each difference stands in the figure's own table below (column \"how / why\").",
    );

    for (k, s) in sections.iter().enumerate() {
        let blocks = markdown::parse(&s.markdown);
        let (heading, body) = match blocks.split_first() {
            Some((Block::Heading(_, h), rest)) => (h.clone(), rest.to_vec()),
            _ => (format!("Section {}", k + 1), blocks.clone()),
        };
        let svgs: Vec<&std::path::PathBuf> = s
            .files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "svg"))
            .collect();
        let stem = svgs
            .first()
            .and_then(|f| f.file_stem())
            .map(|x| x.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("section-{}", k + 1));
        page.section(&stem, &heading);
        for f in &svgs {
            let svg = crate::io::output::read_written(f)?;
            let name = f
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            page.figure(&svg, &format!("{heading} (`{name}`)"))?;
        }
        page.reading(&reading(s, &stem, &body));
        page.heading3("Numbers (as in summary.md)");
        page.raw(&markdown::to_html(&body, 1));
    }
    Ok(page.finish("Written by `hydrorotor paper`. Self-contained: no script, no external file or address."))
}
