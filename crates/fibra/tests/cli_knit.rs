//! `fibra knit` through the binary: a mesh in, a yarn-level model out that every command
//! takes; meshes straight into render/info/generate; deformed copies; colours; bad input.
#![allow(clippy::unwrap_used)]

mod common;
use common::{assert_one_line_error, entries, ok_in, render_tiny, run_in, run_tiny};
use std::path::Path;

/// A 6 × 4 cm quad (two triangles, UVs in metres) as OBJ, in `dir`; `dz` lifts its corner.
fn quad_obj(dir: &Path, name: &str, dz: f32) {
    let text = format!(
        "mtllib missing.mtl\nv 0 0 0\nv 0.06 0 0\nv 0.06 0.04 {dz}\nv 0 0.04 0\nvt 0 0\nvt 0.06 0\nvt 0.06 0.04\nvt 0 0.04\nf 1/1 2/2 3/3 4/4\n"
    );
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn knit_writes_a_model_every_command_takes() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    quad_obj(dir, "quad.obj", 0.0);
    let (_, err) = ok_in(dir, &["knit", "quad.obj", "-o", "quad.bcc"]);
    assert!(err.contains("stitches"), "{err}");
    // Same input, same bytes.
    ok_in(dir, &["knit", "quad.obj", "-o", "again.bcc"]);
    assert_eq!(
        std::fs::read(dir.join("quad.bcc")).unwrap(),
        std::fs::read(dir.join("again.bcc")).unwrap()
    );
    // info describes the written model and the mesh knitted on load alike.
    let (a, _) = ok_in(dir, &["info", "quad.bcc"]);
    let (b, _) = ok_in(dir, &["info", "quad.obj"]);
    let line = |t: &str, k: &str| t.lines().find(|l| l.starts_with(k)).unwrap().to_string();
    assert_eq!(line(&a, "curves"), line(&b, "curves"));
    assert!(line(&b, "knit").contains("stockinette"), "{b}");
    assert!(line(&b, "mesh").contains("2 triangles"), "{b}");
    assert_eq!(line(&a, "control points"), line(&b, "control points"));
    // At 22 x 30 stitches per 10 cm a 6 x 4 cm piece has 13 columns and 11 rows of loops.
    let curves: usize = line(&a, "curves")
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((9..=12).contains(&curves), "{a}");
    // Text curves too, with the same points.
    ok_in(dir, &["knit", "quad.obj", "-o", "quad.txt"]);
    let (t, _) = ok_in(dir, &["info", "quad.txt"]);
    assert_eq!(line(&a, "control points"), line(&t, "control points"));
    // generate takes the mesh directly.
    let (_, g) = ok_in(dir, &["generate", "quad.obj", "-o", "f.ply"]);
    assert!(g.contains("fibers"), "{g}");
}

#[test]
fn deformed_copy_moves_the_yarns_and_rest_copy_reproduces_them() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    quad_obj(dir, "rest.obj", 0.0);
    quad_obj(dir, "bent.obj", 0.02);
    ok_in(dir, &["knit", "rest.obj", "-o", "rest.bcc"]);
    ok_in(
        dir,
        &[
            "knit",
            "rest.obj",
            "--deformed",
            "rest.obj",
            "-o",
            "same.bcc",
        ],
    );
    ok_in(
        dir,
        &[
            "knit",
            "rest.obj",
            "--deformed",
            "bent.obj",
            "-o",
            "bent.bcc",
        ],
    );
    let rest = std::fs::read(dir.join("rest.bcc")).unwrap();
    assert_eq!(rest, std::fs::read(dir.join("same.bcc")).unwrap());
    let bent = std::fs::read(dir.join("bent.bcc")).unwrap();
    assert_eq!(rest.len(), bent.len(), "same curves and points");
    assert_ne!(rest, bent);
    // Other triangles: refused, naming the deformed file.
    std::fs::write(
        dir.join("other.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let out = run_in(
        dir,
        &["knit", "rest.obj", "--deformed", "other.obj", "-o", "x.bcc"],
    );
    assert_one_line_error(&out, "other topology", &["other.obj", "triangles"]);
    assert!(!dir.join("x.bcc").exists());
}

