//! The explicit partition in the plane: each region filled with the colour of its affine
//! law, outlined, and numbered with its index; for more than two states, the slice of
//! every region through a chosen point.

use nalgebra::DVector;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::planar::{inner_disc, slice_polygon};
use super::{bounds, draw_err, tick, PlotError};
use crate::pwa::PwaLaw;
use crate::spec::Signals;

/// Kelly's colours of maximum contrast (without white and black), in his order: the
/// first k are as far apart as k colours can be, so a few laws get very different
/// colours and twenty stay distinguishable.
const QUALITATIVE: [RGBColor; 20] = [
    RGBColor(0xF3, 0xC3, 0x00),
    RGBColor(0x87, 0x56, 0x92),
    RGBColor(0xF3, 0x84, 0x00),
    RGBColor(0xA1, 0xCA, 0xF1),
    RGBColor(0xBE, 0x00, 0x32),
    RGBColor(0xC2, 0xB2, 0x80),
    RGBColor(0x84, 0x84, 0x82),
    RGBColor(0x00, 0x88, 0x56),
    RGBColor(0xE6, 0x8F, 0xAC),
    RGBColor(0x00, 0x67, 0xA5),
    RGBColor(0xF9, 0x93, 0x79),
    RGBColor(0x60, 0x4E, 0x97),
    RGBColor(0xF6, 0xA6, 0x00),
    RGBColor(0xB3, 0x44, 0x6C),
    RGBColor(0xDC, 0xD3, 0x00),
    RGBColor(0x88, 0x2D, 0x17),
    RGBColor(0x8D, 0xB6, 0x00),
    RGBColor(0x65, 0x45, 0x22),
    RGBColor(0xE2, 0x58, 0x22),
    RGBColor(0x2B, 0x3D, 0x26),
];

/// Region boundaries: thin and dark, so neighbouring regions of one law stay apart.
const OUTLINE: RGBColor = RGBColor(30, 30, 30);

/// Picture size (pixels).
const SIZE: (u32, u32) = (960, 780);
/// Width of the legend column right of the chart.
const LEGEND_WIDTH: u32 = 150;
/// Height of the caption lines under the chart.
const CAPTION_HEIGHT: u32 = 80;
/// Smallest font size a region number is drawn at, in plotters' units: the SVG
/// `font-size` is this times [`EM_PER_SIZE`], 8 px.
const MIN_LABEL_SIZE: f64 = 10.0;
/// plotters writes a font of size s as `font-size = s / 1.24`.
const EM_PER_SIZE: f64 = 1.0 / 1.24;

/// The plane of an n > 2 partition: the slice through `point` (its coordinates other than
/// `axes` are fixed), drawn over the coordinates `axes`.
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// The two free coordinates (0-based), drawn as the horizontal and vertical axis.
    pub axes: (usize, usize),
    /// A point of the plane (length n; the entries at `axes` are not used).
    pub point: DVector<f64>,
}

/// A region as drawn: its index in the law, its affine law and its polygon.
struct Drawn {
    index: usize,
    law: usize,
    polygon: Vec<(f64, f64)>,
}

