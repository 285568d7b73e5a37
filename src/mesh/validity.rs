//! The validity report: is a mesh a solid, and what shape is it in.
//!
//! Every boolean checks its result (and [`crate::boolean::boolean`] its operands) with this report, so
//! the usual case — a clean solid — has a linear-time path: half-edges bucketed by their origin vertex,
//! each directed edge looked up once among its end's few outgoing edges, and each vertex's fan walked
//! once. Only when that path meets a problem does the general pass (half-edges sorted by undirected
//! edge, fans by union–find over corners) count and locate every problem; both give the same report.
//! The boolean's check of its operands ([`check_solid`]) takes only the answers it refuses an operand
//! for, on the same two paths.

use rayon::prelude::*;

use super::Mesh;
use crate::geom::{collinear3d, Aabb};

/// What [`Mesh::validity`] found. Counts come with the first offender so that a message can point
/// a user at it ("12 boundary edges, first at vertex 301").
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Validity {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of vertices used by at least one triangle.
    pub vertices: usize,
    /// Number of vertices no triangle uses.
    pub unused_vertices: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges with exactly one incident triangle.
    pub boundary_edges: usize,
    /// A vertex of the first boundary edge, if any.
    pub first_boundary_vertex: Option<u32>,
    /// Edges with more than two incident triangles.
    pub nonmanifold_edges: usize,
    /// A vertex of the first non-manifold edge, if any.
    pub first_nonmanifold_vertex: Option<u32>,
    /// Two-triangle edges whose triangles run the edge in the same direction (orientation flips).
    pub misoriented_edges: usize,
    /// A vertex of the first misoriented edge, if any.
    pub first_misoriented_vertex: Option<u32>,
    /// Vertices whose incident triangles form more than one fan (pinched, "bow-tie" vertices).
    pub nonmanifold_vertices: usize,
    /// The first such vertex, if any.
    pub first_nonmanifold_vertex_pinch: Option<u32>,
    /// Triangles with a repeated index or three exactly collinear corners.
    pub degenerate_triangles: usize,
    /// The first degenerate triangle, if any.
    pub first_degenerate_triangle: Option<usize>,
    /// Connected components (triangles sharing a vertex are connected).
    pub components: usize,
    /// Euler characteristic V − E + F over used vertices.
    pub euler: i64,
    /// Total genus, defined when the mesh is closed and manifold: Σ over components of (2 − χᵢ)/2.
    pub genus: Option<i64>,
    /// Signed volume.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// Bounding box of the used vertices.
    pub bbox: Aabb,
}

impl Validity {
    /// No boundary edges.
    pub fn closed(&self) -> bool {
        self.boundary_edges == 0
    }

    /// Every edge has at most two triangles and every vertex is a single fan.
    pub fn manifold(&self) -> bool {
        self.nonmanifold_edges == 0 && self.nonmanifold_vertices == 0
    }

    /// Neighbouring triangles agree on orientation.
    pub fn oriented(&self) -> bool {
        self.misoriented_edges == 0
    }

    /// Closed, manifold, oriented, no degenerate triangle, and non-negative volume: a solid that
    /// the boolean kernel accepts and that every exporter writes faithfully.
    pub fn is_solid(&self) -> bool {
        self.closed() && self.manifold() && self.oriented() && self.degenerate_triangles == 0 && self.volume >= 0.0
    }

