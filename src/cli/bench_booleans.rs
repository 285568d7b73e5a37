//! `lathe bench booleans`: lathe against manifold3d, in the same run, on the very same f64 meshes.
//!
//! Cases: offset unit spheres made by manifold3d itself (`sphere(1, n)` and a copy moved by
//! (0.5, 0.3, 0.2), exported with `to_mesh64`), about 33k+33k and 131k+131k triangles; and the
//! coaxial revolve (cylinder minus cutter, equal segment counts) at 256 / 1024 / 2048 segments,
//! whose side faces are pairwise coplanar; and a tube (the cylinder minus a narrower one on the same
//! caps, whose two cap fans touch at each centre) at 1024 segments. All differences. Like for like with manifold3d, which
//! validates its input once when a `Manifold` is built (outside its timing), lathe's time is the
//! boolean on [`Solid`]s checked beforehand; the time of [`boolean`] on plain meshes, which checks both
//! operands on every call, is printed beside it. Each time is the median of a few repetitions; the
//! growth exponent is the log-log slope from 1024 to 2048 segments. Peak memory is measured on the
//! 131k case in each process (VmHWM after a reset, minus the resident set before the boolean), lathe's
//! before any timed run, and lathe's peak of live heap bytes beside it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicIsize, Ordering};
use std::time::Instant;

use lathe::cases::oracle::{self, median, OpReport};
use lathe::cases::{bench_coaxial_spec, bench_tube_spec, Case, CaseKind};
use lathe::{boolean, Mesh, Op, Solid};

/// What to run: sphere resolutions, revolve segment counts, repetitions, and which sphere case
/// gets the memory measurement.
pub struct Config {
    /// manifold3d `sphere(1, n)` resolutions.
    pub spheres: Vec<u32>,
    /// Coaxial revolve segment counts; the growth exponent uses the last two.
    pub segments: Vec<u32>,
    /// Tube segment counts.
    pub tubes: Vec<u32>,
    /// Repetitions per case and library.
    pub reps: usize,
    /// Measure peak memory on the sphere case of this resolution.
    pub memory_sphere: Option<u32>,
}

impl Config {
    /// The benchmark as published: 33k and 131k spheres, 256 / 1024 / 2048 segments, a tube of 1024.
    pub fn full() -> Config {
        Config {
            spheres: vec![256, 512],
            segments: vec![256, 1024, 2048],
            tubes: vec![1024],
            // Medians of five for both libraries: of three, one slow run on a busy machine moved the
            // coaxial 2048 ratio by a fifth.
            reps: 5,
            memory_sphere: Some(512),
        }
    }
}

/// Runs the benchmark, printing a table (or, with `json`, one JSON object per line).
pub fn run(json: bool) -> Result<(), String> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    run_config(&Config::full(), json, &mut out)
}

/// One case's measurements.
struct Row {
    name: String,
    tris_in: [usize; 2],
    /// Median time of the boolean on checked solids, and the output's triangle count.
    lathe: Result<(f64, usize), String>,
    /// Median time of [`boolean`] on the meshes, operand checks included.
    checked_ms: Option<f64>,
    manifold: Option<OpReport>,
}

impl Row {
    fn ratio(&self) -> Option<f64> {
        match (&self.lathe, &self.manifold) {
            (Ok((t, _)), Some(m)) if m.median_ms() > 0.0 => Some(t / m.median_ms()),
            _ => None,
        }
    }
}

/// Runs `config`, writing to `out`. Fails when manifold3d is missing or lathe fails on a case
/// (after reporting every case).
pub fn run_config(config: &Config, json: bool, out: &mut dyn Write) -> Result<(), String> {
    oracle::check_available().map_err(|e| e.to_string())?;
    let mut cases = Vec::new();
    for &n in &config.spheres {
        let (a, b) = oracle::sphere_pair(n).map_err(|e| e.to_string())?;
        cases.push(Case { name: format!("spheres-{n}"), seed: 0, kind: CaseKind::Bench, a, b });
    }
    for &n in &config.segments {
        cases.push(bench_coaxial_spec(n).build(None).map_err(|e| e.to_string())?);
    }
    for &n in &config.tubes {
        cases.push(bench_tube_spec(n).build(None).map_err(|e| e.to_string())?);
    }
    // Memory first, while this process's heap holds only the cases: after the timed runs the
    // allocator reuses pages they left resident, and the boolean's resident-set growth reads as 0.
    let memory = config
        .memory_sphere
        .and_then(|n| cases.iter().find(|c| c.name == format!("spheres-{n}")))
        .map(|case| (case, Memory::of(case)));
    let reps = config.reps.max(1);
    let pairs: Vec<(&str, &Mesh, &Mesh)> = cases.iter().map(|c| (c.name.as_str(), &c.a, &c.b)).collect();
    let report = oracle::run_batch_ops(&pairs, &[Op::Difference], reps, false).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let lathe = time_lathe(&case.a, &case.b, reps);
        let row = Row {
            name: case.name.clone(),
            tris_in: [case.a.triangle_count(), case.b.triangle_count()],
            checked_ms: lathe.as_ref().ok().map(|l| l.1),
            lathe: lathe.map(|l| (l.0, l.2)),
            manifold: report.op(i, Op::Difference).cloned(),
        };
        print_row(&row, json, out)?;
        rows.push(row);
    }
    print_growth(config, &rows, json, out)?;
    if let Some((case, memory)) = memory {
        print_memory(case, &memory, json, out)?;
    }
    let failed: Vec<String> =
        rows.iter().filter_map(|r| r.lathe.as_ref().err().map(|e| format!("{}: {e}", r.name))).collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("lathe failed on {} case(s): {}", failed.len(), failed.join("; ")))
    }
}

