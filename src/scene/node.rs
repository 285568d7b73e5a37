//! Scene nodes: bodies, imports and composites, each with a name, transform, colour, visibility
//! and an optional clip plane.
//!
//! In JSON a node is an object with a `name` and exactly one of `body`, `import`, `composite`:
//! `{"name": "cup", "body": {"preset": {"name": "goblet"}}, "color": [0.8, 0.1, 0.1, 1]}`.
//!
//! **Colour.** A leaf's colour is its own `color`, or else the nearest ancestor's, or else the
//! default grey. A composite's `color` only serves as that default for its children (like a
//! Blender collection colour): the triangles of a composite keep the colours of the leaves they
//! came from.
//!
//! **Visibility.** `visible: false` on a top-level node leaves it out of rendering and export. A
//! hidden node *inside* a composite still counts as an operand, like a hidden cutter of a Blender
//! boolean modifier: hiding the tool must not change the result. The editor may draw hidden
//! operands as ghosts.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::clip::ClipPlane;
use super::transform::Transform;
use crate::boolean::Op;
use crate::profile::Profile;
use crate::profile2d::{Positive, Shape2d};

/// Linear RGBA, each channel in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f32; 4]", into = "[f32; 4]")]
pub struct Color([f32; 4]);

impl Color {
    /// The default grey of leaves without a colour.
    pub const DEFAULT: Color = Color([0.8, 0.8, 0.8, 1.0]);

    /// `rgba` if every channel is in [0, 1].
    pub fn new(rgba: [f32; 4]) -> Option<Color> {
        rgba.iter().all(|c| (0.0..=1.0).contains(c)).then_some(Color(rgba))
    }

    /// The channels.
    pub fn rgba(self) -> [f32; 4] {
        self.0
    }
}

impl TryFrom<[f32; 4]> for Color {
    type Error = String;
    fn try_from(c: [f32; 4]) -> Result<Self, Self::Error> {
        Color::new(c)
            .ok_or_else(|| format!("colour {c:?} has a channel outside [0, 1]; colours are linear RGBA in [0, 1]"))
    }
}

impl From<Color> for [f32; 4] {
    fn from(c: Color) -> [f32; 4] {
        c.0
    }
}

/// Segments of a revolved body over its sweep: at least 3 (default 64).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u32", into = "u32")]
pub struct Segments(u32);

impl Segments {
    /// `n` if it is at least 3.
    pub fn new(n: u32) -> Option<Segments> {
        (n >= 3).then_some(Segments(n))
    }

    /// The count.
    pub fn get(self) -> u32 {
        self.0
    }
}

impl Default for Segments {
    fn default() -> Self {
        Segments(64)
    }
}

impl TryFrom<u32> for Segments {
    type Error = String;
    fn try_from(n: u32) -> Result<Self, Self::Error> {
        Segments::new(n).ok_or_else(|| format!("{n} segments is too few for a solid of revolution; use at least 3"))
    }
}

impl From<Segments> for u32 {
    fn from(s: Segments) -> u32 {
        s.0
    }
}

/// A partial sweep `[start, end]` in degrees, `0 < end − start ≤ 360`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 2]", into = "[f64; 2]")]
pub struct Sweep([f64; 2]);

impl Sweep {
    /// `[start, end]` if `0 < end − start ≤ 360`.
    pub fn new(start: f64, end: f64) -> Option<Sweep> {
        let d = end - start;
        (d.is_finite() && d > 0.0 && d <= 360.0).then_some(Sweep([start, end]))
    }

    /// `(start, end)` in degrees.
    pub fn degrees(self) -> (f64, f64) {
        (self.0[0], self.0[1])
    }
}

impl TryFrom<[f64; 2]> for Sweep {
    type Error = String;
    fn try_from([s, e]: [f64; 2]) -> Result<Self, Self::Error> {
        Sweep::new(s, e)
            .ok_or_else(|| format!("sweep [{s}, {e}] is empty or more than a full turn; need 0 < end - start <= 360"))
    }
}

impl From<Sweep> for [f64; 2] {
    fn from(s: Sweep) -> [f64; 2] {
        s.0
    }
}

/// A named preset with its size and parameters (see `lathe::profile::presets`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetSpec {
    /// Preset name (`goblet`, `pawn`, …).
    pub name: String,
    /// Overall width (diameter); the preset's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<Positive>,
    /// Overall height; the preset's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<Positive>,
    /// Extra named parameters.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub params: BTreeMap<String, f64>,
}

/// Where a body's profile comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum BodySource {
    /// A named preset.
    Preset(PresetSpec),
    /// An explicit profile.
    Profile(Profile),
    /// A 2D composition of shapes in the (r, h) half-plane.
    Composition(Shape2d),
}

/// A body of revolution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BodyFile", into = "BodyFile")]
pub struct Body {
    /// The profile.
    pub source: BodySource,
    /// Segments over the sweep.
    pub segments: Segments,
    /// Partial sweep; `None` is a full turn.
    pub sweep: Option<Sweep>,
}

