//! On a terminal, `patwin run` draws a progress bar on stderr; interrupted with Ctrl-C, it
//! clears the bar before the summary, so no stale progress line is left above it. Runs the real
//! binary on a pseudo-terminal of 80 columns.

use std::io::Read;
use std::os::fd::OwnedFd;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use nix::pty::{Winsize, openpty};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

#[test]
fn ctrl_c_leaves_no_progress_line_above_the_summary() {
    let ws = Winsize {
        ws_row: 24,
        ws_col: 80,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    let pty = openpty(Some(&ws), None).expect("a pseudo-terminal");
    let slave = |fd: &OwnedFd| Stdio::from(fd.try_clone().unwrap());
    let scenario = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("scenarios/pvaf.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["run", scenario.to_str().unwrap(), "--no-record"])
        .stdin(slave(&pty.slave))
        .stdout(slave(&pty.slave))
        .stderr(slave(&pty.slave))
        .spawn()
        .unwrap();
    drop(pty.slave);
    // Read the terminal in a thread until the child closes it.
    let master = std::fs::File::from(pty.master.try_clone().unwrap());
    let reader = std::thread::spawn(move || {
        let mut master = master;
        let mut out = Vec::new();
        let mut buf = [0u8; 4096];
        while let Ok(n) = master.read(&mut buf) {
            if n == 0 {
                break;
            }
            out.extend_from_slice(&buf[..n]);
        }
        out
    });
    // Wait for the bar, then Ctrl-C.
    std::thread::sleep(Duration::from_millis(1500));
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the run stops on Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    drop(pty.master);
    let out = String::from_utf8_lossy(&reader.join().unwrap()).into_owned();
    assert_eq!(status.code(), Some(130), "{out}");
    let at = out
        .find("scenario ")
        .unwrap_or_else(|| panic!("no summary in {out:?}"));
    let before = &out[..at];
    assert!(before.contains("eta"), "a progress bar was drawn: {out:?}");
    // Every frame of the bar fits the 80 columns: a line the terminal wraps is one the bar
    // cannot clear (its first half stays on screen).
    for frame in before.split("\x1b[2K").filter(|f| f.contains("eta")) {
        let visible = frame.trim_matches(['\r', '\n']).trim_end();
        assert!(
            visible.chars().count() <= 80,
            "a {}-column frame: {visible:?}",
            visible.chars().count()
        );
        assert!(
            !visible.contains("\x1b[1A"),
            "a frame that moved up a line: {visible:?}"
        );
    }
    // The last thing before the summary clears the bar's line; nothing of it follows.
    let cleared = before.rfind("\x1b[2K").expect("the bar's line is cleared");
    assert!(
        before[cleared + 4..].trim_matches(['\r', '\n']).is_empty(),
        "left above the summary: {:?}",
        &before[cleared..]
    );
    assert!(out.contains("interrupted"), "{out}");
}
