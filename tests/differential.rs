//! Differential tests: lathe's booleans against manifold3d on the very same f64 meshes.
//!
//! The corpus is `lathe::cases`: 300 seeded cases (half of them degenerate placements), bunny cases
//! and fixed box cases. One Python process runs manifold3d on the whole corpus (see
//! `tests/oracle/manifold_oracle.py`); the report is shared by the tests of this file.
//!
//! What is compared, per case and operation:
//! - lathe's own guarantees on every output: closed, oriented, edge-manifold, no degenerate
//!   triangles, no self-intersection (exact check), tags ⊆ input tags; and on every eighth case,
//!   bitwise the same output on a one-thread pool;
//! - identities: vol(A∪B) + vol(A∩B) = vol(A) + vol(B) and vol(A−B) = vol(A) − vol(A∩B);
//! - volume against manifold3d within 1e-9 relative, wherever manifold3d reports no error and, where
//!   the case's construction gives the exact answer, manifold3d's volume is that answer's: lathe is
//!   held to the exact answer there, and manifold3d's volume off it is manifold3d's error
//!   ([`oracle_off_exact`]; two cases in 18,000 fuzzed so far, both A ∪ A of a ring);
//! - surface area and Euler characteristic (manifold3d's genus is 1 − χ/2 over the whole mesh)
//!   against manifold3d, except where the exact and the ε-valid answers legitimately differ. Those
//!   are the named rules of [`Rule`], one per case kind, each with an exact expectation derived
//!   from how the case was built, and three waivers proven on the meshes themselves: manifold3d's
//!   answer holds a zero-volume sheet ([`oracle_not_embedded`]), lathe's exact answer touches
//!   itself and manifold3d's perturbation bridged the contact ([`contact_perturbed`]), or the
//!   reverse: manifold3d's answer touches itself where lathe's exact one passes within rounding of
//!   itself without touching ([`contact_bridged`]).
//!
//! Reproduce one case with `LATHE_CASE=<name substring> cargo test --release --test differential`;
//! run another corpus (fuzzing) with `LATHE_SEED=<u64 or 0x…>` and `LATHE_COUNT=<n>`.
//! Failures print the case name, seed and spec, and write the operands (and lathe's result) as OBJ
//! to `target/differential-failures/`. The tests fail, they do not skip, when python3, manifold3d
//! or the bunny is missing: run `bash tests/run.sh`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

use lathe::cases::oracle::{self, BatchReport, OpReport};
use lathe::cases::{self, Case, CaseKind, CaseSpec, TAG_A, TAG_B};
use lathe::mesh::self_intersections;
use lathe::{boolean, Mesh, Op, Validity};
use rayon::prelude::*;

/// Relative tolerance of volume and area comparisons.
const REL: f64 = 1e-9;

/// Floor of comparisons, relative to the operands' total (so that empty results compare).
const FLOOR: f64 = 1e-12;

const OPS: [Op; 3] = [Op::Union, Op::Intersection, Op::Difference];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The built corpus and manifold3d's report on it.
struct Corpus {
    specs: Vec<CaseSpec>,
    cases: Vec<Case>,
    report: BatchReport,
    oracle_seconds: f64,
}

fn corpus() -> &'static Corpus {
    static CORPUS: OnceLock<Corpus> = OnceLock::new();
    CORPUS.get_or_init(|| {
        if let Err(e) = oracle::check_available() {
            panic!("{e}");
        }
        let bunny = cases::bunny::load(&repo().join("tests/node_modules")).unwrap_or_else(|e| panic!("{e}"));
        // LATHE_SEED / LATHE_COUNT run another corpus (fuzzing); the default is the standard one.
        let env_num = |k: &str| std::env::var(k).ok().and_then(|v| parse_num(&v));
        let seed = env_num("LATHE_SEED").unwrap_or(cases::DEFAULT_SEED);
        let count = env_num("LATHE_COUNT").map_or(cases::DEFAULT_COUNT, |n| n as usize);
        let mut specs: Vec<CaseSpec> = (0..count).map(|i| cases::case_spec(seed, i)).collect();
        specs.extend(cases::bunny_specs(seed, 12));
        specs.extend(cases::box_specs(true));
        if let Ok(filter) = std::env::var("LATHE_CASE") {
            specs.retain(|s| s.name.contains(&filter));
            assert!(!specs.is_empty(), "LATHE_CASE={filter} matches no case");
        }
        let cases: Vec<Case> = specs
            .iter()
            .map(|s| s.build(Some(&bunny)).unwrap_or_else(|e| panic!("{e}\nspec: {}", s.to_json())))
            .collect();
        let pairs: Vec<(&str, &Mesh, &Mesh)> = cases.iter().map(|c| (c.name.as_str(), &c.a, &c.b)).collect();
        let t = Instant::now();
        let report = oracle::run_batch(&pairs, 1, false).unwrap_or_else(|e| panic!("{e}"));
        Corpus { specs, cases, report, oracle_seconds: t.elapsed().as_secs_f64() }
    })
}

/// A decimal or 0x-prefixed hexadecimal number.
fn parse_num(s: &str) -> Option<u64> {
    match s.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16).ok(),
        None => s.parse().ok(),
    }
}

/// Writes a mesh as OBJ (for reproducing a failure in any viewer or in manifold3d).
fn write_obj(path: &std::path::Path, m: &Mesh) {
    let mut s = String::new();
    for p in &m.positions {
        // `{:?}` prints the shortest representation that parses back to the same f64.
        let _ = writeln!(s, "v {:?} {:?} {:?}", p.x, p.y, p.z);
    }
    for t in &m.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let _ = std::fs::write(path, s);
}

