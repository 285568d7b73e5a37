//! [`Solid`]: a mesh that is known to be a valid boolean operand, so booleans on it skip re-checking.
//!
//! The checks of an operand (closed, edge- and vertex-manifold, oriented, no degenerate triangle,
//! non-negative volume) cost about a quarter of a boolean on large meshes. In a CSG tree every inner
//! result is the operand of the next boolean, and the kernel already checks each result's topology, so
//! checking it again as an input is pure waste — manifold3d likewise validates once, when a `Manifold`
//! is built, not per operation. A `Solid` can only be made by checking a [`Mesh`] once
//! ([`Solid::new`]) or as the result of a boolean on solids; the mesh inside cannot be changed
//! except for its materials, which no check reads.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::mesh::{Material, Mesh, SourceTag};

use super::{check_operand, explain, fold_operands, solve, BooleanError, Op, Operand};

/// A closed, oriented, manifold mesh with no degenerate triangle and non-negative volume, checked once.
/// Cloning shares the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    mesh: Arc<Mesh>,
}

impl Solid {
    /// Checks `mesh` as a boolean operand would be checked; errors name it operand A.
    pub fn new(mesh: Mesh) -> Result<Solid, BooleanError> {
        Solid::from_shared(Arc::new(mesh), Operand::A)
    }

    /// Checks a shared mesh without copying it; errors name it `operand`.
    pub fn from_shared(mesh: Arc<Mesh>, operand: Operand) -> Result<Solid, BooleanError> {
        check_operand(&mesh, operand)?;
        Ok(Solid { mesh })
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The shared mesh.
    pub fn shared(&self) -> &Arc<Mesh> {
        &self.mesh
    }

    /// The mesh, copied only if it is shared.
    pub fn into_mesh(self) -> Mesh {
        Arc::unwrap_or_clone(self.mesh)
    }

    /// Replaces the materials (they name and colour tags; no check depends on them).
    pub fn set_materials(&mut self, materials: BTreeMap<SourceTag, Material>) {
        Arc::make_mut(&mut self.mesh).materials = materials;
    }

    /// `self op other`, exactly as [`crate::boolean::boolean`] but without checking the operands again.
    pub fn boolean(&self, other: &Solid, op: Op) -> Result<Solid, BooleanError> {
        let out = solve(&self.mesh, &other.mesh, op, None)
            .map_err(|e| explain(e, &[(&self.mesh, Operand::A), (&other.mesh, Operand::B)]))?;
        Solid::from_result(out)
    }

    /// `op` over all `operands`, exactly as [`crate::boolean::boolean_n`] but without checking them again.
    pub fn boolean_n(operands: &[Solid], op: Op) -> Result<Solid, BooleanError> {
        Solid::boolean_n_with(operands, op, None)
    }

    /// [`Solid::boolean_n`] that gives up with [`BooleanError::Cancelled`] soon after `cancel` becomes
    /// true, as [`crate::boolean::boolean_n_cancellable`] does.
    pub fn boolean_n_cancellable(operands: &[Solid], op: Op, cancel: &AtomicBool) -> Result<Solid, BooleanError> {
        Solid::boolean_n_with(operands, op, Some(cancel))
    }

    fn boolean_n_with(operands: &[Solid], op: Op, cancel: Option<&AtomicBool>) -> Result<Solid, BooleanError> {
        let meshes: Vec<&Mesh> = operands.iter().map(Solid::mesh).collect();
        let named: Vec<(&Mesh, Operand)> = meshes.iter().enumerate().map(|(i, m)| (*m, Operand::Index(i))).collect();
        let out = fold_operands(&meshes, op, cancel).map_err(|e| explain(e, &named))?;
        Solid::from_result(out.into_owned())
    }

    /// Wraps a kernel result. Its topology (closed, manifold, oriented, no degenerate triangle) was
    /// checked by the kernel; what that check does not cover is checked here (cheap, linear), so a
    /// `Solid` never holds a mesh that [`Solid::new`] would refuse.
    fn from_result(mesh: Mesh) -> Result<Solid, BooleanError> {
        let internal = |what: String| BooleanError::Internal(format!("the result is not a valid operand: {what}"));
        mesh.check_structure().map_err(|e| internal(e.to_string()))?;
        if let Some(v) = mesh.positions.iter().position(|p| p.abs().max_element() > super::MAX_COORDINATE) {
            return Err(internal(format!("vertex {v} is out of range")));
        }
        if let Some((v, x)) = super::first_off_grid(&mesh.positions) {
            return Err(internal(format!("vertex {v} has coordinate {x:e}, off the exact grid")));
        }
        let volume = mesh.volume();
        if volume < 0.0 {
            return Err(internal(format!("negative volume {volume}")));
        }
        Ok(Solid { mesh: Arc::new(mesh) })
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::boolean::boolean;
    use crate::mesh::test_shapes::{cube, cube_at};

    #[test]
    fn solid_booleans_equal_mesh_booleans() {
        let (a, b) = (cube(1.0), cube_at(DVec3::splat(0.5), 1.0));
        let (sa, sb) = (Solid::new(a.clone()).expect("a"), Solid::new(b.clone()).expect("b"));
        for op in [Op::Union, Op::Intersection, Op::Difference] {
            let via_solid = sa.boolean(&sb, op).expect("solid boolean");
            assert_eq!(via_solid.mesh(), &boolean(&a, &b, op).expect("mesh boolean"), "{op:?}");
        }
        let c = cube_at(DVec3::new(-0.5, 0.25, 0.25), 1.0);
        let sc = Solid::new(c.clone()).expect("c");
        let n = Solid::boolean_n(&[sa.clone(), sb, sc], Op::Difference).expect("n-ary");
        assert_eq!(n.mesh(), &crate::boolean::boolean_n(&[a, b, c], Op::Difference).expect("mesh n-ary"));
        // A result is itself an operand, with no check in between.
        let again = n.boolean(&sa, Op::Intersection).expect("chained");
        assert!(again.mesh().validity().is_solid());
    }

    #[test]
    fn invalid_mesh_makes_no_solid() {
        let mut open = cube(1.0);
        open.triangles.pop();
        open.tags.pop();
        let e = Solid::from_shared(Arc::new(open), Operand::Index(3)).unwrap_err();
        assert!(matches!(e, BooleanError::Open { operand: Operand::Index(3), edges: 3, .. }), "{e}");
        assert!(matches!(Solid::new(cube(1.0).flipped()), Err(BooleanError::InsideOut { .. })));
    }

    #[test]
    fn materials_change_without_a_check_and_without_touching_other_clones() {
        let s = Solid::new(cube(1.0)).expect("cube");
        let mut t = s.clone();
        let mut m = BTreeMap::new();
        m.insert(SourceTag(0), Material { name: "red".into(), color: [1.0, 0.0, 0.0, 1.0] });
        t.set_materials(m.clone());
        assert_eq!(t.mesh().materials, m);
        assert!(s.mesh().materials.is_empty());
        assert_eq!(t.into_mesh().triangles, s.mesh().triangles);
    }
}
