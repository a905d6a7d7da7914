"""Point-based GI (``pbgi``) through the Python API: its settings in
``methods()``, a render of the Cornell box with its statistics and debug AOVs,
one indirect bounce against ``pt`` with ``max_depth`` 3 on the diffuse and the
Principled Cornell box, and the teaching raster of one pixel."""

import os

import numpy as np
import pytest

import penumbra
from penumbra import teaching

SCENES = os.path.join(os.path.dirname(__file__), "..", "..", "scenes")


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(SCENES, f"{name}.usda"))
    return scene


def lum(img):
    m = img[..., :3].reshape(-1, 3).mean(axis=0)
    return 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]


def test_methods_lists_pbgi_settings():
    m = {x["id"]: x for x in penumbra.methods()}["pbgi"]
    assert m["built"]
    p = {x["name"]: x for x in m["params"]}
    assert p["max_solid_angle"]["default"] == pytest.approx(0.03)
    assert p["raster_res"]["default"] == 12
    assert p["mode"]["choices"] == ["radiance", "ao"]
    assert all(x["doc"] for x in m["params"])


def test_renders_with_stats_and_debug_aovs():
    r = penumbra.render(load("cornell-box"), "pbgi", size=(32, 32), spp=2, settings={"bounces": 1})
    assert np.isfinite(r.image).all() and lum(r.image) > 0
    s = r.report["method_stats"]
    for k in ("surfels", "points", "octree_nodes", "octree_seconds", "bytes_per_surfel", "gathers_per_second", "bounces"):
        assert k in s, k
    assert s["surfels"] > 100 and s["gathers"] > 0
    assert r.aovs["pbgi_points"].shape == (32, 32, 3)
    assert r.aovs["pbgi_level"].shape[:2] == (32, 32)
    assert r.report["error_estimate"]["kind"] == "variance only (biased method)"
    with pytest.raises(Exception):
        penumbra.render(load("cornell-box"), "pbgi", size=(8, 8), spp=1, settings={"mode": "nope"})


# The Principled walls' specular layer reflects the light: pbgi traces it like pt, and its image
# mean is noisy at few samples (seeds 0-2 at 4 spp: 0.966, 1.017, 0.999; at 16 spp: 0.992,
# 0.989, 1.031 of pt's), so that case gets 16 spp and 5 %.
@pytest.mark.parametrize("name,spp,tol", [("cornell-box", 4, 0.03), ("cornell-box-principled", 16, 0.05)])
def test_one_bounce_matches_pt(name, spp, tol):
    scene = load(name)
    pt = penumbra.render(scene, "pt", size=(32, 32), spp=256, settings={"max_depth": 3})
    pb = penumbra.render(scene, "pbgi", size=(32, 32), spp=spp, settings={"bounces": 1, "max_depth": 3})
    ratio = lum(pb.image) / lum(pt.image)
    assert abs(ratio - 1) < tol, ratio


def test_teaching_raster_of_one_pixel(tmp_path):
    path = tmp_path / "raster.png"
    img, info = teaching.pbgi_raster(load("cornell-box"), (16, 20), size=(32, 32), settings={"raster_res": 8}, path=path)
    assert img.shape == (16, 16, 3) and np.isfinite(img).all()
    assert path.exists()
    cov, _ = teaching.pbgi_raster(load("cornell-box"), (16, 20), size=(32, 32), settings={"raster_res": 8}, coverage=True)
    assert cov.max() <= 1.0 + 1e-6 and cov.max() > 0.5
    assert info["clusters"] + info["disks"] + info["exact"] > 0
    assert len(info["irradiance"]) == 3
