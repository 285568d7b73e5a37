//! Structural edits of the scene tree addressed by node paths (indices from the root list down).
//! Each returns the changed scene or a reason the edit cannot apply; none touches the input.

use lathe::scene::{Body, Composite, Node, NodeKind, Segments};
use lathe::{Op, Scene};

/// A node's address: `[i]` is `scene.nodes[i]`, `[i, j]` its `j`-th child, and so on.
pub type NodePath = Vec<usize>;

/// The list that holds the node at `path` (the root list or a composite's children) and its index there.
fn parent_list<'a>(scene: &'a mut Scene, path: &[usize]) -> Result<(&'a mut Vec<Node>, usize), String> {
    let (&last, parent) = path.split_last().ok_or("no node selected")?;
    let list = if parent.is_empty() {
        &mut scene.nodes
    } else {
        scene
            .node_mut(parent)
            .and_then(Node::children_mut)
            .ok_or_else(|| format!("node {parent:?} is not a composite"))?
    };
    if last >= list.len() {
        return Err(format!("node {path:?} does not exist"));
    }
    Ok((list, last))
}

/// A name not yet used anywhere in the scene, from `base`: `base`, `base 2`, `base 3`, ...
pub fn fresh_name(scene: &Scene, base: &str) -> String {
    fn used(nodes: &[Node], name: &str) -> bool {
        nodes.iter().any(|n| n.name == name || used(n.children(), name))
    }
    let mut name = base.to_string();
    let mut i = 2;
    while used(&scene.nodes, &name) {
        name = format!("{base} {i}");
        i += 1;
    }
    name
}

/// Appends a body made from preset `preset` (its default size) at the root; returns its path.
pub fn add_preset(scene: &Scene, preset: &str) -> Result<(Scene, NodePath), String> {
    if !lathe::profile::presets().iter().any(|p| p.name == preset) {
        return Err(format!("there is no preset named {preset:?}"));
    }
    let mut s = scene.clone();
    let name = fresh_name(&s, preset);
    s.nodes.push(Node::new(&name, NodeKind::Body(Body::preset(preset, Segments::default()))));
    let path = vec![s.nodes.len() - 1];
    Ok((s, path))
}

/// Removes the nodes at `paths` (deepest and last first, so earlier paths stay valid).
pub fn delete(scene: &Scene, paths: &[NodePath]) -> Result<Scene, String> {
    if paths.is_empty() {
        return Err("select a node to delete".into());
    }
    let mut s = scene.clone();
    let mut sorted = paths.to_vec();
    sorted.sort();
    sorted.dedup();
    // A path inside another deleted node goes with its ancestor.
    let kept: Vec<NodePath> =
        sorted.iter().filter(|p| !sorted.iter().any(|q| q.len() < p.len() && p.starts_with(q))).cloned().collect();
    for p in kept.iter().rev() {
        let (list, i) = parent_list(&mut s, p)?;
        list.remove(i);
    }
    Ok(s)
}

/// Inserts a copy of the node at `path` right after it, with a fresh name; returns the copy's path.
pub fn duplicate(scene: &Scene, path: &[usize]) -> Result<(Scene, NodePath), String> {
    let mut copy = scene.node(path).cloned().ok_or("select a node to duplicate")?;
    let mut s = scene.clone();
    copy.name = fresh_name(&s, &format!("{} copy", copy.name));
    let (list, i) = parent_list(&mut s, path)?;
    list.insert(i + 1, copy);
    let mut new_path = path.to_vec();
    if let Some(last) = new_path.last_mut() {
        *last += 1;
    }
    Ok((s, new_path))
}

/// Replaces the nodes at `paths` (siblings, at least two) by one composite `op` of them, placed where
/// the first of them was, the operands in selection order (the first is the minuend of a difference).
pub fn group(scene: &Scene, paths: &[NodePath], op: Op) -> Result<(Scene, NodePath), String> {
    if paths.len() < 2 {
        return Err("select at least two nodes to combine (Ctrl+click adds to the selection)".into());
    }
    let parent = &paths[0][..paths[0].len().saturating_sub(1)];
    if paths.iter().any(|p| p.is_empty() || &p[..p.len() - 1] != parent) {
        return Err("the selected nodes must share the same parent to be combined".into());
    }
    let indices: Vec<usize> = paths.iter().filter_map(|p| p.last().copied()).collect();
    let mut unique = indices.clone();
    unique.sort();
    unique.dedup();
    if unique.len() != indices.len() {
        return Err("a node is selected twice".into());
    }
    let mut s = scene.clone();
    let mut probe = parent.to_vec();
    probe.push(indices[0]);
    let (list, _) = parent_list(&mut s, &probe)?;
    if let Some(&bad) = indices.iter().find(|&&i| i >= list.len()) {
        return Err(format!("node {bad} does not exist"));
    }
    let children: Vec<Node> = indices.iter().map(|&i| list[i].clone()).collect();
    let at = *unique.first().unwrap_or(&0);
    for &i in unique.iter().rev() {
        list.remove(i);
    }
    let base = match op {
        Op::Union => "union",
        Op::Intersection => "intersection",
        Op::Difference => "difference",
    };
    // The operands keep their names, so the original scene holds exactly the names in use.
    let name = fresh_name(scene, base);
    list.insert(at, Node::new(&name, NodeKind::Composite(Composite { op, children })));
    Ok((s, [parent, &[at]].concat()))
}

