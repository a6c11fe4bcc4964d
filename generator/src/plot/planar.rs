//! Planar geometry for drawing: slices of polytopes through a point, polygon areas and
//! the interior point where a label fits best.

use nalgebra::{DMatrix, DVector};

/// The slice `{(y_i, y_j) : A y <= b, y_k = point_k for k ∉ {i, j}}` of a polytope,
/// as a counter-clockwise polygon (empty when the plane misses the polytope or touches
/// it in an edge or a vertex only). `window` is a box known to contain the slice (e.g. the bounding box of
/// the polytope's projection): it is clipped by every half-plane in turn.
pub fn slice_polygon(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    axes: (usize, usize),
    point: &DVector<f64>,
    window: ((f64, f64), (f64, f64)),
) -> Vec<(f64, f64)> {
    let ((x0, x1), (y0, y1)) = window;
    let mut poly = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    for r in 0..a.nrows() {
        let (p, q) = (a[(r, axes.0)], a[(r, axes.1)]);
        let fixed: f64 = (0..a.ncols())
            .filter(|&k| k != axes.0 && k != axes.1)
            .map(|k| a[(r, k)] * point[k])
            .sum();
        poly = clip(&poly, p, q, b[r] - fixed);
        if poly.is_empty() {
            return poly;
        }
    }
    // A plane through a face or a vertex leaves a sliver, not a region.
    if polygon_area(&poly) <= SLIVER * (x1 - x0) * (y1 - y0) {
        return Vec::new();
    }
    poly
}

/// Slices with less than this fraction of the window's area are the plane grazing a
/// face or a vertex, not a region to draw.
const SLIVER: f64 = 1e-9;

/// Sutherland–Hodgman: the part of the convex polygon `poly` with `p·x + q·y <= c`.
fn clip(poly: &[(f64, f64)], p: f64, q: f64, c: f64) -> Vec<(f64, f64)> {
    let side = |v: (f64, f64)| p * v.0 + q * v.1 - c;
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, &cur) in poly.iter().enumerate() {
        let prev = poly[(k + poly.len() - 1) % poly.len()];
        let (sc, sp) = (side(cur), side(prev));
        if (sc <= 0.0) != (sp <= 0.0) {
            let t = sp / (sp - sc);
            out.push((prev.0 + t * (cur.0 - prev.0), prev.1 + t * (cur.1 - prev.1)));
        }
        if sc <= 0.0 {
            out.push(cur);
        }
    }
    out
}

/// The area of a simple polygon (positive when counter-clockwise).
pub fn polygon_area(poly: &[(f64, f64)]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        / 2.0
}

/// The distance from `p` to the nearest edge line of the convex polygon `poly`
/// (counter-clockwise); negative outside.
fn edge_distance(poly: &[(f64, f64)], p: (f64, f64)) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = dx.hypot(dy);
            if len == 0.0 {
                return f64::INFINITY;
            }
            (dx * (p.1 - a.1) - dy * (p.0 - a.0)) / len
        })
        .fold(f64::INFINITY, f64::min)
}

