//! Line and point figures drawn with plotters on any backend: the run's
//! PNG and SVG plots, the reproduction pages' inline SVG, the sweeps'
//! scatter plots.

use plotters::prelude::*;

/// One series of a figure.
pub struct Series {
    pub label: String,
    /// Abscissa of each value; `None`: the figure's axis.
    pub x: Option<Vec<f64>>,
    pub values: Vec<f64>,
    pub color: RGBColor,
    /// Drawn as dots of this radius [px] (e.g. the lock points), not a
    /// line.
    pub dots: Option<u32>,
}

impl Series {
    pub fn line(label: &str, values: Vec<f64>, color: RGBColor) -> Self {
        Series {
            label: label.to_owned(),
            x: None,
            values,
            color,
            dots: None,
        }
    }
}

/// The abscissa of a figure.
#[derive(Clone)]
pub struct Axis {
    pub values: Vec<f64>,
    pub label: String,
}

/// Tick label text for an axis spanning `lo..hi`: scientific notation
/// throughout where the values are small or large, else as many decimals
/// as the span needs, the same for every tick of the axis.
fn tick_label(v: f64, lo: f64, hi: f64) -> String {
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if !(1e-2..1e6).contains(&mag) {
        return if v == 0.0 {
            "0".to_owned()
        } else {
            format!("{v:.2e}")
        };
    }
    let decimals = if span > 0.0 {
        (1.0 - (span / 5.0).log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    format!("{v:.decimals$}")
}

pub fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x: &Axis,
    ylabel: &str,
    series: &[Series],
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: &dyn std::fmt::Display| e.to_string();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let time = &x.values;
    let finite_range = |vals: &mut dyn Iterator<Item = f64>| {
        vals.filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let (mut t0, mut t1) = finite_range(&mut time.iter().copied());
    for s in series {
        if let Some(xs) = &s.x {
            let (a, b) = finite_range(&mut xs.iter().copied());
            t0 = t0.min(a);
            t1 = t1.max(b);
        }
    }
    if !t0.is_finite() {
        return Err("no finite abscissa".into());
    }
    let t1 = t1.max(t0 + 1e-9);
    let (lo, hi) = finite_range(&mut series.iter().flat_map(|s| s.values.iter().copied()));
    if !lo.is_finite() || !hi.is_finite() {
        return Err("no finite values".into());
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs() * 1e-6).max(1e-12);
    let (y0, y1) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(&area)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x.label.as_str())
        .y_desc(ylabel)
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&|v| tick_label(*v, t0, t1))
        .y_label_formatter(&|v| tick_label(*v, y0, y1))
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| err(&e))?;
    for s in series {
        let color = s.color;
        let xs: &[f64] = s.x.as_deref().unwrap_or(time);
        // At most ~4000 points per series: plenty for a 1000-px-wide figure.
        let stride = (xs.len() / 4000).max(1);
        let pts = xs
            .iter()
            .zip(&s.values)
            .step_by(stride)
            .filter(|(_, v)| v.is_finite())
            .map(|(t, v)| (*t, *v));
        let anno = if let Some(r) = s.dots {
            chart
                .draw_series(pts.map(|p| Circle::new(p, r, color.filled())))
                .map_err(|e| err(&e))?
        } else {
            // Break the line at NaNs (a gap, not a jump).
            let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (t, v) in xs.iter().zip(&s.values).step_by(stride) {
                if v.is_finite() {
                    if let Some(seg) = segments.last_mut() {
                        seg.push((*t, *v));
                    }
                } else if segments.last().is_some_and(|seg| !seg.is_empty()) {
                    segments.push(Vec::new());
                }
            }
            chart
                .draw_series(segments.into_iter().map(|seg| PathElement::new(seg, color)))
                .map_err(|e| err(&e))?
        };
        anno.label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    area.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The SVG text of a figure, `width` × `height` px.
pub fn svg_string(
    size: (u32, u32),
    title: &str,
    x: &Axis,
    ylabel: &str,
    series: &[Series],
) -> Result<String, String> {
    let mut out = String::new();
    draw(
        SVGBackend::with_string(&mut out, size).into_drawing_area(),
        title,
        x,
        ylabel,
        series,
    )?;
    Ok(out)
}