/// Flips the visibility of the node at `path`.
pub fn toggle_visible(scene: &Scene, path: &[usize]) -> Result<Scene, String> {
    let mut s = scene.clone();
    let node = s.node_mut(path).ok_or("select a node to hide or show")?;
    node.visible = !node.visible;
    Ok(s)
}

/// Gives the node at `path` the name `name` (trimmed); an empty name or one another node has is refused.
pub fn rename(scene: &Scene, path: &[usize], name: &str) -> Result<Scene, String> {
    let name = name.trim();
    if name.is_empty() {
        return Err("a node needs a name: type at least one character".into());
    }
    let current = scene.node(path).ok_or("select a node to rename")?;
    if current.name == name {
        return Ok(scene.clone());
    }
    // Names identify nodes in the tree and in exports (glTF node names, OBJ groups): keep them unique.
    if fresh_name(scene, name) != name {
        return Err(format!("another node is already named {name:?}: choose a different name"));
    }
    let mut s = scene.clone();
    if let Some(n) = s.node_mut(path) {
        n.name = name.to_string();
    }
    Ok(s)
}

/// Where a dragged node goes: into composite `parent` (`[]` is the root list) before child `index`
/// (`index` = the list's length appends).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Place {
    /// The composite (or the root, `[]`) that receives the node.
    pub parent: NodePath,
    /// Position among the receiver's children, counted before the node is taken out.
    pub index: usize,
}

