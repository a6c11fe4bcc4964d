//! Planar convex hulls for drawing (Andrew's monotone chain).

use nalgebra::DVector;

/// The convex hull of planar points, counter-clockwise, without collinear points.
/// Fewer than three distinct points are returned as they are (sorted, deduplicated).
pub fn convex_hull_2d(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let scale = p
        .iter()
        .fold(0.0f64, |m, (x, y)| m.max(x.abs()).max(y.abs()))
        .max(1.0);
    // Cross products below this (relative to the squared extent) count as collinear.
    let eps = 1e-12 * scale * scale;
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= eps {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= eps {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The orthogonal projection of a set (its vertices) onto coordinates `i`, `j`: the hull
/// of the projected vertices.
pub fn project_hull(vertices: &[DVector<f64>], i: usize, j: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = vertices.iter().map(|v| (v[i], v[j])).collect();
    convex_hull_2d(&pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_interior_and_collinear_points() {
        let pts = [
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
        ];
        let h = convex_hull_2d(&pts);
        assert_eq!(h, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
    }

    #[test]
    fn projection_of_a_cube_is_a_square() {
        let mut v = Vec::new();
        for a in [-1.0, 1.0] {
            for b in [-2.0, 2.0] {
                for c in [-3.0, 3.0] {
                    v.push(DVector::from_vec(vec![a, b, c]));
                }
            }
        }
        let h = project_hull(&v, 0, 2);
        assert_eq!(h.len(), 4);
        assert!(h.contains(&(1.0, 3.0)) && h.contains(&(-1.0, -3.0)));
    }
}
