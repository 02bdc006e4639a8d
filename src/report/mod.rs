//! The self-contained HTML report: one page, figures inline as SVG, no script, no external file
//! or address.
//!
//! - [`html`]: the page builder (escaping, tables, inline figures, one inline style sheet).
//! - [`markdown`]: the Markdown subset of `summary.md` as HTML (the `paper` page reuses the
//!   summary's own text and tables).

pub mod html;
pub mod markdown;