/// Moves the node at `from` to `to` (reorder within its list or re-parent into another composite);
/// returns the node's new path. A node cannot move into itself or its own subtree.
pub fn move_to(scene: &Scene, from: &[usize], to: &Place) -> Result<(Scene, NodePath), String> {
    if from.is_empty() {
        return Err("select a node to move".into());
    }
    if to.parent.starts_with(from) {
        return Err("a composite cannot be moved into itself or into one of its own children".into());
    }
    let target_len = if to.parent.is_empty() {
        scene.nodes.len()
    } else {
        match scene.node(&to.parent).map(|n| &n.kind) {
            Some(NodeKind::Composite(c)) => c.children.len(),
            Some(_) => return Err("nodes can only be dropped into a composite or between nodes".into()),
            None => return Err(format!("node {:?} does not exist", to.parent)),
        }
    };
    let mut s = scene.clone();
    let (list, i) = parent_list(&mut s, from)?;
    let node = list.remove(i);
    // Taking the node out shifts its later siblings (and everything below them) up by one.
    let depth = from.len() - 1;
    let mut parent = to.parent.clone();
    let mut index = to.index.min(target_len);
    if parent.len() > depth && parent[..depth] == from[..depth] && parent[depth] > from[depth] {
        parent[depth] -= 1;
    }
    if parent[..] == from[..depth] && index > from[depth] {
        index -= 1;
    }
    let list = if parent.is_empty() {
        &mut s.nodes
    } else {
        s.node_mut(&parent).and_then(Node::children_mut).ok_or("the drop target is not a composite")?
    };
    let index = index.min(list.len());
    list.insert(index, node);
    parent.push(index);
    Ok((s, parent))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(nodes: &[Node]) -> Vec<String> {
        nodes.iter().map(|n| n.name.clone()).collect()
    }

    #[test]
    fn move_to_reorders_reparents_and_refuses_cycles() {
        let (s, _) = add_preset(&two_bodies(), "cone").unwrap();
        // [cylinder, sphere, cone] → cone first.
        let (m, p) = move_to(&s, &[2], &Place { parent: vec![], index: 0 }).unwrap();
        assert_eq!(names(&m.nodes), ["cone", "cylinder", "sphere"]);
        assert_eq!(p, vec![0]);
        // Moving down past itself counts positions before the move: cylinder to the end.
        let (m, p) = move_to(&s, &[0], &Place { parent: vec![], index: 3 }).unwrap();
        assert_eq!(names(&m.nodes), ["sphere", "cone", "cylinder"]);
        assert_eq!(p, vec![2]);
        // Group sphere and cone, then drop the cylinder (before the group) into it.
        let (g, gp) = group(&s, &[vec![1], vec![2]], Op::Union).unwrap();
        assert_eq!(gp, vec![1]);
        let (m, p) = move_to(&g, &[0], &Place { parent: vec![1], index: 2 }).unwrap();
        assert_eq!(names(&m.nodes), ["union"]);
        assert_eq!(names(m.nodes[0].children()), ["sphere", "cone", "cylinder"]);
        assert_eq!(p, vec![0, 2]);
        assert_eq!(m.node(&p).unwrap().name, "cylinder");
        // And out again to the root.
        let (back, p) = move_to(&m, &[0, 2], &Place { parent: vec![], index: 0 }).unwrap();
        assert_eq!(names(&back.nodes), ["cylinder", "union"]);
        assert_eq!(p, vec![0]);
        // No cycles, no dropping into a body.
        assert!(move_to(&g, &[1], &Place { parent: vec![1], index: 0 }).unwrap_err().contains("itself"));
        assert!(move_to(&g, &[1], &Place { parent: vec![0], index: 0 }).unwrap_err().contains("composite"));
    }

    #[test]
    fn rename_refuses_empty_and_taken_names() {
        let s = two_bodies();
        assert!(rename(&s, &[0], "  ").unwrap_err().contains("needs a name"));
        assert!(rename(&s, &[0], "sphere").unwrap_err().contains("already named"));
        let r = rename(&s, &[0], " column ").unwrap();
        assert_eq!(names(&r.nodes), ["column", "sphere"]);
        assert_eq!(rename(&s, &[0], "cylinder").unwrap(), s);
    }

    fn two_bodies() -> Scene {
        let (s, _) = add_preset(&Scene::default(), "cylinder").unwrap();
        add_preset(&s, "sphere").unwrap().0
    }

    #[test]
    fn add_preset_names_bodies_uniquely_and_refuses_unknown_presets() {
        let (s, p) = add_preset(&two_bodies(), "sphere").unwrap();
        assert_eq!(p, vec![2]);
        assert_eq!(s.nodes[2].name, "sphere 2");
        assert!(add_preset(&s, "teapot").unwrap_err().contains("teapot"));
    }

    #[test]
    fn group_makes_a_composite_in_selection_order() {
        let (s, p) = group(&two_bodies(), &[vec![1], vec![0]], Op::Difference).unwrap();
        assert_eq!(p, vec![0]);
        assert_eq!(s.nodes.len(), 1);
        let NodeKind::Composite(c) = &s.nodes[0].kind else { panic!("not a composite") };
        assert_eq!(c.op, Op::Difference);
        assert_eq!(c.children.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(), ["sphere", "cylinder"]);
        assert_eq!(s.nodes[0].name, "difference");
    }

    #[test]
    fn group_refuses_a_single_node_and_mixed_parents() {
        let s = two_bodies();
        assert!(group(&s, &[vec![0]], Op::Union).is_err());
        let (g, _) = group(&s, &[vec![0], vec![1]], Op::Union).unwrap();
        let (g, _) = add_preset(&g, "cone").unwrap();
        assert!(group(&g, &[vec![0, 0], vec![1]], Op::Union).unwrap_err().contains("same parent"));
    }

    #[test]
    fn delete_and_duplicate_keep_paths_consistent() {
        let s = two_bodies();
        let (d, p) = duplicate(&s, &[0]).unwrap();
        assert_eq!(p, vec![1]);
        assert_eq!(d.nodes[1].name, "cylinder copy");
        let d = delete(&d, &[vec![0], vec![2]]).unwrap();
        assert_eq!(d.nodes.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(), ["cylinder copy"]);
        assert!(delete(&d, &[vec![5]]).is_err());
        assert!(delete(&d, &[]).is_err());
    }

    #[test]
    fn toggle_visible_flips_and_flips_back() {
        let s = two_bodies();
        let h = toggle_visible(&s, &[1]).unwrap();
        assert!(!h.nodes[1].visible);
        assert_eq!(toggle_visible(&h, &[1]).unwrap(), s);
    }
}
