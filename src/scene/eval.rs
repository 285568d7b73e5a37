//! Evaluation: scene → meshes, with a per-node cache.
//!
//! Each node's mesh (in its parent's frame) is cached under a 128-bit hash of everything that
//! determines it: its own parameters, transform, clip, effective colour, name and source tag, the
//! keys of its children, and for an import the content of the file. Editing one leaf therefore
//! changes the keys of that leaf and its ancestors only; everything else is a cache hit. After each
//! evaluation, entries the scene no longer uses are dropped, so memory follows the scene.
//!
//! Source tags are handed out to leaves (bodies and imports) in depth-first order, starting at 1;
//! each leaf's colour becomes the [`Material`] of its tag, so colours survive booleans. Tags are
//! part of the keys, so inserting a leaf re-evaluates the leaves after it (appending does not).
//!
//! Composites whose operands' bounding boxes are strictly apart need no kernel call: a union of
//! separated solids is their concatenation, a separated subtrahend removes nothing, and an
//! intersection with a separated operand is empty. Everything else goes to the kernel, on
//! [`Solid`]s: a node's mesh is checked as an operand at most once while it is cached, and a composite's
//! result (when no clip or transform changes it) is an operand of its parent without any check.
//! Operands all turned by one rotation are combined in their common unturned frame, and the result
//! turned after ([`common_frame`]): bodies built to line up still do in the kernel. Among other
//! operands, each group turned alike is combined first, in its frame ([`turned_alike_combined`]).
//!
//! [`Evaluator::evaluate_with`] reports progress and can be cancelled through an [`EvalControl`]
//! shared with another thread (the editor evaluates off its UI thread). Cancellation is checked
//! between nodes and, inside a composite's boolean, between the kernel's stages; a cancelled pass
//! keeps the entries it already built (they are keyed by content, so they stay correct) and skips
//! only the pruning of unused entries.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use glam::{DMat3, DVec3};

use super::error::{EvalError, SceneError};
use super::file::resolve;
use super::node::{Body, BodySource, Color, Import, Node, NodeKind};
use super::transform::{Scale, Transform};
use super::Scene;
use crate::boolean::{BooleanError, Op, Operand, Solid};
use crate::io::{read_mesh_bytes, Format, ImportOptions};
use crate::mesh::{Material, Mesh, SourceTag};
use crate::profile::{preset, PresetParams};
use crate::profile2d::revolve_composition;
use crate::revolve::{revolve, RevolveOptions};

/// One visible top-level node's mesh, for rendering.
#[derive(Clone, Debug)]
pub struct TopLevelMesh {
    /// Index in `Scene::nodes`.
    pub index: usize,
    /// The node's name.
    pub name: String,
    /// Its mesh in world coordinates.
    pub mesh: Arc<Mesh>,
}

/// What one evaluation did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalStats {
    /// Paths of the nodes built this time (cache misses), in evaluation order (children first).
    pub evaluated: Vec<String>,
    /// Nodes whose mesh came from the cache.
    pub reused: usize,
}

/// The result of evaluating a scene.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Visible top-level nodes, in scene order.
    pub nodes: Vec<TopLevelMesh>,
    /// All visible top-level meshes in one (concatenated: top-level nodes are separate objects;
    /// put them in a union composite to fuse them).
    pub merged: Mesh,
    /// Cache behaviour of this evaluation.
    pub stats: EvalStats,
    /// Things a user should know that did not stop evaluation (an import's reader notes, a clip
    /// that removes everything, an empty boolean), each prefixed with its node path.
    pub warnings: Vec<String>,
}

/// Progress and cancellation of one evaluation, shared between the evaluating thread and an
/// observer. Counters count nodes of the whole tree (leaves and composites, hidden ones included).
#[derive(Debug, Default)]
pub struct EvalControl {
    cancel: AtomicBool,
    done: AtomicUsize,
    total: AtomicUsize,
    /// Label of the node being built (a cache miss), empty when none is.
    current: Mutex<String>,
}

/// A snapshot of an [`EvalControl`]'s progress.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct EvalProgress {
    /// Nodes finished (built or taken from the cache).
    pub done: usize,
    /// Nodes in the scene.
    pub total: usize,
    /// The node being built, e.g. `nodes[1] "cup"`; empty between builds.
    pub current: String,
}

