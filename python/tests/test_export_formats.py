"""fibra-io's exports opened by the real consumers: OpenUSD (usd-core) and Mitsuba 3.

The files come from the Rust test `export_pyfixture` (twelve helical fibers, 41 vertices
each, radius 0.05), run once per session through cargo. A missing package or cargo skips
loudly, and fails instead when CI=true.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI") in ("true", "1")


def need(module):
    """Imports `module`, skipping (or failing under CI=true) when it is missing."""
    try:
        return __import__(module)
    except ImportError as e:
        if IN_CI:
            pytest.fail(f"{module} is required under CI=true: {e}")
        pytest.skip(f"SKIP: {module} not installed (pip install -r python/requirements.txt)")


@pytest.fixture(scope="session")
def exported(tmp_path_factory):
    """The directory holding fibers.{obj,ply,bcc,usda,txt,xml} and expected.json."""
    cargo = os.environ.get("CARGO") or shutil.which("cargo")
    if cargo is None:
        if IN_CI:
            pytest.fail("cargo is required under CI=true")
        pytest.skip("SKIP: cargo not found (set CARGO or put cargo on PATH)")
    out = tmp_path_factory.mktemp("export")
    cmd = [cargo, "test", "-q", "-p", "fibra-io", "--test", "export_pyfixture", "--",
           "--ignored", "--exact", "write_fixture_files"]
    env = dict(os.environ, FIBRA_EXPORT_OUT=str(out))
    run = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, f"cargo failed:\n{run.stdout}\n{run.stderr}"
    return out


@pytest.fixture(scope="session")
def expected(exported):
    return json.loads((exported / "expected.json").read_text())


def obj_points(path):
    """The `v` records of an OBJ file, as float32 triples."""
    np = need("numpy")
    rows = [line.split()[1:] for line in path.read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=np.float32)


def test_usd_opens_the_stage_and_sees_the_curves(exported, expected):
    need("pxr")
    np = need("numpy")
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(str(exported / "fibers.usda"))
    assert stage is not None
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == pytest.approx(expected["meters_per_unit"])
    prim = stage.GetDefaultPrim()
    assert prim.GetTypeName() == "BasisCurves"
    curves = UsdGeom.BasisCurves(prim)
    assert curves.GetTypeAttr().Get() == UsdGeom.Tokens.linear
    assert curves.GetWrapAttr().Get() == UsdGeom.Tokens.nonperiodic
    assert list(curves.GetCurveVertexCountsAttr().Get()) == expected["counts"]

    points = np.array(curves.GetPointsAttr().Get(), dtype=np.float32)
    assert points.shape == (expected["vertices"], 3)
    np.testing.assert_array_equal(points, obj_points(exported / "fibers.obj"))

    widths = np.array(curves.GetWidthsAttr().Get(), dtype=np.float32)
    assert widths.shape == (expected["vertices"],)
    np.testing.assert_allclose(widths, 2 * expected["radius"], rtol=1e-6)
    assert curves.GetWidthsInterpolation() == UsdGeom.Tokens.vertex

    # The extent against bounds computed here, not by the exporter: the OBJ's points grown by
    # the fibers' radius, and OpenUSD's own computation from the stage's points and widths.
    ref = obj_points(exported / "fibers.obj").astype(np.float64)
    bound = np.array([ref.min(axis=0) - expected["radius"], ref.max(axis=0) + expected["radius"]])
    authored = np.array(curves.GetExtentAttr().Get(), dtype=np.float64)
    np.testing.assert_allclose(authored, bound, rtol=1e-6, atol=1e-6)
    computed = UsdGeom.Boundable.ComputeExtentFromPlugins(curves, Usd.TimeCode.Default())
    np.testing.assert_allclose(np.array(computed), bound, rtol=1e-6, atol=1e-6)


def test_usd_animation_has_time_sampled_points_and_extents(exported, expected):
    """fibers_anim.usda: the fixture's fibers over frames 0..=2 at 12 fps, moved 0.3 along x a
    frame (what `fibra generate` writes for an animated input)."""
    need("pxr")
    np = need("numpy")
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(str(exported / "fibers_anim.usda"))
    assert stage is not None
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 2)
    assert stage.GetTimeCodesPerSecond() == 12
    assert stage.GetFramesPerSecond() == 12
    curves = UsdGeom.BasisCurves(stage.GetDefaultPrim())
    pts = curves.GetPointsAttr()
    assert pts.GetTimeSamples() == [0.0, 1.0, 2.0]
    assert list(curves.GetCurveVertexCountsAttr().Get()) == expected["counts"]
    ref = obj_points(exported / "fibers.obj").astype(np.float64)
    for t in range(3):
        p = np.array(pts.Get(Usd.TimeCode(t)), dtype=np.float64)
        assert p.shape == (expected["vertices"], 3)
        np.testing.assert_allclose(p, ref + [0.3 * t, 0, 0], rtol=1e-6, atol=1e-6)
        bound = np.array([p.min(axis=0) - expected["radius"], p.max(axis=0) + expected["radius"]])
        authored = np.array(curves.GetExtentAttr().Get(Usd.TimeCode(t)), dtype=np.float64)
        np.testing.assert_allclose(authored, bound, rtol=1e-6, atol=1e-6)
        computed = UsdGeom.Boundable.ComputeExtentFromPlugins(curves, Usd.TimeCode(t))
        np.testing.assert_allclose(np.array(computed), bound, rtol=1e-6, atol=1e-6)
    # Between samples USD interpolates the points linearly.
    mid = np.array(pts.Get(Usd.TimeCode(0.5)), dtype=np.float64)
    np.testing.assert_allclose(mid, ref + [0.15, 0, 0], rtol=1e-5, atol=1e-5)


def test_usd_validators_find_nothing_wrong(exported):
    need("pxr")
    from pxr import Usd, UsdValidation

    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    assert len(validators) > 0
    for name in ["fibers.usda", "fibers_anim.usda"]:
        stage = Usd.Stage.Open(str(exported / name))
        errors = UsdValidation.ValidationContext(validators).Validate(stage)
        assert [f"{e.GetName()}: {e.GetMessage()}" for e in errors] == [], name


def test_mitsuba_loads_the_scene_and_renders_the_fibers(exported, expected):
    mi = need("mitsuba")
    np = need("numpy")
    mi.set_variant("scalar_rgb")

    scene = mi.load_file(str(exported / "fibers.xml"))
    params = mi.traverse(scene)
    counts = [params[k] for k in params.keys() if k.endswith("control_point_count")]
    assert counts == [expected["vertices"]]

    image = np.array(mi.render(scene, spp=4))
    assert image.shape == (64, 64, 3)
    assert np.isfinite(image).all()
    # The constant environment (radiance 0.3) fills the background; fibers differ from it.
    covered = np.abs(image - 0.3).max(axis=2) > 0.02
    assert 0.05 < covered.mean() < 0.6, covered.mean()
    assert covered[:, 28:36].mean() > 0.5, "the yarn runs up the image centre"
    assert not covered[:, :8].any() and not covered[:, -8:].any(), "the sides are background"


def test_ply_and_bcc_agree_with_obj(exported, expected):
    np = need("numpy")
    ref = obj_points(exported / "fibers.obj")
    data = (exported / "fibers.ply").read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    n = expected["vertices"]
    vertices = np.frombuffer(data, dtype="<f4", count=4 * n, offset=end).reshape(n, 4)
    np.testing.assert_array_equal(vertices[:, :3], ref)
    np.testing.assert_allclose(vertices[:, 3], expected["radius"], rtol=1e-7)
    counts = np.frombuffer(data, dtype="<u4", offset=end + 16 * n)
    assert counts.tolist() == expected["counts"]

    bcc = (exported / "fibers.bcc").read_bytes()
    assert bcc[:7] == b"BCC\x44PL\x03"
    assert int.from_bytes(bcc[8:16], "little") == expected["fibers"]
    assert int.from_bytes(bcc[16:24], "little") == n
