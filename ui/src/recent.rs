//! The list of recently opened or saved scene files: the last [`LIMIT`], newest first, kept as
//! JSON in the user's config directory (`$XDG_CONFIG_HOME/lathe/recent.json`, else
//! `~/.config/lathe/recent.json`) and written atomically (a temporary file renamed over the old
//! one), so a crash mid-write never leaves a half list. A broken list is ignored with a message and
//! replaced on the next change.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Most files remembered.
pub const LIMIT: usize = 10;

/// The file name inside the config directory.
const FILE_NAME: &str = "recent.json";

/// Recent scene files, newest first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecentFiles {
    paths: Vec<PathBuf>,
    /// Where the list is stored; `None` keeps it in memory only (tests, no home directory).
    store: Option<PathBuf>,
}

impl RecentFiles {
    /// An empty list that is never written.
    pub fn in_memory() -> RecentFiles {
        RecentFiles::default()
    }

    /// The config directory: `$XDG_CONFIG_HOME/lathe`, else `$HOME/.config/lathe`; `None` without either.
    pub fn default_dir() -> Option<PathBuf> {
        let nonempty = |v: &str| std::env::var_os(v).filter(|s| !s.is_empty()).map(PathBuf::from);
        nonempty("XDG_CONFIG_HOME")
            .map(|d| d.join("lathe"))
            .or_else(|| nonempty("HOME").map(|h| h.join(".config/lathe")))
    }

    /// The list stored in `dir` (empty if there is none yet), and a message if the stored file
    /// could not be used.
    pub fn load(dir: &Path) -> (RecentFiles, Option<String>) {
        let store = dir.join(FILE_NAME);
        let mut list = RecentFiles { paths: Vec::new(), store: Some(store.clone()) };
        let text = match std::fs::read_to_string(&store) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return (list, None),
            Err(e) => return (list, Some(format!("recent files list {} ignored: {e}", store.display()))),
        };
        match parse(&text) {
            Ok(paths) => {
                list.paths = paths;
                (list, None)
            }
            Err(e) => (list, Some(format!("recent files list {} is broken and was ignored: {e}", store.display()))),
        }
    }

    /// The files, newest first.
    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }

    /// Puts `path` first (absolute, once), drops the oldest beyond [`LIMIT`], and stores the list.
    pub fn add(&mut self, path: &Path) -> Result<(), String> {
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        self.paths.retain(|p| *p != path);
        self.paths.insert(0, path);
        self.paths.truncate(LIMIT);
        self.store()
    }

    /// Forgets `path` (it no longer opens) and stores the list.
    pub fn remove(&mut self, path: &Path) -> Result<(), String> {
        self.paths.retain(|p| p != path);
        self.store()
    }

    fn store(&self) -> Result<(), String> {
        let Some(file) = &self.store else {
            return Ok(());
        };
        let files: Vec<serde_json::Value> =
            self.paths.iter().map(|p| p.to_string_lossy().into_owned().into()).collect();
        let text = serde_json::json!({ "version": 1, "files": files }).to_string();
        write_atomically(file, text.as_bytes())
            .map_err(|e| format!("cannot store the recent files list {}: {e}", file.display()))
    }
}

fn parse(text: &str) -> Result<Vec<PathBuf>, String> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let files = value.get("files").and_then(|f| f.as_array()).ok_or("no `files` array")?;
    let mut out = Vec::new();
    for f in files.iter().take(LIMIT) {
        out.push(PathBuf::from(f.as_str().ok_or("an entry of `files` is not a string")?));
    }
    Ok(out)
}

/// Writes `bytes` to a temporary file beside `file`, then renames it over `file`.
fn write_atomically(file: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = file.with_extension(format!("json.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, file)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lathe-ui-recent-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn keeps_the_last_ten_newest_first_once_each_across_loads() {
        let d = dir("ten");
        let (mut r, msg) = RecentFiles::load(&d);
        assert_eq!((r.paths().len(), msg), (0, None));
        for i in 0..12 {
            r.add(&d.join(format!("s{i}.json"))).unwrap();
        }
        r.add(&d.join("s5.json")).unwrap();
        let (back, msg) = RecentFiles::load(&d);
        assert_eq!(msg, None);
        assert_eq!(back.paths().len(), LIMIT);
        assert_eq!(back.paths()[0], d.join("s5.json"));
        assert_eq!(back.paths()[1], d.join("s11.json"));
        assert_eq!(back.paths().iter().filter(|p| p.ends_with("s5.json")).count(), 1);
        assert!(!back.paths().contains(&d.join("s1.json")));
        assert_eq!(back, r);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_broken_list_is_ignored_with_a_message_and_replaced() {
        let d = dir("broken");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(FILE_NAME), "{\"files\": [3").unwrap();
        let (mut r, msg) = RecentFiles::load(&d);
        assert!(r.paths().is_empty());
        assert!(msg.is_some_and(|m| m.contains("broken")));
        r.add(Path::new("/x/a.json")).unwrap();
        assert_eq!(RecentFiles::load(&d).0.paths(), [PathBuf::from("/x/a.json")]);
        let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()).collect();
        assert_eq!(leftovers.len(), 1, "no temporary file is left behind");
        let _ = std::fs::remove_dir_all(&d);
    }
}
