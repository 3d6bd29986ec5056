//! Failed and interrupted runs never leave a half-written output nor a temporary file.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_one_line_error, entries, fibra, knit_sample, run_in};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// A directory that is not empty sits at the target path: the sink writes everything, and then
/// the final rename fails (a directory cannot be replaced by a file).
fn rename_fails(target: &str, blocker: &str) {
    let dir = tempfile::tempdir().unwrap();
    knit_sample(dir.path());
    let block = dir.path().join(blocker);
    std::fs::create_dir(&block).unwrap();
    std::fs::write(block.join("keep"), b"mine").unwrap();
    let before = entries(dir.path());
    let args = [
        "generate",
        "knit.bcc",
        "-o",
        target,
        "--fibers-per-ply",
        "2",
    ];
    let out = run_in(dir.path(), &args);
    assert_one_line_error(&out, target, &[blocker]);
    assert_eq!(
        entries(dir.path()),
        before,
        "{target}: nothing new in the folder"
    );
    assert_eq!(entries(&block), vec!["keep".to_string()]);
    assert_eq!(std::fs::read(block.join("keep")).unwrap(), b"mine");
}

#[test]
fn a_failed_final_rename_leaves_nothing() {
    for ext in ["obj", "ply", "bcc", "usda", "txt"] {
        let target = format!("out.{ext}");
        rename_fails(&target, &target);
    }
}

#[test]
fn a_failed_scene_rename_leaves_no_curve_file() {
    rename_fails("out.txt", "out.xml");
}

/// Hidden temporary files (`.NAME.tmp-PID...`) in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    entries(dir)
        .into_iter()
        .filter(|n| n.starts_with('.') && n.contains(".tmp-"))
        .collect()
}

#[cfg(unix)]
#[test]
fn ctrl_c_during_a_long_generate_leaves_nothing() {
    let Some(model) = fibra_testdata::data_file("bcc/alien_sweater.bcc") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("sweater.obj");
    let mut child = fibra()
        // The whole export (15.5 GB) would be refused up front on a fuller disk; the test
        // stops it after a second, so it claims a disk that fits it (see `disk.rs`).
        .env("FIBRA_FREE_BYTES", "1000000000000")
        .args(["generate", model.to_str().unwrap(), "-o"])
        .arg(&target)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary output exists (the Ctrl-C handler is in place by then) and
    // generation has run for a while, then interrupt it as a terminal would.
    let start = Instant::now();
    while temporaries(dir.path()).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no temporary file"
        );
        assert!(child.try_wait().unwrap().is_none(), "fibra ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(1000));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the full sweater takes longer"
    );
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let stopped = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        stopped.elapsed() < Duration::from_secs(5),
        "stops promptly: {:?}",
        stopped.elapsed()
    );
    let line = assert_one_line_error(&out, "interrupted", &["interrupted", "sweater.obj"]);
    assert!(line.contains("nothing written"), "{line}");
    assert!(!target.exists(), "no partial target");
    assert!(
        entries(dir.path()).is_empty(),
        "left: {:?}",
        entries(dir.path())
    );
}