impl Body {
    /// A full-turn body of preset `name` with default size and `segments`.
    pub fn preset(name: &str, segments: Segments) -> Body {
        let spec = PresetSpec { name: name.into(), width: None, height: None, params: BTreeMap::new() };
        Body { source: BodySource::Preset(spec), segments, sweep: None }
    }
}

/// The JSON form of [`Body`]: exactly one of `preset`, `profile`, `composition`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    preset: Option<PresetSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    profile: Option<Profile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    composition: Option<Shape2d>,
    #[serde(default)]
    segments: Segments,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sweep: Option<Sweep>,
}

impl TryFrom<BodyFile> for Body {
    type Error = String;
    fn try_from(f: BodyFile) -> Result<Self, Self::Error> {
        let source = match (f.preset, f.profile, f.composition) {
            (Some(p), None, None) => BodySource::Preset(p),
            (None, Some(p), None) => BodySource::Profile(p),
            (None, None, Some(c)) => BodySource::Composition(c),
            _ => return Err("a body needs exactly one of `preset`, `profile`, `composition`".into()),
        };
        Ok(Body { source, segments: f.segments, sweep: f.sweep })
    }
}

impl From<Body> for BodyFile {
    fn from(b: Body) -> BodyFile {
        let (mut preset, mut profile, mut composition) = (None, None, None);
        match b.source {
            BodySource::Preset(p) => preset = Some(p),
            BodySource::Profile(p) => profile = Some(p),
            BodySource::Composition(c) => composition = Some(c),
        }
        BodyFile { preset, profile, composition, segments: b.segments, sweep: b.sweep }
    }
}

/// A mesh read from a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Import {
    /// The file, relative to the scene file's directory (or absolute).
    pub path: PathBuf,
    /// Merge vertices closer than this distance; `None` merges only identical positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weld: Option<Positive>,
}

/// A boolean over any number of children.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Composite {
    /// Union, intersection, or difference (the first child minus all others).
    pub op: Op,
    /// The operands.
    #[serde(default)]
    pub children: Vec<Node>,
}

/// What a node is.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    /// A body of revolution.
    Body(Body),
    /// An imported mesh.
    Import(Import),
    /// A boolean of child nodes.
    Composite(Composite),
}

/// One node of the scene tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NodeFile", into = "NodeFile")]
pub struct Node {
    /// Name, shown in the editor and used for materials and error messages.
    pub name: String,
    /// What the node is.
    pub kind: NodeKind,
    /// Placement in the parent's frame.
    pub transform: Transform,
    /// Colour (see the module docs for inheritance).
    pub color: Option<Color>,
    /// Whether a top-level node is drawn and exported (see the module docs).
    pub visible: bool,
    /// Optional clip plane in the node's local frame.
    pub clip: Option<ClipPlane>,
}

impl Node {
    /// A visible node with identity transform, no colour and no clip.
    pub fn new(name: &str, kind: NodeKind) -> Node {
        Node { name: name.into(), kind, transform: Transform::IDENTITY, color: None, visible: true, clip: None }
    }

    /// The children of a composite, mutably; `None` for leaves.
    pub fn children_mut(&mut self) -> Option<&mut Vec<Node>> {
        match &mut self.kind {
            NodeKind::Composite(c) => Some(&mut c.children),
            _ => None,
        }
    }

    /// The children (empty for leaves).
    pub fn children(&self) -> &[Node] {
        match &self.kind {
            NodeKind::Composite(c) => &c.children,
            _ => &[],
        }
    }
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// The JSON form of [`Node`]: exactly one of `body`, `import`, `composite`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeFile {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    body: Option<Body>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    import: Option<Import>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    composite: Option<Composite>,
    #[serde(default, skip_serializing_if = "Transform::is_identity")]
    transform: Transform,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    color: Option<Color>,
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    visible: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    clip: Option<ClipPlane>,
}

impl TryFrom<NodeFile> for Node {
    type Error = String;
    fn try_from(f: NodeFile) -> Result<Self, Self::Error> {
        let kind = match (f.body, f.import, f.composite) {
            (Some(b), None, None) => NodeKind::Body(b),
            (None, Some(i), None) => NodeKind::Import(i),
            (None, None, Some(c)) => NodeKind::Composite(c),
            _ => return Err(format!("node `{}` needs exactly one of `body`, `import`, `composite`", f.name)),
        };
        Ok(Node { name: f.name, kind, transform: f.transform, color: f.color, visible: f.visible, clip: f.clip })
    }
}

impl From<Node> for NodeFile {
    fn from(n: Node) -> NodeFile {
        let (mut body, mut import, mut composite) = (None, None, None);
        match n.kind {
            NodeKind::Body(b) => body = Some(b),
            NodeKind::Import(i) => import = Some(i),
            NodeKind::Composite(c) => composite = Some(c),
        }
        NodeFile {
            name: n.name,
            body,
            import,
            composite,
            transform: n.transform,
            color: n.color,
            visible: n.visible,
            clip: n.clip,
        }
    }
}
