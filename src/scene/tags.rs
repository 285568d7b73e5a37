//! Which leaf node each source tag belongs to, so a picked triangle can be traced back to the body
//! or import it came from. The rule mirrors the evaluator's (`eval.rs`): every leaf, visible or
//! not, takes the next tag in depth-first order starting at 1, so the mapping depends on the
//! scene's tree only and needs no evaluation.

use super::node::{Node, NodeKind};
use super::Scene;
use crate::mesh::SourceTag;

/// The path (indices from `Scene::nodes` down through composite children) of every leaf, in
/// tag order: the leaf tagged `SourceTag(k)` is at index `k − 1`.
pub fn leaf_paths(scene: &Scene) -> Vec<Vec<usize>> {
    fn walk(nodes: &[Node], prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        for (i, n) in nodes.iter().enumerate() {
            prefix.push(i);
            match &n.kind {
                NodeKind::Composite(c) => walk(&c.children, prefix, out),
                NodeKind::Body(_) | NodeKind::Import(_) => out.push(prefix.clone()),
            }
            prefix.pop();
        }
    }
    let mut out = Vec::new();
    walk(&scene.nodes, &mut Vec::new(), &mut out);
    out
}

/// The path of the leaf whose triangles carry `tag`, if the scene has such a leaf.
pub fn leaf_of_tag(scene: &Scene, tag: SourceTag) -> Option<Vec<usize>> {
    let k = usize::try_from(tag.0).ok()?.checked_sub(1)?;
    leaf_paths(scene).into_iter().nth(k)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::scene::{demo_scene, Evaluator};

    #[test]
    fn every_evaluated_tag_names_the_leaf_whose_material_it_carries() {
        let scene = demo_scene().unwrap();
        let eval = Evaluator::new().evaluate(&scene, Path::new(".")).unwrap();
        let paths = leaf_paths(&scene);
        assert_eq!(paths, vec![vec![0], vec![1], vec![2, 0], vec![2, 1]]);
        let mut seen = 0;
        for top in &eval.nodes {
            for (tag, material) in &top.mesh.materials {
                let path = leaf_of_tag(&scene, *tag).unwrap();
                assert_eq!(path[0], top.index, "tag {tag:?} crosses top-level nodes");
                assert_eq!(scene.node(&path).unwrap().name, material.name);
                seen += 1;
            }
        }
        // The hidden cutter's tag survives on the faces it cut out of the block.
        assert_eq!(seen, 4);
        assert_eq!(leaf_of_tag(&scene, SourceTag(0)), None);
        assert_eq!(leaf_of_tag(&scene, SourceTag(5)), None);
    }
}
