//! Euclidean distances between points, segments and triangles (mm), the
//! closest-point constructions of Ericson, "Real-Time Collision Detection"
//! (2005), §5.1.5 (point–triangle) and §5.1.9 (segment–segment).

use super::exact::segment_intersects_triangle;
use nalgebra::Vector3;

type V = Vector3<f64>;

/// Distance between the closed segments `p0p1` and `q0q1` (Ericson §5.1.9,
/// with the parallel and degenerate cases clamped).
pub fn segment_segment_distance(p0: &V, p1: &V, q0: &V, q1: &V) -> f64 {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= f64::MIN_POSITIVE && e <= f64::MIN_POSITIVE {
        return r.norm();
    }
    if a <= f64::MIN_POSITIVE {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= f64::MIN_POSITIVE {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

/// Distance from point `p` to the closed triangle `abc` (Ericson §5.1.5: the
/// Voronoi region of the closest feature, by barycentric coordinates).
pub fn point_triangle_distance(p: &V, a: &V, b: &V, c: &V) -> f64 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm();
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (p - (a + ab * v + ac * w)).norm()
}

/// Distance between the closed segment `pq` and the closed triangle `abc`:
/// zero if they meet (exact test), else the least of the endpoint–triangle and
/// segment–edge distances (the closest pair then lies on one of those features).
pub fn segment_triangle_distance(p: &V, q: &V, a: &V, b: &V, c: &V) -> f64 {
    if segment_intersects_triangle(p, q, a, b, c) {
        return 0.0;
    }
    point_triangle_distance(p, a, b, c)
        .min(point_triangle_distance(q, a, b, c))
        .min(segment_segment_distance(p, q, a, b))
        .min(segment_segment_distance(p, q, b, c))
        .min(segment_segment_distance(p, q, c, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> V {
        V::new(x, y, z)
    }

    #[test]
    fn segment_segment_hand_cases() {
        // Skew perpendicular lines one unit apart.
        let d = segment_segment_distance(&v(-1., 0., 0.), &v(1., 0., 0.), &v(0., -1., 1.), &v(0., 1., 1.));
        assert!((d - 1.0).abs() < 1e-15);
        // Parallel, overlapping: distance is the offset.
        let d = segment_segment_distance(&v(0., 0., 0.), &v(2., 0., 0.), &v(1., 0.5, 0.), &v(3., 0.5, 0.));
        assert!((d - 0.5).abs() < 1e-15);
        // Collinear with a gap: endpoint to endpoint.
        let d = segment_segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(3., 0., 0.), &v(4., 0., 0.));
        assert!((d - 2.0).abs() < 1e-15);
        // Closest points at an endpoint of one and the interior of the other.
        let d = segment_segment_distance(&v(0., 0., 0.), &v(0., 0., 1.), &v(-1., 3., 4.), &v(1., 3., 4.));
        assert!((d - 18f64.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn point_triangle_regions() {
        let (a, b, c) = (v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        assert!((point_triangle_distance(&v(0.2, 0.2, 3.), &a, &b, &c) - 3.).abs() < 1e-15);
        assert!((point_triangle_distance(&v(-1., -1., 0.), &a, &b, &c) - 2f64.sqrt()).abs() < 1e-15);
        assert!((point_triangle_distance(&v(0.5, -2., 0.), &a, &b, &c) - 2.).abs() < 1e-15);
        assert!((point_triangle_distance(&v(1., 1., 0.), &a, &b, &c) - 0.5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn segment_triangle_crossing_and_apart() {
        let (a, b, c) = (v(0., 0., 0.), v(4., 0., 0.), v(0., 4., 0.));
        assert_eq!(segment_triangle_distance(&v(1., 1., -1.), &v(1., 1., 1.), &a, &b, &c), 0.0);
        // Passes beside the hypotenuse, at distance √2/2 from it.
        let d = segment_triangle_distance(&v(2.5, 2.5, -1.), &v(2.5, 2.5, 1.), &a, &b, &c);
        assert!((d - 0.5f64.sqrt()).abs() < 1e-14);
        // Parallel above the face: endpoint–face distance.
        let d = segment_triangle_distance(&v(1., 1., 2.), &v(2., 1., 2.), &a, &b, &c);
        assert!((d - 2.).abs() < 1e-15);
    }
}
