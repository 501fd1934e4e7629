//! Line plots as SVG text (plotters' SVG backend), for inlining in
//! `report.html`.

use anyhow::{anyhow, Result};
use plotters::prelude::*;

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
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all: Vec<(f64, f64)> = fig
        .curves
        .iter()
        .flat_map(|c| c.points.iter().filter(finite).copied())
        .collect();
    if all.is_empty() {
        return Err(anyhow!("no finite points to plot"));
    }
    let (mut x0, mut x1, mut y0, mut y1) = all.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
    );
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0).max(1e-12 * y1.abs().max(1.0));
    y0 -= pad;
    y1 += pad;
    x0 = x0.min(x1);
    let mut out = String::new();
    {
        let area = SVGBackend::with_string(&mut out, (900, 420)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| anyhow!("plot '{title}': {e}");
        area.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(fig.x_label.as_str())
            .y_desc(fig.y_label.as_str())
            .draw()
            .map_err(|x| e(&x))?;
        for (i, c) in fig.curves.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    c.points.iter().filter(finite).copied(),
                    color.stroke_width(2),
                ))
                .map_err(|x| e(&x))?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(&x))?;
        area.present().map_err(|x| e(&x))?;
    }
    Ok(out)
}
