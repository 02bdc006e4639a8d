//! Figures built from result structs (physics never imports `plot`).
//!
//! One generic figure type serves every plot of the project: a grid of [`Panel`]s, each with
//! linear or logarithmic axes and any number of named line [`Series`]. The panel builders (one
//! file per figure kind: Bode, Campbell, unbalance orbit, coupled response, support, fit overlay)
//! are plain data and always available; drawing them as SVG ([`svg::render_svg`],
//! [`svg::write_svg`], re-exported here) needs the `plot` feature (plotters).
//!
//! One style for every figure (see [`svg`]): ticks chosen and labelled by the renderer (one
//! notation per axis, 2–5 sub-decade labels on a log axis shorter than 2.5 decades), the legend
//! in a strip below the axes (never over data), swatches that show a curve's dashes, horizontal
//! and vertical reference lines whose labels are placed where they hit no data and no other
//! label, and reference lines far outside the data's range named in a note instead of setting
//! the scale.

pub mod bode;
pub mod campbell;
pub mod eigenvalues;
pub mod fit_overlay;
pub mod histogram;
pub mod orbit;
pub mod support;
#[cfg(feature = "plot")]
pub mod svg;

#[cfg(feature = "plot")]
pub use svg::{render_svg, write_svg, SUPERSAMPLE};

/// One named curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Abscissae.
    pub xs: Vec<f64>,
    /// Ordinates (same length as `xs`); non-finite values break the line.
    pub ys: Vec<f64>,
    /// Draw as a dashed line (second curve of a comparison).
    pub dashed: bool,
    /// Draw markers instead of a line (measured data).
    pub markers: bool,
    /// A reference curve (such as the 1× line of a Campbell diagram): thin, black, outside the
    /// palette, so that it reads as neither a mode nor a measurement.
    pub reference: bool,
    /// Line with a marker at every point (a sweep of few points).
    pub marked: bool,
    /// A wide pale band beneath the other curves (an envelope such as an orbit's major axis).
    pub halo: bool,
}

impl Series {
    /// A solid line.
    pub fn line(name: impl Into<String>, xs: Vec<f64>, ys: Vec<f64>) -> Self {
        Series {
            name: name.into(),
            xs,
            ys,
            dashed: false,
            markers: false,
            reference: false,
            marked: false,
            halo: false,
        }
    }
    /// A dashed line.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// Markers only.
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }
    /// A reference curve (thin black line outside the palette).
    pub fn reference(mut self) -> Self {
        self.reference = true;
        self
    }
    /// Line with a marker at every point.
    pub fn marked(mut self) -> Self {
        self.marked = true;
        self
    }
    /// A wide pale band beneath the other curves.
    pub fn halo(mut self) -> Self {
        self.halo = true;
        self
    }
}

/// One chart of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// Label of the x axis (with unit).
    pub x_label: String,
    /// Label of the y axis (with unit).
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The curves.
    pub series: Vec<Series>,
    /// Vertical marker lines (x position, label), e.g. characteristic frequencies; the labels
    /// sit in a band above the data.
    pub vlines: Vec<(f64, String)>,
    /// Horizontal reference lines (y position, label), e.g. limits; one far outside the data's
    /// range (beyond 2.5× its span, or a decade on a log axis) is named in a note instead of
    /// stretching the axis.
    pub hlines: Vec<(f64, String)>,
    /// Notes printed in the legend strip below the axes.
    pub notes: Vec<String>,
    /// Kept for compatibility: the legend is always drawn in a strip below the axes (outside the
    /// data), whatever the corner.
    pub legend: LegendCorner,
}

/// Corner of a panel that held the legend (kept for compatibility; the legend is now drawn
/// below the axes, where it covers no data).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendCorner {
    /// Top right (default).
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

impl Panel {
    /// An empty panel.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            vlines: Vec::new(),
            hlines: Vec::new(),
            notes: Vec::new(),
            legend: LegendCorner::UpperRight,
        }
    }
    /// Kept for compatibility (the legend is drawn below the axes).
    pub fn legend_at(mut self, corner: LegendCorner) -> Self {
        self.legend = corner;
        self
    }
    /// Use logarithmic axes.
    pub fn log(mut self, log_x: bool, log_y: bool) -> Self {
        self.log_x = log_x;
        self.log_y = log_y;
        self
    }
    /// Add a curve.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
    /// Add a vertical marker.
    pub fn vline(mut self, x: f64, label: impl Into<String>) -> Self {
        self.vlines.push((x, label.into()));
        self
    }
    /// Add a horizontal reference line.
    pub fn hline(mut self, y: f64, label: impl Into<String>) -> Self {
        self.hlines.push((y, label.into()));
        self
    }
    /// Add a note (printed below the axes).
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
        self
    }
}

pub use campbell::campbell_panels;
pub use eigenvalues::eigenvalue_panels;
pub use orbit::unbalance_panels;
pub use support::support_panels;
