//! Driving the manifold3d oracle (`tests/oracle/manifold_oracle.py`, embedded here so that it runs
//! from any directory): one Python process per batch of cases, meshes exchanged bit for bit.
//!
//! The batch file format is documented in the script: magic `LATHEMB1`, a case count, then per case
//! a name and two meshes as little-endian `u64` counts, `f64` positions and `u32` triangles.
//! Results come back as one JSON object per line.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;

use crate::boolean::Op;
use crate::mesh::{Mesh, SourceTag};

/// The oracle script.
pub const SCRIPT: &str = include_str!("../../tests/oracle/manifold_oracle.py");

/// The batch file's magic bytes.
pub const MAGIC: &[u8; 8] = b"LATHEMB1";

/// Why the oracle gave no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OracleError {
    /// python3 or manifold3d is not installed.
    #[error("the manifold3d oracle is not available ({0}); run `bash tests/run.sh`")]
    Missing(String),
    /// The script failed.
    #[error("the manifold3d oracle failed: {0}")]
    Failed(String),
    /// A temporary file could not be written or read.
    #[error("oracle exchange file: {0}")]
    Io(String),
    /// The script's output or a batch file is malformed.
    #[error("cannot parse oracle data: {0}")]
    Parse(String),
}

/// manifold3d's report on one input mesh.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct InputReport {
    /// Case index in the batch.
    pub case: usize,
    /// Case name.
    pub name: String,
    /// "a" or "b".
    pub mesh: String,
    /// manifold3d's status ("NoError" when it accepted the mesh).
    pub status: String,
    /// Volume.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// manifold3d's genus: 1 − χ/2 over the whole mesh.
    pub genus: i64,
    /// Triangles after manifold3d's import.
    pub num_tri: usize,
}

/// manifold3d's result of one boolean.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct OpReport {
    /// Case index in the batch.
    pub case: usize,
    /// Case name.
    pub name: String,
    /// The operation.
    pub op: Op,
    /// manifold3d's status ("NoError" when the result is valid).
    pub status: String,
    /// Volume.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// manifold3d's genus: 1 − χ/2 over the whole mesh.
    pub genus: i64,
    /// Triangles of the result.
    pub num_tri: usize,
    /// Connected components, when asked for.
    #[serde(default)]
    pub components: Option<usize>,
    /// The boolean's time in each repetition, milliseconds.
    pub time_ms: Vec<f64>,
}

impl InputReport {
    /// The Euler characteristic that manifold3d's genus stands for.
    pub fn euler(&self) -> i64 {
        2 - 2 * self.genus
    }
}

impl OpReport {
    /// The Euler characteristic that manifold3d's genus stands for (0 for an empty result).
    pub fn euler(&self) -> i64 {
        2 - 2 * self.genus
    }

    /// Median of the repetitions' times.
    pub fn median_ms(&self) -> f64 {
        median(&self.time_ms)
    }
}

/// Median of `xs` (NaN for none).
pub fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Everything one batch returned.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BatchReport {
    /// Two per case, `a` then `b`.
    pub inputs: Vec<InputReport>,
    /// Three per case: union, intersection, difference.
    pub ops: Vec<OpReport>,
}

impl BatchReport {
    /// manifold3d's report on input `mesh` ("a" or "b") of case `case`.
    pub fn input(&self, case: usize, mesh: &str) -> Option<&InputReport> {
        self.inputs.iter().find(|r| r.case == case && r.mesh == mesh)
    }

    /// manifold3d's result of `op` on case `case`.
    pub fn op(&self, case: usize, op: Op) -> Option<&OpReport> {
        self.ops.iter().find(|r| r.case == case && r.op == op)
    }
}

/// A temporary file path unique to this process and call.
fn temp_path(ext: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("lathe-oracle-{}-{n}.{ext}", std::process::id()))
}

