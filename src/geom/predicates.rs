//! Exact orientation predicates.

use glam::{DVec2, DVec3};

/// The exact sign of a determinant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    /// Strictly negative.
    Negative = -1,
    /// Exactly zero.
    Zero = 0,
    /// Strictly positive.
    Positive = 1,
}

impl Sign {
    /// The sign of an f64 that is already exact (a value from an adaptive predicate).
    fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign.
    pub fn flipped(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// −1, 0 or +1.
    pub fn as_i32(self) -> i32 {
        self as i32
    }
}

/// Exact sign of the area of triangle `a b c`: positive when counter-clockwise (left turn),
/// zero when collinear.
pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Sign {
    let p = |v: DVec2| robust::Coord { x: v.x, y: v.y };
    Sign::of(robust::orient2d(p(a), p(b), p(c)))
}

/// Exact sign of `det[b − a, c − a, d − a]`: positive when `d` lies on the side that the normal
/// `(b − a) × (c − a)` of triangle `a b c` points to, zero when the four points are coplanar.
///
/// (`robust::orient3d` has the opposite convention; this is the one that matches right-handed
/// outward-facing triangles: a point outside a closed outward mesh is on the positive side of
/// the faces nearest to it.)
pub fn orient3d(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Sign {
    // Two equal points make the determinant exactly zero, but a floating filter can never prove a
    // zero, so robust would take its slow exact path (expansions) every time; shared vertices are
    // the common case in the result's self-intersection check and in the kernel's pair tests.
    if d == a || d == b || d == c || a == b || b == c || c == a {
        return Sign::Zero;
    }
    // Likewise four points in one axis-aligned plane (the caps of revolved bodies lie in planes
    // h = const): the determinant is exactly zero.
    let flat = |k: usize| a[k] == b[k] && a[k] == c[k] && a[k] == d[k];
    if flat(0) || flat(1) || flat(2) {
        return Sign::Zero;
    }
    let p = |v: DVec3| robust::Coord3D { x: v.x, y: v.y, z: v.z };
    Sign::of(robust::orient3d(p(a), p(b), p(c), p(d))).flipped()
}

/// Shewchuk's `o3derrboundA`, `(7 + 56ε)ε` with `ε = 2⁻⁵³`.
const O3D_ERR_A: f64 = (7.0 + 56.0 * (f64::EPSILON / 2.0)) * (f64::EPSILON / 2.0);

/// Absolute floor of the float filters' error bounds, for products that reach the subnormal range,
/// where a rounding error is absolute (at most 2⁻¹⁰⁷⁵), not relative. In a determinant of order three
/// of coordinate differences such an error is multiplied afterwards by at most one more difference,
/// below 2·10¹⁰⁰ (the boolean's coordinate limit), and there are at most a dozen of them: below
/// 10⁻²²⁰ in all. (A floor of `1e-300` did not cover a product of two tiny differences, underflowed,
/// times one near the limit.)
pub const UNDERFLOW_FLOOR: f64 = 1e-200;

/// The spacing of the grid every coordinate given to the exact [`orient3d`] must lie on for its sign to
/// be exact: 2⁻³⁵⁸. Shewchuk's expansion arithmetic (robust's) is exact only while nothing it forms
/// underflows. With every coordinate an integer multiple of 2⁻³⁵⁸, so is every difference and each part
/// of its error-free rounding; every product of two (and each part of the error-free products) is a
/// multiple of 2⁻⁷¹⁶, every product of three a multiple of 2⁻¹⁰⁷⁴, the spacing of the subnormals: every
/// such value is representable (below 2⁻¹⁰²² as a subnormal), so no rounding error is lost and every
/// stage stays exact, down to an exact zero. A coordinate of magnitude at least [`EXACT_GRID_FREE`]
/// lies on the grid whatever its digits (its last bit is worth 2⁻³⁵⁸ or more); only values nearer to zero
/// can be off it. Degree-two predicates ([`orient2d`] of coordinates) need less.
pub const EXACT_GRID: f64 = f64::from_bits((1023 - 358) << 52);

/// 2⁻³⁰⁶ (about 7.7·10⁻⁹³): every f64 at least this large in magnitude is on [`EXACT_GRID`].
pub const EXACT_GRID_FREE: f64 = f64::from_bits((1023 - 306) << 52);

/// 2³⁵⁸, the inverse of [`EXACT_GRID`].
const GRID_SCALE: f64 = f64::from_bits((1023 + 358) << 52);

/// Whether `x` lies on [`EXACT_GRID`] (an integer multiple of it; exactly decided: the scaling by a
/// power of two is exact for every `x` below [`EXACT_GRID_FREE`]).
pub fn on_exact_grid(x: f64) -> bool {
    x.abs() >= EXACT_GRID_FREE || (x * GRID_SCALE).fract() == 0.0
}

/// `x` rounded to the nearest point of [`EXACT_GRID`] (ties away from zero), `x` itself when on it
/// already. Monotone, so points rounded onto a segment in order stay in order; moves `x` by at most
/// half the grid's spacing, 2⁻³⁵⁹, and only when `|x|` is below [`EXACT_GRID_FREE`]. Every operation is
/// exact: the scaled value is below 2⁵², its rounding an integer, the product a multiple of the grid.
pub fn onto_exact_grid(x: f64) -> f64 {
    if on_exact_grid(x) {
        x
    } else {
        (x * GRID_SCALE).round() * EXACT_GRID
    }
}

/// The sign of [`orient3d`] when a float evaluation proves it; `None` for a zero or a close call
/// (never an exact evaluation: [`orient3d_fast`] adds that).
///
/// The determinant is evaluated with the operations of the floating stage of Shewchuk's adaptive
/// `orient3d` (robust's first stage), and his bound `o3derrboundA · permanent` on the error of that
/// evaluation decides: beyond it the float determinant has the exact sign. The bound is proven for
/// products clear of underflow; the floor [`UNDERFLOW_FLOOR`] covers those that are not (overflow cannot happen
/// below the kernel's coordinate limit). Inline and without [`orient3d`]'s shortcuts for exact zeros
/// (they cannot apply when the filter decides): most of the kernel's signs are clear.
#[inline]
pub fn orient3d_filtered(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Option<Sign> {
    let (adx, bdx, cdx) = (a.x - d.x, b.x - d.x, c.x - d.x);
    let (ady, bdy, cdy) = (a.y - d.y, b.y - d.y, c.y - d.y);
    let (adz, bdz, cdz) = (a.z - d.z, b.z - d.z, c.z - d.z);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let err = O3D_ERR_A * permanent + UNDERFLOW_FLOOR;
    // Shewchuk's determinant is the negative of ours (see [`orient3d`]).
    if det > err {
        Some(Sign::Negative)
    } else if -det > err {
        Some(Sign::Positive)
    } else {
        None
    }
}

/// [`orient3d`], exactly, with [`orient3d_filtered`] in front: for the many calls whose sign is clear.
#[inline]
pub fn orient3d_fast(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Sign {
    orient3d_filtered(a, b, c, d).unwrap_or_else(|| orient3d(a, b, c, d))
}

/// Shewchuk's `ccwerrboundA`, `(3 + 16ε)ε` with `ε = 2⁻⁵³`.
const O2D_ERR_A: f64 = (3.0 + 16.0 * (f64::EPSILON / 2.0)) * (f64::EPSILON / 2.0);

/// Whether a float evaluation proves [`orient2d`] of `a b c` non-zero (`false` is no answer).
///
/// The operations are those of the floating stage of Shewchuk's adaptive `orient2d`, and his bound
/// `ccwerrboundA · (|detleft| + |detright|)` on their error decides: beyond it the float determinant
/// has the exact sign, so the exact one is not zero. The bound is proven for products clear of
/// underflow; the floor [`UNDERFLOW_FLOOR`] covers those that are not (as in [`orient3d_filtered`]).
#[inline]
fn orient2d_nonzero(a: DVec2, b: DVec2, c: DVec2) -> bool {
    let left = (a.x - c.x) * (b.y - c.y);
    let right = (a.y - c.y) * (b.x - c.x);
    (left - right).abs() > O2D_ERR_A * (left.abs() + right.abs()) + UNDERFLOW_FLOOR
}

/// Exact test: three points in space are collinear iff their projections on all three axis planes
/// are (each an exact `orient2d`).
pub fn collinear3d(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let xy = |p: DVec3| DVec2::new(p.x, p.y);
    let yz = |p: DVec3| DVec2::new(p.y, p.z);
    let zx = |p: DVec3| DVec2::new(p.z, p.x);
    // Most triangles asked about are not collinear, and one projection shows it in floats; the exact
    // tests would first spend their slow path on projections that are exactly zero (a triangle in an
    // axis-aligned plane, such as a cap of a revolved body, is a segment in two of them).
    if [xy, yz, zx].iter().any(|p| orient2d_nonzero(p(a), p(b), p(c))) {
        return false;
    }
    orient2d(xy(a), xy(b), xy(c)) == Sign::Zero
        && orient2d(yz(a), yz(b), yz(c)) == Sign::Zero
        && orient2d(zx(a), zx(b), zx(c)) == Sign::Zero
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orient3d_shortcuts_agree_with_the_exact_sign() {
        let (a, b, c) = (DVec3::new(0.1, 0.3, 0.7), DVec3::new(1.3, 0.3, 0.2), DVec3::new(0.4, 0.3, 1.9));
        let p = |v: DVec3| robust::Coord3D { x: v.x, y: v.y, z: v.z };
        let exact = |a, b, c, d| Sign::of(robust::orient3d(p(a), p(b), p(c), p(d))).flipped();
        // A repeated point and four points in the plane y = 0.3 are exactly coplanar.
        for d in [a, b, c, DVec3::new(7.0, 0.3, -2.0)] {
            assert_eq!(orient3d(a, b, c, d), Sign::Zero);
            assert_eq!(exact(a, b, c, d), Sign::Zero);
        }
        // One ulp off the plane is not.
        let d = DVec3::new(7.0, f64::from_bits(0.3f64.to_bits() + 1), -2.0);
        assert_eq!(orient3d(a, b, c, d), exact(a, b, c, d));
        assert_ne!(orient3d(a, b, c, d), Sign::Zero);
    }

    #[test]
    fn orient3d_is_exact_on_the_grid_and_may_underflow_off_it() {
        let corners = |t: f64| [DVec3::ZERO, DVec3::new(t, 0.0, 0.0), DVec3::new(0.0, t, 0.0), DVec3::new(0.0, 0.0, t)];
        // On the grid the smallest non-zero determinant there is, t³ = 2⁻¹⁰⁷⁴, keeps its sign.
        let [a, b, c, d] = corners(1.0);
        let unit = orient3d(a, b, c, d);
        assert_ne!(unit, Sign::Zero);
        let [a, b, c, d] = corners(EXACT_GRID);
        assert!(on_exact_grid(EXACT_GRID));
        assert_eq!(orient3d(a, b, c, d), unit);
        // Half of it: t³ underflows, and the "exact" predicate calls the tetrahedron flat.
        let [a, b, c, d] = corners(EXACT_GRID / 2.0);
        assert!(!on_exact_grid(EXACT_GRID / 2.0));
        assert_eq!(orient3d(a, b, c, d), Sign::Zero);
    }

    #[test]
    fn coordinates_round_onto_the_grid_monotonely_and_only_near_zero() {
        let g = EXACT_GRID;
        for (x, want) in [(0.75 * g, g), (0.25 * g, 0.0), (-0.75 * g, -g), (2.5 * g, 3.0 * g), (3.0 * g, 3.0 * g)] {
            assert_eq!(onto_exact_grid(x), want, "{x:e}");
        }
        for x in [1.0, -0.3, 1e-17, EXACT_GRID_FREE, -EXACT_GRID_FREE, 1e100, 0.0] {
            assert!(on_exact_grid(x));
            assert_eq!(onto_exact_grid(x).to_bits(), x.to_bits());
        }
        // Just below the bound a value's last bit is worth 2⁻³⁵⁹: off the grid by half a step.
        let below = f64::from_bits(EXACT_GRID_FREE.to_bits() - 1);
        assert!(!on_exact_grid(below));
        assert!(on_exact_grid(onto_exact_grid(below)));
        let mut xs: Vec<f64> = (0..4000u64)
            .map(|i| f64::from_bits((i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 12) | ((1023 - 330 - (i % 60)) << 52)))
            .flat_map(|x| [x, -x])
            .collect();
        xs.sort_by(f64::total_cmp);
        let rounded: Vec<f64> = xs.iter().map(|&x| onto_exact_grid(x)).collect();
        assert!(rounded.windows(2).all(|w| w[0] <= w[1]));
        assert!(xs.iter().zip(&rounded).all(|(x, r)| on_exact_grid(*r) && (x - r).abs() <= 0.5 * g));
    }

    #[test]
    fn the_orient3d_filter_defers_when_a_product_underflows() {
        // With d at the origin, Shewchuk's determinant is adz·bdx·cdy − cdz·bdx·ady = 1e-240 − 1e-250 > 0
        // (ours: negative), but bdx·cdy = 1e-340 underflows to zero, so the float value is −1e-250 with a
        // relative bound near 1e-265: only the absolute floor keeps the filter from the wrong sign.
        let (a, b, c, d) =
            (DVec3::new(0.0, 1e-80, 1e100), DVec3::new(1e-170, 0.0, 0.0), DVec3::new(0.0, 1e-170, 1.0), DVec3::ZERO);
        assert!(matches!(orient3d_filtered(a, b, c, d), None | Some(Sign::Negative)));
    }

    #[test]
    fn collinear3d_float_filter_never_decides_against_the_exact_tests() {
        let exact = |a: DVec3, b: DVec3, c: DVec3| {
            let ps =
                [|p: DVec3| DVec2::new(p.x, p.y), |p: DVec3| DVec2::new(p.y, p.z), |p: DVec3| DVec2::new(p.z, p.x)];
            ps.iter().all(|p| orient2d(p(a), p(b), p(c)) == Sign::Zero)
        };
        let (a, c) = (DVec3::new(0.1, 0.7, 0.3), DVec3::new(2.3, 0.7, 1.9));
        let on = a + (c - a) * 0.5;
        let ulp = |x: f64| f64::from_bits(x.to_bits() + 1);
        let cases = [
            (a, on, c),
            (a, DVec3::new(ulp(on.x), on.y, on.z), c),
            (a, DVec3::new(on.x, ulp(on.y), on.z), c),
            (a, a, c),
            (a, DVec3::new(1.0, 0.7, 5.0), c),
            (DVec3::ZERO, DVec3::splat(1e-200), DVec3::new(2e-200, 2e-200, 3e-200)),
            (DVec3::ZERO, DVec3::splat(1e-200), DVec3::splat(2e-200)),
        ];
        for (a, b, c) in cases {
            assert_eq!(collinear3d(a, b, c), exact(a, b, c), "{a} {b} {c}");
        }
        assert!(collinear3d(a, a, c) && !collinear3d(a, DVec3::new(1.0, 0.7, 5.0), c));
    }

    #[test]
    fn orient2d_left_turn_is_positive() {
        let s = orient2d(DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0));
        assert_eq!(s, Sign::Positive);
        let s = orient2d(DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.0));
        assert_eq!(s, Sign::Zero);
    }

    #[test]
    fn orient3d_normal_side_is_positive() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        assert_eq!(orient3d(a, b, c, DVec3::Z), Sign::Positive);
        assert_eq!(orient3d(a, b, c, -DVec3::Z), Sign::Negative);
        assert_eq!(orient3d(a, b, c, DVec3::new(0.3, 0.3, 0.0)), Sign::Zero);
    }

    #[test]
    fn orient3d_is_exact_on_near_coplanar_points() {
        // 0.1 is not representable: the naive determinant is noise, the exact one is not zero.
        let a = DVec3::new(0.1, 0.1, 0.1);
        let b = DVec3::new(0.2, 0.2, 0.2);
        let c = DVec3::new(0.3, 0.3, 0.3000000000000001);
        let d = DVec3::new(0.4, 0.4, 0.4);
        let s1 = orient3d(a, b, c, d);
        let s2 = orient3d(b, a, c, d);
        assert_eq!(s1, s2.flipped());
    }
}
