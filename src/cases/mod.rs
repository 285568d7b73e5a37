//! Seeded generated boolean cases shared by the differential tests and `lathe bench booleans`.
//!
//! A case is two solids `a` and `b` and the kind of placement that produced them. Everything comes
//! from one seed through [`SplitMix64`], so a case is reproduced from `(seed, index)` alone
//! ([`case_spec`]) and the corpus never changes under a dependency update. Generation is in two
//! steps: a [`CaseSpec`] (profiles, segment counts, placements — plain data, printable) and
//! [`CaseSpec::build`], which revolves the profiles with [`crate::revolve()`].
//!
//! Half of the corpus is random (random profiles and rigid motions), the other half cycles through
//! the degenerate placements of [`CaseKind`], built exactly: coordinates are dyadic, motions of
//! degenerate cases are signed axis permutations and dyadic translations, and the seam of every
//! revolved body (θ = 0) lies exactly in the plane z = 0 of its own frame.
//!
//! The manifold3d oracle that the differential tests and the bench compare against is driven from
//! [`oracle`]; the bunny (a real mesh nobody here made) is read by [`bunny`].

pub mod bunny;
pub mod motion;
pub mod oracle;
mod placements;
pub mod profiles;
mod rng;

use glam::{DMat4, DVec3};

use crate::mesh::{Material, Mesh, SourceTag};
use crate::profile::{Profile, ProfileError};
use crate::revolve::{revolve, RevolveOptions};

pub use crate::mesh::cuboid;
pub use motion::{Frame, Spin};
pub use rng::{mix, SplitMix64};

/// The seed of the standard corpus.
pub const DEFAULT_SEED: u64 = 0x1A7E_B001;

/// The number of generated cases in the standard corpus.
pub const DEFAULT_COUNT: usize = 300;

/// The tag of operand `a`'s triangles.
pub const TAG_A: SourceTag = SourceTag(1);

/// The tag of operand `b`'s triangles.
pub const TAG_B: SourceTag = SourceTag(2);

/// How the two operands of a case are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CaseKind {
    /// Random profiles, random rigid motion: general position.
    General,
    /// One axis, equal segment counts: coplanar side faces where walls have equal radii.
    Coaxial,
    /// Both bottom caps in one plane, overlapping.
    SharedCap,
    /// The same solid twice.
    Identical,
    /// One strictly inside the other.
    Nested,
    /// Apart.
    Disjoint,
    /// Touching along a face (one standing on the other's flat top).
    TouchFace,
    /// Touching along an edge (walls side by side).
    TouchEdge,
    /// Touching at one vertex (corner to corner).
    TouchVertex,
    /// A vertex of one lies exactly on a face of the other (an apex resting on a cap).
    VertexOnFace,
    /// Edges of the two cross exactly (both seams in one plane).
    EdgeCrossing,
    /// The same segment count, turned by half a segment about the shared axis.
    HalfStep,
    /// Moved by an exact binary fraction.
    DyadicShift,
    /// The Stanford bunny cut by a revolved body.
    Bunny,
    /// A benchmark case.
    Bench,
}

impl CaseKind {
    /// The kinds the generator cycles through (all but bunny and bench cases).
    pub const ALL: [CaseKind; 13] = [
        CaseKind::General,
        CaseKind::Coaxial,
        CaseKind::SharedCap,
        CaseKind::Identical,
        CaseKind::Nested,
        CaseKind::Disjoint,
        CaseKind::TouchFace,
        CaseKind::TouchEdge,
        CaseKind::TouchVertex,
        CaseKind::VertexOnFace,
        CaseKind::EdgeCrossing,
        CaseKind::HalfStep,
        CaseKind::DyadicShift,
    ];

    /// The degenerate placements, in the order the generator cycles through them.
    pub const DEGENERATE: [CaseKind; 12] = [
        CaseKind::Coaxial,
        CaseKind::SharedCap,
        CaseKind::Identical,
        CaseKind::Nested,
        CaseKind::Disjoint,
        CaseKind::TouchFace,
        CaseKind::TouchEdge,
        CaseKind::TouchVertex,
        CaseKind::VertexOnFace,
        CaseKind::EdgeCrossing,
        CaseKind::HalfStep,
        CaseKind::DyadicShift,
    ];

    /// True for the placements built to be exactly degenerate.
    pub fn is_degenerate(self) -> bool {
        CaseKind::DEGENERATE.contains(&self)
    }

