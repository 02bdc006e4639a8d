//! Figures built from result structs (physics never imports `plot`).
//!
//! One generic figure type serves every plot of the project: a grid of [`Panel`]s, each with
//! linear or logarithmic axes and any number of named line [`Series`]. The panel builders (one
//! file per figure kind: Bode, Campbell, unbalance orbit, coupled response, support, fit overlay)
//! are plain data and always available; drawing them as SVG ([`svg::render_svg`],
//! [`svg::write_svg`], re-exported here) needs the `plot` feature (plotters).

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
    /// Vertical marker lines (x position, label), e.g. characteristic frequencies.
    pub vlines: Vec<(f64, String)>,
    /// Where the legend goes (only drawn with two or more series).
    pub legend: LegendCorner,
}

/// Corner of a panel that holds the legend.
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
            legend: LegendCorner::UpperRight,
        }
    }
    /// Put the legend in another corner.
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
}

pub use campbell::campbell_panels;
pub use eigenvalues::eigenvalue_panels;
pub use orbit::unbalance_panels;
pub use support::support_panels;
