//! Exact 2D booleans of a [`Shape2d`] tree on an integer grid, and the resulting regions as
//! closed-loop profiles.

use std::f64::consts::TAU;

use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::Overlay;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::i_float::int::point::IntPoint;
use i_overlay::i_shape::int::shape::{IntContour, IntShapes};

use super::{Profile2dError, Shape2d};
use crate::profile::{Profile, ProfilePoint};

/// Magnitudes above this are rejected: they would leave too few grid bits below the unit.
const MAX_COORDINATE: f64 = 1e15;

/// Bits used by the largest coordinate on the grid. Grid values up to 2^53 (the half-plane clip
/// box) are exact in f64, and far inside the i64 engine's range of 2^62.
const GRID_BITS: i32 = 52;

/// The snapping grid: a point `p` becomes `round(p · 2^k)`; back is an exact division by 2^k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// 2^k.
    scale: f64,
}

impl Grid {
    /// The grid for coordinates of magnitude at most `max_abs`.
    pub fn for_extent(max_abs: f64) -> Result<Grid, Profile2dError> {
        if !(max_abs.is_finite() && max_abs < MAX_COORDINATE) {
            return Err(Profile2dError::OutOfRange { value: max_abs });
        }
        // The exponent of the smallest power of two ≥ max_abs (1 for an all-zero input).
        let e = if max_abs > 0.0 { max_abs.log2().ceil() as i32 } else { 0 };
        Ok(Grid { scale: 2f64.powi(GRID_BITS - e.max(-900)) })
    }

    /// The grid step, 2^-k.
    pub fn step(&self) -> f64 {
        1.0 / self.scale
    }

    fn to_int(self, p: DVec2) -> IntPoint<i64> {
        // Exact multiplication by a power of two, then one rounding; |values| ≤ 2^52.
        IntPoint::new((p.x * self.scale).round() as i64, (p.y * self.scale).round() as i64)
    }

    fn to_f64(self, p: IntPoint<i64>) -> DVec2 {
        DVec2::new(p.x as f64 / self.scale, p.y as f64 / self.scale)
    }
}

/// One connected piece of the composition: an outer loop and the loops of its holes, as closed
/// profiles (the outer loop may run along the axis over one stretch).
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// The outer boundary, counter-clockwise in (r, h).
    pub outer: Profile,
    /// The holes, clockwise in (r, h).
    pub holes: Vec<Profile>,
}

/// The regions of `shape` cut to r ≥ 0, in i_overlay's deterministic output order.
pub fn regions(shape: &Shape2d) -> Result<Vec<Region>, Profile2dError> {
    let max_abs = extent(shape)?;
    let grid = Grid::for_extent(max_abs)?;
    let shapes = evaluate(shape, grid)?;
    // Everything at r < 0 revolves onto the same solid as its mirror image; cut it away.
    let limit = 1i64 << (GRID_BITS + 1);
    let half_plane: IntContour<i64> = vec![
        IntPoint::new(0, -limit),
        IntPoint::new(limit, -limit),
        IntPoint::new(limit, limit),
        IntPoint::new(0, limit),
    ];
    let cut = Overlay::from_subj_and_clip(&shapes, &half_plane).overlay(OverlayRule::Intersect, FillRule::NonZero);
    Ok(cut
        .into_iter()
        .filter_map(|contours| {
            let mut loops = contours.into_iter().map(|c| loop_profile(&c, grid));
            let outer = loops.next()?;
            Some(Region { outer, holes: loops.collect() })
        })
        .collect())
}

fn loop_profile(contour: &IntContour<i64>, grid: Grid) -> Profile {
    Profile::closed(
        contour
            .iter()
            .map(|&p| {
                let q = grid.to_f64(p);
                ProfilePoint::sharp(q.x, q.y)
            })
            .collect(),
    )
}

/// The largest coordinate magnitude any primitive reaches.
fn extent(shape: &Shape2d) -> Result<f64, Profile2dError> {
    let mut max_abs = 0.0f64;
    let mut see = |v: f64| -> Result<(), Profile2dError> {
        if !v.is_finite() || v.abs() >= MAX_COORDINATE {
            return Err(Profile2dError::OutOfRange { value: v });
        }
        max_abs = max_abs.max(v.abs());
        Ok(())
    };
    visit_points(shape, &mut see)?;
    Ok(max_abs)
}

