//! `patwin plot`: figures of a short real recording, and clear errors (never a panic) on files
//! that are not patwin recordings.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use patwin_cli::plot::{CONTACT_SIZE, JOINT_SIZE, TASK_SIZE, default_out_dir, plot_recording};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("patwin_plot_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 33, "{}: too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: no PNG signature",
        path.display()
    );
    assert_eq!(
        &b[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        path.display()
    );
    let be = |s: &[u8]| u32::from_be_bytes(s.try_into().unwrap());
    (be(&b[16..20]), be(&b[20..24]))
}

fn record(dir: &Path) -> PathBuf {
    let path = dir.join("pvaf_short.mcap");
    let setup = patwin::scenario::Setup::from_file(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/pvaf.json"
        )),
        Some(0.5),
    )
    .expect("scenario builds");
    patwin::sim::run(setup, patwin::sim::RunOptions::recording(&path));
    assert!(path.exists());
    path
}

fn plot_cli(file: &Path, out: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .arg("plot")
        .arg(file)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn plots_a_real_recording_and_rejects_other_files() {
    let dir = temp_dir("all");
    let rec = record(&dir);

    // The figures of a real run: one per controlled joint, contact, and the tool path (pvaf
    // states its commands in task units).
    let out = dir.join("figs");
    let report = plot_recording(&rec, &out).expect("plots");
    let names: Vec<String> = report
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "pvaf_short_joint_1_s.png",
            "pvaf_short_contact.png",
            "pvaf_short_task.png"
        ]
    );
    assert_eq!(report.ticks, 5000);
    for (f, size) in report
        .files
        .iter()
        .zip([JOINT_SIZE, CONTACT_SIZE, TASK_SIZE])
    {
        assert_eq!(png_size(f), size, "{}", f.display());
        assert!(
            std::fs::metadata(f).unwrap().len() > 10_000,
            "{}: suspiciously small",
            f.display()
        );
    }
    assert_eq!(default_out_dir(&rec), dir.join("pvaf_short"));

    // The command line: default output directory beside the recording, exit 0.
    let o = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .arg("plot")
        .arg(&rec)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        png_size(&dir.join("pvaf_short/pvaf_short_contact.png")),
        CONTACT_SIZE
    );

    // A text file.
    let text = dir.join("notes.txt");
    std::fs::write(&text, "not a recording\n").unwrap();
    // A truncated recording (cut in the middle).
    let bytes = std::fs::read(&rec).unwrap();
    let truncated = dir.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    // A valid MCAP from someone else.
    let foreign = dir.join("foreign.mcap");
    common::write_foreign_mcap(&foreign);
    let missing = dir.join("missing.mcap");
    for (file, want) in [
        (&text, "not an MCAP file"),
        (&truncated, "truncated"),
        (&foreign, "/pa"),
        (&missing, "cannot open"),
    ] {
        let out = dir.join("never");
        let err = plot_recording(file, &out).unwrap_err().to_string();
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        assert!(err.contains(&name) && err.contains(want), "{name}: {err}");
        assert!(!out.exists(), "{name}: no output directory on an error");
        let (code, stderr) = plot_cli(file, &out);
        assert_eq!(code, 1, "{name}: {stderr}");
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{name}: one line: {stderr}"
        );
        assert!(
            stderr.starts_with("error: ") && stderr.contains(&name),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