/// The partition of `law` in the plane, each region filled with the colour of its affine
/// law and numbered with its index (as in `icgen law --json` and the certificate, from
/// 0). A 2-state law is drawn as it is; a law of more states needs `slice`.
pub fn partition_svg(
    title: &str,
    law: &PwaLaw,
    slice: Option<&Slice>,
    signals: &Signals,
) -> Result<String, PlotError> {
    let axes = match (law.nx, slice) {
        (2, None) => (0, 1),
        (_, Some(s)) if s.point.len() == law.nx && s.axes.0 != s.axes.1 => s.axes,
        (n, _) => {
            return Err(PlotError::NotDrawable(format!(
                "the partition of a {n}-state law is drawn as a slice through a point of \
                 its state space (the other {} coordinates fixed)",
                n.saturating_sub(2)
            )))
        }
    };
    let drawn: Vec<Drawn> = law
        .regions
        .iter()
        .enumerate()
        .filter_map(|(index, r)| {
            let hull = super::project_hull(&r.vertices, axes.0, axes.1);
            let polygon = match slice {
                None => hull,
                Some(s) => {
                    // The slice lies in the projection: its padded box is the window.
                    let window = bounds(hull.iter());
                    slice_polygon(r.set.a(), r.set.b(), axes, &s.point, window)
                }
            };
            (polygon.len() >= 3).then_some(Drawn {
                index,
                law: r.law,
                polygon,
            })
        })
        .collect();
    if drawn.is_empty() {
        return Err(PlotError::NotDrawable(
            "the slice misses the domain of the law: no region to draw (choose a point \
             of the domain)"
                .into(),
        ));
    }
    let colours = law_colours(law.laws.len(), &drawn);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(SIZE.1 - CAPTION_HEIGHT);
        let (left, right) = top.split_horizontally(SIZE.0 - LEGEND_WIDTH);
        let ((x0, x1), (y0, y1)) = bounds(drawn.iter().flat_map(|d| d.polygon.iter()));
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(signals.x_label(axes.0))
            .y_desc(signals.x_label(axes.1))
            .x_label_formatter(&tick(x1 - x0))
            .y_label_formatter(&tick(y1 - y0))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        for d in &drawn {
            let c = colours[d.law];
            chart
                .draw_series(std::iter::once(Polygon::new(d.polygon.clone(), c.filled())))
                .map_err(draw_err)?;
        }
        // Outlines over every fill, so no fill covers a neighbour's boundary.
        for d in &drawn {
            let mut closed = d.polygon.clone();
            closed.push(d.polygon[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    OUTLINE.stroke_width(1),
                )))
                .map_err(draw_err)?;
        }
        // Region numbers, at the centre of the largest disc of each region in pixels.
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let size = (f64::from(w.min(h)) / 45.0).clamp(MIN_LABEL_SIZE, 16.0);
        let mut skipped = 0;
        for d in &drawn {
            let pixels: Vec<(f64, f64)> = d
                .polygon
                .iter()
                .map(|p| {
                    let (px, py) = chart.backend_coord(p);
                    // Pixel rows grow downwards: flip, to keep the polygon counter-clockwise.
                    (f64::from(px), -f64::from(py))
                })
                .collect();
            let text = d.index.to_string();
            let Some(((cx, cy), r)) = inner_disc(&pixels) else {
                skipped += 1;
                continue;
            };
            let Some(font) = label_size(&text, r, size) else {
                skipped += 1;
                continue;
            };
            let style = ("sans-serif", font)
                .into_font()
                .color(&text_colour(colours[d.law]))
                .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw(&Text::new(
                text,
                (cx.round() as i32, (-cy).round() as i32),
                style,
            ))
            .map_err(draw_err)?;
        }
        legend(&right, &colours, law.laws.len())?;
        let mut notes = vec![format!(
            "numbers: the region's index in icgen law --json and the certificate (from 0); \
             {} regions, {} affine laws",
            law.regions.len(),
            law.laws.len()
        )];
        if slice.is_some() {
            notes.push(format!(
                "the slice meets {} of the {} regions",
                drawn.len(),
                law.regions.len()
            ));
        }
        if skipped > 0 {
            notes.push(format!(
                "{skipped} of {} regions drawn are too small to hold their number; it is left out",
                drawn.len()
            ));
        }
        if law.laws.len() > QUALITATIVE.len() {
            notes.push(format!(
                "{} affine laws, {} colours: a colour stands for several laws, but \
                 neighbouring laws differ",
                law.laws.len(),
                QUALITATIVE.len()
            ));
        }
        for (k, note) in notes.iter().enumerate() {
            bottom
                .draw(&Text::new(
                    note.clone(),
                    (12, 6 + 16 * k as i32),
                    ("sans-serif", 13).into_font().color(&BLACK),
                ))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// The font size at which `text` fits into a disc of radius `r` (pixels):
/// `size` when it fits, smaller down to [`MIN_LABEL_SIZE`], otherwise none.
fn label_size(text: &str, r: f64, size: f64) -> Option<f64> {
    // Digits of a sans-serif font are about 0.6 em wide and 0.75 em high.
    let half_diagonal = |s: f64| {
        let em = s * EM_PER_SIZE;
        0.5 * (0.6 * em * text.len() as f64).hypot(0.75 * em)
    };
    let fit = size * (r / half_diagonal(size)).min(1.0);
    (fit >= MIN_LABEL_SIZE).then_some(fit)
}

/// Black on light fills, white on dark ones.
fn text_colour(c: RGBColor) -> RGBColor {
    let luma = 0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2);
    if luma < 110.0 {
        WHITE
    } else {
        BLACK
    }
}

/// One colour per affine law: law i gets colour i when the palette has enough; with
/// more laws, a greedy colouring of the laws' neighbourhood graph (two laws are
/// neighbours when regions of theirs touch in the picture), so that neighbouring laws
/// still differ.
fn law_colours(n_laws: usize, drawn: &[Drawn]) -> Vec<RGBColor> {
    if n_laws <= QUALITATIVE.len() {
        return (0..n_laws).map(|i| QUALITATIVE[i]).collect();
    }
    let mut neighbours = vec![std::collections::BTreeSet::new(); n_laws];
    let extent = drawn
        .iter()
        .flat_map(|d| d.polygon.iter())
        .fold(1.0f64, |m, p| m.max(p.0.abs()).max(p.1.abs()));
    let eps = 1e-7 * extent;
    let boxes: Vec<_> = drawn.iter().map(|d| bounds_raw(&d.polygon)).collect();
    for (i, a) in drawn.iter().enumerate() {
        for (j, b) in drawn.iter().enumerate().skip(i + 1) {
            if a.law == b.law || !overlap(boxes[i], boxes[j], eps) {
                continue;
            }
            if touches(&a.polygon, &b.polygon, eps) || touches(&b.polygon, &a.polygon, eps) {
                neighbours[a.law].insert(b.law);
                neighbours[b.law].insert(a.law);
            }
        }
    }
    // Among the colours no neighbour has, the least used so far: the first twenty laws
    // get twenty colours, and a colour is shared only by laws apart from each other.
    let mut colour: Vec<Option<usize>> = vec![None; n_laws];
    let mut uses = [0usize; QUALITATIVE.len()];
    for law in 0..n_laws {
        let used: Vec<usize> = neighbours[law].iter().filter_map(|&l| colour[l]).collect();
        let free = (0..QUALITATIVE.len())
            .filter(|c| !used.contains(c))
            .min_by_key(|&c| uses[c]);
        let c = free.unwrap_or(law % QUALITATIVE.len());
        uses[c] += 1;
        colour[law] = Some(c);
    }
    colour
        .into_iter()
        .map(|c| QUALITATIVE[c.unwrap_or(0)])
        .collect()
}

