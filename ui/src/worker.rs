//! Scene evaluation off the UI thread. One evaluation runs at a time, on its own thread, which
//! owns the [`Evaluator`] (and so its cache) while it runs and hands it back with the result. A
//! newer submission supersedes the running one: the running one is asked to cancel at its next
//! node boundary and the newer one starts as soon as the evaluator is back. Only the result of the
//! newest submission is ever reported; superseded and cancelled results are dropped, but the
//! cache entries they built stay (they are keyed by content, so they are still correct).

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::Instant;

use lathe::render::{scene_items, PreparedShadow, RenderItem, Settings};
use lathe::scene::{EvalControl, EvalProgress, Evaluation, Evaluator};
use lathe::{Scene, Validity};

use crate::priority::Threads;

/// A successful evaluation with everything the UI thread would otherwise compute in the frame the
/// result arrives, made by the worker: the meshes prepared for the renderer (smoothed normals,
/// colours), the shadow map of the scene's light over them, and the validity of the merged result
/// (on big meshes each costs as much as a frame).
#[derive(Debug)]
pub struct Evaluated {
    /// The evaluation.
    pub evaluation: Evaluation,
    /// [`scene_items`] of it: one render item per top-level node, or why one could not be made.
    pub items: Result<Vec<RenderItem>, String>,
    /// The shadow map of `items` under the scene's light at the default map size, for the
    /// viewport's renderer to adopt (`None` without items or when the light casts none).
    pub shadow: Option<PreparedShadow>,
    /// [`lathe::Mesh::validity`] of the merged result, shown in the status bar.
    pub validity: Validity,
}

/// The outcome of the newest submitted evaluation.
#[derive(Debug)]
pub struct Finished {
    /// The id [`Worker::submit`] returned for it.
    pub id: u64,
    /// The evaluation, or why it failed (the message of the scene error).
    pub result: Result<Evaluated, String>,
    /// Wall-clock milliseconds of the evaluation itself (not of the wait before it started).
    pub ms: f64,
}

/// What a worker thread sends back.
struct Done {
    id: u64,
    evaluator: Evaluator,
    result: Result<Evaluated, String>,
    ms: f64,
}

/// A submission waiting for the evaluator.
struct Job {
    id: u64,
    scene: Scene,
    base_dir: PathBuf,
}

/// The running evaluation.
struct Running {
    id: u64,
    control: Arc<EvalControl>,
    /// Its pool's threads, to lower their priority while the user interacts.
    threads: Arc<Threads>,
}

/// Runs evaluations on a background thread, newest first.
pub struct Worker {
    /// The evaluator while no evaluation runs (`None` while a thread has it).
    evaluator: Option<Evaluator>,
    running: Option<Running>,
    queued: Option<Job>,
    /// The submission whose result is wanted; `None` after a cancel or once reported.
    wanted: Option<u64>,
    next_id: u64,
    tx: Sender<Done>,
    rx: Receiver<Done>,
}

impl Default for Worker {
    fn default() -> Self {
        let (tx, rx) = channel();
        Worker { evaluator: Some(Evaluator::new()), running: None, queued: None, wanted: None, next_id: 1, tx, rx }
    }
}