/// Removes the file when dropped.
struct TempFile(PathBuf);

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Encodes a batch of named mesh pairs.
pub fn encode_batch(cases: &[(&str, &Mesh, &Mesh)]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(cases.len() as u32).to_le_bytes());
    for (name, a, b) in cases {
        out.extend_from_slice(&(name.len() as u32).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        for m in [a, b] {
            out.extend_from_slice(&(m.positions.len() as u64).to_le_bytes());
            out.extend_from_slice(&(m.triangles.len() as u64).to_le_bytes());
            for p in &m.positions {
                for c in p.to_array() {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            for t in &m.triangles {
                for i in t {
                    out.extend_from_slice(&i.to_le_bytes());
                }
            }
        }
    }
    out
}

/// Decodes a batch (as written by [`encode_batch`] or the script's `sphere` mode).
pub fn decode_batch(data: &[u8]) -> Result<Vec<(String, Mesh, Mesh)>, OracleError> {
    let mut r = Reader { data, pos: 0 };
    if r.take(8)? != MAGIC {
        return Err(OracleError::Parse("not a lathe mesh batch (bad magic)".into()));
    }
    let count = r.u32()? as usize;
    let mut cases = Vec::with_capacity(count.min(1 << 16));
    for _ in 0..count {
        let len = r.u32()? as usize;
        let name = String::from_utf8(r.take(len)?.to_vec()).map_err(|e| OracleError::Parse(e.to_string()))?;
        let a = r.mesh()?;
        let b = r.mesh()?;
        cases.push((name, a, b));
    }
    Ok(cases)
}

/// A cursor over a batch.
struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], OracleError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        let end = end.ok_or_else(|| OracleError::Parse(format!("batch truncated at byte {}", self.pos)))?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, OracleError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self) -> Result<u64, OracleError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }

    fn f64(&mut self) -> Result<f64, OracleError> {
        Ok(f64::from_bits(self.u64()?))
    }

    fn mesh(&mut self) -> Result<Mesh, OracleError> {
        let nv = usize::try_from(self.u64()?).map_err(|e| OracleError::Parse(e.to_string()))?;
        let nt = usize::try_from(self.u64()?).map_err(|e| OracleError::Parse(e.to_string()))?;
        // Check the sizes before allocating for them.
        let need = nv.checked_mul(24).and_then(|v| nt.checked_mul(12).and_then(|t| v.checked_add(t)));
        if need.is_none_or(|n| n > self.data.len() - self.pos) {
            return Err(OracleError::Parse(format!("mesh of {nv} vertices, {nt} triangles exceeds the batch")));
        }
        let mut positions = Vec::with_capacity(nv);
        for _ in 0..nv {
            positions.push(DVec3::new(self.f64()?, self.f64()?, self.f64()?));
        }
        let mut triangles = Vec::with_capacity(nt);
        for _ in 0..nt {
            triangles.push([self.u32()?, self.u32()?, self.u32()?]);
        }
        Ok(Mesh::from_triangles(positions, triangles, SourceTag(0)))
    }
}

/// Runs the script with `args`; its stdout on success.
fn run_script(args: &[&str]) -> Result<String, OracleError> {
    let out = Command::new("python3")
        .arg("-c")
        .arg(SCRIPT)
        .args(args)
        .output()
        .map_err(|e| OracleError::Missing(format!("cannot run python3: {e}")))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        if stderr.contains("No module named") {
            return Err(OracleError::Missing(stderr.trim().lines().last().unwrap_or("").to_string()));
        }
        return Err(OracleError::Failed(stderr.trim().to_string()));
    }
    String::from_utf8(out.stdout).map_err(|e| OracleError::Parse(e.to_string()))
}

/// Fails unless python3 with manifold3d and numpy can be run.
pub fn check_available() -> Result<(), OracleError> {
    let out = Command::new("python3")
        .arg("-c")
        .arg("import manifold3d, numpy")
        .output()
        .map_err(|e| OracleError::Missing(format!("cannot run python3: {e}")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(OracleError::Missing(String::from_utf8_lossy(&out.stderr).trim().lines().last().unwrap_or("").into()))
    }
}

fn write_temp(data: &[u8]) -> Result<TempFile, OracleError> {
    let path = temp_path("bin");
    let mut f = std::fs::File::create(&path).map_err(|e| OracleError::Io(format!("{}: {e}", path.display())))?;
    f.write_all(data).map_err(|e| OracleError::Io(format!("{}: {e}", path.display())))?;
    Ok(TempFile(path))
}

fn path_arg(p: &Path) -> Result<&str, OracleError> {
    p.to_str().ok_or_else(|| OracleError::Io(format!("non-UTF-8 temp path {}", p.display())))
}

/// Runs union, intersection and difference on every case in manifold3d, `reps` times each, and
/// reports the inputs too. `components` also counts the results' components (costs a decompose).
pub fn run_batch(cases: &[(&str, &Mesh, &Mesh)], reps: usize, components: bool) -> Result<BatchReport, OracleError> {
    run_batch_ops(cases, &[Op::Union, Op::Intersection, Op::Difference], reps, components)
}

fn op_name(op: Op) -> &'static str {
    match op {
        Op::Union => "union",
        Op::Intersection => "intersection",
        Op::Difference => "difference",
    }
}