/// Median times (ms) of `reps` differences on solids checked beforehand and of `reps` differences of
/// plain meshes (checks included), and the output's triangle count. Both paths must agree bit for bit.
fn time_lathe(a: &Mesh, b: &Mesh, reps: usize) -> Result<(f64, f64, usize), String> {
    let (sa, sb) = (Solid::new(a.clone()), Solid::new(b.clone()));
    let (sa, sb) = (sa.map_err(|e| e.to_string())?, sb.map_err(|e| e.to_string())?);
    let (mut times, mut checked) = (Vec::with_capacity(reps), Vec::with_capacity(reps));
    let mut tris = 0;
    for _ in 0..reps {
        let t = Instant::now();
        let s = sa.boolean(&sb, Op::Difference).map_err(|e| e.to_string())?;
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        let t = Instant::now();
        let m = boolean(a, b, Op::Difference).map_err(|e| e.to_string())?;
        checked.push(t.elapsed().as_secs_f64() * 1000.0);
        if &m != s.mesh() {
            return Err("the boolean on solids and on meshes differ".into());
        }
        tris = m.triangle_count();
    }
    Ok((median(&times), median(&checked), tris))
}

fn io(e: std::io::Error) -> String {
    format!("cannot write the report: {e}")
}

fn json_num(x: Option<f64>) -> serde_json::Value {
    x.filter(|v| v.is_finite()).map_or(serde_json::Value::Null, serde_json::Value::from)
}

fn print_row(row: &Row, json: bool, out: &mut dyn Write) -> Result<(), String> {
    let lathe_ms = row.lathe.as_ref().ok().map(|l| l.0);
    let lathe_tris = row.lathe.as_ref().ok().map(|l| l.1);
    let m_ms = row.manifold.as_ref().map(OpReport::median_ms);
    let m_tris = row.manifold.as_ref().map(|m| m.num_tri);
    if json {
        let v = serde_json::json!({
            "case": row.name,
            "op": "difference",
            "tris_in": row.tris_in,
            "lathe_ms": json_num(lathe_ms),
            "lathe_checked_ms": json_num(row.checked_ms),
            "lathe_tris_out": lathe_tris,
            "lathe_error": row.lathe.as_ref().err(),
            "manifold_ms": json_num(m_ms),
            "manifold_tris_out": m_tris,
            "manifold_status": row.manifold.as_ref().map(|m| m.status.clone()),
            "ratio": json_num(row.ratio()),
        });
        writeln!(out, "{v}").map_err(io)
    } else {
        let fmt_ms = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.1} ms"));
        let fmt_n = |x: Option<usize>| x.map_or("-".to_string(), |n| n.to_string());
        writeln!(
            out,
            "{:<22} in {:>7}+{:<7} lathe {:>11} (checked {:>11}, {:>7} tris)  manifold3d {:>11} ({:>7} tris)  ratio {}{}",
            row.name,
            row.tris_in[0],
            row.tris_in[1],
            fmt_ms(lathe_ms),
            fmt_ms(row.checked_ms),
            fmt_n(lathe_tris),
            fmt_ms(m_ms),
            fmt_n(m_tris),
            row.ratio().map_or("-".to_string(), |r| format!("{r:.2}")),
            row.lathe.as_ref().err().map_or(String::new(), |e| format!("  lathe error: {e}")),
        )
        .map_err(io)
    }
}

/// Log-log slope of time against segment count between the last two revolve cases.
fn print_growth(config: &Config, rows: &[Row], json: bool, out: &mut dyn Write) -> Result<(), String> {
    let [.., n1, n2] = config.segments.as_slice() else {
        return Ok(());
    };
    let find = |n: u32| rows.iter().find(|r| r.name == format!("coaxial-revolve-{n}"));
    let (Some(r1), Some(r2)) = (find(*n1), find(*n2)) else {
        return Ok(());
    };
    let slope = |t1: f64, t2: f64| (t2 / t1).ln() / (f64::from(*n2) / f64::from(*n1)).ln();
    let lathe = match (&r1.lathe, &r2.lathe) {
        (Ok(a), Ok(b)) => Some(slope(a.0, b.0)),
        _ => None,
    };
    let manifold = match (&r1.manifold, &r2.manifold) {
        (Some(a), Some(b)) => Some(slope(a.median_ms(), b.median_ms())),
        _ => None,
    };
    if json {
        let v = serde_json::json!({
            "growth": {"from": n1, "to": n2, "lathe": json_num(lathe), "manifold": json_num(manifold)}
        });
        writeln!(out, "{v}").map_err(io)
    } else {
        let f = |x: Option<f64>| x.map_or("-".to_string(), |s| format!("{s:.2}"));
        writeln!(out, "growth exponent {n1}->{n2} segments: lathe {}  manifold3d {}", f(lathe), f(manifold)).map_err(io)
    }
}