    pub(super) fn of(mesh: &Mesh) -> Validity {
        let nv = mesh.positions.len();
        let mut used = vec![false; nv];
        for t in &mesh.triangles {
            for &i in t {
                if (i as usize) < nv {
                    used[i as usize] = true;
                }
            }
        }
        let vertices = used.iter().filter(|&&u| u).count();
        let bbox = Aabb::from_points(used.iter().zip(&mesh.positions).filter(|(u, _)| **u).map(|(_, p)| *p));
        // The metric half (each a sequential sum, so the bits do not depend on the thread count) runs
        // beside the topology.
        let ((degenerate_triangles, first_degenerate_triangle, volume, area), topology) = rayon::join(
            || {
                let (count, first) = degenerate(mesh);
                (count, first, mesh.volume(), mesh.area())
            },
            || clean_topology(mesh).unwrap_or_else(|| general_topology(mesh, &used)),
        );
        let euler = vertices as i64 - topology.edges as i64 + mesh.triangles.len() as i64;
        let closed_manifold =
            topology.boundary_edges == 0 && topology.nonmanifold_edges == 0 && topology.nonmanifold_vertices == 0;
        let genus = closed_manifold.then(|| (2 * topology.components as i64 - euler) / 2);

        Validity {
            triangles: mesh.triangles.len(),
            vertices,
            unused_vertices: nv - vertices,
            edges: topology.edges,
            boundary_edges: topology.boundary_edges,
            first_boundary_vertex: topology.first_boundary_vertex,
            nonmanifold_edges: topology.nonmanifold_edges,
            first_nonmanifold_vertex: topology.first_nonmanifold_vertex,
            misoriented_edges: topology.misoriented_edges,
            first_misoriented_vertex: topology.first_misoriented_vertex,
            nonmanifold_vertices: topology.nonmanifold_vertices,
            first_nonmanifold_vertex_pinch: topology.first_nonmanifold_vertex_pinch,
            degenerate_triangles,
            first_degenerate_triangle,
            components: topology.components,
            euler,
            genus,
            volume,
            area,
            bbox,
        }
    }
}

/// The edge and vertex part of the report.
#[derive(Debug, Default, PartialEq)]
struct Topology {
    edges: usize,
    boundary_edges: usize,
    first_boundary_vertex: Option<u32>,
    nonmanifold_edges: usize,
    first_nonmanifold_vertex: Option<u32>,
    misoriented_edges: usize,
    first_misoriented_vertex: Option<u32>,
    nonmanifold_vertices: usize,
    first_nonmanifold_vertex_pinch: Option<u32>,
    components: usize,
}

/// Buckets of [`Outgoing`] longer than this are sorted.
const CROWD: usize = 16;

/// Outgoing half-edges of every vertex, bucketed by origin: the linear-time view of a clean mesh.
struct Outgoing {
    /// `out[start[v]..start[v + 1]]` holds (destination, third corner) of the half-edges leaving `v`:
    /// half-edge v → b of triangle (v, b, c) is stored as (b, c). The third corner is what a fan walk
    /// needs ([`Outgoing::pinched`]): with the triangle's index instead, every step of every walk
    /// loaded a triangle from all over the mesh (the walks took 40% less time without those loads on
    /// the 131k spheres).
    start: Vec<u32>,
    out: Vec<(u32, u32)>,
}