fn bounds_raw(p: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    p.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(x0, x1, y0, y1), q| (x0.min(q.0), x1.max(q.0), y0.min(q.1), y1.max(q.1)),
    )
}

fn overlap(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64), eps: f64) -> bool {
    a.0 <= b.1 + eps && b.0 <= a.1 + eps && a.2 <= b.3 + eps && b.2 <= a.3 + eps
}

/// Whether a vertex of `a` lies on an edge of `b` (within `eps`).
fn touches(a: &[(f64, f64)], b: &[(f64, f64)], eps: f64) -> bool {
    a.iter().any(|&p| {
        (0..b.len()).any(|k| {
            let (s, t) = (b[k], b[(k + 1) % b.len()]);
            segment_distance(p, s, t) <= eps
        })
    })
}

fn segment_distance(p: (f64, f64), s: (f64, f64), t: (f64, f64)) -> f64 {
    let (dx, dy) = (t.0 - s.0, t.1 - s.1);
    let len2 = dx * dx + dy * dy;
    let u = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - s.0) * dx + (p.1 - s.1) * dy) / len2).clamp(0.0, 1.0)
    };
    (p.0 - s.0 - u * dx).hypot(p.1 - s.1 - u * dy)
}

/// The colour key right of the chart: one swatch per law, when each law has its own
/// colour.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    colours: &[RGBColor],
    n_laws: usize,
) -> Result<(), PlotError> {
    if n_laws > QUALITATIVE.len() {
        return Ok(());
    }
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    area.draw(&Text::new("affine laws", (8, 40), font.clone()))
        .map_err(draw_err)?;
    for (i, c) in colours.iter().enumerate() {
        let y = 64 + 22 * i as i32;
        area.draw(&Rectangle::new([(8, y), (28, y + 14)], c.filled()))
            .map_err(draw_err)?;
        area.draw(&Rectangle::new(
            [(8, y), (28, y + 14)],
            OUTLINE.stroke_width(1),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(format!("law {i}"), (36, y), font.clone()))
            .map_err(draw_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `k`×`k` grid of unit squares, square (i, j) with law `i * k + j`.
    fn grid(k: usize) -> Vec<Drawn> {
        let mut d = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let (x, y) = (i as f64, j as f64);
                d.push(Drawn {
                    index: d.len(),
                    law: i * k + j,
                    polygon: vec![(x, y), (x + 1.0, y), (x + 1.0, y + 1.0), (x, y + 1.0)],
                });
            }
        }
        d
    }

    #[test]
    fn few_laws_get_distinct_colours() {
        let c = law_colours(16, &grid(4));
        for i in 0..16 {
            for j in 0..i {
                assert_ne!(c[i], c[j], "laws {i} and {j}");
            }
        }
    }

    #[test]
    fn many_laws_differ_from_their_neighbours() {
        let k = 7;
        let d = grid(k);
        let c = law_colours(k * k, &d);
        assert!(c.len() == k * k);
        for i in 0..k {
            for j in 0..k {
                let me = c[i * k + j];
                // The eight squares around (i, j) touch it (corners included).
                for (di, dj) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
                    let (ni, nj) = (i as i64 + di, j as i64 + dj);
                    if (0..k as i64).contains(&ni) && (0..k as i64).contains(&nj) {
                        let other = c[ni as usize * k + nj as usize];
                        assert_ne!(me, other, "({i}, {j}) and ({ni}, {nj})");
                    }
                }
            }
        }
    }

    #[test]
    fn labels_shrink_to_fit_and_are_left_out_below_the_minimum() {
        assert_eq!(label_size("7", 100.0, 14.0), Some(14.0));
        let s = label_size("123", 10.0, 14.0).unwrap();
        assert!((MIN_LABEL_SIZE..14.0).contains(&s), "{s}");
        assert_eq!(label_size("123", 3.0, 14.0), None);
    }

    #[test]
    fn dark_fills_get_white_numbers() {
        assert_eq!(text_colour(RGBColor(0x2B, 0x3D, 0x26)), WHITE);
        assert_eq!(text_colour(RGBColor(0xF3, 0xC3, 0x00)), BLACK);
    }
}