    /// Kebab-case name (as in case names).
    pub fn name(self) -> &'static str {
        match self {
            CaseKind::General => "general",
            CaseKind::Coaxial => "coaxial",
            CaseKind::SharedCap => "shared-cap",
            CaseKind::Identical => "identical",
            CaseKind::Nested => "nested",
            CaseKind::Disjoint => "disjoint",
            CaseKind::TouchFace => "touch-face",
            CaseKind::TouchEdge => "touch-edge",
            CaseKind::TouchVertex => "touch-vertex",
            CaseKind::VertexOnFace => "vertex-on-face",
            CaseKind::EdgeCrossing => "edge-crossing",
            CaseKind::HalfStep => "half-step",
            CaseKind::DyadicShift => "dyadic-shift",
            CaseKind::Bunny => "bunny",
            CaseKind::Bench => "bench",
        }
    }
}

/// A revolved body: profile, segment count, a spin about its axis, then a frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BodySpec {
    /// The generatrix.
    pub profile: Profile,
    /// Segments over the full turn.
    pub segments: u32,
    /// Rotation about the body's own axis, first.
    pub spin: Spin,
    /// Placement, second.
    pub frame: Frame,
}

/// One operand of a case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Operand {
    /// A revolved body.
    Revolved(BodySpec),
    /// The bunny mesh (see [`bunny`]) as it is.
    Bunny,
    /// An axis-aligned box, then a frame.
    Cuboid {
        /// Smallest corner.
        min: DVec3,
        /// Largest corner.
        max: DVec3,
        /// Placement.
        frame: Frame,
    },
}

/// A case before its meshes are built.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CaseSpec {
    /// Unique, stable name: index and kind.
    pub name: String,
    /// The case's own seed (derived from the corpus seed and the index).
    pub seed: u64,
    /// The placement kind.
    pub kind: CaseKind,
    /// Operand `a`.
    pub a: Operand,
    /// Operand `b`.
    pub b: Operand,
    /// A frame applied to both operands last.
    pub common: Frame,
}

/// A generated boolean case: two solids and how they were placed.
#[derive(Clone, Debug)]
pub struct Case {
    /// Unique, stable name.
    pub name: String,
    /// The case's own seed (0 for fixed cases).
    pub seed: u64,
    /// The placement kind.
    pub kind: CaseKind,
    /// First operand, tagged [`TAG_A`] (or the bunny's own tag).
    pub a: Mesh,
    /// Second operand, tagged [`TAG_B`].
    pub b: Mesh,
}

/// Why a case could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// `revolve` rejected a generated profile.
    #[error("case {case}: revolve failed: {error}")]
    Revolve {
        /// Case name.
        case: String,
        /// What revolve said.
        error: ProfileError,
    },
    /// A bunny case was built without the bunny mesh.
    #[error("case {case} needs the bunny mesh (run `bash tests/run.sh` to install it)")]
    NoBunny {
        /// Case name.
        case: String,
    },
    /// The bunny mesh could not be read.
    #[error("cannot read the bunny mesh: {0}")]
    Bunny(String),
}

/// The seed of case `index` in the corpus of `seed`.
pub fn case_seed(seed: u64, index: usize) -> u64 {
    mix(seed ^ mix(index as u64 ^ 0x00CA_5E00_0000_0000))
}

/// The kind of case `index`: even indices are random placements, odd ones cycle through the
/// degenerate kinds (so half the corpus, more than the third asked for, is degenerate).
pub fn case_kind(index: usize) -> CaseKind {
    if index.is_multiple_of(2) {
        CaseKind::General
    } else {
        CaseKind::DEGENERATE[(index / 2) % CaseKind::DEGENERATE.len()]
    }
}

/// The spec of case `index` of the corpus of `seed`.
pub fn case_spec(seed: u64, index: usize) -> CaseSpec {
    let kind = case_kind(index);
    let s = case_seed(seed, index);
    let mut rng = SplitMix64::new(s);
    let (a, b, common) = placements::operands(kind, &mut rng);
    CaseSpec { name: format!("{index:03}-{}", kind.name()), seed: s, kind, a, b, common }
}

