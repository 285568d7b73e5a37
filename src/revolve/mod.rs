//! Revolving a profile around the +Y axis into a closed triangle mesh.
//!
//! The profile's [`Section`] (a simple counter-clockwise polygon in (r, h)) is turned through N steps:
//! a section point (r, h) at angle θ becomes (r cos θ, h, −r sin θ). A point off the axis becomes a
//! ring of N vertices (N + 1 for a partial sweep: the first and last are distinct); a point on the
//! axis becomes one vertex, the apex of a fan, so no triangle has zero area. Each section edge off the
//! axis becomes a strip of quads (two triangles each) or a fan, wound counter-clockwise from outside.
//! A partial sweep adds two planar caps: the section triangulated (constrained Delaunay), once at
//! each end angle. The mesh is closed, oriented and edge-manifold by construction, in time linear in
//! its size. Normals are analytic (see `normals.rs`) and per corner.

mod cap;
mod normals;

use glam::DVec3;

pub use normals::surface_normal;

use crate::mesh::{Mesh, Normals, SourceTag};
use crate::profile::{Profile, ProfileError, Section, SectionEdge};
use normals::SectionNormals;

/// How to revolve.
#[derive(Clone, Debug, PartialEq)]
pub struct RevolveOptions {
    /// Segments over the swept angle (≥ 3).
    pub segments: u32,
    /// Sweep in degrees `(start, end)`; `None` is a full turn. Needs 0 < end − start ≤ 360; exactly
    /// 360 is a full turn starting at `start`.
    pub sweep: Option<(f64, f64)>,
    /// Tag for every triangle.
    pub tag: SourceTag,
    /// Chord tolerance for sampling smooth runs, in profile units; `None` is
    /// [`Profile::default_tolerance`] (1/1000 of the profile's size).
    pub tolerance: Option<f64>,
}

impl Default for RevolveOptions {
    fn default() -> Self {
        RevolveOptions { segments: 64, sweep: None, tag: SourceTag(0), tolerance: None }
    }
}

impl RevolveOptions {
    /// Full turn with `segments` segments, tag 0, default tolerance.
    pub fn with_segments(segments: u32) -> RevolveOptions {
        RevolveOptions { segments, ..RevolveOptions::default() }
    }

    /// The start angle and the swept angle in degrees, and whether it is a full turn, after
    /// checking the options.
    pub fn angles(&self) -> Result<(f64, f64, bool), ProfileError> {
        if self.segments < 3 {
            return Err(ProfileError::TooFewSegments { segments: self.segments });
        }
        match self.sweep {
            None => Ok((0.0, 360.0, true)),
            Some((start, end)) => {
                let span = end - start;
                if !(start.is_finite() && end.is_finite() && span > 0.0 && span <= 360.0) {
                    return Err(ProfileError::BadSweep { start, end });
                }
                Ok((start, span, span == 360.0))
            }
        }
    }
}

