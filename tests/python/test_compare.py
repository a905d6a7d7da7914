"""``penumbra compare`` and penumbra.compare: equal-time error of methods against a reference."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from penumbra import compare as cmp

ROOT = Path(__file__).resolve().parents[2]
CORNELL = str(ROOT / "scenes" / "cornell-box.usda")


def _have_core() -> bool:
    try:
        import penumbra._core  # noqa: F401
    except ImportError:
        return False
    return True


needs_core = pytest.mark.skipif(not _have_core(), reason="penumbra._core is not built")


def run(*args, env_extra=None, timeout=300):
    env = dict(os.environ)
    paths = [str(ROOT / "python"), env.get("PYTHONPATH")]
    if env_extra:
        paths.insert(0, env_extra)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, paths))
    return subprocess.run([sys.executable, "-m", "penumbra.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=ROOT)


def assert_bad_input(proc, *fragments):
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])


def fake_result():
    """Two methods, three budgets: b has half a's error at every time."""
    def pts(scale, slope=-1.0):
        return [{"budget": t, "seconds": t, "spp": int(100 * t), "rays": int(1e6 * t), "rays_per_second": 1e6,
                 "rel_mse": scale * t ** slope, "smape": 0.1, "mse": 0.1, "bad_samples": 0} for t in (0.25, 0.5, 1.0)]
    return {"scene": "fake.usda", "size": [8, 8], "seed": 0, "metric": "rel_mse", "budgets": [0.25, 0.5, 1.0],
            "methods": [{"id": "a", "settings": {}, "points": pts(0.1)},
                        {"id": "b", "settings": {}, "points": pts(0.05, slope=-0.5)}]}


# -- pure functions ---------------------------------------------------------------------------


def test_budgets():
    assert cmp.budgets(4.0) == [0.25, 0.5, 1.0, 2.0, 4.0]
    assert cmp.budgets(1.0, 1) == [1.0]
    with pytest.raises(ValueError):
        cmp.budgets(0.0)
    with pytest.raises(ValueError):
        cmp.budgets(1.0, 0)


def test_rows_ratio_and_slope():
    rows = cmp.table_rows(fake_result())
    assert [r["method"] for r in rows] == ["a", "b"]
    assert rows[0]["ratio"] == 1.0 and rows[1]["ratio"] == pytest.approx(0.5)  # b: half the error at T
    assert rows[0]["slope"] == pytest.approx(-1.0) and rows[1]["slope"] == pytest.approx(-0.5)
    assert rows[1]["rel_mse"] == pytest.approx(0.05) and rows[1]["spp"] == 100


def test_format_table():
    text = cmp.format_table(fake_result())
    lines = text.splitlines()
    assert lines[0].startswith("| method | spp | seconds | rays/s | rel_mse @ 1 s | est. rel_mse | ÷ a | slope |")
    assert lines[2].split("|")[1].strip() == "a" and lines[3].split("|")[1].strip() == "b"
    assert "1M" in lines[2] and "0.5" in lines[3]


