//! The library's test helpers (`tests/common`) plus the ones that run the `patwin` binary, which
//! this crate builds.
#![allow(dead_code)]

#[path = "../../../tests/common/mod.rs"]
mod core;
pub use core::*;

pub mod png;

/// Runs the `patwin` binary with `args`; (exit code, stderr).
pub fn patwin(args: &[&str]) -> (Option<i32>, String) {
    let (code, _, stderr) = patwin_out(args);
    (code, stderr)
}

/// Runs the `patwin` binary with `args`; (exit code, stdout, stderr).
pub fn patwin_out(args: &[&str]) -> (Option<i32>, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(args)
        .current_dir(repo_root())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