impl Worker {
    /// Evaluates `scene` (imports relative to `base_dir`) in the background, superseding any
    /// evaluation submitted before. Returns the id its [`Finished`] will carry.
    pub fn submit(&mut self, scene: Scene, base_dir: PathBuf) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        self.wanted = Some(id);
        if let Some(r) = &self.running {
            r.control.cancel();
        }
        self.queued = Some(Job { id, scene, base_dir });
        self.start_queued();
        id
    }

    /// Cancels the running evaluation and forgets any queued one; nothing is reported for them.
    pub fn cancel(&mut self) {
        if let Some(r) = &self.running {
            r.control.cancel();
        }
        self.queued = None;
        self.wanted = None;
    }

    /// Lets the UI go first: the running evaluation's threads drop to a low scheduling priority
    /// for the rest of it (see [`crate::priority`]). Call it while the user interacts; the next
    /// evaluation starts at normal priority again.
    pub fn yield_to_ui(&self) {
        if let Some(r) = &self.running {
            r.threads.lower();
        }
    }

    /// The running evaluation's threads, if one runs (tests look at their priority).
    pub fn running_threads(&self) -> Option<Arc<Threads>> {
        self.running.as_ref().map(|r| r.threads.clone())
    }

    /// Node meshes in the evaluator's cache while it is here (`None` while a thread has it).
    pub fn cached_nodes(&self) -> Option<usize> {
        self.evaluator.as_ref().map(Evaluator::cached)
    }

    /// Whether a result is still to come.
    pub fn busy(&self) -> bool {
        self.wanted.is_some()
    }

    /// Progress of the evaluation that is wanted, if it is running.
    pub fn progress(&self) -> Option<EvalProgress> {
        match &self.running {
            Some(r) if Some(r.id) == self.wanted => Some(r.control.progress()),
            _ if self.wanted.is_some() => Some(EvalProgress::default()),
            _ => None,
        }
    }

    /// The newest submission's result if it is ready; never blocks.
    pub fn poll(&mut self) -> Option<Finished> {
        while let Ok(done) = self.rx.try_recv() {
            if let Some(f) = self.receive(done) {
                return Some(f);
            }
        }
        None
    }

    /// Blocks until nothing is running; returns the newest submission's result if it was still
    /// wanted.
    pub fn wait(&mut self) -> Option<Finished> {
        let mut out = None;
        while self.running.is_some() {
            let Ok(done) = self.rx.recv() else {
                break;
            };
            if let Some(f) = self.receive(done) {
                out = Some(f);
            }
        }
        out
    }

    /// Takes a thread's result back: the evaluator returns, a queued job starts, and the result is
    /// passed on if it is the wanted one.
    fn receive(&mut self, done: Done) -> Option<Finished> {
        self.evaluator = Some(done.evaluator);
        self.running = None;
        self.start_queued();
        if self.wanted == Some(done.id) {
            self.wanted = None;
            return Some(Finished { id: done.id, result: done.result, ms: done.ms });
        }
        None
    }

    fn start_queued(&mut self) {
        if self.running.is_some() || self.queued.is_none() {
            return;
        }
        let (Some(job), Some(mut evaluator)) = (self.queued.take(), self.evaluator.take()) else {
            return;
        };
        let control = Arc::new(EvalControl::new());
        let threads = Arc::new(Threads::default());
        self.running = Some(Running { id: job.id, control: control.clone(), threads: threads.clone() });
        let tx = self.tx.clone();
        let spawned = std::thread::Builder::new().name("lathe-eval".into()).spawn(move || {
            threads.register();
            // The kernel's parallel work runs in a pool of its own: the viewport renders on
            // rayon's global pool, and with one shared pool a frame's tiles would queue behind a
            // running boolean's tasks. A fresh pool per evaluation, because a pool lowered for
            // interaction cannot be raised back (`None` if it could not be made: the global pool
            // is used then).
            let registered = threads.clone();
            let pool = rayon::ThreadPoolBuilder::new()
                .thread_name(|i| format!("lathe-eval-{i}"))
                .start_handler(move |_| registered.register())
                .build()
                .ok();
            let start = Instant::now();
            // A kernel panic must not take the editor down: it becomes an error message, and the
            // evaluator is replaced because its cache may hold a half-made entry.
            // Set once the evaluation itself is done (preparing render items is not counted).
            let mut ms = None;
            let mut work = || {
                let evaluation =
                    evaluator.evaluate_with(&job.scene, &job.base_dir, &control).map_err(|e| e.to_string())?;
                ms = Some(start.elapsed().as_secs_f64() * 1e3);
                let items = scene_items(&evaluation).map_err(|e| e.to_string());
                let light = job.scene.light.clone().unwrap_or_default();
                let shadow = match &items {
                    Ok(items) if light.casts_shadows() => {
                        Some(PreparedShadow::build(items, &light, &Settings::default()))
                    }
                    _ => None,
                };
                let validity = evaluation.merged.validity();
                Ok(Evaluated { evaluation, items, shadow, validity })
            };
            let result = std::panic::catch_unwind(AssertUnwindSafe(|| match &pool {
                Some(pool) => pool.install(work),
                None => work(),
            }));
            let (evaluator, result) = match result {
                Ok(r) => (evaluator, r),
                Err(panic) => (Evaluator::new(), Err(format!("internal error in evaluation: {}", panic_text(&panic)))),
            };
            let ms = ms.unwrap_or_else(|| start.elapsed().as_secs_f64() * 1e3);
            // The receiver only disappears with the editor; then nobody needs the result.
            let _ = tx.send(Done { id: job.id, evaluator, result, ms });
        });
        if let Err(e) = spawned {
            // No thread (the evaluator went down with the closure): report the failure as the
            // job's result, through the channel like any other, so the editor reverts cleanly.
            let _ = self.tx.send(Done {
                id: job_id_of(&self.running),
                evaluator: Evaluator::new(),
                result: Err(format!("could not start the evaluation thread: {e}")),
                ms: 0.0,
            });
        }
    }
}

fn job_id_of(running: &Option<Running>) -> u64 {
    running.as_ref().map_or(0, |r| r.id)
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lathe::scene::{Body, Node, NodeKind, Segments};

    fn scene(presets: &[&str]) -> Scene {
        let mut s = Scene::default();
        for p in presets {
            s.nodes.push(Node::new(p, NodeKind::Body(Body::preset(p, Segments::default()))));
        }
        s
    }

    #[test]
    fn only_the_newest_submission_is_reported() {
        let mut w = Worker::default();
        let _first = w.submit(scene(&["sphere", "cone"]), ".".into());
        let second = w.submit(scene(&["torus"]), ".".into());
        assert!(w.busy());
        let f = w.wait().expect("the newest result");
        assert_eq!(f.id, second);
        let done = f.result.unwrap();
        let e = &done.evaluation;
        assert_eq!(e.nodes.len(), 1);
        assert_eq!(e.nodes[0].name, "torus");
        // The render items come prepared with it, one per top-level node.
        let items = done.items.as_ref().unwrap();
        assert_eq!(items.len(), 1);
        assert_eq!(items[0].mesh.triangle_count(), e.nodes[0].mesh.triangles.len());
        assert!(!w.busy() && w.poll().is_none() && w.progress().is_none());
    }

    #[test]
    fn a_cancelled_submission_reports_nothing_and_the_next_one_works() {
        let mut w = Worker::default();
        w.submit(scene(&["vase", "bowl", "pawn"]), ".".into());
        w.cancel();
        assert!(!w.busy());
        assert!(w.wait().is_none());
        let id = w.submit(scene(&["capsule"]), ".".into());
        let f = w.wait().unwrap();
        assert_eq!(f.id, id);
        assert!(!f.result.unwrap().evaluation.merged.triangles.is_empty());
    }
}