impl Outgoing {
    /// `None` when an index is out of range or repeated within a triangle.
    fn new(nv: usize, tris: &[[u32; 3]]) -> Option<Outgoing> {
        let mut start = vec![0u32; nv + 1];
        for tri in tris {
            if tri.iter().any(|&i| i as usize >= nv) || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return None;
            }
            for &a in tri {
                start[a as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut next = start.clone();
        let mut out = vec![(0u32, 0u32); 3 * tris.len()];
        for tri in tris {
            for k in 0..3 {
                let a = tri[k] as usize;
                out[next[a] as usize] = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                next[a] += 1;
            }
        }
        // The centre of a cap fan has as many edges as the fan: its bucket is sorted by destination, so
        // a look-up there is a binary search, not a scan (a scan per edge made such a vertex quadratic).
        // No answer depends on the order within a bucket (a walk on a bucket with a repeated
        // destination finds a pinch whichever of its half-edges it takes).
        for w in start.windows(2) {
            let bucket = &mut out[w[0] as usize..w[1] as usize];
            if bucket.len() > CROWD {
                bucket.sort_unstable();
            }
        }
        Some(Outgoing { start, out })
    }

    fn vertices(&self) -> usize {
        self.start.len() - 1
    }

    fn of(&self, v: u32) -> &[(u32, u32)] {
        &self.out[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
    }

    /// The half-edges a → b. Inlined: it runs twice per half-edge, and as a call it cost the spheres'
    /// operand checks a quarter more instructions than the scan it replaced.
    #[inline(always)]
    fn to(&self, a: u32, b: u32) -> impl Iterator<Item = &(u32, u32)> {
        let mut out = self.of(a);
        if out.len() > CROWD {
            let from = out.partition_point(|h| h.0 < b);
            out = &out[from..];
            out = &out[..out.partition_point(|h| h.0 == b)];
        }
        out.iter().filter(move |h| h.0 == b)
    }

    /// The first of [`Outgoing::to`]`(a, b)`, the step of a fan walk: in a crowded bucket one binary
    /// search, not the two that bound the run (the walks around the two cap centres of a revolved
    /// operand were half of its walks' time).
    #[inline(always)]
    fn first_to(&self, a: u32, b: u32) -> Option<&(u32, u32)> {
        let out = self.of(a);
        if out.len() > CROWD {
            out.get(out.partition_point(|h| h.0 < b)).filter(|h| h.0 == b)
        } else {
            out.iter().find(|h| h.0 == b)
        }
    }

    /// Every half-edge a → b has exactly one reverse b → a. That also makes a → b unique (it is the one
    /// reverse of that b → a), so one look-up per half-edge decides closed, manifold and oriented.
    fn unique_twins(&self, a: u32) -> bool {
        self.of(a).iter().all(|&(b, _)| self.to(b, a).count() == 1)
    }

    /// Around vertex v, triangle (v, b, c) passes on to the triangle of half-edge v → c (the reverse of
    /// its edge c → v): a walk from one outgoing edge visits the whole fan; a shorter cycle is a pinch.
    /// The walk stays within v's bucket.
    fn pinched(&self, v: u32) -> bool {
        let around = self.of(v);
        let Some(&(first, _)) = around.first() else {
            return false;
        };
        let (mut b, mut steps) = (first, 0);
        loop {
            let Some(&(_, c)) = self.first_to(v, b) else {
                return true;
            };
            b = c;
            steps += 1;
            if b == first || steps > around.len() {
                break;
            }
        }
        steps != around.len()
    }
}

/// Closed, edge-manifold, oriented and no pinched vertex (the topological half of a solid), in linear
/// time and without the rest of the report: the kernel's check of its clean results.
///
/// The fan walks alone decide it. A walk that closes over all of a vertex's outgoing edges visits
/// each once, so their destinations are distinct (a repeated half-edge, or a doubled reverse, repeats
/// a destination at its origin); and each step finds the reverse of the edge entering the vertex in
/// the triangle just left, so every half-edge (each enters its destination) has its reverse.
pub(crate) fn is_closed_manifold(nv: usize, tris: &[[u32; 3]]) -> bool {
    let Some(out) = Outgoing::new(nv, tris) else {
        return false;
    };
    (0..nv as u32).into_par_iter().with_min_len(4096).all(|v| !out.pinched(v))
}

/// The topology of a mesh whose every directed edge occurs once and has its reverse once (closed,
/// edge-manifold, oriented), in linear time; `None` when the mesh is not like that (an index out of
/// range, a repeated index, a boundary, non-manifold or misoriented edge), for the general pass.
fn clean_topology(mesh: &Mesh) -> Option<Topology> {
    let out = Outgoing::new(mesh.positions.len(), &mesh.triangles)?;
    let nv = out.vertices();
    let (pinches, mut comps) = rayon::join(
        || clean_pinches(&out),
        || {
            let mut comps = UnionFind::new(nv);
            for a in 0..nv as u32 {
                for &(b, _) in out.of(a) {
                    if a < b {
                        comps.union(a as usize, b as usize);
                    }
                }
            }
            comps
        },
    );
    let (nonmanifold_vertices, first_nonmanifold_vertex_pinch) = pinches?;
    let components = (0..nv).filter(|&v| out.start[v + 1] > out.start[v] && comps.find(v) == v).count();
    Some(Topology {
        edges: mesh.triangles.len() * 3 / 2,
        nonmanifold_vertices,
        first_nonmanifold_vertex_pinch,
        components,
        ..Topology::default()
    })
}

/// For a mesh whose every half-edge has exactly one reverse (else `None`): the number of pinched
/// vertices and the first. One pass over the vertices does both, while each bucket is in cache.
fn clean_pinches(out: &Outgoing) -> Option<(usize, Option<u32>)> {
    let nv = out.vertices() as u32;
    // The usual case, a solid, is decided by the fan walks alone ([`is_closed_manifold`]: walks that
    // all close over their whole buckets prove every half-edge has its one reverse, and no vertex
    // is pinched); only a mesh that fails them pays for the twin look-ups that tell a pinch from a
    // bad edge (the look-ups were half of an operand check on the coaxial revolve).
    if (0..nv).into_par_iter().with_min_len(4096).all(|v| !out.pinched(v)) {
        return Some((0, None));
    }
    // Per vertex: `None` for a half-edge without its one reverse, else whether it is pinched.
    let per_vertex = |v: u32| out.unique_twins(v).then(|| out.pinched(v));
    let pinched = (0..nv)
        .into_par_iter()
        .with_min_len(4096)
        .map(|v| per_vertex(v).map(usize::from))
        .try_reduce(|| 0, |x, y| Some(x + y))?;
    let first = if pinched > 0 { (0..nv).find(|&v| out.pinched(v)) } else { None };
    Some((pinched, first))
}

/// What [`check_solid`] reports: the parts of [`Validity`] for which the boolean kernel refuses an
/// operand, equal to the report's.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SolidFaults {
    /// As [`Validity::degenerate_triangles`].
    pub degenerate_triangles: usize,
    /// As [`Validity::first_degenerate_triangle`].
    pub first_degenerate_triangle: Option<usize>,
    /// As [`Validity::boundary_edges`].
    pub boundary_edges: usize,
    /// As [`Validity::first_boundary_vertex`].
    pub first_boundary_vertex: Option<u32>,
    /// As [`Validity::nonmanifold_edges`].
    pub nonmanifold_edges: usize,
    /// As [`Validity::first_nonmanifold_vertex`].
    pub first_nonmanifold_vertex: Option<u32>,
    /// As [`Validity::misoriented_edges`].
    pub misoriented_edges: usize,
    /// As [`Validity::first_misoriented_vertex`].
    pub first_misoriented_vertex: Option<u32>,
    /// As [`Validity::nonmanifold_vertices`].
    pub nonmanifold_vertices: usize,
    /// As [`Validity::first_nonmanifold_vertex_pinch`].
    pub first_nonmanifold_vertex_pinch: Option<u32>,
    /// As [`Validity::volume`].
    pub volume: f64,
}

impl SolidFaults {
    fn of(v: &Validity) -> SolidFaults {
        SolidFaults {
            degenerate_triangles: v.degenerate_triangles,
            first_degenerate_triangle: v.first_degenerate_triangle,
            boundary_edges: v.boundary_edges,
            first_boundary_vertex: v.first_boundary_vertex,
            nonmanifold_edges: v.nonmanifold_edges,
            first_nonmanifold_vertex: v.first_nonmanifold_vertex,
            misoriented_edges: v.misoriented_edges,
            first_misoriented_vertex: v.first_misoriented_vertex,
            nonmanifold_vertices: v.nonmanifold_vertices,
            first_nonmanifold_vertex_pinch: v.first_nonmanifold_vertex_pinch,
            volume: v.volume,
        }
    }
}

/// The boolean kernel's check of an operand: [`Mesh::validity`] without what only the editor's
/// report shows (area, vertex and edge counts, components, genus, box), whose passes were about half
/// the check's time on a clean mesh. A mesh that is not clean gets the whole report, which locates
/// every problem, and its faults are taken from there.
pub(crate) fn check_solid(mesh: &Mesh) -> SolidFaults {
    let ((degenerate_triangles, first_degenerate_triangle, volume), pinches) = rayon::join(
        || {
            let (count, first) = degenerate(mesh);
            (count, first, mesh.volume())
        },
        || Outgoing::new(mesh.positions.len(), &mesh.triangles).and_then(|out| clean_pinches(&out)),
    );
    let Some((nonmanifold_vertices, first_nonmanifold_vertex_pinch)) = pinches else {
        return SolidFaults::of(&Validity::of(mesh));
    };
    SolidFaults {
        degenerate_triangles,
        first_degenerate_triangle,
        boundary_edges: 0,
        first_boundary_vertex: None,
        nonmanifold_edges: 0,
        first_nonmanifold_vertex: None,
        misoriented_edges: 0,
        first_misoriented_vertex: None,
        nonmanifold_vertices,
        first_nonmanifold_vertex_pinch,
        volume,
    }
}

/// The topology of any mesh: half-edges sorted by undirected edge, fans by union–find over corners.
fn general_topology(mesh: &Mesh, used: &[bool]) -> Topology {
    let nv = mesh.positions.len();
    {
        // Directed half-edges sorted by their undirected key: one pass gives every edge's faces.
        let mut half: Vec<(u32, u32, bool, u32)> = Vec::with_capacity(mesh.triangles.len() * 3);
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= nv) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                half.push((a.min(b), a.max(b), a < b, t as u32));
            }
        }
        super::vertex_sort::sort_by_first_vertex(&mut half, |h| h.0);

