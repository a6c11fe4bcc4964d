//! SVG drawings (plotters, SVG backend, no system fonts): sets as polygons, PWA
//! partitions coloured by law, and closed-loop trajectories.
//!
//! Sets of more than two dimensions are drawn as orthogonal projections onto two chosen
//! coordinates: the vertices are projected and their 2-D convex hull is drawn.

mod hull;
mod partition;
mod planar;

use nalgebra::DVector;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::sim::Trajectory;
use crate::spec::Signals;
use thiserror::Error;

pub use hull::{convex_hull_2d, project_hull};
pub use partition::{partition_svg, Slice};
pub use planar::{ellipse_outline, polygon_area, slice_polygon};

/// Why a picture could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The backend failed (a bug in icgen or in plotters).
    #[error("cannot draw the SVG: {0}")]
    Draw(String),
    /// The picture does not exist for this problem (input error).
    #[error("{0}")]
    NotDrawable(String),
}

impl PlotError {
    /// Whether the request is at fault (exit 2).
    pub fn is_input_error(&self) -> bool {
        matches!(self, PlotError::NotDrawable(_))
    }
}

/// A named polygon in the plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Legend label (e.g. "Ω_max", "C_N").
    pub name: String,
    /// Counter-clockwise hull points.
    pub points: Vec<(f64, f64)>,
}

impl Layer {
    /// The projection of a set (given by its vertices) onto coordinates `axes`.
    pub fn from_vertices(name: &str, vertices: &[DVector<f64>], axes: (usize, usize)) -> Self {
        Layer {
            name: name.to_string(),
            points: project_hull(vertices, axes.0, axes.1),
        }
    }
}

/// Fill colours, cycled.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Limits of a signal drawn on its time panel as dashed lines, one pair per component.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Per component: the lower and the upper limit.
    pub intervals: Vec<(f64, f64)>,
    /// What they are, for the legend: e.g. "bounds of X" or "extent of X (polytopic)".
    pub label: String,
}

/// The limits of the time panels of a closed-loop run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PanelLimits {
    /// On the x(k) panel (the box of X, or the extent of a polytopic X per state).
    pub x: Option<Limits>,
    /// On the u(k) panel.
    pub u: Option<Limits>,
}

/// The dash and gap lengths (pixels) of a limit line.
const DASH: (i32, i32) = (7, 5);

/// Dashed horizontal lines at `lo` and `hi` from k = 0 to `kmax`.
fn draw_limit<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    (lo, hi): (f64, f64),
    kmax: f64,
    style: ShapeStyle,
) -> Result<(), PlotError> {
    for v in [lo, hi] {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(0.0, v), (kmax, v)],
                DASH.0,
                DASH.1,
                style,
            ))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// `(lo, hi)` widened to hold every limit.
fn with_limits(range: (f64, f64), limits: &[(f64, f64)]) -> (f64, f64) {
    if limits.is_empty() {
        return range;
    }
    let lo = limits.iter().map(|l| l.0).fold(f64::INFINITY, f64::min);
    let hi = limits.iter().map(|l| l.1).fold(f64::NEG_INFINITY, f64::max);
    let (a, b) = padded(lo, hi);
    (range.0.min(a), range.1.max(b))
}

/// Opacity of a set's fill: low enough that three nested sets still show the smallest.
const SET_FILL_OPACITY: f64 = 0.22;

/// Tick labels for an axis spanning `span`: three significant digits of the span, no
/// trailing zeros, and never "-0".
fn tick(span: f64) -> impl Fn(&f64) -> String {
    let decimals = if span.is_finite() && span > 0.0 {
        (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        2
    };
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            &s
        };
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    }
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// `[lo, hi]` padded by 5% (and never empty).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    };
    let scale = lo.abs().max(hi.abs()).max(1.0);
    if hi - lo < 1e-9 * scale {
        // A constant series: a unit-wide window around it.
        return (lo - 0.5 * scale, hi + 0.5 * scale);
    }
    let span = hi - lo;
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn bounds<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    (padded(x0, x1), padded(y0, y1))
}

