//! Writes the files that the Python tests (`python/tests/test_export_*.py`) open with USD and
//! Mitsuba. Ignored by default; the Python tests run it as
//! `FIBRA_EXPORT_OUT=DIR cargo test -p fibra-io --test export_pyfixture -- --ignored`.
//! It writes `fibers.{obj,ply,bcc,usda,txt,xml}` and `expected.json` (the input's counts and
//! radius; the Python tests compute bounds themselves), and `fibers_anim.usda`: the same fibers
//! over the frames 0..=2 at 12 fps, shifted by 0.3 along x a frame (time-sampled points).

use std::path::PathBuf;

use fibra_io::export::usda::UsdaAnimSink;
use fibra_io::export::{open_sink, ExportOptions, MitsubaOptions};

/// Twelve helical fibers twisted around the Y axis: a short yarn, 2 units long.
fn yarn() -> Vec<(Vec<[f32; 3]>, f32)> {
    (0..12)
        .map(|f| {
            let phase = f as f32 / 12.0 * std::f32::consts::TAU;
            let ring = if f % 2 == 0 { 0.12 } else { 0.25 };
            let points = (0..=40)
                .map(|i| {
                    let y = -1.0 + 2.0 * i as f32 / 40.0;
                    let a = phase + 3.0 * y;
                    [ring * a.cos(), y, ring * a.sin()]
                })
                .collect();
            (points, 0.05)
        })
        .collect()
}

#[test]
#[ignore = "writes fixtures for the Python tests; needs FIBRA_EXPORT_OUT"]
fn write_fixture_files() {
    let out = PathBuf::from(std::env::var_os("FIBRA_EXPORT_OUT").expect("set FIBRA_EXPORT_OUT"));
    std::fs::create_dir_all(&out).expect("create FIBRA_EXPORT_OUT");
    let fibers = yarn();
    let mitsuba = MitsubaOptions {
        width: 64,
        height: 64,
        spp: 4,
        max_depth: 8,
        ..Default::default()
    };
    let opts = ExportOptions {
        info: "python fixture".into(),
        mitsuba,
        ..Default::default()
    };
    for name in [
        "fibers.obj",
        "fibers.ply",
        "fibers.bcc",
        "fibers.usda",
        "fibers.txt",
    ] {
        let mut sink = open_sink(&out.join(name), &opts).expect("open");
        for (points, radius) in &fibers {
            sink.fiber(points, *radius).expect("valid");
        }
        let summary = sink.finish().expect("finish");
        assert_eq!(summary.fibers, fibers.len() as u64);
    }
    let mut anim = UsdaAnimSink::create(&out.join("fibers_anim.usda"), &opts, 0, 2, 12.0)
        .expect("open the animation");
    for t in 0..=2u64 {
        anim.begin_frame(t).expect("frame");
        for (points, radius) in &fibers {
            let moved: Vec<[f32; 3]> = points
                .iter()
                .map(|p| [p[0] + 0.3 * t as f32, p[1], p[2]])
                .collect();
            anim.fiber(&moved, *radius).expect("valid");
        }
        anim.end_frame().expect("end frame");
    }
    anim.finish().expect("finish the animation");
    let counts: Vec<String> = fibers.iter().map(|f| f.0.len().to_string()).collect();
    let vertices: usize = fibers.iter().map(|f| f.0.len()).sum();
    let json = format!(
        "{{\"fibers\": {}, \"vertices\": {vertices}, \"counts\": [{}], \"radius\": 0.05, \
         \"meters_per_unit\": {}}}\n",
        fibers.len(),
        counts.join(", "),
        opts.meters_per_unit,
    );
    std::fs::write(out.join("expected.json"), json).expect("write expected.json");
}
