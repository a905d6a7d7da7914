"""Scene analysis, what the engine skips, and ``-m auto``: the method chosen from the analysis."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pxr")
penumbra = pytest.importorskip("penumbra._core") and __import__("penumbra")

ROOT = Path(__file__).resolve().parents[2]


def cli(*args):
    return subprocess.run([sys.executable, "-m", "penumbra.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)


@pytest.mark.parametrize("name, chosen, caustics", [
    ("cornell-box", "pt", False),
    ("glass-sphere", "bdpt", True),
    ("pool", "sppm", True),  # the floor seen through the water, lit by a point light
    ("pool-sphere", "sppm", True),  # most light reaches the floor through the water
    ("bathroom", "sppm", True),  # the only light inside a glass shell
])
def test_auto_choice_follows_the_analysis(name, chosen, caustics):
    scene, _ = penumbra.load_usd(ROOT / "scenes" / f"{name}.usda")
    a = scene.analysis()
    assert a["analysis"]["caustic_paths"] is caustics
    # glass-sphere: the caustic is seen directly (few camera rays pass the sphere to the floor)
    assert (a["analysis"]["specular_views_rough"] > 0.3) is (name.startswith("pool"))
    assert (a["analysis"]["lights_behind_specular"] > 0.5) is (name in ("bathroom", "pool", "pool-sphere"))
    want = chosen
    assert a["auto"]["chosen"] == want and len(a["auto"]["why"]) > 20, a
    res = penumbra.render(scene, "auto", spp=2, size=(16, 16), seed=1)
    assert res.report["method"] == want and res.report["auto"] == a["auto"]
    assert np.isfinite(res.image).all()


def test_skipped_names_what_was_not_built():
    scene, _ = penumbra.load_usd(ROOT / "scenes" / "cornell-box.usda")
    skipped = penumbra.render(scene, "pt", spp=1, size=(8, 8)).report["skipped"]
    assert "environment light (none in the scene)" in skipped
    assert "cut-out coverage tests (no alpha < 1)" in skipped
    assert not any("emissive-triangle" in s for s in skipped)  # its light is an emissive mesh

    s = penumbra.Scene()
    s.add_mesh("q", np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0]], np.float32), np.array([[0, 1, 2]], np.uint32))
    s.add_instance(0, np.eye(4), "q")
    s.add_material("leaf", {"type": "diffuse", "alpha": 0.5})
    s.set_environment({"color": [1, 1, 1]})
    rep = penumbra.render(s, "pt", spp=1, size=(8, 8)).report
    assert rep["analysis"]["cutout"] is True
    assert "environment importance tables (constant environment)" in rep["skipped"]
    assert not any("cut-out" in x for x in rep["skipped"])


def test_cli_auto_and_info(tmp_path):
    proc = cli("render", ROOT / "scenes" / "glass-sphere.usda", "-m", "auto", "--spp", 2, "--size", "16x16",
               "--report", tmp_path / "r.json")
    assert proc.returncode == 0, proc.stderr
    assert "auto -> bdpt (" in proc.stdout + proc.stderr, proc.stdout + proc.stderr
    rep = json.loads((tmp_path / "r.json").read_text())
    assert rep["method"] == "bdpt" and rep["auto"]["chosen"] == "bdpt"
    info = cli("info", ROOT / "scenes" / "cornell-box.usda", "--json")
    assert info.returncode == 0, info.stderr
    d = json.loads(info.stdout)
    assert d["auto"]["chosen"] == "pt" and "analysis" in d and isinstance(d["skipped"], list)
    # method settings do not go with auto (it may choose any method); common ones do
    bad = cli("render", ROOT / "scenes" / "cornell-box.usda", "-m", "auto", "--set", "max_depth=3", "-o",
              tmp_path / "x.exr")
    assert bad.returncode == 2 and "max_depth" in bad.stderr
    ok = cli("render", ROOT / "scenes" / "cornell-box.usda", "-m", "auto", "--set", "tile_size=8", "--spp", 1,
             "--size", "8x8", "-o", tmp_path / "y.exr")
    assert ok.returncode == 0, ok.stderr
