//! SVG drawings (plotters, SVG backend, no system fonts): sets as polygons, PWA
//! partitions coloured by law, and closed-loop trajectories.
//!
//! Sets of more than two dimensions are drawn as orthogonal projections onto two chosen
//! coordinates: the vertices are projected and their 2-D convex hull is drawn.

mod hull;

use nalgebra::DVector;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::pwa::PwaLaw;
use crate::sim::Trajectory;
use crate::spec::Signals;
use thiserror::Error;

pub use hull::{convex_hull_2d, project_hull};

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

/// `c` blended with white (`alpha` of the colour), opaque, so stacked sets keep the
/// colour their legend shows.
fn light(c: RGBColor, alpha: f64) -> RGBColor {
    let f = |v: u8| (255.0 - (255.0 - v as f64) * alpha).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Distinct colours for any number of affine laws (golden-angle hues).
fn law_color(i: usize) -> HSLColor {
    HSLColor((i as f64 * 0.618_033_988_75).fract(), 0.55, 0.62)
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

/// Draws `layers` (filled, outlined, in order, so list the largest first) and an optional
/// trajectory on one chart of `area`.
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
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(draw_err)?;
    for (i, l) in layers.iter().enumerate() {
        if l.points.len() < 2 {
            continue;
        }
        let c = light(colors[i % colors.len()], 0.4);
        chart
            .draw_series(std::iter::once(Polygon::new(l.points.clone(), c.filled())))
            .map_err(draw_err)?
            .label(l.name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()));
        let mut closed = l.points.clone();
        closed.push(l.points[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                BLACK.stroke_width(1),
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

/// A 2-D PWA partition, each region filled with the colour of its affine law.
pub fn partition_svg(title: &str, law: &PwaLaw, signals: &Signals) -> Result<String, PlotError> {
    if law.nx != 2 {
        return Err(PlotError::NotDrawable(format!(
            "the partition can be drawn for 2-state plants only (this one has {})",
            law.nx
        )));
    }
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let polys: Vec<(usize, Vec<(f64, f64)>)> = law
            .regions
            .iter()
            .map(|r| (r.law, project_hull(&r.vertices, 0, 1)))
            .collect();
        let ((x0, x1), (y0, y1)) = bounds(polys.iter().flat_map(|(_, p)| p.iter()));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(signals.x_label(0))
            .y_desc(signals.x_label(1))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        let mut labelled = vec![false; law.laws.len()];
        for (li, pts) in &polys {
            if pts.len() < 3 {
                continue;
            }
            let c = law_color(*li);
            let s = chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), c.filled())))
                .map_err(draw_err)?;
            if !labelled[*li] {
                labelled[*li] = true;
                s.label(format!("law {li}")).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled())
                });
            }
            let mut closed = pts.clone();
            closed.push(pts[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    BLACK.stroke_width(1),
                )))
                .map_err(draw_err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// Time series `ys[k][i]` against k, one line per component.
fn draw_series(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    names: &[String],
    ys: &[Vec<f64>],
    kmax: usize,
    y_range: Option<(f64, f64)>,
) -> Result<(), PlotError> {
    let n = ys.first().map_or(0, Vec::len);
    let pts: Vec<(f64, f64)> = ys
        .iter()
        .enumerate()
        .flat_map(|(k, y)| y.iter().map(move |v| (k as f64, *v)))
        .collect();
    let (y0, y1) = y_range.unwrap_or_else(|| bounds(pts.iter()).1);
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
/// domain and Ω_max), plus the panels x(t), u(t) and c*(t).
pub fn trajectory_svg(
    title: &str,
    t: &Trajectory,
    layers: &[Layer],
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
                draw_series(area, "output y(k)", &names, y, steps, None)?
            }
            None => {
                let names: Vec<String> = (0..signals.x.len()).map(|i| signals.x_label(i)).collect();
                draw_series(area, "state x(k)", &names, &t.x, steps, None)?
            }
        }
        let area = next.next().expect("bug in icgen: missing panel");
        let names: Vec<String> = (0..signals.u.len()).map(|i| signals.u_label(i)).collect();
        draw_series(area, "input u(k)", &names, &t.u, steps, None)?;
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
                )?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// One time series per law on one chart (colour by law, legend by law name).
fn draw_laws(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    series: &[(&str, Vec<f64>)],
    kmax: usize,
    y_range: Option<(f64, f64)>,
) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(_, ys)| ys.iter().enumerate().map(|(k, v)| (k as f64, *v)))
        .collect();
    let (y0, y1) = y_range.unwrap_or_else(|| bounds(pts.iter()).1);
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

/// Several laws' runs of one plant overlaid (the book's comparison figures): for
/// 2-state plants the trajectories over `layers`, then one panel per state, one per
/// input and one for c* (of the laws that have it), each with one line per law.
pub fn comparison_svg(
    title: &str,
    runs: &[(String, &Trajectory)],
    layers: &[Layer],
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
            draw_laws(area()?, &name, &series, steps, None)?;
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
            )?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}