impl EvalControl {
    /// A control with nothing done and no cancel request.
    pub fn new() -> EvalControl {
        EvalControl::default()
    }

    /// Asks the evaluation to stop at the next node boundary or, in a boolean, at the kernel's next
    /// stage; it then returns [`SceneError::Cancelled`].
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Nodes done, total, and the node being built.
    pub fn progress(&self) -> EvalProgress {
        EvalProgress {
            done: self.done.load(Ordering::Relaxed),
            total: self.total.load(Ordering::Relaxed),
            current: self.current.lock().map(|c| c.clone()).unwrap_or_default(),
        }
    }

    fn set_current(&self, label: &str) {
        if let Ok(mut c) = self.current.lock() {
            label.clone_into(&mut c);
        }
    }

    fn check(&self) -> Result<(), SceneError> {
        if self.is_cancelled() {
            Err(SceneError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// Number of nodes in `node`'s subtree, itself included.
fn count_nodes(node: &Node) -> usize {
    1 + match &node.kind {
        NodeKind::Composite(c) => c.children.iter().map(count_nodes).sum(),
        _ => 0,
    }
}

/// A cached node result.
#[derive(Debug)]
struct Entry {
    node: NodeMesh,
    warnings: Arc<[String]>,
}

/// A node's mesh and, once known, the same mesh as a checked boolean operand.
#[derive(Clone, Debug)]
struct NodeMesh {
    mesh: Arc<Mesh>,
    solid: Arc<OnceLock<Solid>>,
    /// For a node whose transform rotates: its mesh before that transform; for a composite that
    /// combined operands turned alike (and has no transform or clip of its own): its result in
    /// their common frame. So that a composite of children turned alike can combine them in their
    /// common frame ([`common_frame`]).
    unplaced: Option<Arc<Unplaced>>,
}

/// A node's mesh before its own transform (clip applied), and that transform.
#[derive(Debug)]
struct Unplaced {
    node: NodeMesh,
    transform: Transform,
}

impl NodeMesh {
    /// A mesh not yet checked as an operand, with nothing kept from before its placement.
    fn new(mesh: Mesh) -> NodeMesh {
        NodeMesh { mesh: Arc::new(mesh), solid: Arc::default(), unplaced: None }
    }

    /// A kernel result: already a checked operand.
    fn checked(solid: Solid) -> NodeMesh {
        NodeMesh { mesh: solid.shared().clone(), solid: Arc::new(OnceLock::from(solid)), unplaced: None }
    }

    /// The mesh as an operand, checked on first use (an error names it `operand`).
    fn solid(&self, operand: Operand) -> Result<Solid, BooleanError> {
        if let Some(s) = self.solid.get() {
            return Ok(s.clone());
        }
        let s = Solid::from_shared(self.mesh.clone(), operand)?;
        Ok(self.solid.get_or_init(|| s).clone())
    }
}

/// What a node's build made: a plain mesh, or a boolean result that is already a checked operand,
/// either in place or in its operands' common frame ([`common_frame`]).
enum Made {
    Mesh(Mesh),
    Solid(Solid),
    /// A result made in the common frame of operands turned alike, and the transform that places it.
    Framed(Solid, Transform),
}

type Key = u128;

/// A node's deferred build: its local mesh and warnings, run only on a cache miss.
type Build<'a> = Box<dyn FnOnce() -> Result<(Made, Vec<String>), EvalError> + 'a>;

/// Evaluates scenes, keeping a cache of node meshes between calls.
#[derive(Debug, Default)]
pub struct Evaluator {
    cache: HashMap<Key, Entry>,
    /// Total cache misses over this evaluator's life.
    total_evaluated: u64,
}

/// State of one evaluation pass.
struct Pass<'a> {
    base_dir: &'a Path,
    control: &'a EvalControl,
    next_tag: u32,
    touched: HashSet<Key>,
    stats: EvalStats,
    warnings: Vec<String>,
}

impl Evaluator {
    /// An evaluator with an empty cache.
    pub fn new() -> Evaluator {
        Evaluator::default()
    }

    /// Number of node builds (cache misses) since this evaluator was made.
    pub fn total_evaluated(&self) -> u64 {
        self.total_evaluated
    }

    /// Number of cached meshes.
    pub fn cached(&self) -> usize {
        self.cache.len()
    }

    /// Evaluates `scene`; import paths are relative to `base_dir` (the scene file's directory).
    pub fn evaluate(&mut self, scene: &Scene, base_dir: &Path) -> Result<Evaluation, SceneError> {
        self.evaluate_with(scene, base_dir, &EvalControl::new())
    }

    /// [`evaluate`](Self::evaluate), reporting progress to `control` and stopping with
    /// [`SceneError::Cancelled`] at the first node boundary after `control.cancel()`. The cache
    /// stays valid after a cancel: built entries are kept, unused ones are pruned only by a
    /// pass that completes.
    pub fn evaluate_with(
        &mut self,
        scene: &Scene,
        base_dir: &Path,
        control: &EvalControl,
    ) -> Result<Evaluation, SceneError> {
        control.done.store(0, Ordering::Relaxed);
        control.total.store(scene.nodes.iter().map(count_nodes).sum(), Ordering::Relaxed);
        control.set_current("");
        let mut pass = Pass {
            base_dir,
            control,
            next_tag: 1,
            touched: HashSet::new(),
            stats: EvalStats::default(),
            warnings: Vec::new(),
        };
        let mut nodes = Vec::new();
        let mut merged = Mesh::new();
        for (i, node) in scene.nodes.iter().enumerate() {
            let path = format!("nodes[{i}]");
            let (_, NodeMesh { mesh, .. }) = self.node(node, &path, None, &mut pass)?;
            if node.visible {
                merged.append(&mesh);
                nodes.push(TopLevelMesh { index: i, name: node.name.clone(), mesh });
            }
        }
        let touched = pass.touched;
        self.cache.retain(|k, _| touched.contains(k));
        Ok(Evaluation { nodes, merged, stats: pass.stats, warnings: pass.warnings })
    }

    /// Key and mesh (in the parent's frame) of `node`.
    fn node(
        &mut self,
        node: &Node,
        path: &str,
        inherited: Option<Color>,
        pass: &mut Pass,
    ) -> Result<(Key, NodeMesh), SceneError> {
        pass.control.check()?;
        let color = node.color.or(inherited);
        let label = format!("{path} {:?}", node.name);
        let fail = |source: EvalError| SceneError::Eval { node: label.clone(), source: Box::new(source) };
        let mut h = KeyHasher::default();
        serde_hash(&mut h, &node.transform);
        serde_hash(&mut h, &node.clip);
        let build: Build<'_> = match &node.kind {
            NodeKind::Body(body) => {
                let tag = pass.take_tag();
                let material = material(&node.name, color);
                ("body", tag, &material.name, material.color.map(f32::to_bits)).hash(&mut h);
                serde_hash(&mut h, body);
                Box::new(move || Ok((Made::Mesh(build_body(body, tag, material)?), Vec::new())))
            }
            NodeKind::Import(import) => {
                let tag = pass.take_tag();
                let material = material(&node.name, color);
                ("import", tag, &material.name, material.color.map(f32::to_bits)).hash(&mut h);
                serde_hash(&mut h, import);
                let file = resolve(pass.base_dir, &import.path);
                let bytes = std::fs::read(&file)
                    .map_err(|source| fail(EvalError::ImportFile { file: file.clone(), source }))?;
                (&file, &bytes).hash(&mut h);
                Box::new(move || {
                    let (mesh, warnings) = build_import(import, &file, &bytes, tag, material)?;
                    Ok((Made::Mesh(mesh), warnings))
                })
            }
            NodeKind::Composite(c) => {
                ("composite", c.op).hash(&mut h);
                let mut children = Vec::with_capacity(c.children.len());
                for (j, child) in c.children.iter().enumerate() {
                    let (k, m) = self.node(child, &format!("{path}.composite.children[{j}]"), color, pass)?;
                    k.hash(&mut h);
                    children.push(m);
                }
                let op = c.op;
                let control: &EvalControl = pass.control;
                let cancel = &control.cancel;
                Box::new(move || combine(op, &children, cancel))
            }
        };
        let key = h.finish128();
        pass.touched.insert(key);
        if let Some(entry) = self.cache.get(&key) {
            pass.control.done.fetch_add(1, Ordering::Relaxed);
            pass.stats.reused += 1;
            pass.warnings.extend(entry.warnings.iter().map(|w| format!("{label}: {w}")));
            return Ok((key, entry.node.clone()));
        }
        pass.control.check()?;
        pass.control.set_current(&label);
        let (made, mut warnings) = build().map_err(|e| match e {
            EvalError::Boolean(BooleanError::Cancelled) => SceneError::Cancelled,
            e => fail(e),
        })?;
        let clipped = match (made, &node.clip) {
            (Made::Solid(solid), None) => NodeMesh::checked(solid),
            // Placed, the result keeps its frame: a parent whose other operands are turned alike
            // combines it there too.
            (Made::Framed(solid, place), None) => {
                let mut placed = NodeMesh::new(solid.mesh().transformed(&place.matrix()));
                placed.unplaced = Some(Arc::new(Unplaced { node: NodeMesh::checked(solid), transform: place }));
                placed
            }
            (made, Some(plane)) => {
                let local = match made {
                    Made::Solid(solid) => solid.into_mesh(),
                    Made::Framed(solid, place) => solid.mesh().transformed(&place.matrix()),
                    Made::Mesh(mesh) => mesh,
                };
                let cut = plane.apply(&local).map_err(|e| fail(e.into()))?;
                if cut.is_empty() && !local.is_empty() {
                    warnings.push("the clip plane removes the whole solid; flip `keep` or move the plane".into());
                }
                NodeMesh::new(cut)
            }
            (Made::Mesh(mesh), None) => NodeMesh::new(mesh),
        };
        let built = if node.transform.is_identity() {
            clipped
        } else {
            let mut placed = NodeMesh::new(clipped.mesh.transformed(&node.transform.matrix()));
            if node.transform.rotate.matrix() != DMat3::IDENTITY {
                placed.unplaced = Some(Arc::new(Unplaced { node: clipped, transform: node.transform }));
            }
            placed
        };
        Ok((key, self.store(key, built, warnings, path, &label, pass)))
    }

    /// Caches a node's freshly built mesh and records the build in `pass`.
    fn store(
        &mut self,
        key: Key,
        built: NodeMesh,
        warnings: Vec<String>,
        path: &str,
        label: &str,
        pass: &mut Pass,
    ) -> NodeMesh {
        pass.warnings.extend(warnings.iter().map(|w| format!("{label}: {w}")));
        self.cache.insert(key, Entry { node: built.clone(), warnings: warnings.into() });
        self.total_evaluated += 1;
        pass.stats.evaluated.push(path.to_string());
        pass.control.done.fetch_add(1, Ordering::Relaxed);
        pass.control.set_current("");
        built
    }
}

impl Pass<'_> {
    fn take_tag(&mut self) -> SourceTag {
        let t = SourceTag(self.next_tag);
        self.next_tag += 1;
        t
    }
}

fn material(name: &str, color: Option<Color>) -> Material {
    Material { name: name.to_string(), color: color.unwrap_or(Color::DEFAULT).rgba() }
}

fn build_body(body: &Body, tag: SourceTag, material: Material) -> Result<Mesh, EvalError> {
    let options = RevolveOptions {
        segments: body.segments.get(),
        sweep: body.sweep.map(|s| s.degrees()),
        tag,
        ..RevolveOptions::default()
    };
    let mesh = match &body.source {
        BodySource::Preset(spec) => {
            let params = PresetParams {
                width: spec.width.map(|w| w.get()),
                height: spec.height.map(|h| h.get()),
                params: spec.params.clone(),
            };
            revolve(&preset(&spec.name, &params)?, &options)?
        }
        BodySource::Profile(profile) => revolve(profile, &options)?,
        BodySource::Composition(shape) => revolve_composition(shape, &options)?,
    };
    Ok(mesh.retagged(tag, material))
}

fn build_import(
    import: &Import,
    file: &Path,
    bytes: &[u8],
    tag: SourceTag,
    material: Material,
) -> Result<(Mesh, Vec<String>), EvalError> {
    let format = Format::from_path(file)?;
    let options = ImportOptions { weld: import.weld.map(|w| w.get()) };
    let imported = read_mesh_bytes(format, bytes, file, &options)?;
    Ok((imported.mesh.retagged(tag, material), imported.warnings))
}

/// The boolean of a composite's operands, skipping the kernel where bounding boxes decide.
fn combine(op: Op, children: &[NodeMesh], cancel: &AtomicBool) -> Result<(Made, Vec<String>), EvalError> {
    let materials: BTreeMap<SourceTag, Material> =
        children.iter().flat_map(|c| c.mesh.materials.iter().map(|(t, m)| (*t, m.clone()))).collect();
    let nonempty: Vec<&NodeMesh> = children.iter().filter(|c| !c.mesh.is_empty()).collect();
    let apart = |a: &NodeMesh, b: &NodeMesh| !a.mesh.bbox().overlaps(&b.mesh.bbox());
    // The kernel on checked operands; an error about an operand names its index in `operands`.
    let kernel = |operands: &[&NodeMesh]| -> Result<Made, EvalError> {
        let boolean = |operands: &[&NodeMesh], op: Op| {
            let solids =
                operands.iter().enumerate().map(|(i, c)| c.solid(Operand::Index(i))).collect::<Result<Vec<_>, _>>()?;
            Solid::boolean_n_cancellable(&solids, op, cancel)
        };
        if let Some((framed, place)) = common_frame(operands) {
            return Ok(Made::Framed(boolean(&framed.iter().map(|c| c.as_ref()).collect::<Vec<_>>(), op)?, place));
        }
        // Checked here, so that an error about an operand names its index among all of them.
        for (i, c) in operands.iter().enumerate() {
            c.solid(Operand::Index(i))?;
        }
        let Some(grouped) = turned_alike_combined(op, operands, boolean)? else {
            return Ok(Made::Solid(boolean(operands, op)?));
        };
        let empty = |c: &NodeMesh| c.mesh.is_empty();
        if (op == Op::Intersection && grouped.iter().any(empty)) || (op == Op::Difference && empty(&grouped[0])) {
            return Ok(Made::Mesh(Mesh::new()));
        }
        let rest: Vec<&NodeMesh> = grouped.iter().filter(|c| !empty(c)).collect();
        Ok(match rest.as_slice() {
            [one] => Made::Mesh(Mesh::clone(&one.mesh)),
            _ => Made::Solid(boolean(&rest, op)?),
        })
    };
    let mut out = match op {
        Op::Union => {
            let all_apart = nonempty.iter().enumerate().all(|(i, a)| nonempty.iter().skip(i + 1).all(|b| apart(a, b)));
            if all_apart {
                Made::Mesh(concat(&nonempty))
            } else {
                kernel(&nonempty)?
            }
        }
        Op::Intersection => {
            let any_apart = nonempty.iter().enumerate().any(|(i, a)| nonempty.iter().skip(i + 1).any(|b| apart(a, b)));
            if children.iter().any(|c| c.mesh.is_empty()) || any_apart || nonempty.is_empty() {
                Made::Mesh(Mesh::new())
            } else if nonempty.len() == 1 {
                Made::Mesh(concat(&nonempty))
            } else {
                kernel(&nonempty)?
            }
        }
        Op::Difference => match children.first() {
            None => Made::Mesh(Mesh::new()),
            Some(first) if first.mesh.is_empty() => Made::Mesh(Mesh::new()),
            Some(first) => {
                let cutters: Vec<&NodeMesh> =
                    children.iter().skip(1).filter(|c| !c.mesh.is_empty() && !apart(first, c)).collect();
                if cutters.is_empty() {
                    Made::Mesh(Mesh::clone(&first.mesh))
                } else {
                    kernel(&std::iter::once(first).chain(cutters).collect::<Vec<_>>())?
                }
            }
        },
    };
    let (tags, empty) = match &out {
        Made::Mesh(m) => (&m.tags, m.is_empty()),
        Made::Solid(s) | Made::Framed(s, _) => (&s.mesh().tags, s.mesh().is_empty()),
    };
    let used: HashSet<SourceTag> = tags.iter().copied().collect();
    let materials = materials.into_iter().filter(|(t, _)| used.contains(t)).collect();
    match &mut out {
        Made::Mesh(m) => m.materials = materials,
        Made::Solid(s) | Made::Framed(s, _) => s.set_materials(materials),
    }
    let mut warnings = Vec::new();
    if empty && children.iter().any(|c| !c.mesh.is_empty()) {
        let what = match op {
            Op::Union => "union",
            Op::Intersection => "intersection",
            Op::Difference => "difference",
        };
        warnings.push(format!("the {what} of its children is empty"));
    }
    Ok((out, warnings))
}

/// For a boolean whose operands are not all turned alike ([`common_frame`]) but some are: the
/// operands with each group turned by one rotation combined first, in its common frame, and placed;
/// `None` when no two operands are turned alike. The groups come in the order of their first
/// operands, so a difference's first operand stays first.
///
/// Set-wise it is the same boolean: a union (intersection) of the groups' unions (intersections),
/// and for a difference, its first operand less the others of its group, less the union of each
/// other group. What changes is that the operands built to line up (a bore flush with its
/// cylinder, both turned alike, beside a cross bore that is not) meet in the kernel as built.
/// `boolean(operands, op)` is the kernel on checked operands.
fn turned_alike_combined(
    op: Op,
    operands: &[&NodeMesh],
    boolean: impl Fn(&[&NodeMesh], Op) -> Result<Solid, BooleanError>,
) -> Result<Option<Vec<NodeMesh>>, BooleanError> {
    // Each group with its rotation (`None`: an operand that is not turned, alone).
    let mut groups: Vec<(Option<DMat3>, Vec<&NodeMesh>)> = Vec::new();
    for &c in operands {
        let turn = c.unplaced.as_ref().map(|u| u.transform.rotate.matrix());
        match groups.iter_mut().find(|(t, _)| turn.is_some() && *t == turn) {
            Some((_, g)) => g.push(c),
            None => groups.push((turn, vec![c])),
        }
    }
    if groups.iter().all(|(_, g)| g.len() < 2) {
        return Ok(None);
    }
    let mut out = Vec::with_capacity(groups.len());
    for (k, (_, g)) in groups.iter().enumerate() {
        match common_frame(g) {
            Some((framed, place)) if g.len() > 1 => {
                // A difference's subtrahends turned alike are one subtrahend: their union.
                let op = if op == Op::Difference && k > 0 { Op::Union } else { op };
                let made = boolean(&framed.iter().map(|c| c.as_ref()).collect::<Vec<_>>(), op)?;
                out.push(NodeMesh::new(made.mesh().transformed(&place.matrix())));
            }
            _ => out.extend(g.iter().map(|&c| c.clone())),
        }
    }
    Ok(Some(out))
}

/// The operands of a boolean in the frame they share, and the transform that places a result made
/// there, when every operand is turned by one rotation (the same matrix).
///
/// Why: bodies built to line up (a bore flush with its cylinder's caps) stop lining up to the last
/// bit once each is rotated and rounded on its own, and the exact boolean of the rounded solids
/// keeps what the rounding made, such as slabs an ulp thick over a bore's ends. Unturned, the
/// operands meet as they were built; the result is turned once, after. The frame is the first
/// operand's unrotated one: each operand keeps its own scale, and its translation relative to the
/// first, turned back (none, exactly, when the two are equal), so the kernel sees only scales and
/// translations, which keep axis-aligned planes aligned.
fn common_frame<'a>(operands: &[&'a NodeMesh]) -> Option<(Vec<Cow<'a, NodeMesh>>, Transform)> {
    let unplaced: Vec<&Unplaced> = operands.iter().map(|c| c.unplaced.as_deref()).collect::<Option<_>>()?;
    let first = unplaced.first()?.transform;
    let turn = first.rotate.matrix();
    if unplaced.iter().any(|u| u.transform.rotate.matrix() != turn) {
        return None;
    }
    let origin = DVec3::from_array(first.translate);
    let framed = unplaced
        .iter()
        .map(|u| {
            let at = DVec3::from_array(u.transform.translate);
            // A rotation's inverse is its transpose (exactly so for quarter turns).
            let offset = if at == origin { DVec3::ZERO } else { turn.transpose() * (at - origin) };
            let local = Transform { translate: offset.to_array(), scale: u.transform.scale, ..Transform::IDENTITY };
            if local.is_identity() {
                Cow::Borrowed(&u.node)
            } else {
                Cow::Owned(NodeMesh::new(u.node.mesh.transformed(&local.matrix())))
            }
        })
        .collect();
    Some((framed, Transform { translate: first.translate, rotate: first.rotate, scale: Scale::ONE }))
}