        let mut edges = 0;
        let (mut boundary_edges, mut nonmanifold_edges, mut misoriented_edges) = (0, 0, 0);
        let (mut first_boundary_vertex, mut first_nonmanifold_vertex, mut first_misoriented_vertex) =
            (None, None, None);
        // Union-find over triangle corners (t*3+k) to count fans around each vertex.
        let mut fans = UnionFind::new(mesh.triangles.len() * 3);
        let mut comps = UnionFind::new(nv);
        let corner_of = |t: u32, v: u32| -> usize {
            let tri = mesh.triangles[t as usize];
            t as usize * 3 + tri.iter().position(|&x| x == v).unwrap_or(0)
        };
        let mut i = 0;
        while i < half.len() {
            let (a, b) = (half[i].0, half[i].1);
            let mut j = i;
            while j < half.len() && half[j].0 == a && half[j].1 == b {
                j += 1;
            }
            edges += 1;
            comps.union(a as usize, b as usize);
            match j - i {
                1 => {
                    boundary_edges += 1;
                    first_boundary_vertex.get_or_insert(a);
                }
                2 => {
                    if half[i].2 == half[i + 1].2 {
                        misoriented_edges += 1;
                        first_misoriented_vertex.get_or_insert(a);
                    }
                    let (t0, t1) = (half[i].3, half[i + 1].3);
                    fans.union(corner_of(t0, a), corner_of(t1, a));
                    fans.union(corner_of(t0, b), corner_of(t1, b));
                }
                _ => {
                    nonmanifold_edges += 1;
                    first_nonmanifold_vertex.get_or_insert(a);
                }
            }
            i = j;
        }