/// The specs of bunny cases `0..count` of `seed`: the bunny minus / with a revolved cutter.
pub fn bunny_specs(seed: u64, count: usize) -> Vec<CaseSpec> {
    (0..count)
        .map(|i| {
            let s = case_seed(seed ^ 0xB0_77_E5, i);
            let mut rng = SplitMix64::new(s);
            let b = placements::bunny_cutter(&mut rng);
            CaseSpec {
                name: format!("bunny-{i:02}"),
                seed: s,
                kind: CaseKind::Bunny,
                a: Operand::Bunny,
                b: Operand::Revolved(b),
                common: Frame::IDENTITY,
            }
        })
        .collect()
}

/// Fixed box cases, one per placement that boxes express well (dyadic corners, exact contacts),
/// plus the bunny cut by a box when `with_bunny`. They need no revolve.
pub fn box_specs(with_bunny: bool) -> Vec<CaseSpec> {
    let v = DVec3::new;
    let bx = |min: DVec3, max: DVec3| Operand::Cuboid { min, max, frame: Frame::IDENTITY };
    let unit = || bx(DVec3::ZERO, DVec3::ONE);
    let tilted = Frame::Rigid {
        rotation: glam::DQuat::from_axis_angle(v(1.0, 2.0, 3.0).normalize(), 0.7),
        translation: v(0.5, 0.25, 0.125),
    };
    let mut cases = vec![
        ("overlap", CaseKind::DyadicShift, unit(), bx(v(0.5, 0.25, 0.125), v(1.5, 1.25, 1.125))),
        ("identical", CaseKind::Identical, unit(), unit()),
        ("nested", CaseKind::Nested, unit(), bx(v(0.25, 0.25, 0.25), v(0.75, 0.5, 0.75))),
        ("disjoint", CaseKind::Disjoint, unit(), bx(v(2.0, 0.0, 0.0), v(3.0, 1.0, 1.0))),
        ("touch-face", CaseKind::TouchFace, unit(), bx(v(1.0, 0.25, 0.25), v(2.0, 0.75, 0.75))),
        ("touch-edge", CaseKind::TouchEdge, unit(), bx(v(1.0, 1.0, 0.0), v(2.0, 2.0, 1.0))),
        ("touch-vertex", CaseKind::TouchVertex, unit(), bx(DVec3::ONE, DVec3::splat(2.0))),
        ("shared-face-plane", CaseKind::SharedCap, unit(), bx(v(0.5, 0.0, 0.5), v(1.5, 0.5, 1.5))),
        ("coplanar-sides", CaseKind::Coaxial, unit(), bx(v(0.0, 0.5, 0.0), v(1.0, 1.5, 1.0))),
        (
            "cross",
            CaseKind::EdgeCrossing,
            bx(v(-1.0, -0.25, -0.25), v(1.0, 0.25, 0.25)),
            bx(v(-0.25, -1.0, -0.25), v(0.25, 1.0, 0.25)),
        ),
        ("tilted", CaseKind::General, unit(), Operand::Cuboid { min: DVec3::ZERO, max: DVec3::ONE, frame: tilted }),
    ];
    if with_bunny {
        cases.push(("bunny-box", CaseKind::Bunny, Operand::Bunny, bx(v(-2.0, 2.0, -5.0), v(1.0, 5.0, 5.0))));
    }
    cases
        .into_iter()
        .map(|(name, kind, a, b)| CaseSpec {
            name: format!("box-{name}"),
            seed: 0,
            kind,
            a,
            b,
            common: Frame::IDENTITY,
        })
        .collect()
}

/// The standard corpus's specs: [`DEFAULT_COUNT`] cases of [`DEFAULT_SEED`].
pub fn default_specs() -> Vec<CaseSpec> {
    (0..DEFAULT_COUNT).map(|i| case_spec(DEFAULT_SEED, i)).collect()
}

/// The bench's coaxial case: cylinder (0,0)(1,0)(1,2)(0,2) minus (0,−0.5)(0.6,−0.5)(1.2,1)(0,2.5),
/// both with `segments` segments.
pub fn bench_coaxial_spec(segments: u32) -> CaseSpec {
    bench_spec(format!("coaxial-revolve-{segments}"), profiles::bench_cylinder(), profiles::bench_cutter(), segments)
}

/// The bench's tube: cylinder (0,0)(1,0)(1,2)(0,2) minus the bore (0,0)(0.5,0)(0.5,2)(0,2) on the same
/// caps, both with `segments` segments. Every triangle of each cap fan touches every one of the other
/// fan at the shared centre.
pub fn bench_tube_spec(segments: u32) -> CaseSpec {
    bench_spec(format!("tube-{segments}"), profiles::bench_cylinder(), profiles::bench_bore(), segments)
}

