//! The self-contained HTML report: one page, figures inline as SVG, no script, no external file
//! or address.
//!
//! - [`html`]: the page builder (escaping, tables, inline figures, one inline style sheet).
//! - [`markdown`]: the Markdown subset of `summary.md` as HTML (the `paper` page reuses the
//!   summary's own text and tables).
//! - [`rotor`]: `hydrorotor report`, the design review of a rotor (with actuator and gain);
//!   [`coupled`]: its sections on the rotor with the actuator; [`geometry`]: the side-view
//!   drawing and element table from the FE description.

pub mod coupled;
pub mod geometry;
pub mod html;
pub mod markdown;
pub mod rotor;
