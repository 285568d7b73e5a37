//! The Stanford bunny from the npm package `bunny` (`{positions, cells}`), read through `node`.
//!
//! `bash tests/run.sh` installs the package into `tests/node_modules`. Node prints every f64 in its
//! shortest round-trip form, so the mesh arrives bit for bit.

use std::path::Path;
use std::process::Command;

use glam::DVec3;

use crate::mesh::{Mesh, SourceTag};

use super::CaseError;

/// Reads the bunny from `<node_modules>/bunny` (e.g. `tests/node_modules`).
pub fn load(node_modules: &Path) -> Result<Mesh, CaseError> {
    let dir = node_modules.join("bunny");
    if !dir.is_dir() {
        return Err(CaseError::Bunny(format!("{} is missing; run `bash tests/run.sh`", dir.display())));
    }
    let script = "const b = require(require('path').resolve(process.argv[1])); \
                  process.stdout.write(JSON.stringify({positions: b.positions, cells: b.cells}));";
    let out = Command::new("node")
        .arg("-e")
        .arg(script)
        .arg(&dir)
        .output()
        .map_err(|e| CaseError::Bunny(format!("cannot run node: {e}")))?;
    if !out.status.success() {
        return Err(CaseError::Bunny(format!("node failed: {}", String::from_utf8_lossy(&out.stderr).trim())));
    }
    parse(&out.stdout)
}

/// Parses `{positions: [[x,y,z]...], cells: [[i,j,k]...]}`.
pub fn parse(json: &[u8]) -> Result<Mesh, CaseError> {
    #[derive(serde::Deserialize)]
    struct Raw {
        positions: Vec<[f64; 3]>,
        cells: Vec<[u32; 3]>,
    }
    let raw: Raw = serde_json::from_slice(json).map_err(|e| CaseError::Bunny(format!("bad JSON: {e}")))?;
    let positions = raw.positions.into_iter().map(DVec3::from_array).collect();
    let mesh = Mesh::from_triangles(positions, raw.cells, SourceTag(3));
    mesh.check_structure().map_err(|e| CaseError::Bunny(e.to_string()))?;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_reads_positions_and_cells() {
        let m = parse(br#"{"positions": [[0,0,0],[1,0,0],[0,1,0.5]], "cells": [[0,1,2]]}"#).unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.positions[2], DVec3::new(0.0, 1.0, 0.5));
        assert!(parse(br#"{"positions": [[0,0,0]], "cells": [[0,1,2]]}"#).is_err());
    }
}