/// A bench case: `a` minus `b`, both revolved with `segments` segments in place.
fn bench_spec(name: String, a: Profile, b: Profile, segments: u32) -> CaseSpec {
    let body = |profile| BodySpec { profile, segments, spin: Spin::None, frame: Frame::IDENTITY };
    CaseSpec {
        name,
        seed: 0,
        kind: CaseKind::Bench,
        a: Operand::Revolved(body(a)),
        b: Operand::Revolved(body(b)),
        common: Frame::IDENTITY,
    }
}

impl BodySpec {
    /// Revolves and places the body.
    pub fn build(&self, tag: SourceTag) -> Result<Mesh, ProfileError> {
        let options = RevolveOptions { segments: self.segments, sweep: None, tag, tolerance: None };
        let mesh = revolve(&self.profile, &options)?;
        Ok(mesh.transformed(&(self.frame.matrix() * self.spin.matrix())))
    }
}

impl Operand {
    fn build(&self, tag: SourceTag, name: &str, bunny: Option<&Mesh>, case: &str) -> Result<Mesh, CaseError> {
        let mesh = match self {
            Operand::Revolved(b) => {
                b.build(tag).map_err(|error| CaseError::Revolve { case: case.to_string(), error })?
            }
            Operand::Bunny => bunny.cloned().ok_or_else(|| CaseError::NoBunny { case: case.to_string() })?,
            Operand::Cuboid { min, max, frame } => cuboid(*min, *max, tag).transformed(&frame.matrix()),
        };
        Ok(mesh.retagged(tag, Material { name: name.to_string(), ..Material::default() }))
    }
}

impl CaseSpec {
    /// Builds the meshes (`bunny` is needed by bunny cases only).
    pub fn build(&self, bunny: Option<&Mesh>) -> Result<Case, CaseError> {
        let common: DMat4 = self.common.matrix();
        let place = |m: Mesh| {
            if self.common == Frame::IDENTITY {
                m
            } else {
                m.transformed(&common)
            }
        };
        let a = place(self.a.build(TAG_A, "a", bunny, &self.name)?);
        let b = place(self.b.build(TAG_B, "b", bunny, &self.name)?);
        Ok(Case { name: self.name.clone(), seed: self.seed, kind: self.kind, a, b })
    }

