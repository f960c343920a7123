//! Ipopt's console captured for a moment. Ipopt prints to the C `stdout` (descriptor 1)
//! whatever its console journal takes, and it takes the messages about rejected options
//! ("Tried to set Option: ...") before any `print_level` is in force. A [`Capture`]
//! points descriptor 1 at a pipe, drained by a thread, until it is finished or dropped,
//! and returns what was written. Rust's own stdout is locked meanwhile, so that another
//! thread's `println!` waits instead of being captured; the caller holds the solve lock,
//! so no other Ipopt prints either.
use std::ffi::{c_int, c_void};
use std::io::{Read, StdoutLock, Write};
use std::os::fd::{AsFd, AsRawFd, OwnedFd};
use std::thread::JoinHandle;

unsafe extern "C" {
    fn dup2(from: c_int, to: c_int) -> c_int;
    fn fflush(stream: *mut c_void) -> c_int;
}

/// Descriptor 1 redirected into a pipe (see the module documentation).
pub(super) struct Capture {
    /// The descriptor 1 had before (close-on-exec), restored by [`Capture::restore`].
    saved: Option<OwnedFd>,
    /// The thread reading the pipe until its writers are closed.
    reader: Option<JoinHandle<Vec<u8>>>,
    /// Rust's stdout, held until descriptor 1 is restored.
    _rust_stdout: StdoutLock<'static>,
}

/// Flushes the C library's output streams (Ipopt's journal writes through `stdout`).
fn flush_c_streams() {
    // SAFETY: fflush(NULL) flushes every C output stream; no Rust data is passed.
    unsafe { fflush(std::ptr::null_mut()) };
}

impl Capture {
    /// Redirects descriptor 1 into a pipe; None (and descriptor 1 left as it was) when a
    /// pipe, a duplicate or the reading thread cannot be had.
    pub(super) fn start() -> Option<Capture> {
        let mut rust_stdout = std::io::stdout().lock();
        let _ = rust_stdout.flush();
        flush_c_streams();
        let saved = rust_stdout.as_fd().try_clone_to_owned().ok()?;
        let (mut pipe_out, pipe_in) = std::io::pipe().ok()?;
        let reader = std::thread::Builder::new()
            .name("ipopt-console".into())
            .spawn(move || {
                let mut text = Vec::new();
                let _ = pipe_out.read_to_end(&mut text);
                text
            })
            .ok()?;
        // SAFETY: both descriptors are open (`pipe_in` is owned here, 1 is stdout's);
        // dup2 only makes 1 another descriptor of the pipe's write end.
        let redirected = unsafe { dup2(pipe_in.as_raw_fd(), 1) } >= 0;
        // Descriptor 1 is now the pipe's only writer: restoring it ends the reader.
        drop(pipe_in);
        if !redirected {
            let _ = reader.join();
            return None;
        }
        Some(Capture {
            saved: Some(saved),
            reader: Some(reader),
            _rust_stdout: rust_stdout,
        })
    }

    /// Restores descriptor 1 and returns what was written to it meanwhile.
    pub(super) fn finish(mut self) -> String {
        String::from_utf8_lossy(&self.restore()).into_owned()
    }

    fn restore(&mut self) -> Vec<u8> {
        let Some(saved) = self.saved.take() else {
            return Vec::new();
        };
        flush_c_streams();
        // SAFETY: `saved` is an open descriptor owned here; dup2 makes 1 a copy of it
        // again (and closes 1's pipe end, so the reader sees the end of the pipe). It
        // can fail only transiently (EINTR, EBUSY), so it is tried again.
        let restored = (0..100).any(|_| unsafe { dup2(saved.as_raw_fd(), 1) } >= 0);
        drop(saved);
        let reader = self.reader.take();
        if !restored {
            // The pipe would stay open: leave its reader rather than wait for it.
            return Vec::new();
        }
        reader.and_then(|r| r.join().ok()).unwrap_or_default()
    }
}

impl Drop for Capture {
    fn drop(&mut self) {
        self.restore();
    }
}

/// The first line of what Ipopt said, with its runs of spaces made single (empty when it
/// said nothing).
pub(super) fn first_line(said: &str) -> String {
    said.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}