fn concat(meshes: &[&NodeMesh]) -> Mesh {
    let mut out = Mesh::new();
    for m in meshes {
        out.append(&m.mesh);
    }
    out
}

/// Hashes a value through its JSON form, which is deterministic for our types (struct fields in
/// declaration order, maps sorted).
fn serde_hash<T: serde::Serialize>(h: &mut KeyHasher, value: &T) {
    match serde_json::to_vec(value) {
        Ok(bytes) => bytes.hash(h),
        // Cannot happen for scene types; hashing the error still keeps keys deterministic.
        Err(e) => e.to_string().hash(h),
    }
}

/// Two independent 64-bit SipHashes: a 128-bit key, so that collisions are not a concern.
struct KeyHasher(DefaultHasher, DefaultHasher);

impl Default for KeyHasher {
    fn default() -> Self {
        let mut b = DefaultHasher::new();
        0x9e37_79b9_7f4a_7c15u64.hash(&mut b);
        KeyHasher(DefaultHasher::new(), b)
    }
}

impl KeyHasher {
    fn finish128(&self) -> u128 {
        (u128::from(self.0.finish()) << 64) | u128::from(self.1.finish())
    }
}

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0.finish() ^ self.1.finish()
    }
    fn write(&mut self, bytes: &[u8]) {
        self.0.write(bytes);
        self.1.write(bytes);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Body, Composite, Segments};

    /// A union of two overlapping bodies next to a third body: four nodes, one kernel call.
    fn scene() -> Scene {
        let body =
            |name: &str, preset: &str| Node::new(name, NodeKind::Body(Body::preset(preset, Segments::default())));
        let mut scene = Scene::default();
        let union = Composite { op: Op::Union, children: vec![body("a", "sphere"), body("b", "cylinder")] };
        scene.nodes.push(Node::new("u", NodeKind::Composite(union)));
        scene.nodes.push(body("c", "cone"));
        scene
    }

    #[test]
    fn progress_counts_every_node_and_a_cancelled_control_stops_before_building() {
        let scene = scene();
        let control = EvalControl::new();
        let mut ev = Evaluator::new();
        ev.evaluate_with(&scene, Path::new("."), &control).unwrap();
        assert_eq!(control.progress(), EvalProgress { done: 4, total: 4, current: String::new() });

        let cancelled = EvalControl::new();
        cancelled.cancel();
        let mut fresh = Evaluator::new();
        let err = fresh.evaluate_with(&scene, Path::new("."), &cancelled).unwrap_err();
        assert!(matches!(err, SceneError::Cancelled), "{err:?}");
        assert_eq!((fresh.total_evaluated(), fresh.cached()), (0, 0));
        assert_eq!(cancelled.progress().done, 0);
    }

    #[test]
    fn operands_are_checked_once_and_composite_results_not_at_all() {
        let scene = scene();
        let mut ev = Evaluator::new();
        let first = ev.evaluate(&scene, Path::new(".")).unwrap();
        // The union's result came from the kernel as a checked solid; its two bodies were checked as
        // operands; the lone cone was never an operand, so it was never checked.
        let checked = ev.cache.values().filter(|e| e.node.solid.get().is_some()).count();
        assert_eq!((ev.cache.len(), checked), (4, 3));
        let union = ev.cache.values().find(|e| Arc::ptr_eq(&e.node.mesh, &first.nodes[0].mesh)).expect("union entry");
        let solid = union.node.solid.get().expect("the union's result is a solid");
        assert!(Arc::ptr_eq(solid.shared(), &union.node.mesh));
        assert!(first.nodes[0].mesh.validity().is_solid());
    }

    #[test]
    fn the_cache_stays_correct_whenever_a_pass_is_cancelled() {
        let scene = scene();
        let reference = Evaluator::new().evaluate(&scene, Path::new(".")).unwrap();
        // Cancel from another thread after a varying head start, so passes stop at different nodes
        // (or not at all); whatever was cached, the next full pass must give the reference result.
        for spin in [0u32, 10, 1_000, 100_000, 10_000_000] {
            let mut ev = Evaluator::new();
            let control = EvalControl::new();
            let result = std::thread::scope(|s| {
                s.spawn(|| {
                    for i in 0..spin {
                        std::hint::black_box(i);
                    }
                    control.cancel();
                });
                ev.evaluate_with(&scene, Path::new("."), &control)
            });
            assert!(matches!(result, Ok(_) | Err(SceneError::Cancelled)), "{result:?}");
            let again = ev.evaluate(&scene, Path::new(".")).unwrap();
            assert_eq!(again.merged, reference.merged, "after a cancel with head start {spin}");
            assert_eq!(again.stats.reused + again.stats.evaluated.len(), 4);
        }
    }
}
