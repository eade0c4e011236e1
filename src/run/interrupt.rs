//! SIGINT and SIGTERM stop a run at the end of the step it is in (docs/outputs.md): the
//! handler only records the signal; the step loop looks at it between steps, so the outputs
//! are whole. A second signal of the same kind ends the process at once, as usual.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// The exit status the signal asks for (128 + its number), 0 while none came.
static STATUS: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// Installs the handlers (the `kaen` command does, once, before a run). Without them
/// [`requested`] is always `None`: a library caller keeps its own signal handling.
pub fn install() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let status = STATUS.get_or_init(|| Arc::new(AtomicUsize::new(0)));
    let seen = Arc::new(AtomicBool::new(false));
    for (sig, code) in [(SIGINT, 130), (SIGTERM, 143)] {
        // Order matters: the shutdown checks the flag the next registration sets.
        let _ = signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&seen));
        let _ = signal_hook::flag::register(sig, Arc::clone(&seen));
        let _ = signal_hook::flag::register_usize(sig, Arc::clone(status), code as usize);
    }
}

/// The exit status of the signal that asked the run to stop, if one did.
pub fn requested() -> Option<u8> {
    let s = STATUS.get()?.load(Ordering::Relaxed);
    (s != 0).then_some(s as u8)
}
