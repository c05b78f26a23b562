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
    /// Markers only: a text beside each point (empty: none).
    pub labels: Vec<String>,
}

impl Series {
    pub fn line(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, failed: None, baseline: false, markers: false, dashed: false, labels: Vec::new() }
    }
    /// Markers, each named by a text beside it.
    pub fn named_markers(name: &str, points: Vec<((f64, f64), String)>) -> Self {
        let (points, labels) = points.into_iter().unzip();
        Series { labels, ..Series::markers(name, points) }
    }
    pub fn markers(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, failed: None, baseline: false, markers: true, dashed: false, labels: Vec::new() }
    }
    /// Dashed segments, one per pair of points.
    pub fn jumps(name: &str, pairs: Vec<[(f64, f64); 2]>) -> Self {
        Series { name: name.into(), points: pairs.into_iter().flatten().collect(), failed: None, baseline: false, markers: false, dashed: true, labels: Vec::new() }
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
    /// A second unit on the x axis: each tick reads `v (v * factor)` (e.g.
    /// z in d and, in brackets, in sigma).
    pub x_twin: Option<f64>,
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

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, plotters::coord::Shift>, chart: &Chart, series: &[Series]) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // many series: the legend goes to the right of the chart, not over it
    let outside = series.len() > 6;
    let (w, _) = root.dim_in_pixel();
    let (plot, legend) = root.split_horizontally(if outside { w * 68 / 100 } else { w });
    let root = &plot;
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
    let x_lab = |v: f64| match chart.x_twin {
        Some(f) if !chart.log_x => format!("{} ({})", lab(false, v), lab(false, v * f)),
        _ => lab(chart.log_x, v),
    };
    let mut c = ChartBuilder::on(root)
        .caption(chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - dx)..(x1 + dx), (y0 - dy)..(y1 + dy))
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .x_label_formatter(&|v| x_lab(*v))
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
            if !s.labels.is_empty() {
                let named: Vec<((f64, f64), &String)> =
                    s.points.iter().zip(&s.labels).map(|(&(x, y), l)| ((tx(x), ty(y)), l)).filter(|(q, _)| q.0.is_finite() && q.1.is_finite()).collect();
                c.draw_series(named.into_iter().map(|(q, l)| EmptyElement::at(q) + Text::new(l.clone(), (8, -4), ("sans-serif", 12).into_font().color(&color))))
                    .map_err(|e| e.to_string())?;
            }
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
    if outside {
        legend.fill(&WHITE).map_err(|e| e.to_string())?;
        for (k, s) in series.iter().enumerate() {
            let color = if s.dashed { RGBColor(110, 110, 110) } else { COLORS[k % COLORS.len()] };
            let y = 40 + 20 * k as i32;
            let label = match &s.failed {
                Some(why) => format!("{} ({why})", s.name),
                None => s.name.clone(),
            };
            if s.markers {
                legend.draw(&TriangleMarker::new((14, y), 6, color.filled())).map_err(|e| e.to_string())?;
            } else {
                legend.draw(&PathElement::new(vec![(4, y), (24, y)], color.stroke_width(if s.dashed { 1 } else { 2 }))).map_err(|e| e.to_string())?;
            }
            legend.draw(&Text::new(label, (30, y - 7), ("sans-serif", 13))).map_err(|e| e.to_string())?;
        }
        return Ok(());
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(if chart.legend_upper { SeriesLabelPosition::UpperLeft } else { SeriesLabelPosition::LowerLeft })
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes `stem.png` and `stem.svg`.
pub fn line_chart(stem: &Path, chart: &Chart, series: &[Series]) -> Result<()> {
    panels(stem, &[(chart, series)])
}

/// Charts stacked vertically in one picture: `stem.png` and `stem.svg`.
pub fn panels(stem: &Path, charts: &[(&Chart, &[Series])]) -> Result<()> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| Error::External { program: "plotters".into(), message: format!("{}: {e}", p.display()) };
    // a legend beside the chart (more than 6 series) widens the picture
    let width = if charts.iter().any(|c| c.1.len() > 6) { 1400 } else { 1000 };
    let size = (width, if charts.len() == 1 { 700 } else { 480 * charts.len() as u32 });
    fn all<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, charts: &[(&Chart, &[Series])]) -> std::result::Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        for (area, (chart, series)) in root.split_evenly((charts.len(), 1)).iter().zip(charts) {
            draw(area, chart, series)?;
        }
        root.present().map_err(|e| e.to_string())
    }
    all(BitMapBackend::new(&png, size).into_drawing_area(), charts).map_err(|e| err(&png, e))?;
    all(SVGBackend::new(&svg, size).into_drawing_area(), charts).map_err(|e| err(&svg, e))?;
    Ok(())
}

