//! Live progress on stderr and Ctrl-C as a clean stop.
use dmocc::ipopt::IterationRecord;
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Installs the Ctrl-C handler (once; also for SIGTERM and SIGHUP): it asks the running
/// solve to stop at its next iteration; the iterate reached is then written. A second
/// signal at least [`SECOND_SIGNAL_AFTER`] after the first quits at once with 130; copies
/// of one signal that arrive together (`timeout` sends its signal both to the command
/// and to its process group, and a terminal's Ctrl-C reaches the whole foreground group)
/// count as one.
pub fn install_interrupt_handler() {
    HANDLER.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            let first = *FIRST_SIGNAL.get_or_init(std::time::Instant::now);
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                if first.elapsed() >= SECOND_SIGNAL_AFTER {
                    // A second Ctrl-C: leave at once.
                    std::process::exit(130);
                }
                return;
            }
            say_err!("\ninterrupted: stopping Ipopt at its next iteration (Ctrl-C again to quit)");
        });
    });
}

/// How long after the first signal another one counts as a second Ctrl-C.
pub const SECOND_SIGNAL_AFTER: std::time::Duration = std::time::Duration::from_millis(500);

/// When the first signal arrived.
static FIRST_SIGNAL: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();

/// Stops the running solve at its next iteration, as a first Ctrl-C does.
pub fn request_stop() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// For a sweep's worker: stdin is a pipe from the sweep, which never writes to it; its
/// end (the sweep exited or was killed, even by SIGKILL) stops the solve at its next
/// iteration, which writes its iterate; a solve still running 30 s later quits (130).
pub fn watch_parent() {
    std::thread::spawn(|| {
        let mut sink = [0u8; 64];
        let mut stdin = std::io::stdin();
        while matches!(std::io::Read::read(&mut stdin, &mut sink), Ok(n) if n > 0) {}
        // Not eprintln!: stderr may be a pipe to the parent that is gone (a panic here
        // would end this thread before the stop).
        let _ = writeln!(
            std::io::stderr(),
            "the process that started this worker has ended: stopping"
        );
        request_stop();
        std::thread::sleep(std::time::Duration::from_secs(30));
        std::process::exit(130);
    });
}

/// Whether Ctrl-C was pressed.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// A one-line live display of Ipopt's progress.
pub struct Progress {
    label: String,
    live: bool,
}

impl Progress {
    /// Live on a terminal unless `quiet`.
    pub fn new(label: &str, quiet: bool) -> Self {
        Progress {
            label: label.to_string(),
            live: !quiet && std::io::stderr().is_terminal(),
        }
    }

    /// Shows one iteration; returns false when the solve should stop (Ctrl-C).
    pub fn update(&mut self, start: usize, r: &IterationRecord) -> bool {
        if self.live {
            say_err_part!(
                "\r{:<22} start {:>2}  iter {:>4}  objective {:>13.6e}  inf_pr {:>8.1e}  inf_du {:>8.1e}{}\x1b[K",
                self.label,
                start + 1,
                r.iteration,
                r.objective,
                r.inf_pr,
                r.inf_du,
                if r.restoration { "  (restoration)" } else { "" }
            );
            let _ = std::io::stderr().flush();
        }
        !interrupted()
    }

    /// Ends the live line.
    pub fn finish(&mut self) {
        if self.live {
            say_err_part!("\r\x1b[K");
            let _ = std::io::stderr().flush();
        }
    }
}