        // A vertex is pinched when its corners fall into more than one fan.
        let mut fan_root: Vec<Option<usize>> = vec![None; nv];
        let mut pinched = vec![false; nv];
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for (k, &v) in tri.iter().enumerate() {
                if v as usize >= nv {
                    continue;
                }
                let r = fans.find(t * 3 + k);
                match fan_root[v as usize] {
                    None => fan_root[v as usize] = Some(r),
                    Some(r0) if r0 != r => pinched[v as usize] = true,
                    _ => {}
                }
            }
        }
        let nonmanifold_vertices = pinched.iter().filter(|&&p| p).count();
        let first_nonmanifold_vertex_pinch = pinched.iter().position(|&p| p).map(|v| v as u32);

        let components = (0..nv).filter(|&v| used[v] && comps.find(v) == v).count();
        Topology {
            edges,
            boundary_edges,
            first_boundary_vertex,
            nonmanifold_edges,
            first_nonmanifold_vertex,
            misoriented_edges,
            first_misoriented_vertex,
            nonmanifold_vertices,
            first_nonmanifold_vertex_pinch,
            components,
        }
    }
}

/// Number of degenerate triangles (an index out of range counts too) and the first one.
fn degenerate(mesh: &Mesh) -> (usize, Option<usize>) {
    let nv = mesh.positions.len();
    let bad = |tri: &[u32; 3]| tri.iter().any(|&i| i as usize >= nv) || is_degenerate(mesh, tri);
    let count = mesh.triangles.par_iter().with_min_len(4096).filter(|tri| bad(tri)).count();
    let first = if count > 0 { mesh.triangles.iter().position(bad) } else { None };
    (count, first)
}