/// Reports the failures of one case: prints them and dumps the meshes.
fn dump_failure(spec: &CaseSpec, case: &Case, result: Option<(Op, &Mesh)>) {
    let dir = repo().join("target/differential-failures");
    let _ = std::fs::create_dir_all(&dir);
    write_obj(&dir.join(format!("{}-a.obj", case.name)), &case.a);
    write_obj(&dir.join(format!("{}-b.obj", case.name)), &case.b);
    if let Some((op, m)) = result {
        write_obj(&dir.join(format!("{}-lathe-{op:?}.obj", case.name)), m);
    }
    let _ = std::fs::write(dir.join(format!("{}.json", case.name)), spec.to_json());
}

fn close(x: f64, y: f64, scale: f64) -> bool {
    (x - y).abs() <= REL * x.abs().max(y.abs()) + FLOOR * scale
}

/// The exact-answer rules, by case kind. Where no rule applies, manifold3d is the oracle for
/// volume, area and Euler characteristic alike.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rule {
    /// manifold3d decides everything (general position, and coplanar overlaps where the exact and
    /// the perturbed answers agree: coaxial, shared caps, crossing edges, half steps, shifts).
    Oracle,
    /// `touch-edge`, `touch-vertex`, `vertex-on-face`: the exact union is both solids meeting at
    /// an edge or a point (lathe splits the contact vertices: χ and area add up), the intersection
    /// is empty and the difference is A. manifold3d's perturbation may join or separate the
    /// contact, so only its volume is compared.
    PointOrEdgeContact,
    /// `touch-face`: the union glues two genus-0 solids along one convex patch (χ = χA + χB − 2,
    /// area below the sum); the intersection is empty and the difference is A. manifold3d's area
    /// is compared for the union only where its answer is glued the same way, and never for the
    /// intersection (it keeps the patch as a zero-volume double sheet).
    FaceContact,
    /// `identical`: union and intersection are A, the difference is empty.
    Identical,
    /// `nested`: union is the outer solid, intersection the inner one; outer − inner is a shell
    /// (volumes subtract, areas and χ add), inner − outer is empty.
    Nested,
    /// `disjoint`: the union is both, the intersection empty, the difference A.
    Disjoint,
}

impl Rule {
    fn of(kind: CaseKind) -> Rule {
        match kind {
            CaseKind::TouchEdge | CaseKind::TouchVertex | CaseKind::VertexOnFace => Rule::PointOrEdgeContact,
            CaseKind::TouchFace => Rule::FaceContact,
            CaseKind::Identical => Rule::Identical,
            CaseKind::Nested => Rule::Nested,
            CaseKind::Disjoint => Rule::Disjoint,
            _ => Rule::Oracle,
        }
    }
}

/// An exact expectation: volume, area (None: not known from the construction) and χ.
#[derive(Clone, Copy, Debug)]
struct Expect {
    volume: f64,
    area: Option<f64>,
    euler: i64,
}

const EMPTY: Expect = Expect { volume: 0.0, area: Some(0.0), euler: 0 };

fn same(v: &Validity) -> Expect {
    Expect { volume: v.volume, area: Some(v.area), euler: v.euler }
}

fn both(a: &Validity, b: &Validity) -> Expect {
    Expect { volume: a.volume + b.volume, area: Some(a.area + b.area), euler: a.euler + b.euler }
}

/// What the rule says the exact answer is (None: ask manifold3d).
fn expectation(rule: Rule, op: Op, a: &Validity, b: &Validity) -> Option<Expect> {
    let a_outer = a.volume >= b.volume;
    Some(match (rule, op) {
        (Rule::Oracle, _) => return None,
        (Rule::PointOrEdgeContact | Rule::Disjoint, Op::Union) => both(a, b),
        (Rule::FaceContact, Op::Union) => {
            Expect { volume: a.volume + b.volume, area: None, euler: a.euler + b.euler - 2 }
        }
        (Rule::PointOrEdgeContact | Rule::Disjoint | Rule::FaceContact, Op::Intersection) => EMPTY,
        (Rule::PointOrEdgeContact | Rule::Disjoint | Rule::FaceContact, Op::Difference) => same(a),
        (Rule::Identical, Op::Union | Op::Intersection) => same(a),
        (Rule::Identical, Op::Difference) => EMPTY,
        (Rule::Nested, Op::Union) => same(if a_outer { a } else { b }),
        (Rule::Nested, Op::Intersection) => same(if a_outer { b } else { a }),
        (Rule::Nested, Op::Difference) if a_outer => {
            Expect { volume: a.volume - b.volume, area: Some(a.area + b.area), euler: a.euler + b.euler }
        }
        (Rule::Nested, Op::Difference) => EMPTY,
    })
}

/// Rule `oracle-off-exact`: where the case's construction gives the exact answer ([`expectation`]),
/// lathe is held to it, and a manifold3d volume off it is manifold3d's error, not a disagreement to
/// settle on the meshes (seed 2 case 509: A ∪ A of a 25-segment ring, manifold3d's volume 3.2e-4
/// above vol(A), with A's 300 triangles; see `manifold3d_is_off_the_exact_union_of_a_ring_with_itself`).
fn oracle_off_exact(exact: Option<Expect>, m: &OpReport, vscale: f64) -> bool {
    exact.is_some_and(|e| !close(m.volume, e.volume, vscale))
}