#[test]
fn colours_beside_the_model_are_read_by_render() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    quad_obj(dir, "quad.obj", 0.0);
    ok_in(
        dir,
        &[
            "knit",
            "quad.obj",
            "-o",
            "s.bcc",
            "--knit-colors",
            "stripes",
            "--stripe-rows",
            "2",
        ],
    );
    let colors = std::fs::read_to_string(dir.join("s.colors.txt")).unwrap();
    let lines: Vec<&str> = colors.lines().filter(|l| !l.starts_with('#')).collect();
    let (info, _) = ok_in(dir, &["info", "s.bcc"]);
    assert!(
        info.contains(&format!("curves           {} ", lines.len())),
        "{info}"
    );
    // Rows 0-1 one colour, rows 2-3 the next.
    assert_eq!(lines[0], lines[1]);
    assert_ne!(lines[1], lines[2]);
    // A colour chart cuts yarns where the colour changes (intarsia): more curves.
    std::fs::write(dir.join("chart.txt"), "0011\n").unwrap();
    ok_in(
        dir,
        &[
            "knit",
            "quad.obj",
            "-o",
            "c.bcc",
            "--knit-colors",
            "cells",
            "--color-chart",
            "chart.txt",
        ],
    );
    let (ci, _) = ok_in(dir, &["info", "c.bcc"]);
    let n = |t: &str| -> usize {
        t.lines()
            .find(|l| l.starts_with("curves"))
            .unwrap()
            .split_whitespace()
            .nth(1)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(n(&ci) > 2 * n(&info), "{ci}");
    render_tiny(dir, &["s.bcc", "--colors", "s.colors.txt", "-o", "s.png"]);
    // The mesh straight into render, its knit colours used.
    render_tiny(
        dir,
        &["quad.obj", "--knit-colors", "stripes", "-o", "q.png"],
    );
    assert!(dir.join("q.png").is_file());
    // And into the exact reference.
    run_tiny(
        dir,
        &["reference", "--exact", "quad.obj", "-o", "r.png"],
        &[],
    );
    assert!(dir.join("r.png").is_file());
}

#[test]
fn patterns_and_projection() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    quad_obj(dir, "quad.obj", 0.0);
    std::fs::write(dir.join("cable.txt"), "kppk\nkppk\npkkp\n").unwrap();
    for p in ["garter", "rib2x2", "seed", "cable.txt"] {
        ok_in(dir, &["knit", "quad.obj", "--pattern", p, "-o", "p.bcc"]);
    }
    // No UVs: refused with the way out named; --project knits it.
    std::fs::write(
        dir.join("nouv.obj"),
        "v 0 0 0\nv 0.06 0 0\nv 0.06 0.04 0\nv 0 0.04 0\nf 1 2 3 4\n",
    )
    .unwrap();
    let out = run_in(dir, &["knit", "nouv.obj", "-o", "n.bcc"]);
    assert_one_line_error(&out, "no UVs", &["no UVs", "--project", "nouv.obj"]);
    for how in ["planar", "box", "cylindrical"] {
        let out = run_in(dir, &["knit", "nouv.obj", "--project", how, "-o", "n.bcc"]);
        // A flat quad seen from its side by a cylinder: nothing may fit, but never a panic.
        let (_, err) = common::texts(&out);
        assert!(
            out.status.success() || err.starts_with("error: "),
            "{how}: {err}"
        );
    }
    ok_in(
        dir,
        &["knit", "nouv.obj", "--project", "planar", "-o", "n.bcc"],
    );
    // Built-in surfaces need no file.
    ok_in(
        dir,
        &[
            "knit",
            "builtin:cylinder",
            "--gauge",
            "10x14",
            "-o",
            "sleeve.bcc",
        ],
    );
}

#[test]
fn bad_input_is_one_line_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    quad_obj(dir, "quad.obj", 0.0);
    std::fs::write(dir.join("empty.obj"), "# nothing\n").unwrap();
    std::fs::write(
        dir.join("nan.obj"),
        "v nan 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("flat_uv.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 2 0\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    std::fs::write(dir.join("broken.glb"), b"glTF\x02\x00\x00\x00junk").unwrap();
    let before = entries(dir);
    let cases: [(&[&str], &[&str]); 9] = [
        (&["knit", "missing.obj", "-o", "o.bcc"], &["missing.obj"]),
        (
            &["knit", "empty.obj", "-o", "o.bcc"],
            &["no triangles", "empty.obj"],
        ),
        (
            &["knit", "nan.obj", "-o", "o.bcc"],
            &["non-finite", "nan.obj"],
        ),
        (
            &["knit", "flat_uv.obj", "-o", "o.bcc"],
            &["area", "flat_uv.obj"],
        ),
        (
            &["knit", "broken.glb", "-o", "o.bcc"],
            &["glTF", "broken.glb"],
        ),
        (
            &["knit", "quad.obj", "--gauge", "0x30", "-o", "o.bcc"],
            &["gauge"],
        ),
        (&["knit", "quad.obj", "-o", "o.png"], &[".bcc or .txt"]),
        (
            &["knit", "quad.obj", "--pattern", "cables", "-o", "o.bcc"],
            &["cables"],
        ),
        (
            &[
                "knit",
                "quad.obj",
                "--gauge",
                "200000x300000",
                "-o",
                "o.bcc",
            ],
            &["control points", "limit"],
        ),
    ];
    for (args, names) in cases {
        let out = run_in(dir, args);
        assert_one_line_error(&out, &format!("{args:?}"), names);
    }
    assert_eq!(entries(dir), before, "nothing written");
}
