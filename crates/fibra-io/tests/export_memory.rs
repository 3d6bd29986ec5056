//! Streaming check: writing 2 million vertices must not grow peak memory with the output.
//!
//! Linux only (reads `/proc/self/status`); this file holds one test, so no other test of the
//! same process allocates meanwhile. Peak RSS (VmHWM) is reset through
//! `/proc/self/clear_refs` before each format where the kernel allows it.

use fibra_io::export::{open_sink, ExportOptions, FiberSink, MemorySink};

const VERTICES: usize = 2_000_000;
const PER_FIBER: usize = 200;
/// Kept vertices would cost 12 bytes each (24 MB for 2M); buffers are a few MiB.
const GROWTH_LIMIT_KIB: u64 = 16 * 1024;

fn status_kib(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    line[field.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

#[test]
fn peak_memory_does_not_grow_with_output_size() {
    if status_kib("VmHWM:").is_none() {
        let why = "no VmHWM in /proc/self/status (Linux only): peak memory cannot be measured";
        assert!(
            !fibra_testdata::in_ci(),
            "{why}; CI=true makes this a failure"
        );
        eprintln!("SKIPPED: {why}");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["m.obj", "m.ply", "m.bcc", "m.usda", "m.txt"] {
        let path = dir.path().join(name);
        let sink = open_sink(&path, &ExportOptions::default()).expect("open");
        let (summary, growth) = stream_and_measure(sink);
        eprintln!(
            "{name}: {} MB written, peak RSS grew {growth} KiB",
            summary.bytes / 1_000_000
        );
        assert_eq!(summary.vertices, VERTICES as u64);
        assert!(
            growth < GROWTH_LIMIT_KIB,
            "{name}: peak RSS grew {growth} KiB"
        );
        for f in &summary.files {
            std::fs::remove_file(f).expect("remove");
        }
    }
    // Control: a sink that keeps the vertices must show up in the same measurement.
    let (_, kept) = stream_and_measure(Box::new(MemorySink::default()));
    eprintln!("memory sink (control): peak RSS grew {kept} KiB");
    assert!(
        kept > GROWTH_LIMIT_KIB,
        "the measurement cannot see kept vertices ({kept} KiB)"
    );
}

/// Streams 2M vertices into `sink`; returns its summary and the peak-RSS growth in KiB.
fn stream_and_measure(mut sink: Box<dyn FiberSink>) -> (fibra_io::export::ExportSummary, u64) {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = status_kib("VmRSS:").expect("VmRSS");
    let mut fiber = vec![[0.0f32; 3]; PER_FIBER];
    for f in 0..VERTICES / PER_FIBER {
        for (i, p) in fiber.iter_mut().enumerate() {
            let t = (f * PER_FIBER + i) as f32 * 1e-3;
            *p = [t.sin() * 20.0, t * 0.01, t.cos() * 20.0];
        }
        sink.fiber(&fiber, 0.01).expect("valid");
    }
    let summary = sink.finish().expect("finish");
    let peak = status_kib("VmHWM:").expect("VmHWM");
    (summary, peak.saturating_sub(before))
}