/// Checks one lathe output against its guarantees, the rule's expectation and manifold3d. Returns its
/// validity report, and whether manifold3d's answer was off the exact one ([`oracle_off_exact`]: then
/// it is not compared with).
#[allow(clippy::too_many_arguments)]
fn check_op(
    case: &Case,
    op: Op,
    out: &Mesh,
    va: &Validity,
    vb: &Validity,
    m: &OpReport,
    errors: &mut Vec<String>,
    mismatches: &mut Vec<String>,
) -> (Validity, bool) {
    let v = out.validity();
    let mut fail = |what: String| errors.push(format!("{op:?}: {what}"));
    let mut mismatch = |what: String| mismatches.push(format!("{op:?}: {what}"));
    if !(v.closed() && v.manifold() && v.oriented() && v.degenerate_triangles == 0) {
        fail(format!(
            "not a clean solid: {} boundary edges, {} non-manifold edges, {} pinched vertices, {} misoriented \
             edges, {} degenerate triangles",
            v.boundary_edges, v.nonmanifold_edges, v.nonmanifold_vertices, v.misoriented_edges, v.degenerate_triangles
        ));
    }
    if let Some(s) = self_intersections(out, Some(1)).first() {
        fail(format!("triangles {} and {} intersect", s.a, s.b));
    }
    if let Some(t) = out.tags.iter().find(|t| **t != TAG_A && **t != TAG_B) {
        fail(format!("tag {t:?} is in neither input"));
    }
    let vscale = va.volume.abs() + vb.volume.abs();
    let ascale = va.area + vb.area;
    let rule = Rule::of(case.kind);
    let exact = expectation(rule, op, va, vb);
    if let Some(e) = exact {
        if !close(v.volume, e.volume, vscale) {
            fail(format!("rule {rule:?}: volume {} expected {}", v.volume, e.volume));
        }
        if let Some(area) = e.area {
            if !close(v.area, area, ascale) {
                fail(format!("rule {rule:?}: area {} expected {area}", v.area));
            }
        }
        if v.euler != e.euler {
            fail(format!("rule {rule:?}: euler {} expected {}", v.euler, e.euler));
        }
        if rule == Rule::FaceContact && op == Op::Union && v.area >= ascale {
            fail(format!("rule {rule:?}: union area {} not below the operands' {ascale}", v.area));
        }
    }
    if m.status != "NoError" {
        // manifold3d gave no answer to compare with; the checks above still hold.
        return (v, false);
    }
    if oracle_off_exact(exact, m, vscale) {
        return (v, true);
    }
    if !close(v.volume, m.volume, vscale) {
        fail(format!("volume {} manifold3d {}", v.volume, m.volume));
    }
    let compare_topology = match rule {
        Rule::Oracle | Rule::Identical | Rule::Nested | Rule::Disjoint => true,
        Rule::PointOrEdgeContact => false,
        // The union: glued the same way iff manifold3d's χ is the glued one. The intersection:
        // manifold3d returns the contact patch as a zero-volume double sheet (area twice the
        // patch, measured on this corpus), the exact regularized answer is empty.
        Rule::FaceContact => match op {
            Op::Union => m.euler() == va.euler + vb.euler - 2,
            Op::Intersection => false,
            Op::Difference => true,
        },
    };
    if compare_topology {
        if !close(v.area, m.area, ascale) {
            mismatch(format!("area {} manifold3d {}", v.area, m.area));
        }
        if v.euler != m.euler() {
            mismatch(format!("euler {} manifold3d {} (genus {})", v.euler, m.euler(), m.genus));
        }
    }
    (v, false)
}

