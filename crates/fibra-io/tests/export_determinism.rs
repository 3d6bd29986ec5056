//! The same fibers and options give byte-identical files in separate processes, every file
//! of every format (side files included). The exporters run on one thread (fibra-io has no
//! rayon); that generation's output does not depend on the thread count is checked by
//! fibra-gen's `determinism.rs` (1 vs 3 threads) and `fibra generate` end to end by
//! `cli_generate.rs` (RAYON_NUM_THREADS 1 vs 2, separate processes).

mod export_fixture;

use export_fixture::*;
use fibra_io::export::ExportOptions;
use std::path::Path;

const NAMES: [&str; 5] = ["f.obj", "f.ply", "f.bcc", "f.usda", "f.txt"];

fn options() -> ExportOptions {
    ExportOptions {
        info: "determinism".into(),
        ..ExportOptions::default()
    }
}

/// Writes every format into `dir`; returns the names of all files written, sorted.
fn write_all(dir: &Path) -> Vec<String> {
    let fibers = sample_fibers();
    for name in NAMES {
        export(&dir.join(name), &options(), &fibers);
    }
    dir_entries(dir)
}

#[test]
#[ignore = "run by every_format_is_byte_identical_across_processes in child processes"]
fn probe_write_all() {
    let dir = std::env::var_os("FIBRA_EXPORT_OUT").expect("FIBRA_EXPORT_OUT");
    write_all(Path::new(&dir));
}

/// Runs `probe_write_all` in a child process writing into `dir`.
fn write_all_in_a_child(dir: &Path, threads: &str) {
    let out = std::process::Command::new(std::env::current_exe().expect("test binary"))
        .args(["--ignored", "--exact", "probe_write_all", "--nocapture"])
        .env("FIBRA_EXPORT_OUT", dir)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("child test runs");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && text.contains("1 passed"), "{text}");
}

#[test]
fn every_format_is_byte_identical_across_processes() {
    let dirs = [(); 3].map(|()| tempfile::tempdir().expect("dir"));
    let here = write_all(dirs[0].path());
    write_all_in_a_child(dirs[1].path(), "1");
    write_all_in_a_child(dirs[2].path(), "3");
    // The Mitsuba export writes its scene beside the curves: more files than formats.
    assert!(here.len() > NAMES.len(), "{here:?}");
    for d in &dirs[1..] {
        assert_eq!(dir_entries(d.path()), here, "the same files");
        for name in &here {
            let a = std::fs::read(dirs[0].path().join(name)).expect("a");
            let b = std::fs::read(d.path().join(name)).expect("b");
            assert!(!a.is_empty(), "{name}");
            assert!(a == b, "{name}: this process and a child process differ");
        }
    }
}

#[test]
fn different_input_gives_different_bytes() {
    let mut fibers = sample_fibers();
    let dir = tempfile::tempdir().expect("dir");
    let opts = ExportOptions::default();
    for name in ["f.obj", "f.ply", "f.bcc", "f.usda", "f.txt"] {
        let before = std::fs::read(&export(&dir.path().join(name), &opts, &fibers).files[0]);
        fibers[3].0[1][2] += 0.5;
        let after = std::fs::read(&export(&dir.path().join(name), &opts, &fibers).files[0]);
        assert_ne!(before.expect("before"), after.expect("after"), "{name}");
    }
}
