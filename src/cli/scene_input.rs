//! Loading and evaluating a scene file for the commands that take one (`build`, `render`).

use std::path::Path;
use std::time::Instant;

use lathe::scene::{EvalError, Evaluation, Evaluator, Scene, SceneError};

use super::{CliError, CliResult};

/// A loaded scene, its evaluation and how long evaluation took.
pub struct Evaluated {
    /// The scene as loaded.
    pub scene: Scene,
    /// Its evaluation.
    pub evaluation: Evaluation,
    /// Evaluation time in milliseconds.
    pub eval_ms: f64,
}

/// A scene error for the user: the file is named in front of the path/line the error gives.
/// Evaluation failures are the user's doing (a bad profile, a broken import, a boolean on an open
/// mesh) unless the kernel reports an internal failure; a failed save is the machine's.
pub fn scene_error(file: &Path, e: SceneError) -> CliError {
    match &e {
        SceneError::Write { .. } => CliError::Internal(e.to_string()),
        SceneError::Read { .. } => CliError::BadInput(e.to_string()),
        SceneError::Eval { source, .. } if matches!(&**source, EvalError::Boolean(b) if !b.is_bad_input()) => {
            CliError::Internal(format!("{}: {e}", file.display()))
        }
        _ => CliError::BadInput(format!("{}: {e}", file.display())),
    }
}

/// Evaluates `scene` (whose imports are relative to `base_dir`).
pub fn evaluate(scene: Scene, base_dir: &Path, file: &Path) -> CliResult<Evaluated> {
    let start = Instant::now();
    let evaluation = Evaluator::new().evaluate(&scene, base_dir).map_err(|e| scene_error(file, e))?;
    for w in &evaluation.warnings {
        eprintln!("lathe: warning: {}: {w}", file.display());
    }
    Ok(Evaluated { scene, evaluation, eval_ms: start.elapsed().as_secs_f64() * 1e3 })
}

/// Loads and evaluates the scene file at `path`.
pub fn load(path: &Path) -> CliResult<Evaluated> {
    let scene = Scene::load(path).map_err(|e| scene_error(path, e))?;
    evaluate(scene, &Scene::base_dir_of(path), path)
}