#[test]
fn oracle_and_bunny_are_installed() {
    oracle::check_available().unwrap_or_else(|e| panic!("{e}"));
    let bunny = cases::bunny::load(&repo().join("tests/node_modules")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(bunny.triangle_count(), 3674);
}

/// The exchange and the generator: manifold3d must see every input exactly as lathe does.
#[test]
fn inputs_match_manifold3d() {
    let c = corpus();
    let mut failures = Vec::new();
    for (i, case) in c.cases.iter().enumerate() {
        let mut errors = Vec::new();
        for (label, mesh) in [("a", &case.a), ("b", &case.b)] {
            let v = mesh.validity();
            let Some(m) = c.report.input(i, label) else {
                errors.push(format!("{label}: no manifold3d report"));
                continue;
            };
            if !v.is_solid() {
                errors.push(format!("{label}: lathe says not a solid: {v:?}"));
            }
            if let Some(s) = self_intersections(mesh, Some(1)).first() {
                errors.push(format!("{label}: triangles {} and {} intersect", s.a, s.b));
            }
            if m.status != "NoError" {
                errors.push(format!("{label}: manifold3d rejects it: {}", m.status));
                continue;
            }
            if !close(v.volume, m.volume, v.volume.abs()) {
                errors.push(format!("{label}: volume {} manifold3d {}", v.volume, m.volume));
            }
            if !close(v.area, m.area, v.area) {
                errors.push(format!("{label}: area {} manifold3d {}", v.area, m.area));
            }
            if v.euler != m.euler() {
                errors.push(format!("{label}: euler {} manifold3d {}", v.euler, m.euler()));
            }
        }
        if !errors.is_empty() {
            dump_failure(&c.specs[i], case, None);
            failures.push(format!(
                "{} (seed {:#x}): {}\n  spec: {}",
                case.name,
                case.seed,
                errors.join("; "),
                c.specs[i].to_json()
            ));
        }
    }
    assert!(failures.is_empty(), "{} of {} cases:\n{}", failures.len(), c.cases.len(), failures.join("\n"));
    eprintln!("{} cases' inputs match manifold3d (oracle batch {:.1} s)", c.cases.len(), c.oracle_seconds);
}

/// What one case's three operations gave.
struct Outcome {
    /// Failed guarantees, rules, volumes, identities.
    errors: Vec<String>,
    /// Area or χ differing from manifold3d's, per op: decided by [`oracle_not_embedded`].
    mismatches: Vec<(Op, Vec<String>)>,
    /// lathe's results (for the rule and for failure dumps).
    results: Vec<(Op, Mesh)>,
    /// The ops where manifold3d's volume was off the construction's exact answer ([`oracle_off_exact`]).
    off_exact: Vec<Op>,
}

/// Runs and checks the three operations of one case.
fn run_case(c: &Corpus, i: usize) -> Outcome {
    let case = &c.cases[i];
    let (va, vb) = (case.a.validity(), case.b.validity());
    let mut out = Outcome { errors: Vec::new(), mismatches: Vec::new(), results: Vec::new(), off_exact: Vec::new() };
    let mut vols = [0.0; 3];
    for (k, op) in OPS.into_iter().enumerate() {
        let Some(m) = c.report.op(i, op) else {
            out.errors.push(format!("{op:?}: no manifold3d report"));
            continue;
        };
        match boolean(&case.a, &case.b, op) {
            Ok(mesh) => {
                let mut mismatches = Vec::new();
                let (v, off_exact) = check_op(case, op, &mesh, &va, &vb, m, &mut out.errors, &mut mismatches);
                vols[k] = v.volume;
                if off_exact {
                    out.off_exact.push(op);
                }
                if !mismatches.is_empty() {
                    out.mismatches.push((op, mismatches));
                }
                if i.is_multiple_of(DETERMINISM_EVERY) {
                    if let Some(e) = nondeterminism(case, op, &mesh) {
                        out.errors.push(format!("{op:?}: {e}"));
                    }
                }
                out.results.push((op, mesh));
            }
            Err(e) => out.errors.push(format!("{op:?}: lathe failed: {e}")),
        }
    }
    let scale = va.volume.abs() + vb.volume.abs();
    let [u, n, d] = vols;
    if out.results.len() == 3 {
        if !close(u + n, va.volume + vb.volume, scale) {
            out.errors.push(format!("vol(A∪B)+vol(A∩B) = {} but vol(A)+vol(B) = {}", u + n, va.volume + vb.volume));
        }
        if !close(d, va.volume - n, scale) {
            out.errors.push(format!("vol(A−B) = {d} but vol(A)−vol(A∩B) = {}", va.volume - n));
        }
    }
    out
}

/// Every this many cases, each operation is also run on a one-thread pool and compared bit for bit.
const DETERMINISM_EVERY: usize = 8;

/// The kernel promises bitwise-identical output for any thread count: rerun `op` on one thread.
fn nondeterminism(case: &Case, op: Op, mesh: &Mesh) -> Option<String> {
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(p) => p,
        Err(e) => return Some(format!("cannot build a one-thread pool: {e}")),
    };
    let again = match pool.install(|| boolean(&case.a, &case.b, op)) {
        Ok(m) => m,
        Err(e) => return Some(format!("fails on one thread only: {e}")),
    };
    let bits = |m: &Mesh| m.positions.iter().flat_map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
    let same = bits(&again) == bits(mesh) && again.triangles == mesh.triangles && again.tags == mesh.tags;
    (!same).then(|| "output on one thread differs from the output on the default pool".to_string())
}

/// Rule `oracle-not-embedded`: manifold3d's answer may keep zero-volume sheets or fins where
/// coplanar faces meet (coaxial walls, shared caps), which adds to its area and changes its χ.
/// Where lathe's area or χ differs from manifold3d's, the difference is accepted only when
/// manifold3d's own result mesh demonstrably holds such a sheet — the exact self-intersection check
/// finds a contact in it, or two of its triangles on one edge fold onto each other (see
/// [`has_fin`]) — and lathe's area is below manifold3d's: the sheets can only add area. Volumes
/// are compared strictly in every case.
fn oracle_not_embedded(lathe: &Mesh, manifold: &Mesh) -> bool {
    lathe.area() < manifold.area() && (has_fin(manifold) || !self_intersections(manifold, Some(1)).is_empty())
}

/// Rule `contact-perturbed`: where the exact result touches itself along a ring or at a point (seed 7
/// case 1225, coaxial: a ring of vertices of A lies exactly on the wall of B, so A − B is two solid
/// tori meeting along that ring), lathe splits the contact and manifold3d's symbolic perturbation
/// opens bridges through it, each of which lowers χ by 2 and changes no volume or area beyond
/// rounding. The difference in χ is accepted only when lathe's result demonstrably has such a contact
/// and the numbers fit: lathe's mesh has distinct vertices at one position (the kernel names every
/// point once, so only its split of a contact makes two), the areas agree, and manifold3d's χ is
/// below lathe's by an even number, at most twice the number of split contact points. Volumes are
/// compared strictly in every case.
fn contact_perturbed(lathe: &Mesh, manifold: &Mesh) -> bool {
    let split = split_contact_points(lathe);
    let (ours, theirs) = (lathe.validity(), manifold.validity());
    let drop = ours.euler - theirs.euler;
    split > 0 && close(ours.area, theirs.area, ours.area) && drop > 0 && drop % 2 == 0 && drop as usize <= 2 * split
}

/// The number of positions held by more than one vertex of `m` (bitwise equal coordinates).
fn split_contact_points(m: &Mesh) -> usize {
    contact_positions(m).len()
}

/// The positions held by more than one vertex of `m` (bitwise equal coordinates), in order.
fn contact_positions(m: &Mesh) -> Vec<glam::DVec3> {
    let key = |p: &glam::DVec3| p.to_array().map(|x| (x + 0.0).to_bits());
    let mut keys: Vec<[u64; 3]> = m.positions.iter().map(key).collect();
    keys.sort_unstable();
    keys.chunk_by(|x, y| x == y)
        .filter(|g| g.len() > 1)
        .map(|g| glam::DVec3::from_array(g[0].map(f64::from_bits)))
        .collect()
}

