//! A test's note of what it left out, where the test output shows it. libtest keeps what a
//! passing test prints with `println!` to itself, so a skip said that way is read by no
//! one; this writes to the process's stderr directly, past the capture, with the test's
//! name (libtest names each test's thread after it).

use std::io::Write;

/// Prints `SKIPPED (test): what` to stderr, uncaptured.
pub fn skipped(what: impl std::fmt::Display) {
    let thread = std::thread::current();
    let name = thread.name().unwrap_or("a test");
    // A lost note is no reason to fail the test that skipped.
    let _ = writeln!(std::io::stderr().lock(), "SKIPPED ({name}): {what}");
}