/// Repeated index, or three corners exactly on one line (all three axis projections collinear).
fn is_degenerate(mesh: &Mesh, tri: &[u32; 3]) -> bool {
    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
        return true;
    }
    let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
    collinear3d(a, b, c)
}

/// Disjoint sets with path halving.
struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind { parent: (0..n).collect() }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins so the result does not depend on call order.
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.parent[hi] = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::{check_solid, clean_topology, general_topology, is_closed_manifold, SolidFaults};
    use crate::mesh::test_shapes::{cube, cube_at, square_torus};
    use crate::mesh::Mesh;

    #[test]
    fn closed_cube_is_solid_genus_zero() {
        let v = cube(1.0).validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!((v.vertices, v.edges, v.triangles), (8, 18, 12));
        assert_eq!(v.genus, Some(0));
        assert_eq!(v.components, 1);
        assert_eq!(v.volume, 1.0);
    }

    #[test]
    fn closed_manifold_check_agrees_with_the_report() {
        let cube = cube(1.0);
        let mut two = cube.clone();
        two.append(&cube_at(DVec3::splat(1.0), 1.0));
        // Cubes touching at one corner, welded there: a pinched vertex.
        let pinched = weld_exact(two.clone());
        let mut open = cube.clone();
        open.triangles.pop();
        let mut flipped = cube.clone();
        flipped.triangles[0].swap(1, 2);
        // One face twice (a doubled half-edge and a doubled reverse), and a face replaced by its mirror.
        let mut doubled = cube.clone();
        doubled.triangles.push(cube.triangles[0]);
        let mut both = cube.clone();
        both.triangles.push(flipped.triangles[0]);
        let cases = [(&cube, true), (&two, true), (&pinched, false), (&open, false), (&flipped, false)];
        for (m, expect) in cases.into_iter().chain([(&doubled, false), (&both, false)]) {
            let v = m.validity();
            assert_eq!(v.closed() && v.manifold() && v.oriented(), expect);
            assert_eq!(is_closed_manifold(m.positions.len(), &m.triangles), expect);
        }
    }

    #[test]
    fn open_cube_reports_boundary() {
        let mut m = cube(1.0);
        m.triangles.truncate(10);
        m.tags.truncate(10);
        let v = m.validity();
        assert!(!v.closed());
        assert_eq!(v.boundary_edges, 4);
        assert!(v.first_boundary_vertex.is_some());
        assert_eq!(v.genus, None);
    }

    #[test]
    fn cubes_sharing_an_edge_are_nonmanifold() {
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0));
        // Merge the shared edge's vertices (bitwise-equal positions).
        let m = weld_exact(m);
        let v = m.validity();
        assert!(v.closed());
        assert_eq!(v.nonmanifold_edges, 1);
        assert!(!v.manifold());
        assert_eq!(v.components, 1);
    }

    #[test]
    fn cubes_sharing_a_vertex_are_pinched() {
        let mut m = cube(1.0);
        m.append(&cube_at(DVec3::ONE, 1.0));
        let v = weld_exact(m).validity();
        assert_eq!(v.nonmanifold_edges, 0);
        assert_eq!(v.nonmanifold_vertices, 1);
        assert!(!v.manifold());
    }

    #[test]
    fn torus_has_genus_one() {
        let v = square_torus().validity();
        assert!(v.is_solid(), "{v:?}");
        assert_eq!(v.genus, Some(1));
        assert_eq!(v.volume, 8.0);
    }

    #[test]
    fn flipped_triangle_is_misoriented() {
        let mut m = cube(1.0);
        m.triangles[0].swap(1, 2);
        let v = m.validity();
        assert_eq!(v.misoriented_edges, 3);
        assert!(!v.oriented());
    }

    #[test]
    fn degenerate_triangles_are_counted() {
        let mut m = cube(1.0);
        m.positions.push(DVec3::new(2.0, 0.0, 0.0));
        m.triangles.push([0, 1, 8]);
        m.tags.push(Default::default());
        m.triangles.push([0, 0, 1]);
        m.tags.push(Default::default());
        let v = m.validity();
        assert_eq!(v.degenerate_triangles, 2);
        assert_eq!(v.first_degenerate_triangle, Some(12));
    }

    #[test]
    fn linear_and_general_passes_agree() {
        let sphere = crate::mesh::uv_sphere(DVec3::ZERO, 1.0, 24, 12, Default::default()).expect("sphere");
        let mut pinched = cube(1.0);
        pinched.append(&cube_at(DVec3::ONE, 1.0));
        let mut two = cube(1.0);
        two.append(&cube_at(DVec3::splat(3.0), 1.0));
        let mut unused = cube(1.0);
        unused.positions.push(DVec3::splat(9.0));
        // Two spheres touching pole to pole, welded there: a pinch at a vertex of 48 edges (a sorted
        // bucket, like the poles themselves).
        let mut poles = sphere.clone();
        poles.append(&crate::mesh::uv_sphere(DVec3::Y * 2.0, 1.0, 24, 12, Default::default()).expect("sphere"));
        let poles = weld_exact(poles);
        assert!(!is_closed_manifold(poles.positions.len(), &poles.triangles));
        assert!(is_closed_manifold(sphere.positions.len(), &sphere.triangles));
        assert_eq!(clean_topology(&poles).expect("edges are clean").nonmanifold_vertices, 1);
        for m in [cube(1.0), square_torus(), sphere, weld_exact(pinched), two, unused, poles] {
            let used: Vec<bool> =
                (0..m.positions.len()).map(|v| m.triangles.iter().flatten().any(|&i| i as usize == v)).collect();
            let clean = clean_topology(&m).expect("a clean mesh takes the linear path");
            assert_eq!(clean, general_topology(&m, &used));
        }
        let mut open = cube(1.0);
        open.triangles.pop();
        assert_eq!(clean_topology(&open), None);
        let mut flipped = cube(1.0);
        flipped.triangles[0].swap(1, 2);
        assert_eq!(clean_topology(&flipped), None);
    }

    #[test]
    fn operand_check_gives_the_faults_of_the_report() {
        // Clean meshes (linear path, with and without a pinch) and every kind of fault (full report).
        let sphere = crate::mesh::uv_sphere(DVec3::ZERO, 1.0, 24, 12, Default::default()).expect("sphere");
        let mut poles = sphere.clone();
        poles.append(&crate::mesh::uv_sphere(DVec3::Y * 2.0, 1.0, 24, 12, Default::default()).expect("sphere"));
        let mut pinched = cube(1.0);
        pinched.append(&cube_at(DVec3::ONE, 1.0));
        let mut edge = cube(1.0);
        edge.append(&cube_at(DVec3::new(1.0, 1.0, 0.0), 1.0));
        let mut open = cube(1.0);
        open.triangles.pop();
        let mut flipped = cube(1.0);
        flipped.triangles[0].swap(1, 2);
        let mut degenerate = cube(1.0);
        degenerate.positions.push(DVec3::new(2.0, 0.0, 0.0));
        degenerate.triangles.push([0, 1, 8]);
        let mut repeated = cube(1.0);
        repeated.triangles[3] = [0, 0, 1];
        let meshes = [
            cube(1.0),
            cube(1.0).flipped(),
            square_torus(),
            sphere,
            weld_exact(poles),
            weld_exact(pinched),
            weld_exact(edge),
            open,
            flipped,
            degenerate,
            repeated,
        ];
        let mut faults = 0;
        for m in &meshes {
            let v = m.validity();
            let f = check_solid(m);
            assert_eq!(f, SolidFaults::of(&v), "{v:?}");
            faults += usize::from(!v.is_solid());
        }
        assert_eq!(faults, meshes.len() - 3);
    }

    fn weld_exact(m: Mesh) -> Mesh {
        let mut map = std::collections::HashMap::new();
        let mut pos = Vec::new();
        let remap: Vec<u32> = m
            .positions
            .iter()
            .map(|p| {
                *map.entry(p.to_array().map(f64::to_bits)).or_insert_with(|| {
                    pos.push(*p);
                    pos.len() as u32 - 1
                })
            })
            .collect();
        let tris = m.triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect();
        Mesh { positions: pos, triangles: tris, ..m }
    }
}
