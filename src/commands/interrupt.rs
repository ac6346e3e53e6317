//! Ctrl-C for the long commands: the first press asks the work to stop at
//! its next safe point (a flag it polls), a second one ends the process.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Installs the process's Ctrl-C handler and returns the flag it sets.
/// `first` is printed on the first press; on the second the process exits
/// with 130 after printing `second` (if any). A process has one handler:
/// only the first call installs one (commands run one per process).
pub fn interrupt_on_ctrl_c(first: &'static str, second: Option<&'static str>) -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            if let Some(message) = second {
                eprintln!("\n{message}");
            }
            std::process::exit(130);
        }
        eprintln!("\n{first}");
    });
    interrupt
}
