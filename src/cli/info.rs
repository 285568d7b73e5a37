//! `lathe info FILE [--json]`: the validity report of a mesh file.

use std::path::PathBuf;

use lathe::Validity;

use super::{read_input, CliResult};

/// Arguments of `lathe info`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mesh file (.glb .gltf .obj .stl).
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Merge vertices closer than EPS on import (default: only bitwise-equal positions).
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f64>,
}

/// Runs `lathe info`.
pub fn run(args: Args) -> CliResult {
    let mesh = read_input(&args.file, args.weld)?;
    let v = mesh.validity();
    if args.json {
        println!("{}", report_json(&v));
    } else {
        print!("{}", report_text(&v));
    }
    Ok(())
}

/// The JSON report: the keys `triangles, vertices, closed, manifold, oriented, volume, area, genus,
/// components, bbox` (checked by tests and later issues), plus details.
pub fn report_json(v: &Validity) -> serde_json::Value {
    let bbox = if v.bbox.is_empty() {
        serde_json::Value::Null
    } else {
        serde_json::json!({ "min": v.bbox.min.to_array(), "max": v.bbox.max.to_array() })
    };
    serde_json::json!({
        "triangles": v.triangles,
        "vertices": v.vertices,
        "closed": v.closed(),
        "manifold": v.manifold(),
        "oriented": v.oriented(),
        "volume": v.volume,
        "area": v.area,
        "genus": v.genus,
        "components": v.components,
        "bbox": bbox,
        "boundary_edges": v.boundary_edges,
        "nonmanifold_edges": v.nonmanifold_edges,
        "nonmanifold_vertices": v.nonmanifold_vertices,
        "misoriented_edges": v.misoriented_edges,
        "degenerate_triangles": v.degenerate_triangles,
        "euler": v.euler,
    })
}

/// The human-readable report, one fact per line.
pub fn report_text(v: &Validity) -> String {
    let mut s = String::new();
    let mut line = |k: &str, val: String| s.push_str(&format!("{k:<12} {val}\n"));
    line("triangles", v.triangles.to_string());
    line("vertices", v.vertices.to_string());
    line(
        "closed",
        match v.first_boundary_vertex {
            None => "yes".into(),
            Some(at) => format!("no: {} boundary edges, first at vertex {at}", v.boundary_edges),
        },
    );
    line(
        "manifold",
        if v.manifold() {
            "yes".into()
        } else {
            format!("no: {} non-manifold edges, {} pinched vertices", v.nonmanifold_edges, v.nonmanifold_vertices)
        },
    );
    line(
        "oriented",
        match v.first_misoriented_vertex {
            None => "yes".into(),
            Some(at) => format!("no: {} flipped edges, first at vertex {at}", v.misoriented_edges),
        },
    );
    line("degenerate", v.degenerate_triangles.to_string());
    line("volume", format!("{}", v.volume));
    line("area", format!("{}", v.area));
    line("genus", v.genus.map_or("undefined (not a closed manifold)".into(), |g| g.to_string()));
    line("components", v.components.to_string());
    if v.bbox.is_empty() {
        line("bbox", "empty".into());
    } else {
        line("bbox", format!("{:?} .. {:?}", v.bbox.min.to_array(), v.bbox.max.to_array()));
    }
    s
}