/// Draws `layers` (translucent fills with outlines in the layer's colour, the largest
/// area first, so nested sets stay visible even where projections coincide) and an
/// optional trajectory on one chart of `area`.
fn draw_plane(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    labels: (&str, &str),
    layers: &[Layer],
    colors: &[RGBColor],
    path: Option<&[(f64, f64)]>,
) -> Result<(), PlotError> {
    let all: Vec<(f64, f64)> = layers
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .chain(path.unwrap_or(&[]).iter().copied())
        .collect();
    let ((x0, x1), (y0, y1)) = bounds(all.iter());
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .x_label_formatter(&tick(x1 - x0))
        .y_label_formatter(&tick(y1 - y0))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(draw_err)?;
    // Outer first: by area, largest first (stable, so equal sets keep their order).
    let mut order: Vec<usize> = (0..layers.len()).collect();
    order.sort_by(|&i, &j| {
        polygon_area(&layers[j].points)
            .abs()
            .total_cmp(&polygon_area(&layers[i].points).abs())
    });
    // Outer outlines wider, so where projections share an edge every set's colour
    // still shows, as nested stripes.
    let n_layers = order.len();
    for (depth, i) in order.into_iter().enumerate() {
        let l = &layers[i];
        if l.points.len() < 2 {
            continue;
        }
        let width = 1 + 3 * (n_layers - 1 - depth) as u32;
        let c = colors[i % colors.len()];
        let fill = c.mix(SET_FILL_OPACITY);
        chart
            .draw_series(std::iter::once(Polygon::new(
                l.points.clone(),
                fill.filled(),
            )))
            .map_err(draw_err)?
            .label(l.name.clone())
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Rectangle::new([(0, -5), (12, 5)], fill.filled())
                    + Rectangle::new([(0, -5), (12, 5)], c.stroke_width(2))
            });
        let mut closed = l.points.clone();
        closed.push(l.points[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                c.stroke_width(width),
            )))
            .map_err(draw_err)?;
    }
    if let Some(p) = path {
        chart
            .draw_series(LineSeries::new(p.iter().copied(), BLACK.stroke_width(2)))
            .map_err(draw_err)?
            .label("trajectory")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(p.iter().map(|&q| Circle::new(q, 2, BLACK.filled())))
            .map_err(draw_err)?;
    }
    if !layers.is_empty() || path.is_some() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The sets of a problem as overlapping polygons.
pub fn sets_svg(
    title: &str,
    axes: (usize, usize),
    layers: &[Layer],
    signals: &Signals,
) -> Result<String, PlotError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (lx, ly) = (signals.x_label(axes.0), signals.x_label(axes.1));
        draw_plane(&root, title, (&lx, &ly), layers, &PALETTE, None)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// Time series `ys[k][i]` against k, one line per component, with the component's
/// limits (when given) as dashed lines of its colour.
fn draw_series(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    names: &[String],
    ys: &[Vec<f64>],
    kmax: usize,
    y_range: Option<(f64, f64)>,
    limits: Option<&Limits>,
) -> Result<(), PlotError> {
    let n = ys.first().map_or(0, Vec::len);
    let pts: Vec<(f64, f64)> = ys
        .iter()
        .enumerate()
        .flat_map(|(k, y)| y.iter().map(move |v| (k as f64, *v)))
        .collect();
    let (y0, y1) = y_range.unwrap_or_else(|| {
        with_limits(
            bounds(pts.iter()).1,
            limits.map_or(&[][..], |l| &l.intervals[..]),
        )
    });
    let kmax = kmax.max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..kmax, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("k")
        .x_label_formatter(&|k| format!("{k:.0}"))
        .y_label_formatter(&tick(y1 - y0))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(draw_err)?;
    for i in 0..n {
        let c = color(i);
        let label = names
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("{}", i + 1));
        chart
            .draw_series(LineSeries::new(
                ys.iter().enumerate().map(|(k, y)| (k as f64, y[i])),
                c.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], c.stroke_width(2)));
        if let Some(&range) = limits.and_then(|l| l.intervals.get(i)) {
            draw_limit(&mut chart, range, kmax, c.stroke_width(1))?;
        }
    }
    if let Some(l) = limits.filter(|l| !l.intervals.is_empty()) {
        // The legend entry of the limits: an empty series with a dashed sample.
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(draw_err)?
            .label(format!("{} (dashed)", l.label))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (4, 0)], grey.stroke_width(1))
                    + PathElement::new(vec![(8, 0), (12, 0)], grey.stroke_width(1))
            });
    }
    if n > 0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// A closed-loop run: for 2-state plants the state trajectory over `layers` (e.g. the