/// One panel of [`maps`]: a field on a triangulated surface drawn flat.
pub struct Map<'a> {
    pub title: String,
    /// Plane coordinates of the vertices (e.g. the undeformed disk).
    pub xy: &'a [[f64; 2]],
    pub triangles: &'a [[usize; 3]],
    /// One value per vertex; each triangle takes its vertices' mean.
    pub values: Vec<f64>,
    /// The colour scale's ends (values outside are clamped).
    pub range: (f64, f64),
    /// What the colour measures (under the colour bar).
    pub label: String,
}

/// Viridis, from five anchors.
fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let (a, b) = (A[k], A[k + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_map<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, m: &Map) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let (body, bar) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(70));
    let ext = m.xy.iter().fold(0.0f64, |a, p| a.max(p[0].abs()).max(p[1].abs())) * 1.02;
    let ext = if ext > 0.0 { ext } else { 1.0 };
    let mut c = ChartBuilder::on(&body).caption(&m.title, ("sans-serif", 16)).margin(6).build_cartesian_2d(-ext..ext, -ext..ext).map_err(|e| e.to_string())?;
    let (lo, hi) = m.range;
    let span = (hi - lo).max(1e-300);
    c.draw_series(m.triangles.iter().map(|t| {
        let v = t.iter().map(|&i| m.values[i]).sum::<f64>() / 3.0;
        let col = viridis((v - lo) / span);
        Polygon::new(t.iter().map(|&i| (m.xy[i][0], m.xy[i][1])).collect::<Vec<_>>(), col.filled())
    }))
    .map_err(|e| e.to_string())?;
    let mut b = ChartBuilder::on(&bar).margin_left(30).margin_right(30).x_label_area_size(30).build_cartesian_2d(lo..hi, 0.0..1.0).map_err(|e| e.to_string())?;
    b.configure_mesh().disable_y_mesh().disable_y_axis().disable_x_mesh().x_labels(5).x_desc(m.label.as_str()).label_style(("sans-serif", 12)).draw().map_err(|e| e.to_string())?;
    let n = 100;
    b.draw_series((0..n).map(|k| {
        let (a, z) = (lo + span * k as f64 / n as f64, lo + span * (k + 1) as f64 / n as f64);
        Rectangle::new([(a, 0.0), (z, 1.0)], viridis((k as f64 + 0.5) / n as f64).filled())
    }))
    .map_err(|e| e.to_string())?;
    Ok(())
}

/// Maps in a grid of `cols` columns, with a title: `stem.png` and `stem.svg`.
pub fn maps(stem: &Path, title: &str, cols: usize, panels: &[Map]) -> Result<()> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| Error::External { program: "plotters".into(), message: format!("{}: {e}", p.display()) };
    let rows = panels.len().div_ceil(cols.max(1));
    let size = (420 * cols as u32, 40 + 470 * rows as u32);
    fn all<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, title: &str, cols: usize, rows: usize, panels: &[Map]) -> std::result::Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(|e| e.to_string())?;
        for (area, m) in root.split_evenly((rows, cols)).iter().zip(panels) {
            draw_map(area, m)?;
        }
        root.present().map_err(|e| e.to_string())
    }
    all(BitMapBackend::new(&png, size).into_drawing_area(), title, cols, rows, panels).map_err(|e| err(&png, e))?;
    all(SVGBackend::new(&svg, size).into_drawing_area(), title, cols, rows, panels).map_err(|e| err(&svg, e))?;
    Ok(())
}
