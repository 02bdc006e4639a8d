//! Reproduction of the paper's figures and characteristic numbers (`hydrorotor paper`).
//!
//! Each figure is a function that computes its data with the library, writes its files into
//! the output folder and returns a [`Section`] of the Markdown summary comparing the computed
//! numbers with those printed in the paper. [`reproduce`] runs them all and writes `summary.md`.
//!
//! - [`fig7`]: Fig. 7, transfer characteristic of the actuator (eq. 16–17).
//! - [`fig8`]: Fig. 8 (synthetic), noise-excited measurement, H1 estimate and parameter fit (§5.2).
//! - [`fig10`]: Fig. 10, unbalanced rotor through the critical speeds with and without control;
//!   [`fig10_range`] puts the paper's single-speed gain beside a range design and the
//!   actuator-authority bound.

pub mod fig10;
pub mod fig10_range;
pub mod fig7;
pub mod fig8;
pub mod html;

use crate::actuator::ActuatorParams;
use crate::error::Result;
use std::path::{Path, PathBuf};

/// One part of the summary and the files it wrote.
#[derive(Debug, Clone)]
pub struct Section {
    /// Markdown text (starting with a `##` heading).
    pub markdown: String,
    /// Files written for this section.
    pub files: Vec<PathBuf>,
    /// The compared numbers of the section's table (empty when the paper prints none).
    pub comparisons: Vec<Comparison>,
}

/// One compared number: the paper's value and ours.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// Value stated in the paper.
    pub paper: f64,
    /// Value computed here.
    pub computed: f64,
    /// Unit of both.
    pub unit: String,
    /// How the computed value was obtained and why it may differ.
    pub note: String,
}

impl Comparison {
    /// (computed − paper) / paper.
    pub fn rel_diff(&self) -> f64 {
        (self.computed - self.paper) / self.paper
    }
}

/// Render comparisons as a Markdown table.
pub fn comparison_table(rows: &[Comparison]) -> String {
    let mut s =
        String::from("| quantity | paper | computed | rel. diff. | how / why |\n|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} {} | {:.4} {} | {:+.2} % | {} |\n",
            r.quantity.replace('|', "\\|"),
            r.paper,
            r.unit,
            r.computed,
            r.unit,
            100.0 * r.rel_diff(),
            r.note.replace('|', "\\|")
        ));
    }
    s
}

/// Run every figure into `out_dir` and write `summary.md` and `report.html` (the same
/// sections as one self-contained page, [`html::paper_page`]); returns the files written.
pub fn reproduce(out_dir: &Path) -> Result<Vec<PathBuf>> {
    let p = ActuatorParams::paper_fig6();
    let sections = vec![
        fig7::fig7(&p, out_dir)?,
        fig8::fig8(&p, out_dir)?,
        fig10::fig10(&p, out_dir)?,
        // Later figures (Fig. 8, Fig. 10) add one line each here.
    ];
    let mut md = String::from(
        "# hydrorotor — reproduction of *Hydraulic actuator system for rotor control*\n\n\
         Every number below is computed by this build from the paper's Fig. 6 data; the paper's \
         printed value stands beside it with the relative difference.\n\n",
    );
    let mut files = Vec::new();
    for s in &sections {
        md.push_str(&s.markdown);
        md.push('\n');
        files.extend(s.files.iter().cloned());
    }
    let summary = out_dir.join("summary.md");
    crate::io::write_atomic(&summary, md.as_bytes())?;
    files.push(summary);
    let page = html::paper_page(&sections)?;
    let report = out_dir.join("report.html");
    crate::io::write_atomic(&report, page.as_bytes())?;
    files.push(report);
    Ok(files)
}