/// Calls `f` on every coordinate bound of every primitive (extremes for circles and ellipses).
fn visit_points(shape: &Shape2d, f: &mut dyn FnMut(f64) -> Result<(), Profile2dError>) -> Result<(), Profile2dError> {
    match shape {
        Shape2d::Rect { corner, size } => {
            f(corner[0])?;
            f(corner[1])?;
            f(corner[0] + size[0].get())?;
            f(corner[1] + size[1].get())
        }
        Shape2d::Circle { center, radius, .. } => {
            let r = radius.get();
            for v in [center[0] - r, center[0] + r, center[1] - r, center[1] + r] {
                f(v)?;
            }
            Ok(())
        }
        Shape2d::Ellipse { center, radii, .. } => {
            let (a, b) = (radii[0].get(), radii[1].get());
            for v in [center[0] - a, center[0] + a, center[1] - b, center[1] + b] {
                f(v)?;
            }
            Ok(())
        }
        Shape2d::Polygon { points } => points.iter().flatten().try_for_each(|&v| f(v)),
        Shape2d::Profile(p) => p.points.iter().try_for_each(|q| f(q.r).and_then(|_| f(q.h))),
        Shape2d::Union(ops) | Shape2d::Intersection(ops) | Shape2d::Difference(ops) => {
            ops.iter().try_for_each(|s| visit_points(s, f))
        }
    }
}

/// The normalized shapes (outer counter-clockwise, holes clockwise) of `shape` on `grid`.
fn evaluate(shape: &Shape2d, grid: Grid) -> Result<IntShapes<i64>, Profile2dError> {
    let (rule, ops) = match shape {
        Shape2d::Union(ops) => (OverlayRule::Union, ops),
        Shape2d::Intersection(ops) => (OverlayRule::Intersect, ops),
        Shape2d::Difference(ops) => (OverlayRule::Difference, ops),
        primitive => {
            let contour: IntContour<i64> = primitive_points(primitive)?.into_iter().map(|p| grid.to_int(p)).collect();
            // A subject-only overlay normalizes orientation and resolves self-intersections.
            return Ok(Overlay::from_subj(&contour).overlay(OverlayRule::Subject, FillRule::NonZero));
        }
    };
    let mut operands = ops.iter();
    let Some(first) = operands.next() else {
        return Ok(Vec::new());
    };
    let mut acc = evaluate(first, grid)?;
    for op in operands {
        let next = evaluate(op, grid)?;
        acc = Overlay::from_subj_and_clip(&acc, &next).overlay(rule, FillRule::NonZero);
    }
    Ok(acc)
}

/// The polygon of a primitive shape in f64.
fn primitive_points(shape: &Shape2d) -> Result<Vec<DVec2>, Profile2dError> {
    let ellipse = |c: [f64; 2], a: f64, b: f64, n: u32| -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let t = TAU * f64::from(i) / f64::from(n);
                DVec2::new(c[0] + a * t.cos(), c[1] + b * t.sin())
            })
            .collect()
    };
    match shape {
        Shape2d::Rect { corner, size } => {
            let (r0, h0) = (corner[0], corner[1]);
            let (r1, h1) = (r0 + size[0].get(), h0 + size[1].get());
            Ok(vec![DVec2::new(r0, h0), DVec2::new(r1, h0), DVec2::new(r1, h1), DVec2::new(r0, h1)])
        }
        Shape2d::Circle { center, radius, segments } => {
            Ok(ellipse(*center, radius.get(), radius.get(), segments.get()))
        }
        Shape2d::Ellipse { center, radii, segments } => {
            Ok(ellipse(*center, radii[0].get(), radii[1].get(), segments.get()))
        }
        Shape2d::Polygon { points } => {
            if points.len() < 3 {
                return Err(Profile2dError::TooFewPoints { found: points.len() });
            }
            Ok(points.iter().map(|&[r, h]| DVec2::new(r, h)).collect())
        }
        Shape2d::Profile(profile) => profile_polygon(profile),
        Shape2d::Union(_) | Shape2d::Intersection(_) | Shape2d::Difference(_) => Ok(Vec::new()),
    }
}