/// Rule `contact-bridged`, the reverse of [`contact_perturbed`]: where the operands place a vertex
/// within rounding of the other's surface, manifold3d's ε-valid answer may touch itself at a point
/// (and split it there) while the exact answer for the f64 inputs does not touch: a bridge of
/// rounding width stays, each lowering χ by 2 and changing no volume or area beyond rounding.
/// Seed 3 case 1485 (a triangular tube minus a half-step body of revolution, difference): two of
/// B's ring vertices lie exactly in A's bottom cap plane and, by the exact orient3d, 6e-17 inside
/// A's outer wall, where B's wall leaves A through that wall; below the height (4e-16) where B's
/// wall crosses A's, A's material passes around B's vertex. The difference in χ is accepted only
/// when manifold3d's mesh has distinct vertices at one position (its split contact), lathe's mesh
/// has at each such position two distinct vertices within rounding (2⁻⁴⁰ of the coordinates'
/// reach: the bridge's two sides), the areas agree, and lathe's χ is below manifold3d's by an even
/// number, at most twice the number of those positions. Volumes are compared strictly in every case.
fn contact_bridged(lathe: &Mesh, manifold: &Mesh) -> bool {
    let reach = lathe.positions.iter().fold(0.0f64, |r, p| r.max(p.abs().max_element()));
    let within = reach * 2f64.powi(-40);
    let bridged = contact_positions(manifold)
        .into_iter()
        .filter(|c| lathe.positions.iter().filter(|p| p.distance(*c) <= within).count() >= 2)
        .count();
    let distinct = split_contact_points(lathe) == 0;
    let (ours, theirs) = (lathe.validity(), manifold.validity());
    let drop = theirs.euler - ours.euler;
    distinct
        && bridged > 0
        && close(ours.area, theirs.area, ours.area)
        && drop > 0
        && drop % 2 == 0
        && drop as usize <= 2 * bridged
}

/// Rule `contact-bar`, the line form of [`contact_bridged`]: where an edge of one operand lies, in
/// exact terms, on a face of the other, and rounding puts that face an ulp inside the edge, the exact
/// answer for the f64 inputs keeps a bar of the operand an ulp wide along the edge, which manifold3d
/// drops. Seed 24 case 211 (an edge crossing, difference): the inradius of B's 3-segment prism is
/// 0.171875 + 0.46875, exactly the reach of A's 32-gon edge from B's axis, and the rounded
/// cos(2π/3) puts B's face an ulp inside it; the bar, 0.375 long, joins two parts of A − B that
/// manifold3d keeps apart. Each bar joining two components lowers χ by 2 and adds an area of
/// rounding width. Accepted only when lathe's mesh, without its triangles of rounding width (area
/// at most 2⁻⁴⁰ of the squared reach of its coordinates), falls into exactly manifold3d's number of
/// components, more than lathe's; lathe's χ is below manifold3d's by twice the difference; and the
/// areas agree. Volumes are compared strictly in every case.
fn contact_bar(lathe: &Mesh, manifold: &Mesh) -> bool {
    let reach = lathe.positions.iter().fold(0.0f64, |r, p| r.max(p.abs().max_element()));
    let thin = reach * reach * 2f64.powi(-40);
    let area = |t: usize| {
        let [a, b, c] = lathe.corners(t);
        (b - a).cross(c - a).length() / 2.0
    };
    let kept: Vec<[u32; 3]> =
        (0..lathe.triangles.len()).filter(|&t| area(t) > thin).map(|t| lathe.triangles[t]).collect();
    let tags = vec![Default::default(); kept.len()];
    let parts = Mesh { positions: lathe.positions.clone(), triangles: kept, tags, ..Mesh::new() }.validity().components;
    let (ours, theirs) = (lathe.validity(), manifold.validity());
    let joined = theirs.components as i64 - ours.components as i64;
    joined > 0
        && parts == theirs.components
        && theirs.euler - ours.euler == 2 * joined
        && close(ours.area, theirs.area, ours.area)
}

/// True when two triangles on one edge of `m` face opposite ways to within 1e-9 (a dihedral angle
/// below about 4.5e-5 rad): a zero-volume fin, folded too flat for the exact check to see a contact
/// once its vertices were rounded. A measurement of manifold3d's output, never of lathe's.
fn has_fin(m: &Mesh) -> bool {
    let normal = |t: usize| {
        let [a, b, c] = m.corners(t);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut edges: std::collections::HashMap<(u32, u32), usize> = std::collections::HashMap::new();
    for (t, tri) in m.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if let Some(&u) = edges.get(&(b, a)) {
                if normal(t).dot(normal(u)) < -1.0 + 1e-9 {
                    return true;
                }
            }
            edges.insert((a, b), t);
        }
    }
    false
}

