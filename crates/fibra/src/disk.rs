//! Refusing a long job up front when its output would not fit on the disk.
//!
//! How it works: the free space of the output's file system is `statvfs`'s `f_bavail ×
//! f_frsize` (the blocks an unprivileged user may still take). The environment variable
//! `FIBRA_FREE_BYTES` replaces it (tests use it to fake a full disk).

use anyhow::{bail, Result};
use std::path::Path;

/// Bytes free for this user on the file system holding `dir` (`None` if it cannot be told).
pub fn free_bytes(dir: &Path) -> Option<u64> {
    if let Ok(v) = std::env::var("FIBRA_FREE_BYTES") {
        return v.trim().parse().ok();
    }
    statvfs_free(dir)
}

#[cfg(unix)]
fn statvfs_free(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut s = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a NUL-terminated path and `s` a buffer of the struct statvfs fills.
    let rc = unsafe { libc::statvfs(c.as_ptr(), s.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled the struct.
    let s = unsafe { s.assume_init() };
    #[allow(clippy::useless_conversion)] // the field types differ between platforms
    Some(u64::from(s.f_bavail).saturating_mul(u64::from(s.f_frsize)))
}

#[cfg(not(unix))]
fn statvfs_free(_dir: &Path) -> Option<u64> {
    None
}

/// The folder an output path is written in.
pub fn folder_of(out: &Path) -> &Path {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

pub fn megabytes(b: u64) -> String {
    format!("{:.1} MB", b as f64 / 1e6)
}

/// Fail with the estimate when `estimate` bytes (described by `what`) would not fit beside
/// `out`.
pub fn check_fits(out: &Path, estimate: u64, what: &str) -> Result<()> {
    let dir = folder_of(out);
    if let Some(free) = free_bytes(dir) {
        if estimate > free {
            bail!(
                "{} would need about {} ({what}) but only {} are free in {}; nothing written",
                out.display(),
                megabytes(estimate),
                megabytes(free),
                dir.display()
            );
        }
    }
    Ok(())
}
