//! Line plots as SVG text (plotters' SVG backend), for inlining in
//! `report.html`.

use anyhow::{anyhow, Result};
use plotters::style::RGBColor;

use crate::plot::{svg_string, Axis, Series};

/// One curve: label and (x, y) points.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A figure: axes labels and curves.
#[derive(Debug, Clone)]
pub struct Figure {
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// At most `n` points of `points`, evenly strided (keeps the pages small).
pub fn thin(points: Vec<(f64, f64)>, n: usize) -> Vec<(f64, f64)> {
    if points.len() <= n || n < 2 {
        return points;
    }
    let stride = points.len().div_ceil(n);
    points.into_iter().step_by(stride).collect()
}

/// The SVG text of `fig` with `title`, 900 × 420 px.
pub fn svg(title: &str, fig: &Figure) -> Result<String> {
    let series: Vec<Series> = fig
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| Series {
            label: c.label.clone(),
            x: Some(c.points.iter().map(|p| p.0).collect()),
            values: c.points.iter().map(|p| p.1).collect(),
            color: COLORS[i % COLORS.len()],
            dots: None,
        })
        .collect();
    let x = Axis {
        values: Vec::new(),
        label: fig.x_label.clone(),
    };
    svg_string((900, 420), title, &x, &fig.y_label, &series)
        .map_err(|e| anyhow!("plot '{title}': {e}"))
}