def test_plot_writes_a_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "err.png"
    cmp.plot(fake_result(), out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_says_what_to_do(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    with pytest.raises(ImportError, match="pip install matplotlib"):
        cmp.plot(fake_result(), "never.png")


def test_parse_method_settings():
    from penumbra.cli import UsageError, parse_method_settings

    methods = {
        "pt": {"id": "pt", "params": [{"name": "max_depth", "type": "int", "min": -1, "max": 1000},
                                      {"name": "clamp", "type": "float", "min": 0.0, "max": None}]},
        "ao": {"id": "ao", "params": [{"name": "max_depth", "type": "int", "min": -1, "max": 1000},
                                      {"name": "distance", "type": "float", "min": 0.0, "max": None}]},
    }
    got = parse_method_settings(["max_depth=4", "pt.clamp=10", "ao.distance=0.5"], methods)
    assert got == {"pt": {"max_depth": 4, "clamp": 10.0}, "ao": {"max_depth": 4, "distance": 0.5}}
    for bad, fragment in [("bdpt.max_depth=1", "not in --methods"), ("nope=1", "no method"),
                          ("pt.distance=1", "distance"), ("novalue", "KEY=VALUE"), ("pt.max_depth=x", "integer")]:
        with pytest.raises(UsageError, match=fragment):
            parse_method_settings([bad], methods)


# -- with the engine --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cornell():
    if not _have_core():
        pytest.skip("penumbra._core is not built")
    import penumbra

    scene, warnings = penumbra.load_usd(CORNELL)
    assert warnings == []
    return scene


@needs_core
def test_compare_api(cornell):
    ref, report = cmp.render_reference(cornell, "pt", spp=64, size=(16, 16), seed=1)
    assert ref.shape == (16, 16, 4) and report["spp"] == 64
    seen = []
    result = cmp.compare(cornell, ["pt", "ao"], ref, [0.02, 0.04], seed=0, settings={"pt": {"max_depth": 8}},
                         on_point=lambda m, p: seen.append((m, p["budget"])), scene_name="cornell")
    assert seen == [("pt", 0.02), ("pt", 0.04), ("ao", 0.02), ("ao", 0.04)]
    assert result["size"] == [16, 16] and result["budgets"] == [0.02, 0.04]
    pt, ao = result["methods"]
    assert pt["settings"] == {"max_depth": 8} and ao["settings"] == {}
    for entry in (pt, ao):
        assert all(p["spp"] >= 1 for p in entry["points"])  # (not monotone for sure: budgets are wall time)
        for p in entry["points"]:
            assert p["seconds"] > 0 and p["rays_per_second"] > 0 and math.isfinite(p["rel_mse"])
    # pt converges to the pt reference; ao is another quantity altogether.
    assert pt["points"][-1]["rel_mse"] < 0.1 * ao["points"][-1]["rel_mse"]
    rows = result["rows"]
    assert rows[0]["ratio"] == 1.0 and rows[1]["ratio"] > 10
    json.dumps(result)  # JSON-able as it is
    with pytest.raises(ValueError, match="reference is 16x16"):
        cmp.compare(cornell, ["pt"], ref, [0.01], size=(8, 8))


@needs_core
def test_cli_compare_renders_reference_then_reuses_it(tmp_path):
    ref = tmp_path / "ref.exr"
    proc = run("compare", CORNELL, "--methods", "pt,ao", "--reference-method", "pt", "--reference-spp", 32,
               "--time", 0.08, "--steps", 2, "--size", "16x16", "--seed", 3, "--save-reference", ref,
               "--json", tmp_path / "c.json", "--plot", tmp_path / "c.png", "--set", "pt.max_depth=6")
    assert proc.returncode == 0, proc.stderr
    assert "rendering the reference: pt, 32 spp, 16x16, seed 4" in proc.stderr
    table = [ln for ln in proc.stdout.splitlines() if ln.startswith("|")]
    assert table[0].startswith("| method | spp |") and [ln.split("|")[1].strip() for ln in table[2:]] == ["pt", "ao"]
    result = json.loads((tmp_path / "c.json").read_text())
    assert result["budgets"] == [0.04, 0.08] and result["seed"] == 3
    assert result["reference"]["method"] == "pt" and result["reference"]["seed"] == 4
    assert result["methods"][0]["settings"] == {"max_depth": 6}
    assert len(result["methods"][1]["points"]) == 2
    if (tmp_path / "c.png").exists() or _have_matplotlib():
        assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    assert ref.exists()

    again = run("compare", CORNELL, "--methods", "pt", "--reference", ref, "--times", "0.02,0.04",
                "--json", tmp_path / "d.json")
    assert again.returncode == 0, again.stderr
    d = json.loads((tmp_path / "d.json").read_text())
    assert d["size"] == [16, 16] and d["budgets"] == [0.02, 0.04] and d["reference"]["path"] == str(ref)
    assert_bad_input(run("compare", CORNELL, "--methods", "pt", "--reference", ref, "--time", 0.01,
                         "--size", "8x8"), "16x16", "8x8")


@needs_core
def test_cli_compare_output_dir_without_reference(tmp_path):
    """No --reference: a pt reference is rendered first (said so), and -o DIR gets table, CSV, JSON, plot."""
    out = tmp_path / "cmp"
    proc = run("compare", CORNELL, "--methods", "pt,ao", "--times", "0.02,0.04", "--size", "16x16",
               "--reference-time", "0.3", "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert "no --reference given: rendering the reference: pt, 0.3 s, 16x16, seed 1" in proc.stderr
    assert {p.name for p in out.iterdir()} == {"table.md", "points.csv", "compare.json", "plot.png", "reference.exr"}
    table = (out / "table.md").read_text().splitlines()
    assert table[0].startswith("| method | spp |") and len(table) == 4
    import csv

    rows = list(csv.DictReader((out / "points.csv").open()))
    assert [(r["method"], float(r["budget"])) for r in rows] == [("pt", 0.02), ("pt", 0.04), ("ao", 0.02), ("ao", 0.04)]
    assert all(float(r["rel_mse"]) > 0 and int(r["spp"]) >= 1 for r in rows)
    result = json.loads((out / "compare.json").read_text())
    assert result["reference"]["method"] == "pt" and result["reference"]["spp"] >= 1
    assert (out / "plot.png").read_bytes()[:4] == b"\x89PNG"


def _have_matplotlib() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


@needs_core
@pytest.mark.parametrize("args, fragments", [
    (["--methods", "pt", "--time", "1", "--reference-spp", "4", "--reference-time", "2"], ["not both"]),
    (["--methods", "pt,nope", "--time", "1", "--reference-method", "pt", "--reference-spp", "4"], ["unknown method"]),
    (["--methods", "pt,pt", "--time", "1", "--reference-method", "pt", "--reference-spp", "4"], ["more than once"]),
    (["--methods", "", "--time", "1", "--reference-method", "pt", "--reference-spp", "4"], ["empty"]),
    (["--methods", "pt", "--time", "1", "--reference", "none.exr"], ["none.exr"]),
    (["--methods", "pt", "--time", "1", "--reference", "x.exr", "--reference-spp", "4"], ["not both"]),
    (["--methods", "pt", "--time", "1", "--times", "1,2", "--reference", "x.exr"], ["not allowed"]),
    (["--methods", "pt", "--reference", "x.exr"], ["--time"]),
    (["--methods", "pt", "--times", "1,x", "--reference-method", "pt", "--reference-spp", "4"], ["--times"]),
    (["--methods", "pt", "--times", "0,1", "--reference-method", "pt", "--reference-spp", "4"], ["> 0"]),
    (["--methods", "pt", "--time", "1", "--reference-method", "pt", "--reference-spp", "4", "--set", "ao.x=1"],
     ["not in --methods"]),
    (["--methods", "pt", "--time", "1", "--reference-method", "pt", "--reference-spp", "4", "--set", "pt.nope=1"],
     ["nope"]),
])
def test_cli_compare_bad_input(args, fragments):
    assert_bad_input(run("compare", CORNELL, *args), *fragments)


@needs_core
def test_cli_compare_without_matplotlib_fails_before_rendering(tmp_path):
    fake = tmp_path / "nomatplotlib"
    (fake / "matplotlib").mkdir(parents=True)
    (fake / "matplotlib" / "__init__.py").write_text("raise ImportError('No module named matplotlib')\n")
    proc = run("compare", CORNELL, "--methods", "pt", "--reference-method", "pt", "--reference-spp", 4,
               "--time", 0.01, "--size", "8x8", "--plot", tmp_path / "p.png", env_extra=str(fake))
    assert_bad_input(proc, "matplotlib", "pip install matplotlib")
    assert "rendering the reference" not in proc.stderr