/// lathe against manifold3d, its own guarantees and the volume identities, on every case and op.
#[test]
fn booleans_match_manifold3d() {
    let c = corpus();
    let t = Instant::now();
    let mut outcomes: Vec<Outcome> = (0..c.cases.len()).into_par_iter().map(|i| run_case(c, i)).collect();
    let lathe_seconds = t.elapsed().as_secs_f64();
    // manifold3d's own meshes, fetched in one batch for the cases whose area or χ differ.
    let disputed: Vec<usize> = (0..outcomes.len()).filter(|&i| !outcomes[i].mismatches.is_empty()).collect();
    let pairs: Vec<(&str, &Mesh, &Mesh)> =
        disputed.iter().map(|&i| (c.cases[i].name.as_str(), &c.cases[i].a, &c.cases[i].b)).collect();
    let theirs =
        if pairs.is_empty() { Vec::new() } else { oracle::result_meshes(&pairs).unwrap_or_else(|e| panic!("{e}")) };
    let mut waived: Vec<String> = (outcomes.iter().enumerate())
        .flat_map(|(i, o)| o.off_exact.iter().map(move |op| format!("{} {op:?} (off exact)", c.cases[i].name)))
        .collect();
    for (&i, meshes) in disputed.iter().zip(&theirs) {
        let o = &mut outcomes[i];
        for (op, what) in std::mem::take(&mut o.mismatches) {
            let k = OPS.iter().position(|&x| x == op).unwrap_or(0);
            let ours = o.results.iter().find(|(x, _)| *x == op).map(|(_, m)| m);
            if ours.is_some_and(|m| oracle_not_embedded(m, &meshes[k])) {
                waived.push(format!("{} {op:?}", c.cases[i].name));
            } else if ours.is_some_and(|m| contact_perturbed(m, &meshes[k])) {
                waived.push(format!("{} {op:?} (contact)", c.cases[i].name));
            } else if ours.is_some_and(|m| contact_bridged(m, &meshes[k])) {
                waived.push(format!("{} {op:?} (bridge)", c.cases[i].name));
            } else if ours.is_some_and(|m| contact_bar(m, &meshes[k])) {
                waived.push(format!("{} {op:?} (bar)", c.cases[i].name));
            } else {
                o.errors.extend(what.into_iter().map(|w| format!("{w} (manifold3d's answer has no sheet)")));
            }
        }
    }
    let mut failures = Vec::new();
    for (i, o) in outcomes.iter().enumerate().filter(|(_, o)| !o.errors.is_empty()) {
        let case = &c.cases[i];
        let bad = o.results.iter().find(|(op, _)| o.errors.iter().any(|e| e.starts_with(&format!("{op:?}:"))));
        dump_failure(&c.specs[i], case, bad.map(|(op, m)| (*op, m)));
        failures.push(format!(
            "{} (seed {:#x}): {}\n  spec: {}",
            case.name,
            case.seed,
            o.errors.join("; "),
            c.specs[i].to_json()
        ));
    }
    assert!(failures.is_empty(), "{} of {} cases:\n{}", failures.len(), c.cases.len(), failures.join("\n"));
    eprintln!(
        "{} cases x 3 ops match manifold3d (lathe {lathe_seconds:.1} s, oracle {:.1} s); rules oracle-off-exact \
         (volume, area and χ), oracle-not-embedded, contact-perturbed, contact-bridged and contact-bar (area and χ) waived \
         {} ops: {}",
        c.cases.len(),
        c.oracle_seconds,
        waived.len(),
        waived.join(", ")
    );
}

/// Rule `contact-perturbed` excuses nothing without a contact lathe split, nor a χ that did not drop
/// by an even number: two unit cubes touching along an edge (lathe's union splits the edge's two
/// ends) against itself, against the same union with the split welded (χ one lower), and a plain
/// cube against anything.
#[test]
fn contact_rule_needs_a_split_contact() {
    use glam::DVec3;
    let a = cases::cuboid(DVec3::ZERO, DVec3::ONE, TAG_A);
    let b = cases::cuboid(DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 2.0, 1.0), TAG_B);
    let u = boolean(&a, &b, Op::Union).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(split_contact_points(&u), 2);
    assert!(!contact_perturbed(&u, &u));
    let mut welded = u.clone();
    let first: std::collections::HashMap<[u64; 3], u32> =
        u.positions.iter().enumerate().rev().map(|(i, p)| (p.to_array().map(f64::to_bits), i as u32)).collect();
    for t in welded.triangles.iter_mut() {
        *t = t.map(|v| first[&u.positions[v as usize].to_array().map(f64::to_bits)]);
    }
    let welded = welded.without_unused_vertices();
    assert_eq!(welded.validity().euler, u.validity().euler - 1);
    assert!(!contact_perturbed(&u, &welded));
    assert_eq!(split_contact_points(&a), 0);
    assert!(!contact_perturbed(&a, &u));
}

/// Rule `contact-bridged` excuses nothing without a contact manifold3d split and lathe bridged within
/// rounding: two unit cubes touching along an edge (the union split at the edge's two ends, standing
/// for manifold3d's answer) against the same cubes overlapping by 2⁻⁵⁰ there (a bridge, χ 2 lower),
/// by 2⁻²⁰ (no longer within rounding), and either against itself.
#[test]
fn bridge_rule_needs_a_split_contact_and_a_bridge_within_rounding() {
    use glam::DVec3;
    let a = cases::cuboid(DVec3::ZERO, DVec3::ONE, TAG_A);
    let union_at = |d: f64| {
        let b = cases::cuboid(DVec3::new(1.0 - d, 1.0 - d, 0.0), DVec3::new(2.0, 2.0, 1.0), TAG_B);
        boolean(&a, &b, Op::Union).unwrap_or_else(|e| panic!("{e}"))
    };
    let (touching, bridged, wide) = (union_at(0.0), union_at(2f64.powi(-50)), union_at(2f64.powi(-20)));
    assert_eq!(touching.validity().euler - bridged.validity().euler, 2);
    assert!(contact_bridged(&bridged, &touching));
    assert!(!contact_bridged(&wide, &touching));
    assert!(!contact_bridged(&bridged, &bridged));
    assert!(!contact_bridged(&touching, &touching));
}

