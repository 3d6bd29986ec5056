//! Finds fibra's shared test data: real BCC models, Cornell configs and generated fibers.
//!
//! The data is not in the repository (its licence is not stated). Tests find it through one
//! variable, `FIBRA_DATA`, which defaults to `../shared/data` beside the checkout. When it is
//! missing a test skips loudly, except with `CI=true`, where a missing data set fails the run.

use std::path::PathBuf;

/// Whether we run under CI (`CI=true` or `CI=1`).
pub fn in_ci() -> bool {
    matches!(std::env::var("CI").as_deref(), Ok("true") | Ok("1"))
}

/// The workspace root: two levels above the running test's crate (cargo sets
/// `CARGO_MANIFEST_DIR` when it runs a test), else above this crate as it was built.
pub fn workspace_root() -> PathBuf {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
    manifest
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")))
        .ancestors()
        .nth(2)
        .expect("crates/fibra-testdata sits two levels below the root")
        .to_path_buf()
}

/// The shared data folder, or `None` (after a loud message) when it is absent outside CI.
///
/// # Panics
/// With `CI=true` when the folder is missing: CI must never skip data tests.
pub fn data_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("FIBRA_DATA") {
        Some(d) => PathBuf::from(d),
        None => workspace_root().join("../shared/data"),
    };
    if dir.join("bcc").is_dir() {
        return Some(dir);
    }
    if in_ci() {
        panic!(
            "test data not found at {} (set FIBRA_DATA); CI=true makes this a failure",
            dir.display()
        );
    }
    eprintln!(
        "SKIPPED: test data not found at {} (set FIBRA_DATA to run this test)",
        dir.display()
    );
    None
}

/// A file below the data folder, or `None` when the folder is absent (see [`data_dir`]).
///
/// # Panics
/// When the folder exists but the file does not: the data set is incomplete.
pub fn data_file(rel: &str) -> Option<PathBuf> {
    let p = data_dir()?.join(rel);
    assert!(p.is_file(), "test data file missing: {}", p.display());
    Some(p)
}

/// The BCC models of the shared data (six of them), in name order; empty outside CI when the
/// data folder is absent.
///
/// # Panics
/// When the folder exists but its `bcc/` holds no `.bcc` file under `CI=true` (the tests that
/// loop over the models would check nothing); outside CI that says SKIPPED and returns nothing.
pub fn bcc_models() -> Vec<PathBuf> {
    let Some(dir) = data_dir() else {
        return Vec::new();
    };
    let bcc = dir.join("bcc");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&bcc)
        .expect("bcc folder readable")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "bcc"))
        .collect();
    v.sort();
    if v.is_empty() {
        let why = format!("no .bcc model in {}", bcc.display());
        assert!(!in_ci(), "{why}; CI=true makes this a failure");
        eprintln!("SKIPPED: {why} (the tests over the shared models check nothing)");
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `probe_bcc_models` in a child process with `FIBRA_DATA=data` and `CI=ci`.
    fn run_probe(data: &std::path::Path, ci: Option<&str>) -> (bool, String) {
        let mut cmd = std::process::Command::new(std::env::current_exe().expect("test binary"));
        cmd.args([
            "--ignored",
            "--exact",
            "tests::probe_bcc_models",
            "--nocapture",
        ])
        .env("FIBRA_DATA", data)
        .env_remove("CI");
        if let Some(ci) = ci {
            cmd.env("CI", ci);
        }
        let out = cmd.output().expect("child test runs");
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.success(), text)
    }

    #[test]
    #[ignore = "run by an_empty_model_folder_skips_loudly_but_fails_under_ci in a child process"]
    fn probe_bcc_models() {
        println!("models: {}", bcc_models().len());
    }

    #[test]
    fn an_empty_model_folder_skips_loudly_but_fails_under_ci() {
        let data = std::env::temp_dir().join(format!("fibra-testdata-{}", std::process::id()));
        let bcc = data.join("bcc");
        std::fs::create_dir_all(&bcc).expect("temp data folder");
        std::fs::write(bcc.join("notes.txt"), "not a model").expect("write");
        let (ok, text) = run_probe(&data, None);
        assert!(ok && text.contains("SKIPPED: no .bcc model in"), "{text}");
        assert!(text.contains("models: 0"), "{text}");
        for ci in ["true", "1"] {
            let (ok, text) = run_probe(&data, Some(ci));
            assert!(!ok, "CI={ci} must fail: {text}");
            assert!(text.contains("CI=true makes this a failure"), "{text}");
        }
        // Control: with a model in the folder the same probe finds it, under CI too.
        std::fs::write(bcc.join("a.bcc"), b"BCC").expect("write");
        let (ok, text) = run_probe(&data, Some("1"));
        assert!(ok && text.contains("models: 1"), "{text}");
        assert!(!text.contains("SKIPPED"), "{text}");
        let _ = std::fs::remove_dir_all(&data);
    }
}
