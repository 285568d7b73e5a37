//! Scheduling priority of the background evaluation. On a machine with two cores the kernel's
//! threads, the render threads and the UI thread all compete; the scheduler shares the CPU fairly
//! among runnable threads, so a frame waited for its share behind the kernel. While the user
//! interacts (orbits, drags), the running evaluation's threads are made "nicer": a frame that has
//! work gets the cores first and the kernel runs in the time between frames. Without interaction
//! the evaluation keeps normal priority, so an edit's result is not slowed down by other programs.
//!
//! Lowering is one-way for an unprivileged process (raising a nice value back needs
//! `CAP_SYS_NICE`), which is why each evaluation gets fresh threads ([`crate::worker`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The nice value of evaluation threads while the user interacts (0 is normal, 19 the lowest).
/// The scheduler weighs nice 0 about ten times as much as nice 10.
pub const YIELDING_NICE: i32 = 10;

/// The threads of one evaluation, which can all be lowered at once from another thread.
#[derive(Debug, Default)]
pub struct Threads {
    ids: Mutex<Vec<i64>>,
    lowered: AtomicBool,
}

impl Threads {
    /// Records the calling thread (call it first thing on each of the threads); it is lowered at
    /// once if [`Threads::lower`] came before it.
    pub fn register(&self) {
        let Some(id) = this_thread_id() else { return };
        if let Ok(mut ids) = self.ids.lock() {
            ids.push(id);
        }
        if self.lowered.load(Ordering::SeqCst) {
            set_nice(id, YIELDING_NICE);
        }
    }

    /// Lowers every registered thread (and any registering later) to [`YIELDING_NICE`]; only the
    /// first call does anything.
    pub fn lower(&self) {
        if self.lowered.swap(true, Ordering::SeqCst) {
            return;
        }
        if let Ok(ids) = self.ids.lock() {
            for &id in ids.iter() {
                set_nice(id, YIELDING_NICE);
            }
        }
    }

    /// Whether [`Threads::lower`] was called.
    pub fn is_lowered(&self) -> bool {
        self.lowered.load(Ordering::SeqCst)
    }

    /// The registered threads' ids.
    pub fn ids(&self) -> Vec<i64> {
        self.ids.lock().map(|v| v.clone()).unwrap_or_default()
    }
}

/// The calling thread's kernel id (Linux only).
pub fn this_thread_id() -> Option<i64> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: gettid takes no arguments and cannot fail.
        Some(unsafe { libc::syscall(libc::SYS_gettid) } as i64)
    }
    #[cfg(not(target_os = "linux"))]
    None
}

/// Sets thread `id`'s nice value (Linux: threads have their own). Failure is harmless — the thread
/// keeps its priority — so it is ignored.
fn set_nice(id: i64, nice: i32) {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority takes no pointers and only changes the scheduling of thread `id`.
    unsafe {
        let _ = libc::setpriority(libc::PRIO_PROCESS, id as libc::id_t, nice);
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (id, nice);
}

/// Thread `id`'s nice value (`None` off Linux or on failure).
pub fn nice_of(id: i64) -> Option<i32> {
    #[cfg(target_os = "linux")]
    // SAFETY: as above; getpriority returns -1 both as a value and as an error, told apart by errno.
    unsafe {
        *libc::__errno_location() = 0;
        let v = libc::getpriority(libc::PRIO_PROCESS, id as libc::id_t);
        if v == -1 && *libc::__errno_location() != 0 {
            return None;
        }
        Some(v)
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = id;
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    #[cfg(target_os = "linux")]
    fn lowering_reaches_registered_and_later_threads_only() {
        let own = nice_of(this_thread_id().unwrap()).unwrap();
        let threads = Arc::new(Threads::default());
        let (t, (go_tx, go_rx)) = (threads.clone(), std::sync::mpsc::channel::<()>());
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let early = std::thread::spawn(move || {
            t.register();
            ready_tx.send(()).unwrap();
            go_rx.recv().unwrap();
            nice_of(this_thread_id().unwrap())
        });
        ready_rx.recv().unwrap();
        assert!(!threads.is_lowered());
        threads.lower();
        go_tx.send(()).unwrap();
        // Raising a nice value needs privileges, so a thread already nicer than this stays so.
        let want = Some(own.max(YIELDING_NICE));
        assert_eq!(early.join().unwrap(), want);
        let t = threads.clone();
        let late = std::thread::spawn(move || {
            t.register();
            nice_of(this_thread_id().unwrap())
        });
        assert_eq!(late.join().unwrap(), want);
        assert_eq!(threads.ids().len(), 2);
        assert_eq!(nice_of(this_thread_id().unwrap()), Some(own), "the caller was lowered too");
    }
}