/// domain and Ω_max), plus the panels x(t), u(t) (with `limits` dashed) and c*(t).
pub fn trajectory_svg(
    title: &str,
    t: &Trajectory,
    layers: &[Layer],
    limits: &PanelLimits,
    signals: &Signals,
) -> Result<String, PlotError> {
    let nx = t.x.first().map_or(0, Vec::len);
    let steps = t.x.len().saturating_sub(1);
    let mut buf = String::new();
    {
        let plane = nx == 2;
        let size = if plane { (1100, 900) } else { (800, 900) };
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(draw_err)?;
        let panels = if plane {
            root.split_evenly((2, 2))
        } else {
            root.split_evenly((3, 1))
        };
        let mut next = panels.iter();
        if plane {
            let path: Vec<(f64, f64)> = t.x.iter().map(|x| (x[0], x[1])).collect();
            let area = next.next().expect("bug in icgen: missing panel");
            draw_plane(
                area,
                "state trajectory",
                (&signals.x_label(0), &signals.x_label(1)),
                layers,
                &PALETTE,
                Some(&path),
            )?;
        }
        // An input-output plant's state is made of past outputs and inputs: its
        // measured output is the signal to show.
        let area = next.next().expect("bug in icgen: missing panel");
        match &t.y {
            Some(y) => {
                let names: Vec<String> = (0..signals.y.len()).map(|i| signals.y_label(i)).collect();
                draw_series(area, "output y(k)", &names, y, steps, None, None)?
            }
            None => {
                let names: Vec<String> = (0..signals.x.len()).map(|i| signals.x_label(i)).collect();
                draw_series(
                    area,
                    "state x(k)",
                    &names,
                    &t.x,
                    steps,
                    None,
                    limits.x.as_ref(),
                )?
            }
        }
        let area = next.next().expect("bug in icgen: missing panel");
        let names: Vec<String> = (0..signals.u.len()).map(|i| signals.u_label(i)).collect();
        draw_series(
            area,
            "input u(k)",
            &names,
            &t.u,
            steps,
            None,
            limits.u.as_ref(),
        )?;
        let area = next.next().expect("bug in icgen: missing panel");
        match (&t.c, &t.lyapunov) {
            (None, Some(v)) => {
                let vs: Vec<Vec<f64>> = v.iter().map(|v| vec![*v]).collect();
                draw_series(
                    area,
                    "Lyapunov function V_1(k)",
                    &["V_1".to_string()],
                    &vs,
                    steps,
                    None,
                    None,
                )?;
            }
            _ => {
                let cs: Vec<Vec<f64>> =
                    t.c.as_ref()
                        .map(|c| c.iter().map(|v| vec![*v]).collect())
                        .unwrap_or_default();
                draw_series(
                    area,
                    "interpolation coefficient c*(k)",
                    &["c*".to_string()],
                    &cs,
                    steps,
                    Some((-0.05, 1.05)),
                    None,
                )?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// One time series per law on one chart (colour by law, legend by law name), with the
/// signal's `limit` (its interval and what it is) dashed.
fn draw_laws(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    series: &[(&str, Vec<f64>)],
    kmax: usize,
    y_range: Option<(f64, f64)>,
    limit: Option<((f64, f64), &str)>,
) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(_, ys)| ys.iter().enumerate().map(|(k, v)| (k as f64, *v)))
        .collect();
    let (y0, y1) = y_range.unwrap_or_else(|| {
        let limits: Vec<(f64, f64)> = limit.iter().map(|l| l.0).collect();
        with_limits(bounds(pts.iter()).1, &limits)
    });
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..kmax.max(1) as f64, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("k")
        .x_label_formatter(&|k| format!("{k:.0}"))
        .y_label_formatter(&tick(y1 - y0))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(draw_err)?;
    for (i, (name, ys)) in series.iter().enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(
                ys.iter().enumerate().map(|(k, v)| (k as f64, *v)),
                c.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], c.stroke_width(2)));
    }
    if let Some((range, label)) = limit {
        let grey = RGBColor(90, 90, 90);
        draw_limit(&mut chart, range, kmax.max(1) as f64, grey.stroke_width(1))?;
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(draw_err)?
            .label(format!("{label} (dashed)"))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (4, 0)], grey.stroke_width(1))
                    + PathElement::new(vec![(8, 0), (12, 0)], grey.stroke_width(1))
            });
    }
    if !series.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Component `i` of `limits`, with their label.
fn limit_of(limits: Option<&Limits>, i: usize) -> Option<((f64, f64), &str)> {
    limits.and_then(|l| Some((*l.intervals.get(i)?, l.label.as_str())))
}

