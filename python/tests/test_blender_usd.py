"""fibra's USD export opened by Blender (the `bpy` module from PyPI) as hair curves.

`bpy` is large (bpy 5.0.1: a 374 MB wheel, 821 MB installed, about 40 s to install, 1.5 s to
import) and pins numpy<2, which conflicts with python/requirements.txt; it lives in its own
environment: `python3 -m venv .venv-blender && .venv-blender/bin/pip install -r
python/requirements-blender.txt`, then `.venv-blender/bin/python -m pytest
python/tests/test_blender_usd.py`. Without bpy the test skips loudly; with FIBRA_BLENDER=1 a
missing bpy fails instead (CI sets it once it installs that environment).

The file comes from the Rust test `export_pyfixture` (twelve helical fibers, 41 vertices
each, radius 0.05), as in test_export_formats.py.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def need_bpy():
    try:
        import bpy  # noqa: F401
    except ImportError as e:
        if os.environ.get("FIBRA_BLENDER") == "1":
            pytest.fail(f"bpy is required with FIBRA_BLENDER=1: {e}")
        pytest.skip("SKIP: bpy not installed (pip install -r python/requirements-blender.txt)")
    return bpy


@pytest.fixture(scope="module")
def bpy_module():
    return need_bpy()


@pytest.fixture(scope="module")
def exported(bpy_module, tmp_path_factory):
    cargo = os.environ.get("CARGO") or shutil.which("cargo")
    if cargo is None:
        if os.environ.get("FIBRA_BLENDER") == "1" or os.environ.get("CI") in ("true", "1"):
            pytest.fail("cargo is required with FIBRA_BLENDER=1 or under CI")
        pytest.skip("SKIP: cargo not found (set CARGO or put cargo on PATH)")
    out = tmp_path_factory.mktemp("export")
    cmd = [cargo, "test", "-q", "-p", "fibra-io", "--test", "export_pyfixture", "--",
           "--ignored", "--exact", "write_fixture_files"]
    env = dict(os.environ, FIBRA_EXPORT_OUT=str(out))
    run = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, f"cargo failed:\n{run.stdout}\n{run.stderr}"
    return out


def test_blender_imports_the_usd_fibers_as_hair_curves(bpy_module, exported):
    bpy = bpy_module
    expected = json.loads((exported / "expected.json").read_text())
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert bpy.ops.wm.usd_import(filepath=str(exported / "fibers.usda")) == {"FINISHED"}
    curves = [o for o in bpy.data.objects if o.type == "CURVES"]
    assert len(curves) == 1, [(o.name, o.type) for o in bpy.data.objects]
    data = curves[0].data
    assert [len(c.points) for c in data.curves] == expected["counts"]
    assert len(data.points) == expected["vertices"]
    radius = data.attributes["radius"]
    assert radius.domain == "POINT"
    values = [v.value for v in radius.data]
    # USD widths are diameters, Blender radii are halves of them, in the file's units.
    assert min(values) == pytest.approx(expected["radius"], rel=1e-5)
    assert max(values) == pytest.approx(expected["radius"], rel=1e-5)


def test_blender_plays_the_time_sampled_usd_animation(bpy_module, exported):
    """fibers_anim.usda (frames 0..=2, the fixture moved 0.3 along x a frame, as `fibra
    generate` writes an animated input): Blender takes the frame range and moves the hair
    curves with the frame (a cache modifier reads the time samples)."""
    bpy = bpy_module
    expected = json.loads((exported / "expected.json").read_text())
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert bpy.ops.wm.usd_import(filepath=str(exported / "fibers_anim.usda")) == {"FINISHED"}
    scene = bpy.context.scene
    assert (scene.frame_start, scene.frame_end) == (0, 2)
    curves = [o for o in bpy.data.objects if o.type == "CURVES"]
    assert len(curves) == 1, [(o.name, o.type) for o in bpy.data.objects]
    first = []
    for frame in (0, 1, 2):
        scene.frame_set(frame)
        evaluated = curves[0].evaluated_get(bpy.context.evaluated_depsgraph_get())
        pts = [tuple(p.position) for p in evaluated.data.points]
        assert len(pts) == expected["vertices"]
        assert [len(c.points) for c in evaluated.data.curves] == expected["counts"]
        if frame == 0:
            first = pts
            continue
        for a, b in zip(first, pts):
            assert b[0] - a[0] == pytest.approx(0.3 * frame, abs=1e-5)
            assert (b[1], b[2]) == pytest.approx((a[1], a[2]), abs=1e-6)