/// The system allocator, counting live heap bytes and their peak while [`COUNTING`] is set (one
/// relaxed load per call otherwise).
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);

#[global_allocator]
static ALLOCATOR: Counting = Counting;

impl Counting {
    fn add(bytes: isize) {
        if COUNTING.load(Ordering::Relaxed) {
            let now = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
    }
}

// SAFETY: every call is forwarded to `System` unchanged; the counters only observe sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            Counting::add(layout.size() as isize);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            Counting::add(layout.size() as isize);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, that is from `System`, with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        Counting::add(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `dealloc` and `alloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            Counting::add(new_size as isize - layout.size() as isize);
        }
        p
    }
}

/// Runs `f` and returns its result with the peak of heap bytes allocated during it and not yet
/// freed (bytes freed during it that were allocated before count negative, as they should: they
/// are room the boolean gave back). Frees of blocks allocated before counting began are counted
/// too, which can only lower the live count, never raise the peak.
fn heap_peak<T>(f: impl FnOnce() -> T) -> (T, u64) {
    LIVE.store(0, Ordering::Relaxed);
    PEAK.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::SeqCst);
    let r = f();
    COUNTING.store(false, Ordering::SeqCst);
    (r, PEAK.load(Ordering::Relaxed).max(0) as u64)
}

/// This process's VmRSS and VmHWM in KiB (Linux).
fn vm_kib() -> Option<(u64, u64)> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| s.lines().find(|l| l.starts_with(name))?.split_whitespace().nth(1)?.parse::<u64>().ok();
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Peak memory of one lathe difference in this process: VmHWM is reset first (Linux ≥ 4.0), so the
/// peak read afterwards is the boolean's own, measured against the resident set before it; and the
/// peak of heap bytes it held ([`heap_peak`]). Returns (RSS before, VmHWM, heap peak bytes).
fn lathe_peak(a: &Mesh, b: &Mesh) -> Result<(u64, u64, u64), String> {
    let (before, _) = vm_kib().ok_or("no /proc/self/status")?;
    std::fs::write("/proc/self/clear_refs", "5").map_err(|e| format!("cannot reset VmHWM: {e}"))?;
    let (m, heap) = heap_peak(|| boolean(a, b, Op::Difference));
    let m = m.map_err(|e| e.to_string())?;
    let (_, peak) = vm_kib().ok_or("no /proc/self/status")?;
    drop(m);
    Ok((before, peak, heap))
}

/// Peak memory of one difference by each library.
struct Memory {
    /// [`lathe_peak`]'s (RSS before, VmHWM, heap peak bytes).
    lathe: Result<(u64, u64, u64), String>,
    /// manifold3d's, measured in its own process.
    manifold: Result<oracle::MemoryReport, String>,
}

impl Memory {
    fn of(case: &Case) -> Memory {
        Memory {
            lathe: lathe_peak(&case.a, &case.b),
            manifold: oracle::peak_memory(&case.a, &case.b, Op::Difference).map_err(|e| e.to_string()),
        }
    }
}

fn print_memory(case: &Case, memory: &Memory, json: bool, out: &mut dyn Write) -> Result<(), String> {
    let (lathe, manifold) = (&memory.lathe, &memory.manifold);
    let lathe_delta = lathe.as_ref().ok().map(|(b, p, _)| p.saturating_sub(*b));
    let lathe_heap = lathe.as_ref().ok().map(|(_, _, h)| h / 1024);
    let m_delta = manifold.as_ref().ok().map(|m| m.delta_kib.max(0) as u64);
    if json {
        let v = serde_json::json!({
            "memory": {
                "case": case.name,
                "lathe_peak_delta_kib": lathe_delta,
                "lathe_heap_peak_kib": lathe_heap,
                "lathe_error": lathe.as_ref().err(),
                "manifold_peak_delta_kib": m_delta,
                "manifold_error": manifold.as_ref().err(),
            }
        });
        writeln!(out, "{v}").map_err(io)
    } else {
        let f = |x: Option<u64>| x.map_or("-".to_string(), |k| format!("{:.1} MiB", k as f64 / 1024.0));
        writeln!(
            out,
            "peak memory of the boolean on {}: lathe {} (heap bytes held at most: {})  manifold3d {}",
            case.name,
            f(lathe_delta),
            f(lathe_heap),
            f(m_delta)
        )
        .map_err(io)
    }
}