/// The region a profile encloses with its caps and the axis, smooth runs sampled to the
/// profile's default tolerance (the revolve module's [`Profile::section`]).
fn profile_polygon(profile: &Profile) -> Result<Vec<DVec2>, Profile2dError> {
    Ok(profile.section(profile.default_tolerance()).map_err(Profile2dError::Operand)?.points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile2d::{CircleSegments, Positive};

    fn area(p: &Profile) -> f64 {
        let n = p.points.len();
        (0..n)
            .map(|i| {
                let (a, b) = (p.points[i], p.points[(i + 1) % n]);
                a.r * b.h - b.r * a.h
            })
            .sum::<f64>()
            / 2.0
    }

    fn rect(r0: f64, h0: f64, r1: f64, h1: f64) -> Shape2d {
        Shape2d::rect(r0, h0, r1, h1).unwrap()
    }

    #[test]
    fn regions_difference_makes_a_hole() {
        let shape = Shape2d::Difference(vec![rect(0.0, 0.0, 4.0, 4.0), rect(1.0, 1.0, 2.0, 2.0)]);
        let regions = regions(&shape).unwrap();
        assert_eq!(regions.len(), 1);
        assert_eq!(regions[0].holes.len(), 1);
        assert_eq!(area(&regions[0].outer), 16.0);
        assert_eq!(area(&regions[0].holes[0]), -1.0);
    }

    #[test]
    fn regions_cut_to_the_half_plane_keep_the_axis_exact() {
        let circle = Shape2d::Circle {
            center: [0.0, 3.0],
            radius: Positive::new(1.0).unwrap(),
            segments: CircleSegments::default(),
        };
        let regions = regions(&circle).unwrap();
        assert_eq!(regions.len(), 1);
        let outer = &regions[0].outer;
        assert!(outer.points.iter().all(|p| p.r >= 0.0));
        let on_axis: Vec<f64> = outer.points.iter().filter(|p| p.r == 0.0).map(|p| p.h).collect();
        assert_eq!(on_axis.len(), 2, "{outer:?}");
        assert!(on_axis.contains(&2.0) && on_axis.contains(&4.0));
        // Half of the inscribed 32-gon.
        let expected = 0.5 * 32.0 / 2.0 * (TAU / 32.0).sin();
        assert!((area(outer) - expected).abs() < 1e-12);
    }

    #[test]
    fn regions_union_and_intersection_fold_over_operands() {
        let a = rect(0.0, 0.0, 2.0, 2.0);
        let b = rect(1.0, 1.0, 3.0, 3.0);
        let c = rect(1.5, 0.0, 5.0, 5.0);
        let u = regions(&Shape2d::Union(vec![a.clone(), b.clone(), c.clone()])).unwrap();
        assert_eq!(u.len(), 1);
        assert_eq!(area(&u[0].outer), 4.0 + 4.0 + 3.5 * 5.0 - 1.0 - 0.5 * 2.0 - 1.5 * 2.0 + 0.5);
        let i = regions(&Shape2d::Intersection(vec![a, b, c])).unwrap();
        assert_eq!(i.len(), 1);
        assert_eq!(area(&i[0].outer), 0.5);
    }

    #[test]
    fn regions_of_disjoint_shapes_are_separate() {
        let shape = Shape2d::Union(vec![rect(0.0, 0.0, 1.0, 1.0), rect(2.0, 0.0, 3.0, 1.0)]);
        assert_eq!(regions(&shape).unwrap().len(), 2);
        let empty = Shape2d::Intersection(vec![rect(0.0, 0.0, 1.0, 1.0), rect(2.0, 0.0, 3.0, 1.0)]);
        assert!(regions(&empty).unwrap().is_empty());
    }

    #[test]
    fn regions_reject_huge_and_tiny_polygons() {
        let huge = Shape2d::Polygon { points: vec![[0.0, 0.0], [1e16, 0.0], [0.0, 1.0]] };
        assert!(matches!(regions(&huge), Err(Profile2dError::OutOfRange { .. })));
        let two = Shape2d::Polygon { points: vec![[0.0, 0.0], [1.0, 0.0]] };
        assert_eq!(regions(&two), Err(Profile2dError::TooFewPoints { found: 2 }));
    }

    #[test]
    fn regions_of_a_profile_operand_follow_its_section() {
        // An open profile from the axis out and back to the axis: a 2 × 2 square, cut by a rect.
        let pts = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)];
        let profile = Profile::open(pts.iter().map(|&(r, h)| ProfilePoint::sharp(r, h)).collect());
        let shape = Shape2d::Difference(vec![Shape2d::Profile(profile), rect(1.0, 1.0, 3.0, 3.0)]);
        let regions = regions(&shape).unwrap();
        assert_eq!(regions.len(), 1);
        assert_eq!(area(&regions[0].outer), 3.0);
        let bad = Profile::open(vec![ProfilePoint::sharp(-1.0, 0.0), ProfilePoint::sharp(1.0, 1.0)]);
        assert!(matches!(regions_of(bad), Err(Profile2dError::Operand(_))));
    }

    fn regions_of(p: Profile) -> Result<Vec<Region>, Profile2dError> {
        regions(&Shape2d::Profile(p))
    }

    #[test]
    fn grid_keeps_typical_coordinates_exact() {
        let g = Grid::for_extent(6.0).unwrap();
        assert_eq!(g.step(), 2f64.powi(-49));
        for v in [0.0, 0.1, -2.75, 5.999] {
            let p = g.to_f64(g.to_int(DVec2::new(v, v)));
            assert!((p.x - v).abs() <= g.step() / 2.0);
        }
    }
}