/// Several laws' runs of one plant overlaid (the book's comparison figures): for
/// 2-state plants the trajectories over `layers`, then one panel per state, one per
/// input and one for c* (of the laws that have it), each with one line per law.
pub fn comparison_svg(
    title: &str,
    runs: &[(String, &Trajectory)],
    layers: &[Layer],
    limits: &PanelLimits,
    signals: &Signals,
) -> Result<String, PlotError> {
    let Some((_, first)) = runs.first() else {
        return Err(PlotError::NotDrawable("no run to draw".into()));
    };
    let nx = first.x.first().map_or(0, Vec::len);
    let nu = first.u.first().map_or(0, Vec::len);
    let steps = runs
        .iter()
        .map(|(_, t)| t.x.len().saturating_sub(1))
        .max()
        .unwrap_or(0);
    let with_c: Vec<(&str, Vec<f64>)> = runs
        .iter()
        .filter_map(|(n, t)| t.c.clone().map(|c| (n.as_str(), c)))
        .collect();
    let plane = nx == 2;
    let panels = usize::from(plane) + nx + nu + usize::from(!with_c.is_empty());
    let rows = panels.div_ceil(2);
    let mut buf = String::new();
    {
        let size = (1100, 80 + 320 * rows as u32);
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(draw_err)?;
        let areas = root.split_evenly((rows, 2));
        let mut next = areas.iter();
        let mut area = || {
            next.next()
                .ok_or_else(|| PlotError::Draw("bug in icgen: missing panel".into()))
        };
        if plane {
            let a = area()?;
            let all: Vec<(f64, f64)> = layers
                .iter()
                .flat_map(|l| l.points.iter().copied())
                .chain(
                    runs.iter()
                        .flat_map(|(_, t)| t.x.iter().map(|x| (x[0], x[1]))),
                )
                .collect();
            let ((x0, x1), (y0, y1)) = bounds(all.iter());
            let mut chart = ChartBuilder::on(a)
                .caption("state trajectories", ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc(signals.x_label(0))
                .y_desc(signals.x_label(1))
                .x_label_formatter(&tick(x1 - x0))
                .y_label_formatter(&tick(y1 - y0))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(draw_err)?;
            for (i, l) in layers.iter().enumerate() {
                if l.points.len() < 2 {
                    continue;
                }
                let mut closed = l.points.clone();
                closed.push(l.points[0]);
                let c =
                    RGBColor(90, 90, 90).mix(0.3 + 0.7 * (i as f64 + 1.0) / layers.len() as f64);
                chart
                    .draw_series(std::iter::once(PathElement::new(closed, c.stroke_width(1))))
                    .map_err(draw_err)?
                    .label(l.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], c));
            }
            for (i, (name, t)) in runs.iter().enumerate() {
                let c = color(i);
                chart
                    .draw_series(LineSeries::new(
                        t.x.iter().map(|x| (x[0], x[1])),
                        c.stroke_width(2),
                    ))
                    .map_err(draw_err)?
                    .label(name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 12, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(draw_err)?;
        }
        for i in 0..nx {
            let series: Vec<(&str, Vec<f64>)> = runs
                .iter()
                .map(|(n, t)| (n.as_str(), t.x.iter().map(|x| x[i]).collect()))
                .collect();
            draw_laws(
                area()?,
                &format!("state {}", signals.x_series(i)),
                &series,
                steps,
                None,
                limit_of(limits.x.as_ref(), i),
            )?;
        }
        for i in 0..nu {
            let series: Vec<(&str, Vec<f64>)> = runs
                .iter()
                .map(|(n, t)| (n.as_str(), t.u.iter().map(|u| u[i]).collect()))
                .collect();
            let name = if nu == 1 && !signals.given {
                "input u(k)".to_string()
            } else {
                format!("input {}", signals.u_series(i))
            };
            draw_laws(
                area()?,
                &name,
                &series,
                steps,
                None,
                limit_of(limits.u.as_ref(), i),
            )?;
        }
        if !with_c.is_empty() {
            // Two-level laws' coefficient runs to 2 (1 + c_1* on the outer level).
            let top = with_c
                .iter()
                .flat_map(|(_, c)| c.iter().copied())
                .fold(1.0, f64::max);
            draw_laws(
                area()?,
                "interpolation coefficient c*(k)",
                &with_c,
                steps,
                Some((-0.05 * top, 1.05 * top)),
                None,
            )?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_negative_zero_and_no_trailing_zeros() {
        let t = tick(2.1);
        assert_eq!(t(&-0.0), "0");
        assert_eq!(t(&-1e-17), "0");
        assert_eq!(t(&0.8), "0.8");
        assert_eq!(t(&-0.6000000000000001), "-0.6");
        assert_eq!(t(&1.0), "1");
        let t = tick(20.0);
        assert_eq!(t(&-10.0), "-10");
        assert_eq!(t(&2.5), "2.5");
        // Small ranges keep their digits.
        let t = tick(2e-4);
        assert_eq!(t(&1.5e-4), "0.00015");
    }
}
