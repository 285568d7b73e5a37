//! Scene files: JSON with a `version`, strict fields, errors with path and line, atomic saves.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::error::SceneError;
use super::locate::{display, line_of, Seg};
use super::node::{Node, NodeKind};
use super::Scene;

/// Parses a scene; import paths are checked relative to `base_dir`.
pub(super) fn parse(text: &str, base_dir: &Path) -> Result<Scene, SceneError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let inner = e.inner();
        let mut message = inner.to_string();
        // serde_json appends " at line L column C"; we report them apart.
        if let Some(i) = message.rfind(" at line ") {
            message.truncate(i);
        }
        let path = e.path().to_string();
        SceneError::Invalid { path, line: inner.line(), column: inner.column(), message }
    })?;
    check_imports(text, &scene.nodes, base_dir, &mut vec![Seg::Key("nodes".into())])?;
    check_views(text, &scene)?;
    Ok(scene)
}

/// Cameras and the light must be usable, camera names unique, and the active camera defined.
fn check_views(text: &str, scene: &Scene) -> Result<(), SceneError> {
    let line = |path: &[Seg]| line_of(text, path).unwrap_or(0);
    for (i, camera) in scene.cameras.iter().enumerate() {
        let path = [Seg::Key("cameras".into()), Seg::Index(i)];
        let problem = match camera.check() {
            Err(e) => Some(e.to_string()),
            Ok(()) if scene.cameras[..i].iter().any(|c| c.name == camera.name) => {
                Some(format!("camera name {:?} is used twice; give each camera its own name", camera.name))
            }
            Ok(()) => None,
        };
        if let Some(message) = problem {
            return Err(SceneError::View { path: display(&path), line: line(&path), message });
        }
    }
    if let Some(light) = &scene.light {
        if let Err(e) = light.check() {
            let path = [Seg::Key("light".into())];
            return Err(SceneError::View { path: display(&path), line: line(&path), message: e.to_string() });
        }
    }
    if let Some(name) = &scene.active_camera {
        if !scene.cameras.iter().any(|c| &c.name == name) {
            let known = scene.cameras.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ");
            return Err(SceneError::UnknownCamera {
                name: name.clone(),
                line: line(&[Seg::Key("active_camera".into())]),
                known: if known.is_empty() { "none".into() } else { known },
            });
        }
    }
    Ok(())
}

/// Every import file must exist (checked at load so the message can point at the line).
fn check_imports(text: &str, nodes: &[Node], base_dir: &Path, path: &mut Vec<Seg>) -> Result<(), SceneError> {
    for (i, node) in nodes.iter().enumerate() {
        path.push(Seg::Index(i));
        match &node.kind {
            NodeKind::Import(import) => {
                let resolved = resolve(base_dir, &import.path);
                if !resolved.is_file() {
                    path.extend([Seg::Key("import".into()), Seg::Key("path".into())]);
                    return Err(SceneError::MissingImport {
                        path: display(path),
                        line: line_of(text, path).unwrap_or(0),
                        file: import.path.clone(),
                        resolved,
                    });
                }
            }
            NodeKind::Composite(c) => {
                path.extend([Seg::Key("composite".into()), Seg::Key("children".into())]);
                check_imports(text, &c.children, base_dir, path)?;
                path.truncate(path.len() - 2);
            }
            NodeKind::Body(_) => {}
        }
        path.pop();
    }
    Ok(())
}

/// `file` relative to `base_dir` unless it is absolute.
pub(super) fn resolve(base_dir: &Path, file: &Path) -> PathBuf {
    if file.is_absolute() {
        file.to_path_buf()
    } else {
        base_dir.join(file)
    }
}

/// Reads and parses the scene file at `path`.
pub(super) fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = fs::read_to_string(path).map_err(|source| SceneError::Read { file: path.to_path_buf(), source })?;
    parse(&text, &base_dir_of(path))
}

/// The directory import paths of the scene file at `path` are relative to.
pub(super) fn base_dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `text` to `path` through a temporary file in the same directory, fsynced and renamed
/// over the target: a failure at any step leaves the old file as it was.
pub(super) fn save_text(text: &str, path: &Path) -> Result<(), SceneError> {
    let err = |source| SceneError::Write { file: path.to_path_buf(), source };
    let name = path.file_name().ok_or_else(|| err(std::io::Error::other("the path names no file")))?;
    let dir = base_dir_of(path);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let written = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        // Best effort: the temporary file may not exist if creating it failed.
        let _ = fs::remove_file(&tmp);
        return Err(err(e));
    }
    // Make the rename itself durable; not every platform can open a directory, so this is best effort.
    if let Ok(d) = fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}