/// [`run_batch`] for the given operations only.
pub fn run_batch_ops(
    cases: &[(&str, &Mesh, &Mesh)],
    ops: &[Op],
    reps: usize,
    components: bool,
) -> Result<BatchReport, OracleError> {
    let file = write_temp(&encode_batch(cases))?;
    let reps = reps.max(1).to_string();
    let op_list = ops.iter().map(|&o| op_name(o)).collect::<Vec<_>>().join(",");
    let mut args = vec!["batch", path_arg(&file.0)?, "--reps", &reps, "--ops", &op_list];
    if !components {
        args.push("--no-components");
    }
    let out = run_script(&args)?;
    let mut report = BatchReport::default();
    for line in out.lines().filter(|l| !l.trim().is_empty()) {
        if line.contains("\"op\"") {
            report.ops.push(serde_json::from_str(line).map_err(|e| OracleError::Parse(format!("{e}: {line}")))?);
        } else {
            report.inputs.push(serde_json::from_str(line).map_err(|e| OracleError::Parse(format!("{e}: {line}")))?);
        }
    }
    if report.inputs.len() != 2 * cases.len() || report.ops.len() != ops.len() * cases.len() {
        return Err(OracleError::Parse(format!(
            "expected {} input and {} op reports, got {} and {}",
            2 * cases.len(),
            ops.len() * cases.len(),
            report.inputs.len(),
            report.ops.len()
        )));
    }
    Ok(report)
}

/// manifold3d's `sphere(1, n)` and a copy moved by (0.5, 0.3, 0.2), as manifold3d's own f64 meshes.
pub fn sphere_pair(n: u32) -> Result<(Mesh, Mesh), OracleError> {
    let path = temp_path("bin");
    let file = TempFile(path);
    run_script(&["sphere", &n.to_string(), path_arg(&file.0)?])?;
    let data = std::fs::read(&file.0).map_err(|e| OracleError::Io(format!("{}: {e}", file.0.display())))?;
    let mut cases = decode_batch(&data)?;
    let (_, a, b) = cases.pop().ok_or_else(|| OracleError::Parse("sphere batch is empty".into()))?;
    Ok((a, b))
}

/// manifold3d's own union, intersection and difference meshes of every case (for testing the
/// harness on answers it did not compute).
pub fn result_meshes(cases: &[(&str, &Mesh, &Mesh)]) -> Result<Vec<[Mesh; 3]>, OracleError> {
    let input = write_temp(&encode_batch(cases))?;
    let output = TempFile(temp_path("bin"));
    run_script(&["results", path_arg(&input.0)?, path_arg(&output.0)?])?;
    let data = std::fs::read(&output.0).map_err(|e| OracleError::Io(format!("{}: {e}", output.0.display())))?;
    let flat = decode_batch(&data)?;
    if flat.len() != 3 * cases.len() {
        return Err(OracleError::Parse(format!("expected {} results, got {}", 3 * cases.len(), flat.len())));
    }
    let mut it = flat.into_iter().map(|(_, m, _)| m);
    let mut out = Vec::with_capacity(cases.len());
    while let (Some(u), Some(n), Some(d)) = (it.next(), it.next(), it.next()) {
        out.push([u, n, d]);
    }
    Ok(out)
}

/// Peak memory of one manifold3d boolean, measured in the Python process.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct MemoryReport {
    /// Resident set before the boolean, KiB.
    pub rss_before_kib: u64,
    /// Peak resident set during the boolean (VmHWM after a reset), KiB.
    pub peak_kib: u64,
    /// `peak_kib − rss_before_kib`.
    pub delta_kib: i64,
    /// Triangles of the result.
    pub num_tri: usize,
}

/// Peak memory of manifold3d computing `a op b`.
pub fn peak_memory(a: &Mesh, b: &Mesh, op: Op) -> Result<MemoryReport, OracleError> {
    let file = write_temp(&encode_batch(&[("memory", a, b)]))?;
    let out = run_script(&["memory", path_arg(&file.0)?, "0", op_name(op)])?;
    serde_json::from_str(out.trim()).map_err(|e| OracleError::Parse(format!("{e}: {out}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, square_torus};

    #[test]
    fn batch_round_trips_bit_for_bit() {
        let mut a = cube(1.0);
        a.positions[3] = DVec3::new(0.1, -0.0, 1e-300);
        let b = square_torus();
        let data = encode_batch(&[("x", &a, &b), ("ü", &b, &a)]);
        let back = decode_batch(&data).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].0, "ü");
        let bits = |m: &Mesh| m.positions.iter().flat_map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&back[0].1), bits(&a));
        assert_eq!(back[0].2.triangles, b.triangles);
    }

    #[test]
    fn truncated_batches_are_errors() {
        let data = encode_batch(&[("x", &cube(1.0), &cube(2.0))]);
        for cut in [0, 7, 12, 30, data.len() - 1] {
            assert!(decode_batch(&data[..cut]).is_err(), "cut {cut}");
        }
    }

    #[test]
    fn median_of_even_and_odd() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