/// The centre and radius of (nearly) the largest disc inside the convex,
/// counter-clockwise polygon `poly`: the distance to the nearest edge is concave, so a
/// grid search refined around its best point converges to the Chebyshev centre.
pub fn inner_disc(poly: &[(f64, f64)]) -> Option<((f64, f64), f64)> {
    if poly.len() < 3 {
        return None;
    }
    let n = poly.len() as f64;
    let mut best = (
        poly.iter().map(|p| p.0).sum::<f64>() / n,
        poly.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let mut r = edge_distance(poly, best);
    let (mut hx, mut hy) = poly.iter().fold((0.0f64, 0.0f64), |(hx, hy), p| {
        (hx.max((p.0 - best.0).abs()), hy.max((p.1 - best.1).abs()))
    });
    const GRID: i32 = 8;
    for _ in 0..6 {
        let centre = best;
        for i in -GRID..=GRID {
            for j in -GRID..=GRID {
                let q = (
                    centre.0 + hx * f64::from(i) / f64::from(GRID),
                    centre.1 + hy * f64::from(j) / f64::from(GRID),
                );
                let d = edge_distance(poly, q);
                if d > r {
                    (best, r) = (q, d);
                }
            }
        }
        hx /= 4.0;
        hy /= 4.0;
    }
    (r > 0.0).then_some((best, r))
}

/// Points on the outline of E(P) projected onto `axes`, counter-clockwise.
const ELLIPSE_POINTS: usize = 180;

/// The projection of `E(P) = {x : xᵀP⁻¹x <= 1}` onto the coordinates `axes` is the
/// ellipse of the 2×2 block of P on those coordinates (its support function in a
/// direction d of the plane is `sqrt(dᵀ P d)`): the image of the unit circle under a
/// Cholesky factor L of that block, `P_block = L Lᵀ`.
pub fn ellipse_outline(p: &nalgebra::DMatrix<f64>, (i, j): (usize, usize)) -> Vec<(f64, f64)> {
    let block = nalgebra::Matrix2::new(p[(i, i)], p[(i, j)], p[(j, i)], p[(j, j)]);
    let Some(c) = block.cholesky() else {
        return Vec::new();
    };
    let l = c.l();
    (0..ELLIPSE_POINTS)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / ELLIPSE_POINTS as f64;
            let v = l * nalgebra::Vector2::new(t.cos(), t.sin());
            (v[0], v[1])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_of_a_cube_through_its_middle_is_a_square() {
        // The unit cube [0, 1]^3 cut at x3 = 0.5.
        let mut a = DMatrix::zeros(6, 3);
        let mut b = DVector::zeros(6);
        for k in 0..3 {
            a[(2 * k, k)] = 1.0;
            b[2 * k] = 1.0;
            a[(2 * k + 1, k)] = -1.0;
        }
        let point = DVector::from_vec(vec![0.0, 0.0, 0.5]);
        let s = slice_polygon(&a, &b, (0, 1), &point, ((-2.0, 2.0), (-2.0, 2.0)));
        assert!((polygon_area(&s) - 1.0).abs() < 1e-12, "{s:?}");
        // In the plane of the top face: the face; above it: nothing.
        let point = DVector::from_vec(vec![0.0, 0.0, 1.0]);
        let s = slice_polygon(&a, &b, (0, 1), &point, ((-2.0, 2.0), (-2.0, 2.0)));
        assert!((polygon_area(&s) - 1.0).abs() < 1e-12, "{s:?}");
        let point = DVector::from_vec(vec![0.0, 0.0, 1.5]);
        let s = slice_polygon(&a, &b, (0, 1), &point, ((-2.0, 2.0), (-2.0, 2.0)));
        assert!(s.is_empty(), "{s:?}");
    }

    #[test]
    fn slice_of_a_tilted_simplex() {
        // x + y + z <= 1, x, y, z >= 0, cut at z = 0.5: the triangle of legs 0.5.
        let a = DMatrix::from_row_slice(
            4,
            3,
            &[
                1.0, 1.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0,
            ],
        );
        let b = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]);
        let point = DVector::from_vec(vec![9.0, 9.0, 0.5]);
        let s = slice_polygon(&a, &b, (0, 1), &point, ((0.0, 1.0), (0.0, 1.0)));
        assert_eq!(s.len(), 3);
        assert!((polygon_area(&s) - 0.125).abs() < 1e-12);
        // Through the apex (0, 0, 1): a point, not a region.
        let point = DVector::from_vec(vec![0.0, 0.0, 1.0]);
        let s = slice_polygon(&a, &b, (0, 1), &point, ((0.0, 1.0), (0.0, 1.0)));
        assert!(s.is_empty(), "{s:?}");
    }

    #[test]
    fn inner_disc_of_a_rectangle_and_a_triangle() {
        let rect = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)];
        let (c, r) = inner_disc(&rect).unwrap();
        assert!(
            (r - 1.0).abs() < 1e-3 && (c.1 - 1.0).abs() < 1e-3,
            "{c:?} {r}"
        );
        // The right triangle with legs 3 and 4 has inradius 1 at (1, 1).
        let tri = [(0.0, 0.0), (4.0, 0.0), (0.0, 3.0)];
        let (c, r) = inner_disc(&tri).unwrap();
        assert!((r - 1.0).abs() < 1e-3, "{r}");
        assert!(
            (c.0 - 1.0).abs() < 1e-2 && (c.1 - 1.0).abs() < 1e-2,
            "{c:?}"
        );
        assert!(inner_disc(&[(0.0, 0.0), (1.0, 0.0)]).is_none());
    }
}
