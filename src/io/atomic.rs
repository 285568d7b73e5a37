//! Atomic file replacement: write a sibling temp file, fsync it, rename it over the target.
//!
//! A failed or interrupted write never damages an existing file: until the rename, the target is
//! untouched, and a rename within one directory is atomic on POSIX and on NTFS. When a format
//! writes several files (.gltf + .bin, .obj + .mtl) all of them are staged first and renamed only
//! once every one is complete.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::IoError;

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A complete, synced temp file waiting to be renamed over its target. Dropped uncommitted, it
/// removes its temp file.
pub(crate) struct Staged {
    target: PathBuf,
    temp: PathBuf,
    committed: bool,
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: a leftover temp file is untidy, not harmful.
            let _ = fs::remove_file(&self.temp);
        }
    }
}

fn temp_path(target: &Path) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Writes `target`'s new content to a temp file beside it with `write`, then flushes and fsyncs it.
pub(crate) fn stage(target: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<Staged, IoError> {
    let err = |source| IoError::Write { path: target.to_path_buf(), source };
    if target.is_dir() {
        return Err(err(io::Error::new(io::ErrorKind::IsADirectory, "the target is a directory")));
    }
    let temp = temp_path(target);
    let file = OpenOptions::new().write(true).create_new(true).open(&temp).map_err(err)?;
    // From here on, dropping `staged` removes the temp file on every error path.
    let staged = Staged { target: target.to_path_buf(), temp, committed: false };
    let mut out = BufWriter::with_capacity(1 << 20, file);
    write(&mut out).map_err(err)?;
    let file: File = out.into_inner().map_err(|e| err(e.into_error()))?;
    file.sync_all().map_err(err)?;
    Ok(staged)
}

/// Renames every staged file over its target, in order, and syncs the directories.
pub(crate) fn commit(mut staged: Vec<Staged>) -> Result<Vec<PathBuf>, IoError> {
    let mut written = Vec::with_capacity(staged.len());
    for s in &mut staged {
        fs::rename(&s.temp, &s.target).map_err(|source| IoError::Write { path: s.target.clone(), source })?;
        s.committed = true;
        written.push(s.target.clone());
    }
    for s in &staged {
        sync_dir(&s.target);
    }
    Ok(written)
}

/// Makes the rename durable. Not every platform can open a directory, so failure is ignored: the
/// data itself was already synced.
fn sync_dir(target: &Path) {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lathe-atomic-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).ok();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .map(|r| r.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        v.sort();
        v
    }

    #[test]
    fn failing_writer_leaves_old_file_and_no_temp() {
        let dir = scratch("fail");
        let target = dir.join("a.stl");
        fs::write(&target, b"old content").unwrap();
        let r = stage(&target, |w| {
            w.write_all(&[7u8; 3 << 20])?; // More than the buffer: real bytes reach the temp file.
            Err(io::Error::other("simulated disk full"))
        });
        assert!(matches!(r, Err(IoError::Write { .. })));
        assert_eq!(fs::read(&target).unwrap(), b"old content");
        assert_eq!(entries(&dir), vec!["a.stl".to_string()]);
    }

    #[test]
    fn uncommitted_stage_is_removed_and_target_kept() {
        let dir = scratch("drop");
        let target = dir.join("b.obj");
        fs::write(&target, b"old").unwrap();
        let s = stage(&target, |w| w.write_all(b"new")).unwrap();
        assert_eq!(entries(&dir).len(), 2);
        drop(s);
        assert_eq!(fs::read(&target).unwrap(), b"old");
        assert_eq!(entries(&dir), vec!["b.obj".to_string()]);
    }

    #[test]
    fn commit_replaces_the_target() {
        let dir = scratch("ok");
        let target = dir.join("c.stl");
        fs::write(&target, b"old").unwrap();
        let s = stage(&target, |w| w.write_all(b"new")).unwrap();
        assert_eq!(commit(vec![s]).unwrap(), vec![target.clone()]);
        assert_eq!(fs::read(&target).unwrap(), b"new");
        assert_eq!(entries(&dir), vec!["c.stl".to_string()]);
    }

    #[test]
    fn directory_target_is_refused() {
        let dir = scratch("dir");
        let target = dir.join("d.mtl");
        fs::create_dir(&target).unwrap();
        assert!(matches!(stage(&target, |w| w.write_all(b"x")), Err(IoError::Write { .. })));
    }
}
