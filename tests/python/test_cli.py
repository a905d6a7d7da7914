"""The ``penumbra`` command line, run as a subprocess (``python -m penumbra.cli``)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pxr")

ROOT = Path(__file__).resolve().parents[2]
CORNELL = str(ROOT / "scenes" / "cornell-box.usda")
ALL_METHODS = {"pt", "lt", "bdpt", "pm", "ppm", "sppm", "ic", "ao", "pbgi", "vpl", "mlt"}


def _have_core() -> bool:
    try:
        import penumbra._core  # noqa: F401
    except ImportError:
        return False
    return True


# Everything that runs the engine; the argument checks at the end run without it.
needs_core = pytest.mark.skipif(not _have_core(), reason="penumbra._core is not built")


def run(*args, module="penumbra.cli", timeout=300):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "python"), env.get("PYTHONPATH")]))
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=ROOT)


def assert_bad_input(proc, *fragments):
    """Exit 2 and exactly one short line on stderr, no traceback."""
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])


@pytest.fixture(scope="module")
def methods():
    proc = run("methods", "--json")
    assert proc.returncode == 0, proc.stderr
    return {m["id"]: m for m in json.loads(proc.stdout)}


@needs_core
def test_methods(methods):
    assert set(methods) >= ALL_METHODS
    assert methods["pt"]["built"] and methods["ao"]["built"] and methods["mlt"]["built"]
    for m in methods.values():
        for p in m["params"]:
            assert {"name", "type", "default", "min", "max", "doc"} <= set(p)
    proc = run("methods")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    for mid in ALL_METHODS:
        assert any(line.split()[:1] == [mid] for line in lines), mid
    for p in methods["pt"]["params"]:
        assert p["name"] in proc.stdout


@needs_core
def test_methods_list_choices(methods):
    kernel = next(p for p in methods["pm"]["params"] if p["name"] == "kernel")
    assert kernel["type"] == "choice" and kernel["choices"] == ["box", "cone", "epanechnikov"]
    proc = run("methods")
    assert proc.returncode == 0, proc.stderr
    lines = [x.split() for x in proc.stdout.splitlines()]
    for name, names in [("kernel", "{box|cone|epanechnikov}"), ("secondary", "{direct|path|cache|photon}"),
                        ("radius", "{harmonic|minimum}")]:
        assert any(x[:2] == [name, "choice"] and names in x for x in lines), name


@needs_core
def test_render_set_choice(tmp_path):
    base = ["render", CORNELL, "-m", "pm", "--spp", 1, "--size", "8x8", "--set", "photons=2000",
            "--set", "gather_rays=1"]
    proc = run(*base, "--set", "kernel=cone", "--report", tmp_path / "r.json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "r.json").read_text())["settings"]["kernel"] == "cone"
    assert_bad_input(run(*base, "--set", "kernel=gauss", "-o", tmp_path / "x.exr"),
                     "kernel", "gauss", "box, cone, epanechnikov")


@needs_core
def test_python_dash_m_penumbra():
    proc = run("methods", module="penumbra")
    assert proc.returncode == 0, proc.stderr
    assert "pt" in proc.stdout


@needs_core
def test_compare_help():
    proc = run("compare", "--help")
    assert proc.returncode == 0, proc.stderr
    for flag in ("--methods", "--reference", "--reference-method", "--reference-spp", "--time", "--times",
                 "--steps", "--plot", "--json", "--set"):
        assert flag in proc.stdout, flag
    assert "max_depth" in proc.stdout  # the method parameter table, as for render


@needs_core
def test_info():
    proc = run("info", CORNELL, "--json")
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert (info["meshes"], info["triangles"], info["instances"]) == (8, 32, 8)
    assert (info["materials"], info["lights"], info["camera"], info["warnings"]) == (4, 0, "pinhole", 0)
    text = run("info", CORNELL)
    assert text.returncode == 0 and "triangles" in text.stdout and "32" in text.stdout


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("render")
    proc = run("render", CORNELL, "-m", "pt", "--spp", 4, "--size", "16x16", "--seed", 1,
               "-o", out / "c.exr", "--png", out / "c.png", "--report", out / "c.json")
    assert proc.returncode == 0, proc.stderr
    return out, proc


@needs_core
def test_render_outputs(rendered):
    import numpy as np
    import penumbra
    from PIL import Image

    out, proc = rendered
    assert "Traceback" not in proc.stderr and "warning" not in proc.stderr
    image = penumbra.read_exr(str(out / "c.exr"))
    assert image.shape == (16, 16, 4) and np.isfinite(image).all() and image[..., :3].mean() > 0
    with Image.open(out / "c.png") as png:
        assert png.size == (16, 16)
    report = json.loads((out / "c.json").read_text())
    assert report["method"] == "pt" and report["spp"] == 4
    assert report["seconds"]["load"] > 0
    assert "error" not in report
    # speed against error, without a reference: one line after the render
    est = report["error_estimate"]
    line = proc.stdout.strip().splitlines()[-1]
    assert line.startswith("pt: 16x16, 4 spp, ") and f", est. relMSE {est['rel_mse']:.2g} (variance)" in line, line


@needs_core
def test_render_reference_adds_error(rendered, tmp_path):
    out, _ = rendered
    proc = run("render", CORNELL, "--spp", 4, "--size", "16x16", "--seed", 1,
               "--reference", out / "c.exr", "--report", tmp_path / "r.json")
    assert proc.returncode == 0, proc.stderr
    error = json.loads((tmp_path / "r.json").read_text())["error"]
    assert {"rel_mse", "smape", "mse", "mean_ratio"} <= set(error)
    assert error["rel_mse"] < 1e-6  # same seed, same spp: the same image


@needs_core
def test_render_set_and_ao(methods, tmp_path):
    args = ["render", CORNELL, "-m", "ao", "--spp", 2, "--size", "8x8", "--report", tmp_path / "ao.json"]
    params = methods["ao"]["params"]
    if params:
        p = params[0]
        args += ["--set", f"{p['name']}={json.dumps(p['default']) if isinstance(p['default'], bool) else p['default']}"]
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "ao.json").read_text())["method"] == "ao"


@needs_core
def test_render_default_size_is_the_files(tmp_path):
    proc = run("render", CORNELL, "--spp", 1, "-o", tmp_path / "d.exr")
    assert proc.returncode == 0, proc.stderr
    import penumbra

    assert penumbra.read_exr(str(tmp_path / "d.exr")).shape == (256, 256, 4)


@needs_core
def test_load_warnings_on_stderr(tmp_path):
    scene = tmp_path / "cube.usda"
    scene.write_text(Path(CORNELL).read_text() + '\ndef Cube "box"\n{\n}\n')
    proc = run("info", scene)
    assert proc.returncode == 0, proc.stderr
    assert "warning: /box:" in proc.stderr


# -- bad input: exit 2, one line -----------------------------------------------


@needs_core
def test_missing_scene(tmp_path):
    assert_bad_input(run("render", tmp_path / "nope.usda", "--size", "8x8", "-o", tmp_path / "x.exr"), "nope.usda")
    assert_bad_input(run("info", tmp_path / "nope.usda"), "nope.usda")


@needs_core
def test_malformed_scene(tmp_path):
    bad = tmp_path / "bad.usda"
    bad.write_text("this is not USD {")
    assert_bad_input(run("render", bad, "--size", "8x8", "-o", tmp_path / "x.exr"), "cannot open USD file")
    assert_bad_input(run("info", bad), "cannot open USD file")
    nan = tmp_path / "nan.usda"
    nan.write_text('#usda 1.0\n(\n    metersPerUnit = 1\n    upAxis = "Z"\n)\ndef Mesh "m"\n{\n'
                   "    point3f[] points = [(0, 0, 0), (1, 0, 0), (nan, 1, 0)]\n"
                   "    int[] faceVertexCounts = [3]\n    int[] faceVertexIndices = [0, 1, 2]\n}\n")
    assert_bad_input(run("info", nan), "/m")


@pytest.mark.parametrize("method, extra, fragment", [("nope", [], "unknown method"),
                                                    ("mlt", ["--set", "mutation=veach", "--light-passes"], "not built")])
@needs_core
def test_bad_method(tmp_path, method, extra, fragment):
    assert_bad_input(run("render", CORNELL, "-m", method, *extra, "--spp", 1, "--size", "8x8",
                         "-o", tmp_path / "x.exr"), fragment, method)


@pytest.mark.parametrize("size", ["100000x100000", "16384x16384", "0x16", "abc", "16"])
@needs_core
def test_bad_size(tmp_path, size):
    assert_bad_input(run("render", CORNELL, "--spp", 1, "--size", size, "-o", tmp_path / "x.exr"), "size")
    assert not (tmp_path / "x.exr").exists()


@needs_core
def test_bad_set(methods, tmp_path):
    proc = run("render", CORNELL, "--spp", 1, "--size", "8x8", "--set", "no_such_param=1", "-o", tmp_path / "x.exr")
    assert_bad_input(proc, "no_such_param")
    for p in methods["pt"]["params"]:
        assert p["name"] in proc.stderr  # the valid ones are listed
    assert_bad_input(run("render", CORNELL, "--set", "novalue", "-o", tmp_path / "x.exr"), "KEY=VALUE")
    numeric = [p for p in methods["pt"]["params"] if p["type"] in ("int", "float", "f32", "f64", "u32", "i32")]
    if numeric:
        assert_bad_input(run("render", CORNELL, "--set", f"{numeric[0]['name']}=banana",
                             "-o", tmp_path / "x.exr"), numeric[0]["name"])


@pytest.mark.parametrize("args", [["--spp", "0"], ["--spp", "x"], ["--spp", "1", "--time", "1"], ["--bogus"]])
@needs_core
def test_bad_options(tmp_path, args):
    assert_bad_input(run("render", CORNELL, *args, "-o", tmp_path / "x.exr"))


@needs_core
def test_bad_reference(tmp_path):
    assert_bad_input(run("render", CORNELL, "--spp", 1, "--size", "8x8", "--reference", tmp_path / "none.exr",
                         "-o", tmp_path / "x.exr"), "none.exr")


# -- pure argument checks (no engine needed) ---------------------------------


@pytest.fixture
def cli():
    return pytest.importorskip("penumbra.cli")


def test_parse_size(cli):
    assert cli.parse_size("320x200") == (320, 200) and cli.parse_size("8X8") == (8, 8)
    assert cli.parse_size("16384x8192") == (16384, 8192)
    for bad in ("100000x100000", "16385x1", "16384x16384", "0x5", "5", "axb", "-1x4"):
        with pytest.raises(cli.UsageError):
            cli.parse_size(bad)


PARAMS = {"id": "pt", "built": True, "params": [
    {"name": "max_depth", "type": "int", "default": -1, "min": -1, "max": 1000, "doc": ""},
    {"name": "rr", "type": "bool", "default": True, "min": None, "max": None, "doc": ""},
    {"name": "clamp", "type": "float", "default": 0.0, "min": 0.0, "max": None, "doc": ""},
    {"name": "mode", "type": "str", "default": "a", "min": None, "max": None, "doc": ""},
    {"name": "kernel", "type": "choice", "default": "cone", "min": None, "max": None, "doc": "",
     "choices": ["box", "cone", "epanechnikov"], "choice_docs": ["", "", ""]},
]}


def test_parse_settings(cli):
    got = cli.parse_settings(["max_depth=8", "rr=false", "clamp=10", "mode=b"], PARAMS)
    assert got == {"max_depth": 8, "rr": False, "clamp": 10.0, "mode": "b"}
    assert isinstance(got["clamp"], float) and isinstance(got["max_depth"], int)
    for bad, fragment in [("depth=1", "max_depth"), ("max_depth=1.5", "integer"), ("max_depth=-2", "range"),
                          ("rr=maybe", "true/false"), ("clamp=x", "number"), ("clamp=-1", "range"),
                          ("noequals", "KEY=VALUE")]:
        with pytest.raises(cli.UsageError, match=fragment):
            cli.parse_settings([bad], PARAMS)


def test_parse_choice(cli):
    assert cli.parse_settings(["kernel=box"], PARAMS) == {"kernel": "box"}
    assert cli.parse_settings(["kernel= epanechnikov"], PARAMS) == {"kernel": "epanechnikov"}
    assert cli.parse_settings(["kernel=2"], PARAMS) == {"kernel": 2}  # the old index
    for bad in ("gauss", "3", "-1", "Box", ""):
        with pytest.raises(cli.UsageError, match="kernel.*not one of box, cone, epanechnikov"):
            cli.parse_settings([f"kernel={bad}"], PARAMS)


def test_parse_value(cli):
    assert [cli.parse_value(v) for v in ("true", "False", "3", "2.5", "1e3", "abc")] == [
        True, False, 3, 2.5, 1000.0, "abc"]


def test_format_methods(cli):
    text = cli.format_methods([PARAMS, {"id": "mlt", "built": False, "params": []}])
    assert text.splitlines()[0].split() == ["pt", "built"] and "max_depth" in text and "not built" in text
    line = next(x for x in text.splitlines() if x.split()[:1] == ["kernel"])
    assert line.split()[:4] == ["kernel", "choice", "default", '"cone"'] and "{box|cone|epanechnikov}" in line


@needs_core
def test_render_target_error(tmp_path):
    """--target-error stops at the first pass whose estimate reaches it."""
    proc = run("render", CORNELL, "-m", "pt", "--target-error", "0.02", "--size", "16x16", "--seed", 1,
               "-o", tmp_path / "t.exr", "--report", tmp_path / "t.json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads((tmp_path / "t.json").read_text())
    est = report["error_estimate"]
    assert est["rel_mse"] <= 0.02 < est["curve"][-2][2], est
    bad = run("render", CORNELL, "--target-error", "0", "--size", "8x8", "-o", tmp_path / "b.exr")
    assert bad.returncode != 0 and "target-error" in bad.stderr


@needs_core
def test_render_light_passes(tmp_path):
    proc = run("render", CORNELL, "-m", "pt", "--spp", "2", "--size", "8x8", "--light-passes",
               "--lpe", "mine=C D L", "-o", tmp_path / "l.exr")
    assert proc.returncode == 0, proc.stderr
    bad = run("render", CORNELL, "--spp", "1", "--size", "8x8", "--lpe", "nope", "-o", tmp_path / "b.exr")
    assert bad.returncode != 0 and "NAME=EXPRESSION" in bad.stderr
    bad = run("render", CORNELL, "--spp", "1", "--size", "8x8", "--lpe", "x=C Q L", "-o", tmp_path / "b.exr")
    assert bad.returncode != 0 and "unknown symbol 'Q'" in bad.stderr
