//! Histograms of sweep results (the uncertainty sweep's per-sample metrics), drawn as step
//! outlines with the quantiles marked.

use super::{Panel, Series};

/// A panel with the histogram of `values` over `bins` equal bins (step outline, count per bin),
/// vertical lines at the 5 %, 50 % and 95 % quantiles, and optionally at a limit.
pub fn histogram_panel(
    title: &str,
    x_label: &str,
    values: &[f64],
    bins: usize,
    quantiles: [f64; 3],
    limit: Option<(f64, &str)>,
) -> Panel {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let mut p = Panel::new(title, x_label, "samples");
    if finite.is_empty() {
        return p;
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bins = bins.max(1);
    let width = if hi > lo { (hi - lo) / bins as f64 } else { 1.0 };
    let mut counts = vec![0usize; bins];
    for v in &finite {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let (mut xs, mut ys) = (vec![lo], vec![0.0]);
    for (k, c) in counts.iter().enumerate() {
        let a = lo + width * k as f64;
        xs.extend([a, a + width]);
        ys.extend([*c as f64, *c as f64]);
    }
    xs.push(lo + width * bins as f64);
    ys.push(0.0);
    p = p.with(Series::line(format!("{} samples", finite.len()), xs, ys));
    for (q, name) in quantiles.iter().zip(["5 %", "median", "95 %"]) {
        if q.is_finite() {
            p = p.vline(*q, name);
        }
    }
    if let Some((x, name)) = limit {
        p = p.vline(x, name);
    }
    p
}
