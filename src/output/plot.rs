//! PNG line plots (convergence curves, energy histories) via plotters' bitmap backend.
//!
//! Text uses the DejaVu Sans bytes embedded in the binary, so plotting works on machines
//! without system fonts. plotters can only encode PNG to a path, so the image is rendered to
//! a temporary `.png` beside the target and renamed over it (same crash safety as
//! [`write_atomic`](super::atomic::write_atomic)).

use std::path::Path;
use std::sync::Once;

use anyhow::{Context as _, bail};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::atomic::write_atomic_with;
use super::glyphs::Glyphs;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    #[default]
    Line,
    Markers,
    LineMarkers,
}

/// One curve; points are `(x, y)` in data units.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: SeriesStyle,
}

/// Everything that goes into one chart. Axis ranges are derived from the data.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotSpec {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

const FONT: &str = "sans-serif";

/// Colour-blind friendly palette (Okabe–Ito), black last; cycles for many series.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A failure here surfaces later as a drawing error naming the font.
        let _ = register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
        let _ = register_font(FONT, FontStyle::Oblique, dejavu::sans::oblique());
        let _ = register_font(FONT, FontStyle::Italic, dejavu::sans::oblique());
    });
}

/// Renders `spec` as a `width` x `height` PNG at `path` (written atomically, parent
/// directories created). Non-finite points, and non-positive ones on a log axis, are skipped;
/// an empty plot still gets axes.
pub fn plot_png(path: &Path, spec: &PlotSpec, width: u32, height: u32) -> anyhow::Result<()> {
    if width < 16 || height < 16 {
        bail!("plot size {width}x{height} is too small");
    }
    register_fonts();
    let usable = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let series: Vec<Vec<(f64, f64)>> = spec
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .copied()
                .filter(|&(x, y)| usable(x, spec.log_x) && usable(y, spec.log_y))
                .collect()
        })
        .collect();
    let (x0, x1) = axis_range(series.iter().flatten().map(|p| p.0), spec.log_x);
    let (y0, y1) = axis_range(series.iter().flatten().map(|p| p.1), spec.log_y);
    let fx = tick_formatter(x0, x1, spec.log_x);
    let fy = tick_formatter(y0, y1, spec.log_y);
    let layout = Layout {
        legend: legend_corner(spec, &series, (x0, x1), (y0, y1)),
        x_ticks: label_count(x0, x1, spec.log_x),
        y_ticks: label_count(y0, y1, spec.log_y),
    };

    write_atomic_with(path, ".png", |tmp| -> anyhow::Result<()> {
        let root = Glyphs(BitMapBackend::new(tmp, (width, height))).into_drawing_area();
        let fmts = (
            &fx as &dyn Fn(&f64) -> String,
            &fy as &dyn Fn(&f64) -> String,
        );
        match (spec.log_x, spec.log_y) {
            (false, false) => draw(&root, spec, &series, layout, x0..x1, y0..y1, fmts),
            (true, false) => draw(
                &root,
                spec,
                &series,
                layout,
                (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
                y0..y1,
                fmts,
            ),
            (false, true) => draw(
                &root,
                spec,
                &series,
                layout,
                x0..x1,
                (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
                fmts,
            ),
            (true, true) => draw(
                &root,
                spec,
                &series,
                layout,
                (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
                (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
                fmts,
            ),
        }?;
        root.present()
            .with_context(|| format!("encoding PNG {}", tmp.display()))?;
        Ok(())
    })
    .with_context(|| format!("writing plot {}", path.display()))
}

/// Placement decisions made from the data before drawing.
struct Layout {
    legend: SeriesLabelPosition,
    x_ticks: (usize, usize),
    y_ticks: (usize, usize),
}

type Formatters<'f> = (&'f dyn Fn(&f64) -> String, &'f dyn Fn(&f64) -> String);

fn draw<XR, YR>(
    root: &DrawingArea<Glyphs<BitMapBackend<'_>>, plotters::coord::Shift>,
    spec: &PlotSpec,
    series: &[Vec<(f64, f64)>],
    layout: Layout,
    x: XR,
    y: YR,
    (fx, fy): Formatters<'_>,
) -> anyhow::Result<()>
where
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: ValueFormatter<f64>,
    YR::CoordDescType: ValueFormatter<f64>,
{
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(root)
        .caption(&spec.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_labels(layout.x_ticks.0)
        .y_labels(layout.y_ticks.0)
        .x_max_light_lines(layout.x_ticks.1)
        .y_max_light_lines(layout.y_ticks.1)
        .x_desc(&spec.x_label)
        .y_desc(&spec.y_label)
        .x_label_formatter(fx)
        .y_label_formatter(fy)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;

    for (i, (s, pts)) in spec.series.iter().zip(series).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let line = color.stroke_width(2);
        let (lines, markers) = match s.style {
            SeriesStyle::Line => (true, pts.len() == 1), // lone point: a line would be invisible
            SeriesStyle::Markers => (false, true),
            SeriesStyle::LineMarkers => (true, true),
        };
        let anno = if lines {
            chart.draw_series(LineSeries::new(pts.iter().copied(), line))?
        } else {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?
        };
        // One element type for every style; unused parts are drawn transparent.
        let icon_line = if lines {
            line
        } else {
            TRANSPARENT.stroke_width(0)
        };
        let icon_dot = if markers {
            color.filled()
        } else {
            TRANSPARENT.filled()
        };
        anno.label(s.label.as_str()).legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new([(0, 0), (20, 0)], icon_line)
                + Circle::new((10, 0), 3, icon_dot)
        });
        if lines && markers {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
    }
    if spec.series.len() > 1 {
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(layout.legend)
            .draw()?;
    }
    Ok(())
}

/// The plot corner least covered by data, so the legend hides as little as possible.
/// Lines are sampled along their segments, not just at their vertices.
fn legend_corner(
    spec: &PlotSpec,
    series: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    let norm = |v: f64, lo: f64, hi: f64, log: bool| {
        let (v, lo, hi) = if log {
            (v.log10(), lo.log10(), hi.log10())
        } else {
            (v, lo, hi)
        };
        (v - lo) / (hi - lo)
    };
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    let mut count = |u: f64, v: f64| {
        let (right, left, top, bottom) = (u > 0.55, u < 0.45, v > 0.6, v < 0.4);
        for (i, hit) in [right && top, left && top, right && bottom, left && bottom]
            .into_iter()
            .enumerate()
        {
            counts[i] += usize::from(hit);
        }
    };
    for (s, pts) in spec.series.iter().zip(series) {
        let uv: Vec<(f64, f64)> = pts
            .iter()
            .map(|&(x, y)| (norm(x, x0, x1, spec.log_x), norm(y, y0, y1, spec.log_y)))
            .collect();
        for &(u, v) in &uv {
            count(u, v);
        }
        if s.style != SeriesStyle::Markers {
            for w in uv.windows(2) {
                for k in 1..8 {
                    let t = k as f64 / 8.0;
                    count(
                        w[0].0 + t * (w[1].0 - w[0].0),
                        w[0].1 + t * (w[1].1 - w[0].1),
                    );
                }
            }
        }
    }
    match (0..4).min_by_key(|&i| counts[i]) {
        Some(1) => SeriesLabelPosition::UpperLeft,
        Some(2) => SeriesLabelPosition::LowerRight,
        Some(3) => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// Data range plus a 5 % margin (in log space for log axes). Empty data gives [0, 1]
/// (or [1, 10]); a single value is widened so plotters gets a non-empty range.
fn axis_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .map(|v| if log { v.log10() } else { v })
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    let span = hi - lo;
    let pad = if !span.is_finite() {
        0.0 // the data already spans all of f64
    } else if span > 1e-12 * lo.abs().max(hi.abs()) {
        0.05 * span
    } else if log {
        0.5 // degenerate: one decade around the value
    } else if lo == 0.0 {
        1.0
    } else {
        0.1 * lo.abs()
    };
    let (mut lo, mut hi) = ((lo - pad).max(-f64::MAX), (hi + pad).min(f64::MAX));
    if log {
        // plotters places log ticks from the first power of ten in range; without one the
        // axis would have no labels at all.
        if lo.ceil() > hi {
            (lo, hi) = (lo.floor(), hi.ceil());
        }
        (
            10f64.powf(lo).max(f64::MIN_POSITIVE),
            10f64.powf(hi).min(f64::MAX),
        )
    } else {
        (lo, hi)
    }
}

/// Tick positions 1, 2, 5 × 10^k inside [lo, hi] (plotters' own log ticks are powers of ten
/// only, which leaves a narrow axis with one label); every decade only on wide axes.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let ticks = |mantissas: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    if k1 - k0 > 3 {
        return ticks(&[1.0]);
    }
    let coarse = ticks(&[1.0, 2.0, 5.0]);
    if coarse.len() >= 3 {
        coarse
    } else {
        ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    }
}

/// Label count hint for plotters. On log axes spanning at most two decades, asking for ten
/// per decade makes plotters emit every 1..9 x 10^k, which [`tick_formatter`] thins to 1, 2, 5;
/// wider log axes get one label per decade.
/// Returns (labels, light lines between labels); the 1..9 ticks already form a fine grid.
fn label_count(lo: f64, hi: f64, log: bool) -> (usize, usize) {
    if !log {
        return (10, 4);
    }
    let decades = (hi / lo).log10().floor().max(1.0) as usize;
    if decades <= 2 {
        (10 * decades, 0)
    } else {
        (10, 4)
    }
}

/// Tick labels: plain decimals for moderate magnitudes, scientific otherwise. Linear axes use
/// a precision matched to the tick spacing so neighbouring labels stay distinct.
fn tick_formatter(lo: f64, hi: f64, log: bool) -> impl Fn(&f64) -> String {
    let step = (hi - lo).abs() / 10.0;
    let step_exp = if step > 0.0 && step.is_finite() {
        step.log10().floor() as i32
    } else {
        0
    };
    move |&v: &f64| {
        if v == 0.0 || (!log && v.abs() < step * 1e-6) {
            return "0".into();
        }
        // The epsilon keeps 0.001 computed as 0.000999.. in the right decade.
        let exp = (v.abs().log10() + 1e-9).floor() as i32;
        if log {
            if (-3..=4).contains(&exp) {
                trim_decimal(format!("{:.*}", (2 - exp).max(0) as usize, v))
            } else {
                trim_sci(format!("{v:.2e}"))
            }
        } else if (-3..=4).contains(&exp) {
            trim_decimal(format!("{:.*}", (1 - step_exp).clamp(0, 12) as usize, v))
        } else {
            trim_sci(format!(
                "{:.*e}",
                (exp - step_exp + 1).clamp(0, 12) as usize,
                v
            ))
        }
    }
}

fn trim_decimal(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn trim_sci(s: String) -> String {
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_decimal(m.to_string())),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

    fn assert_png(path: &Path) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.starts_with(PNG_SIGNATURE),
            "not a PNG: {}",
            path.display()
        );
        let dir = path.parent().unwrap();
        let stray: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|n| n.to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(stray.is_empty(), "temp files left: {stray:?}");
    }

    fn spec(log: bool, series: Vec<Series>) -> PlotSpec {
        PlotSpec {
            title: "L2 error vs h".into(),
            x_label: "h".into(),
            y_label: "error".into(),
            log_x: log,
            log_y: log,
            series,
        }
    }

    fn convergence() -> Vec<Series> {
        let h = [0.1, 0.05, 0.025, 0.0125];
        vec![
            Series {
                label: "measured".into(),
                points: h.iter().map(|&h| (h, 3.0 * h * h)).collect(),
                style: SeriesStyle::LineMarkers,
            },
            Series {
                label: "O(h²)".into(),
                points: h.iter().map(|&h| (h, 2.0 * h * h)).collect(),
                style: SeriesStyle::Line,
            },
            Series {
                label: "raw".into(),
                points: vec![(0.07, 1e-2), (0.0, 1.0), (f64::NAN, 1.0), (0.03, -1.0)],
                style: SeriesStyle::Markers,
            },
        ]
    }

    #[test]
    fn linear_plot_is_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plots/linear.png");
        plot_png(&path, &spec(false, convergence()), 640, 480).unwrap();
        assert_png(&path);
    }

    #[test]
    fn log_log_plot_is_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("loglog.png");
        plot_png(&path, &spec(true, convergence()), 640, 480).unwrap();
        assert_png(&path);
        // Overwrite in place.
        plot_png(&path, &spec(true, convergence()[..1].to_vec()), 320, 240).unwrap();
        assert_png(&path);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let dir = tempfile::tempdir().unwrap();
        let one = |x: f64, y: f64, style| Series {
            label: "one".into(),
            points: vec![(x, y)],
            style,
        };
        let cases = [
            spec(false, vec![]),
            spec(true, vec![]),
            spec(
                false,
                vec![Series {
                    label: "e".into(),
                    points: vec![],
                    style: SeriesStyle::Line,
                }],
            ),
            spec(false, vec![one(0.0, 0.0, SeriesStyle::Line)]),
            spec(true, vec![one(1e-9, 5.0, SeriesStyle::LineMarkers)]),
            spec(true, vec![one(-1.0, 0.0, SeriesStyle::Markers)]),
            spec(
                false,
                vec![
                    one(1e300, -1e300, SeriesStyle::Line),
                    one(-1e300, 1e300, SeriesStyle::Line),
                ],
            ),
        ];
        for (i, s) in cases.iter().enumerate() {
            let path = dir.path().join(format!("case{i}.png"));
            plot_png(&path, s, 300, 200).unwrap_or_else(|e| panic!("case {i}: {e:#}"));
            assert_png(&path);
        }
        assert!(plot_png(&dir.path().join("zero.png"), &cases[0], 0, 100).is_err());
    }

    #[test]
    fn ranges_and_labels() {
        assert_eq!(axis_range([2.0].into_iter(), false), (1.8, 2.2));
        assert_eq!(axis_range(std::iter::empty(), false), (0.0, 1.0));
        let (lo, hi) = axis_range([1e-3, 1e-1].into_iter(), true);
        assert!(
            lo < 1e-3 && lo > 5e-4 && hi > 1e-1 && hi < 2e-1,
            "{lo} {hi}"
        );
        let f = tick_formatter(0.0, 1.0, false);
        assert_eq!(f(&0.5), "0.5");
        assert_eq!(f(&1e-17), "0");
        let f = tick_formatter(0.0, 2e-6, false);
        assert_eq!(f(&1.2e-6), "1.2e-6");
        let f = tick_formatter(1e-8, 1.0, true);
        assert_eq!(f(&1e-5), "1e-5");
        assert_eq!(f(&0.02), "0.02");
        assert_eq!(f(&100.0), "100");
    }
}