/// Rule `contact-bar` excuses nothing without a bar of rounding width that joins what manifold3d
/// keeps apart: two unit cubes 1 apart (standing for manifold3d's answer, two components) against the
/// same cubes joined by a bar 2⁻⁵⁰ wide (χ 2 lower), by one 2⁻²⁰ wide (no longer of rounding width),
/// and either against itself.
#[test]
fn bar_rule_needs_a_bar_of_rounding_width_joining_components() {
    use glam::DVec3;
    let union = |a: &Mesh, b: &Mesh| boolean(a, b, Op::Union).unwrap_or_else(|e| panic!("{e}"));
    let apart = union(
        &cases::cuboid(DVec3::ZERO, DVec3::ONE, TAG_A),
        &cases::cuboid(DVec3::new(2.0, 0.0, 0.0), DVec3::new(3.0, 1.0, 1.0), TAG_A),
    );
    let joined_by = |d: f64| union(&apart, &cases::cuboid(DVec3::new(0.5, 0.0, 0.0), DVec3::new(2.5, d, d), TAG_B));
    let (bar, wide) = (joined_by(2f64.powi(-50)), joined_by(2f64.powi(-20)));
    assert_eq!((apart.validity().components, bar.validity().components), (2, 1));
    assert_eq!(apart.validity().euler - bar.validity().euler, 2);
    assert!(contact_bar(&bar, &apart));
    assert!(!contact_bar(&wide, &apart));
    assert!(!contact_bar(&bar, &bar));
    assert!(!contact_bar(&apart, &apart));
}

