//! Charts (PNG and SVG) with plotters; labels use the embedded DejaVu Sans.
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).unwrap_or_else(|_| panic!("embedded font is valid"));
    });
}

/// One line of a chart; `failed` marks its last point with a cross and a reason.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub failed: Option<String>,
    /// Dashed-looking baseline (drawn thinner with markers).
    pub baseline: bool,
    /// Markers only (events on a curve), no line.
    pub markers: bool,
    /// Drawn as dashed segments between pairs of points (jumps).
    pub dashed: bool,
}

impl Series {
    pub fn line(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, failed: None, baseline: false, markers: false, dashed: false }
    }
    pub fn markers(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, failed: None, baseline: false, markers: true, dashed: false }
    }
    /// Dashed segments, one per pair of points.
    pub fn jumps(name: &str, pairs: Vec<[(f64, f64); 2]>) -> Self {
        Series { name: name.into(), points: pairs.into_iter().flatten().collect(), failed: None, baseline: false, markers: false, dashed: true }
    }
}

pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
    /// Legend in the upper left corner (default lower left).
    pub legend_upper: bool,
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 23, 23),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, chart: &Chart, series: &[Series]) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let tx = |v: f64| if chart.log_x { v.max(1e-300).log10() } else { v };
    let ty = |v: f64| if chart.log_y { v.max(1e-300).log10() } else { v };
    let pts: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().map(|&(x, y)| (tx(x), ty(y)))).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1)));
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let (dx, dy) = ((x1 - x0).max(1e-9) * 0.05, (y1 - y0).max(1e-9) * 0.05);
    // log axes: label whole decades only
    let lab = |log: bool, v: f64| {
        if !log {
            let a = v.abs();
            if a >= 100.0 || a == 0.0 {
                format!("{v:.0}")
            } else if a >= 1.0 {
                format!("{v:.2}")
            } else {
                format!("{v:.3}")
            }
        } else if (v - v.round()).abs() < 1e-6 {
            format!("1e{}", v.round() as i64)
        } else {
            String::new()
        }
    };
    let mut c = ChartBuilder::on(&root)
        .caption(chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - dx)..(x1 + dx), (y0 - dy)..(y1 + dy))
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .x_label_formatter(&|v| lab(chart.log_x, *v))
        .y_label_formatter(&|v| lab(chart.log_y, *v))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, s) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        if s.dashed {
            let p: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (tx(x), ty(y))).collect();
            let gray = RGBColor(110, 110, 110);
            for pair in p.chunks_exact(2).filter(|q| q.iter().all(|v| v.0.is_finite() && v.1.is_finite())) {
                c.draw_series(DashedLineSeries::new(pair.to_vec(), 6, 4, gray.stroke_width(1))).map_err(|e| e.to_string())?;
            }
            if !p.is_empty() {
                c.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(|e| e.to_string())?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], gray.stroke_width(1)));
            }
            continue;
        }
        // a NaN point separates pieces of one series (a branch broken by jumps)
        let pieces: Vec<Vec<(f64, f64)>> = s
            .points
            .split(|q| q.0.is_nan() || q.1.is_nan())
            .map(|piece| piece.iter().map(|&(x, y)| (tx(x), ty(y))).filter(|p| p.0.is_finite() && p.1.is_finite()).collect::<Vec<_>>())
            .filter(|piece| !piece.is_empty())
            .collect();
        if pieces.len() > 1 && !s.markers {
            for piece in &pieces[1..] {
                c.draw_series(LineSeries::new(piece.clone(), color.stroke_width(2))).map_err(|e| e.to_string())?;
            }
        }
        let p: Vec<(f64, f64)> = if s.markers { pieces.concat() } else { pieces.first().cloned().unwrap_or_default() };
        let width = if s.baseline { 1 } else { 2 };
        let label = match &s.failed {
            Some(why) => format!("{} ({why})", s.name),
            None => s.name.clone(),
        };
        if s.markers {
            c.draw_series(p.iter().map(|&q| TriangleMarker::new(q, 7, color.filled())))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| TriangleMarker::new((x + 9, y), 6, color.filled()));
            continue;
        }
        c.draw_series(LineSeries::new(p.clone(), color.stroke_width(width)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        if s.baseline {
            c.draw_series(p.iter().step_by((p.len() / 25).max(1)).map(|&q| Circle::new(q, 3, color.filled()))).map_err(|e| e.to_string())?;
        }
        if let (Some(_), Some(&last)) = (&s.failed, p.last()) {
            c.draw_series(std::iter::once(Cross::new(last, 8, color.stroke_width(3)))).map_err(|e| e.to_string())?;
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(if chart.legend_upper { SeriesLabelPosition::UpperLeft } else { SeriesLabelPosition::LowerLeft })
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes `stem.png` and `stem.svg`.
pub fn line_chart(stem: &Path, chart: &Chart, series: &[Series]) -> Result<()> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| Error::External { program: "plotters".into(), message: format!("{}: {e}", p.display()) };
    draw(BitMapBackend::new(&png, (1000, 700)).into_drawing_area(), chart, series).map_err(|e| err(&png, e))?;
    draw(SVGBackend::new(&svg, (1000, 700)).into_drawing_area(), chart, series).map_err(|e| err(&svg, e))?;
    Ok(())
}