    /// The spec as one line of JSON, for failure reports.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// Builds the standard corpus.
pub fn default_cases() -> Result<Vec<Case>, CaseError> {
    default_specs().iter().map(|s| s.build(None)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_are_reproducible_from_seed_and_index() {
        let all = default_specs();
        assert_eq!(all.len(), DEFAULT_COUNT);
        assert_eq!(case_spec(DEFAULT_SEED, 137), all[137]);
        assert_ne!(case_spec(DEFAULT_SEED + 1, 137), all[137]);
    }

    #[test]
    fn at_least_a_third_of_the_corpus_is_degenerate() {
        let all = default_specs();
        let degenerate = all.iter().filter(|s| s.kind.is_degenerate()).count();
        assert!(degenerate * 3 >= all.len(), "{degenerate}");
        for kind in CaseKind::DEGENERATE {
            assert!(all.iter().filter(|s| s.kind == kind).count() >= 10, "{kind:?}");
        }
    }

    #[test]
    fn names_are_unique() {
        let mut names: Vec<String> = default_specs().into_iter().map(|s| s.name).collect();
        names.extend(bunny_specs(DEFAULT_SEED, 12).into_iter().map(|s| s.name));
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
    }

    #[test]
    fn degenerate_cases_use_exact_frames_only() {
        for s in default_specs().iter().filter(|s| s.kind.is_degenerate()) {
            assert!(matches!(s.common, Frame::Exact { .. }), "{}", s.name);
            for op in [&s.a, &s.b] {
                if let Operand::Revolved(b) = op {
                    assert!(matches!(b.frame, Frame::Exact { .. }), "{}", s.name);
                    let exact_spin = !matches!(b.spin, Spin::Radians(_));
                    assert!(exact_spin || s.kind == CaseKind::HalfStep, "{}", s.name);
                }
            }
        }
    }

    #[test]
    fn specs_serialize_for_reports() {
        let j = case_spec(DEFAULT_SEED, 1).to_json();
        assert!(j.contains("\"kind\":\"coaxial\""), "{j}");
    }

    /// Builds a case in its own frame (the common exact motion left out) for checking its structure.
    fn build_local(spec: &CaseSpec) -> Case {
        let local = CaseSpec { common: Frame::IDENTITY, ..spec.clone() };
        local.build(None).unwrap_or_else(|e| panic!("{e}"))
    }

    fn shared_positions(a: &Mesh, b: &Mesh) -> usize {
        let key = |p: &DVec3| p.to_array().map(|c| (c + 0.0).to_bits());
        let set: std::collections::HashSet<_> = a.positions.iter().map(key).collect();
        b.positions.iter().filter(|p| set.contains(&key(p))).count()
    }

    fn contacts(a: &Mesh, b: &Mesh) -> usize {
        let mut m = a.clone();
        m.append(b);
        crate::mesh::self_intersections(&m, Some(1)).len()
    }

    #[test]
    fn every_case_builds_into_two_solids() {
        for spec in default_specs() {
            let c = spec.build(None).unwrap_or_else(|e| panic!("{e}"));
            for m in [&c.a, &c.b] {
                let v = m.validity();
                assert!(v.is_solid() && v.volume > 0.0, "{}: {v:?}", c.name);
            }
            assert!(c.a.tags.iter().all(|t| *t == TAG_A) && c.b.tags.iter().all(|t| *t == TAG_B));
        }
    }

    #[test]
    fn degenerate_placements_are_exactly_degenerate() {
        for spec in default_specs().iter().filter(|s| s.kind.is_degenerate()) {
            let c = build_local(spec);
            let (a, b) = (&c.a, &c.b);
            let (ba, bb) = (a.bbox(), b.bbox());
            let name = &c.name;
            match c.kind {
                CaseKind::Identical => assert_eq!(a.positions, b.positions, "{name}"),
                CaseKind::Disjoint => assert!(!ba.overlaps(&bb) && contacts(a, b) == 0, "{name}"),
                CaseKind::Nested => {
                    let (outer, inner) = if ba.size().length() > bb.size().length() { (ba, bb) } else { (bb, ba) };
                    assert!(inner.min.cmpgt(outer.min).all() && inner.max.cmplt(outer.max).all(), "{name}");
                    assert_eq!(contacts(a, b), 0, "{name}");
                }
                CaseKind::TouchVertex => {
                    // Touching only where they share a position: no improper contact at all.
                    assert!(shared_positions(a, b) >= 1, "{name}");
                    assert_eq!(contacts(a, b), 0, "{name}");
                }
                CaseKind::TouchEdge => {
                    // Both walls lie on the line x = max x(A), z = 0 and overlap along it.
                    assert_eq!(ba.max.x, bb.min.x, "{name}");
                    let wall = |m: &Mesh, x: f64| {
                        let ys = m.positions.iter().filter(|p| p.x == x && p.z == 0.0).map(|p| p.y);
                        ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)))
                    };
                    let ((alo, ahi), (blo, bhi)) = (wall(a, ba.max.x), wall(b, ba.max.x));
                    assert!(alo.max(blo) < ahi.min(bhi), "{name}: walls {alo}..{ahi} and {blo}..{bhi}");
                }
                CaseKind::TouchFace => {
                    assert_eq!(ba.max.y, bb.min.y, "{name}");
                    assert!(contacts(a, b) > 0, "{name}: the caps overlap");
                }
                CaseKind::VertexOnFace => {
                    assert_eq!(ba.max.y, bb.min.y, "{name}");
                    assert!(contacts(a, b) > 0, "{name}: the apex touches the cap");
                }
                CaseKind::SharedCap => assert_eq!(ba.min.y, bb.min.y, "{name}"),
                CaseKind::EdgeCrossing => {
                    let seam = |m: &Mesh| m.positions.iter().filter(|p| p.z == 0.0).count();
                    assert!(seam(a) >= 2 && seam(b) >= 2, "{name}");
                }
                CaseKind::Coaxial | CaseKind::HalfStep => {
                    let segs = |o: &Operand| match o {
                        Operand::Revolved(b) => b.segments,
                        _ => 0,
                    };
                    assert_eq!(segs(&spec.a), segs(&spec.b), "{name}");
                }
                _ => {}
            }
        }
    }
}