/// sin and cos of an angle in degrees, exact at multiples of 90° and symmetric: the angle is reduced
/// to [0°, 45°] with exact steps (quadrant, then complement), so `cos 90° = 0` exactly and a body's
/// vertices at 90°, 180° and 270° lie exactly on the coordinate planes. Booleans of bodies with
/// a plane through their axis (clipping in half, coaxial pairs) then meet exact coplanarity instead
/// of 1e-16 slivers.
pub fn sin_cos_deg(degrees: f64) -> (f64, f64) {
    let d = degrees.rem_euclid(360.0);
    let quadrant = (d / 90.0).floor().min(3.0);
    // Exact: d and 90·quadrant are within a factor of two of each other, or quadrant is 0.
    let r = d - 90.0 * quadrant;
    let (s, c) = if r < 45.0 {
        r.to_radians().sin_cos()
    } else if r == 45.0 {
        (std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2)
    } else {
        // Exact complement (Sterbenz): 90 − r for r in (45, 90].
        let (s, c) = (90.0 - r).to_radians().sin_cos();
        (c, s)
    };
    match quadrant as u8 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The sampled angles of a revolve.
pub(crate) struct Angles {
    /// cos θ_j for every ring j.
    cos: Vec<f64>,
    /// sin θ_j for every ring j.
    sin: Vec<f64>,
    /// cos of the middle angle of step j (fan apex normals).
    mid_cos: Vec<f64>,
    /// sin of the middle angle of step j.
    mid_sin: Vec<f64>,
    /// True for a full turn: ring N is ring 0.
    full: bool,
    /// Number of steps N.
    steps: usize,
}

impl Angles {
    fn new(start: f64, span: f64, full: bool, steps: usize) -> Angles {
        let rings = if full { steps } else { steps + 1 };
        // Degrees, so that quarter turns are exact (see `sin_cos_deg`).
        let at = |j: f64| start + span * j / steps as f64;
        let (sin, cos): (Vec<f64>, Vec<f64>) = (0..rings).map(|j| sin_cos_deg(at(j as f64))).unzip();
        let (mid_sin, mid_cos) = (0..steps).map(|j| sin_cos_deg(at(j as f64 + 0.5))).unzip();
        Angles { cos, sin, mid_cos, mid_sin, full, steps }
    }

    /// The ring after ring `j` (wraps on a full turn).
    fn next(&self, j: usize) -> usize {
        if self.full && j + 1 == self.steps {
            0
        } else {
            j + 1
        }
    }
}

/// Revolves `profile` into a closed, outward, edge-manifold mesh.
pub fn revolve(profile: &Profile, options: &RevolveOptions) -> Result<Mesh, ProfileError> {
    let (start, span, full) = options.angles()?;
    let tolerance = options.tolerance.unwrap_or_else(|| profile.default_tolerance());
    let section = profile.section(tolerance)?;
    revolve_section(&section, start, span, full, options)
}

/// Revolves an already checked section; `start` and `span` in degrees.
fn revolve_section(
    section: &Section,
    start: f64,
    span: f64,
    full: bool,
    options: &RevolveOptions,
) -> Result<Mesh, ProfileError> {
    let n = section.len();
    let steps = options.segments as usize;
    let rings = if full { steps } else { steps + 1 };
    let on_axis: Vec<bool> = section.points.iter().map(|p| p.x == 0.0).collect();

    // Vertex ids: one per axis point, a ring per other point.
    let mut first_vertex = Vec::with_capacity(n);
    let mut count: u64 = 0;
    for &axis in &on_axis {
        first_vertex.push(count);
        count += if axis { 1 } else { rings as u64 };
    }
    let quads = on_axis.iter().filter(|a| !**a).count() as u64 * steps as u64 * 2;
    if count >= u32::MAX as u64 || quads + count >= u32::MAX as u64 {
        return Err(ProfileError::TooLarge { vertices: count });
    }
    let angles = Angles::new(start, span, full, steps);
    let vertex = |k: usize, j: usize| -> u32 {
        let k = k % n;
        (first_vertex[k] + if on_axis[k] { 0 } else { j as u64 }) as u32
    };

    let mut positions = reserved(count as usize, count)?;
    for (k, p) in section.points.iter().enumerate() {
        if on_axis[k] {
            positions.push(DVec3::new(0.0, p.y, 0.0));
        } else {
            positions.extend((0..rings).map(|j| DVec3::new(p.x * angles.cos[j], p.y, -p.x * angles.sin[j])));
        }
    }

    let normals = SectionNormals::new(section, &angles);
    let mut vectors = normals.vectors;
    let mut triangles = reserved(quads as usize, count)?;
    let mut corner_normals = reserved(quads as usize, count)?;
    for k in 0..n {
        if section.segments[k].origin == SectionEdge::Axis {
            continue;
        }
        let (a_axis, b_axis) = (on_axis[k], on_axis[(k + 1) % n]);
        let (ns, ne) = (normals.start[k], normals.end[k]);
        for j in 0..steps {
            let j1 = angles.next(j);
            let (a0, a1, b0, b1) = (vertex(k, j), vertex(k, j1), vertex(k + 1, j), vertex(k + 1, j1));
            if a_axis {
                triangles.push([a0, b1, b0]);
                corner_normals.push([ns.at(j), ne.at(j1), ne.at(j)]);
            } else if b_axis {
                triangles.push([a0, a1, b0]);
                corner_normals.push([ns.at(j), ns.at(j1), ne.at(j)]);
            } else {
                triangles.push([a0, a1, b1]);
                corner_normals.push([ns.at(j), ns.at(j1), ne.at(j1)]);
                triangles.push([a0, b1, b0]);
                corner_normals.push([ns.at(j), ne.at(j1), ne.at(j)]);
            }
        }
    }

    if !full {
        let point_of = |k: usize| section.segments[k].origin.point().unwrap_or(0);
        let cap = cap::triangulate(section, point_of)?;
        // The counter-clockwise section at θ faces −∂/∂θ: outward at the start, inward at the end.
        let last = rings - 1;
        let start_normal = vectors.len() as u32;
        vectors.push(DVec3::new(angles.sin[0], 0.0, angles.cos[0]));
        vectors.push(DVec3::new(-angles.sin[last], 0.0, -angles.cos[last]));
        for t in &cap {
            let [p, q, r] = t.map(|k| k as usize);
            triangles.push([vertex(p, 0), vertex(q, 0), vertex(r, 0)]);
            corner_normals.push([start_normal; 3]);
            triangles.push([vertex(p, last), vertex(r, last), vertex(q, last)]);
            corner_normals.push([start_normal + 1; 3]);
        }
    }

    let mut mesh = Mesh::from_triangles(positions, triangles, options.tag);
    mesh.normals = Some(Normals { vectors, triangles: corner_normals });
    Ok(mesh)
}

/// An empty vector with room for `n` items, or `TooLarge` when the memory is not there (rather than
/// aborting on a request the user made with a huge segment count).
fn reserved<T>(n: usize, vertices: u64) -> Result<Vec<T>, ProfileError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| ProfileError::TooLarge { vertices })?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_are_exact() {
        assert_eq!(sin_cos_deg(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_deg(90.0), (1.0, 0.0));
        assert_eq!(sin_cos_deg(180.0), (0.0, -1.0));
        assert_eq!(sin_cos_deg(270.0), (-1.0, 0.0));
        assert_eq!(sin_cos_deg(360.0), (0.0, 1.0));
        assert_eq!(sin_cos_deg(-90.0), (-1.0, 0.0));
        let (s, c) = sin_cos_deg(45.0);
        assert_eq!(s, c);
        for d in [10.0, 123.4, 200.0, 333.3] {
            let (s, c) = sin_cos_deg(d);
            let (s0, c0) = f64::to_radians(d).sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "{d}");
        }
    }

    #[test]
    fn full_turn_puts_half_turn_vertices_on_the_plane() {
        let p = crate::profile::preset("sphere", &crate::profile::PresetParams::new()).unwrap();
        let m = revolve(&p, &RevolveOptions::with_segments(24)).unwrap();
        // Ring index 12 of 24 is at 180°: z must be exactly 0 (−r·sin θ).
        let on_plane = m.positions.iter().filter(|p| p.z == 0.0).count();
        let x_neg = m.positions.iter().filter(|p| p.z == 0.0 && p.x < 0.0).count();
        assert!(x_neg > 0 && on_plane > x_neg, "{on_plane} {x_neg}");
    }
    use crate::profile::ProfilePoint;

    fn cylinder() -> Profile {
        Profile::open(vec![
            ProfilePoint::sharp(0.0, 0.0),
            ProfilePoint::sharp(1.0, 0.0),
            ProfilePoint::sharp(1.0, 2.0),
            ProfilePoint::sharp(0.0, 2.0),
        ])
    }

    #[test]
    fn full_cylinder_is_a_closed_solid_with_shared_seam() {
        let m = revolve(&cylinder(), &RevolveOptions::with_segments(8));
        let Ok(m) = m else { panic!("{m:?}") };
        assert_eq!(m.vertex_count(), 2 + 2 * 8);
        assert_eq!(m.triangle_count(), 8 + 16 + 8);
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!(v.genus, Some(0));
        let expected = 4.0 * (std::f64::consts::TAU / 8.0).sin() * 2.0;
        assert!((m.volume() - expected).abs() < 1e-12 * expected, "{} vs {expected}", m.volume());
    }

    #[test]
    fn partial_cylinder_has_two_caps() {
        let o = RevolveOptions { segments: 4, sweep: Some((0.0, 90.0)), ..RevolveOptions::default() };
        let m = revolve(&cylinder(), &o);
        let Ok(m) = m else { panic!("{m:?}") };
        let v = m.validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!(v.genus, Some(0));
    }

    #[test]
    fn bad_options_are_errors() {
        let o = RevolveOptions::with_segments(2);
        assert_eq!(revolve(&cylinder(), &o), Err(ProfileError::TooFewSegments { segments: 2 }));
        for sweep in [(0.0, 0.0), (10.0, 5.0), (0.0, 361.0), (f64::NAN, 90.0), (0.0, f64::INFINITY)] {
            let o = RevolveOptions { sweep: Some(sweep), ..RevolveOptions::default() };
            assert!(matches!(revolve(&cylinder(), &o), Err(ProfileError::BadSweep { .. })), "{sweep:?}");
        }
        let o = RevolveOptions { tolerance: Some(0.0), ..RevolveOptions::default() };
        assert!(matches!(revolve(&cylinder(), &o), Err(ProfileError::BadTolerance { .. })));
    }
}