/// The premise of rule `oracle-off-exact`, on the case that needed it: manifold3d's union of a ring
/// (a closed profile revolved with 25 segments, seed 2 case 509) with an identical copy is not the
/// ring, by 3.2e-4 of its volume, while lathe's is the ring exactly. The rule waives that case, and
/// no case where manifold3d gives the exact answer (A ∩ A here).
#[test]
fn manifold3d_is_off_the_exact_union_of_a_ring_with_itself() {
    oracle::check_available().unwrap_or_else(|e| panic!("{e}"));
    let spec = cases::case_spec(2, 509);
    let case = spec.build(None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(case.kind, cases::CaseKind::Identical);
    let pairs = [(case.name.as_str(), &case.a, &case.b)];
    let report = oracle::run_batch(&pairs, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let (va, vb) = (case.a.validity(), case.b.validity());
    for (op, off) in [(Op::Union, true), (Op::Intersection, false), (Op::Difference, false)] {
        let m = report.op(0, op).expect("manifold3d report");
        assert_eq!(m.status, "NoError");
        let out = boolean(&case.a, &case.b, op).unwrap_or_else(|e| panic!("{e}"));
        let (mut errors, mut mismatches) = (Vec::new(), Vec::new());
        let (_, off_exact) = check_op(&case, op, &out, &va, &vb, m, &mut errors, &mut mismatches);
        assert!(errors.is_empty() && mismatches.is_empty(), "{op:?}: {errors:?} {mismatches:?}");
        assert_eq!(off_exact, off, "{op:?}: manifold3d volume {} vs vol(A) {}", m.volume, va.volume);
    }
    let union = report.op(0, Op::Union).expect("manifold3d report");
    assert!((union.volume - va.volume).abs() > 1e-4 * va.volume, "manifold3d {} vs {}", union.volume, va.volume);
}

/// The rules' expectations are themselves consistent with the volume identities.
#[test]
fn rules_respect_the_volume_identities() {
    let a = cases::cuboid(glam::DVec3::ZERO, glam::DVec3::ONE, TAG_A).validity();
    let b = cases::cuboid(glam::DVec3::splat(0.25), glam::DVec3::splat(0.5), TAG_B).validity();
    for rule in [Rule::PointOrEdgeContact, Rule::FaceContact, Rule::Identical, Rule::Nested, Rule::Disjoint] {
        let (a, b) = if rule == Rule::Identical { (&a, &a) } else { (&a, &b) };
        let e = |op| expectation(rule, op, a, b).expect("rule gives an expectation");
        let (u, n, d) = (e(Op::Union).volume, e(Op::Intersection).volume, e(Op::Difference).volume);
        assert!(close(u + n, a.volume + b.volume, 1.0), "{rule:?}");
        assert!(close(d, a.volume - n, 1.0), "{rule:?}");
    }
    assert!(expectation(Rule::Oracle, Op::Union, &a, &b).is_none());
}

/// The checks themselves, on answers lathe did not compute: manifold3d's own result meshes of the
/// box cases (where its answers are the exact ones) must pass every check and rule.
#[test]
fn checks_accept_manifold3d_answers_on_box_cases() {
    oracle::check_available().unwrap_or_else(|e| panic!("{e}"));
    let cases: Vec<Case> =
        cases::box_specs(false).iter().map(|s| s.build(None).expect("boxes need no revolve")).collect();
    let pairs: Vec<(&str, &Mesh, &Mesh)> = cases.iter().map(|c| (c.name.as_str(), &c.a, &c.b)).collect();
    let report = oracle::run_batch(&pairs, 1, true).unwrap_or_else(|e| panic!("{e}"));
    let results = oracle::result_meshes(&pairs).unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let (va, vb) = (case.a.validity(), case.b.validity());
        for (k, op) in OPS.into_iter().enumerate() {
            let out = results[i][k].clone().retagged(TAG_A, Default::default());
            let m = report.op(i, op).expect("manifold3d report");
            let (mut errors, mut mismatches) = (Vec::new(), Vec::new());
            check_op(case, op, &out, &va, &vb, m, &mut errors, &mut mismatches);
            errors.append(&mut mismatches);
            failures.extend(errors.into_iter().map(|e| format!("{}: {e}", case.name)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// And the checks do catch a wrong answer: manifold3d's union passed off as the intersection.
#[test]
fn checks_reject_a_wrong_answer() {
    oracle::check_available().unwrap_or_else(|e| panic!("{e}"));
    let spec = cases::box_specs(false).into_iter().find(|s| s.name == "box-overlap").expect("box-overlap case");
    let case = spec.build(None).expect("boxes need no revolve");
    let pairs = [(case.name.as_str(), &case.a, &case.b)];
    let report = oracle::run_batch(&pairs, 1, false).unwrap_or_else(|e| panic!("{e}"));
    let results = oracle::result_meshes(&pairs).unwrap_or_else(|e| panic!("{e}"));
    let (va, vb) = (case.a.validity(), case.b.validity());
    let wrong = results[0][0].clone().retagged(TAG_A, Default::default());
    let mut errors = Vec::new();
    check_op(
        &case,
        Op::Intersection,
        &wrong,
        &va,
        &vb,
        report.op(0, Op::Intersection).expect("report"),
        &mut errors,
        &mut Vec::new(),
    );
    assert!(errors.iter().any(|e| e.contains("volume")), "{errors:?}");
    // A mesh with a hole and a foreign tag is caught by the guarantees alone.
    let mut broken = results[0][1].clone().retagged(lathe::SourceTag(7), Default::default());
    broken.triangles.pop();
    broken.tags.pop();
    let mut errors = Vec::new();
    check_op(
        &case,
        Op::Intersection,
        &broken,
        &va,
        &vb,
        report.op(0, Op::Intersection).expect("report"),
        &mut errors,
        &mut Vec::new(),
    );
    assert!(errors.iter().any(|e| e.contains("boundary")), "{errors:?}");
    assert!(errors.iter().any(|e| e.contains("tag")), "{errors:?}");
}

/// Volume and area of the region `ccw` (a counter-clockwise polygon in the (r, h) half-plane)
/// revolved with `n` segments. Two bodies revolved with the same `n` around one axis are images of
/// their profile regions under one piecewise-linear map, so their booleans are the revolved 2D
/// booleans of the regions: an analytic oracle for coaxial cases, independent of manifold3d.
fn revolved_region(ccw: &[(f64, f64)], n: u32) -> (f64, f64) {
    let nf = f64::from(n);
    let k = nf / 2.0 * (std::f64::consts::TAU / nf).sin();
    let (s, c) = (std::f64::consts::PI / nf).sin_cos();
    let (mut v, mut a) = (0.0, 0.0);
    for i in 0..ccw.len() {
        let ((r1, h1), (r2, h2)) = (ccw[i], ccw[(i + 1) % ccw.len()]);
        // The N-gon frustum under the segment (signed by direction) and its N planar trapezoids.
        v += k * (h2 - h1) * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0;
        a += nf * (r1 + r2) * s * ((h2 - h1).powi(2) + ((r2 - r1) * c).powi(2)).sqrt();
    }
    (v, a)
}

fn assert_analytic(name: &str, m: &Mesh, expect: (f64, f64)) {
    let v = m.validity();
    assert!(v.is_solid(), "{name}: {v:?}");
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    assert!(rel(v.volume, expect.0) < 1e-12, "{name}: volume {} analytic {}", v.volume, expect.0);
    assert!(rel(v.area, expect.1) < 1e-12, "{name}: area {} analytic {}", v.area, expect.1);
}

/// The bench's cylinder minus cutter: the cutter's cone meets the wall r = 1 at h = 0.5 and 1.25
/// (dyadic), leaving two triangular rings: (0.8,0)(1,0)(1,0.5) and (1,1.25)(1,2)(0.4,2).
#[test]
fn coaxial_bench_difference_is_the_analytic_one() {
    for n in [3, 8, 64, 256] {
        let case = cases::bench_coaxial_spec(n).build(None).unwrap_or_else(|e| panic!("{e}"));
        let out = boolean(&case.a, &case.b, Op::Difference).unwrap_or_else(|e| panic!("{e}"));
        let (v1, a1) = revolved_region(&[(0.8, 0.0), (1.0, 0.0), (1.0, 0.5)], n);
        let (v2, a2) = revolved_region(&[(1.0, 1.25), (1.0, 2.0), (0.4, 2.0)], n);
        assert_analytic(&case.name, &out, (v1 + v2, a1 + a2));
        assert_eq!(out.validity().components, 2, "{}", case.name);
    }
}

/// The peers' failure: coaxial 64-segment cylinders (r 1, h 2) offset by 1 along the axis. A − B is
/// the unit-height cylinder, A ∩ B too, A ∪ B the height-3 one — at scale 1 and at scale 2^-20.
#[test]
fn offset_cylinders_are_analytic_at_any_scale() {
    for scale in [1.0, f64::powi(2.0, -20)] {
        let cyl = |lo: f64, hi: f64| cases::profiles::scaled(&cases::profiles::cylinder(1.0, lo, hi), scale);
        let body =
            |p| cases::BodySpec { profile: p, segments: 64, spin: cases::Spin::None, frame: cases::Frame::IDENTITY };
        let a = body(cyl(0.0, 2.0)).build(TAG_A).unwrap_or_else(|e| panic!("{e}"));
        let b = body(cyl(1.0, 3.0)).build(TAG_B).unwrap_or_else(|e| panic!("{e}"));
        let rect = |lo: f64, hi: f64| revolved_region(&[(0.0, lo), (scale, lo), (scale, hi), (0.0, hi)], 64);
        let run = |op| boolean(&a, &b, op).unwrap_or_else(|e| panic!("{e}"));
        assert_analytic("A-B", &run(Op::Difference), rect(0.0, scale));
        assert_analytic("A∩B", &run(Op::Intersection), rect(scale, 2.0 * scale));
        assert_analytic("A∪B", &run(Op::Union), rect(0.0, 3.0 * scale));
    }
}
