"""Irradiance caching through the Python API and the CLI: ``ic`` beats ``pt``
at equal error with 3x fewer rays on the Cornell box (against the committed
Mitsuba 3 reference) and on the sunlit room (against a committed 8192-spp pt
reference; ``python tests/python/test_ic.py --make-ref`` re-renders it), with
mean bias <= 3 %; the debug AOVs; the photon secondary."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")
REFS = os.path.join(ROOT, "tests", "refs")
SIZE = (64, 64)


def reference(name):
    if name == "cornell-box":
        return np.load(os.path.join(REFS, "cornell-box-64-mitsuba.npz"))["mean"].astype(np.float32)
    return np.load(os.path.join(REFS, f"{name}-64-pt.npz"))["mean"].astype(np.float32)


def make_sunlit_reference(spp=8192):
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "sunlit-room.usda"))
    img = penumbra.render(scene, "pt", spp=spp, size=SIZE, seed=12345).image[..., :3]
    np.savez_compressed(os.path.join(REFS, "sunlit-room-64-pt.npz"), mean=img, spp=spp)


# Measured (64x64, seed 1; deterministic), session-9 defaults (rr_depth 2, secondary_rr_depth 3):
#   cornell-box: ic 433k rays rel_mse 0.00175, mean -0.2 %; pt at 3x the rays (55 spp,
#     1.33M) 0.00230 (before: ic 0.00103 with 493k rays, pt 0.00175).
#   sunlit-room: ic (kappa 1.5) 657k rays rel_mse 0.0096, mean +0.9 %; pt at 3x the rays
#     (61 spp, 1.97M) 0.0430 (before: 0.0145 with 777k rays, pt 0.0341).
CASES = {
    "cornell-box": {"rays": 256, "r_max": 10.0},
    "sunlit-room": {"rays": 256, "r_max": 10.0, "kappa": 1.5},
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_ic_beats_pt_with_a_third_of_the_rays(name):
    scene, _ = penumbra.load_usd(os.path.join(SCENES, f"{name}.usda"))
    ref = reference(name)
    ic = penumbra.render(scene, "ic", spp=32, size=SIZE, seed=1, settings=CASES[name])
    e_ic = penumbra.error_metrics(ic.image[..., :3], ref)
    rays_ic = ic.report["rays"]["total"]
    # pt's rays per sample, then pt with at least 3x ic's rays
    probe = penumbra.render(scene, "pt", spp=4, size=SIZE, seed=1).report["rays"]["total"] / 4
    spp = math.ceil(3 * rays_ic / probe)
    pt = penumbra.render(scene, "pt", spp=spp, size=SIZE, seed=1)
    e_pt = penumbra.error_metrics(pt.image[..., :3], ref)
    print(name, "ic", rays_ic, e_ic["rel_mse"], e_ic["mean_ratio"], "pt", spp, pt.report["rays"]["total"],
          e_pt["rel_mse"])
    assert pt.report["rays"]["total"] >= 3 * rays_ic
    assert e_ic["rel_mse"] < e_pt["rel_mse"]
    assert all(abs(r - 1) <= 0.03 for r in e_ic["mean_ratio"]), e_ic["mean_ratio"]


def test_sunlit_room_scene():
    from penumbra.usd import read_usd

    d = read_usd(os.path.join(SCENES, "sunlit-room.usda"))
    assert d.warnings == []
    pts = np.concatenate([np.asarray(m.positions, dtype=np.float64).reshape(-1, 3) for m in d.meshes])
    assert np.allclose(pts.min(0), [-3, -2, 0]) and np.allclose(pts.max(0), [3, 2, 3])
    walls = next(m for m in d.meshes if m.name.endswith("/walls"))
    w = np.asarray(walls.positions).reshape(-1, 3)
    on_window_wall = w[np.isclose(w[:, 1], 2.0)]
    # the window: 1.5 x 1.2 m, from z = 1 to 2.2, |x| <= 0.75
    for v, axis in [(0.75, 0), (-0.75, 0), (1.0, 2), (2.2, 2)]:
        assert np.isclose(on_window_wall[:, axis], v).any(), (v, axis)
    assert all(0.6 <= c <= 0.8 for _, m in d.materials for c in m["base_color"])
    ((_, sun),) = d.lights
    assert sun["type"] == "distant" and sun["angle"] == 0.5 and sun["direction"][2] < 0 and sun["direction"][1] < 0
    assert d.environment["color"][0] == pytest.approx(0.4)
    assert sum(m.name.split("/")[-1].startswith("box") for m in d.meshes) == 3
    # the sun reaches the floor through the window: the brightest pixels are floor pixels
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "sunlit-room.usda"))
    res = penumbra.render(scene, "pt", spp=8, size=(32, 32), seed=2, settings={"max_depth": 2})
    lum = res.image[..., :3].mean(-1)
    normal_z = res.aovs["normal"][..., 2]
    bright = lum > 0.5 * lum.max()
    assert bright.sum() >= 10 and (normal_z[bright] > 0.9).mean() > 0.5


def test_ao_cache_within_a_distance_keeps_its_mean():
    """AO caching with max_distance: translation gradients would take the distance limit for
    occluder edges. Measured over seeds 1-8 at 64x64, sunlit-room at 1 m (AO mean 0.80):
    -1.0 % +- 0.2 % (standard error; sd 0.7 % per seed); with translation gradients it was
    +4.8 % (sd 0.4 %)."""
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "sunlit-room.usda"))
    far = {"max_distance": 1.0}
    plain = penumbra.render(scene, "ao", spp=64, size=SIZE, seed=11, settings={"samples": 4, **far})
    cached = penumbra.render(scene, "ao", spp=4, size=SIZE, seed=2, settings={"cache": True, **far})
    a, b = np.asarray(cached.image)[..., 0].mean(), np.asarray(plain.image)[..., 0].mean()
    assert cached.report["method_stats"]["records"] > 20
    assert abs(a / b - 1) < 0.025, (a, b)


def test_debug_aovs_and_report():
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "sunlit-room.usda"))
    res = penumbra.render(scene, "ic", spp=2, size=(32, 32), seed=3, settings={"rays": 64, "secondary": "direct"})
    for k in ("ic_records", "ic_used", "ic_computed"):
        assert res.aovs[k].shape == (32, 32, 1)
    ms = res.report["method_stats"]
    assert res.aovs["ic_records"].sum() > 0
    assert res.aovs["ic_records"].sum() <= ms["records"][0]
    assert res.aovs["ic_used"].max() >= 1
    assert 0 <= res.aovs["ic_computed"].min() and res.aovs["ic_computed"].max() <= 1
    assert ms["rays_per_record"] == ms["grid"][0] * ms["grid"][1]


def test_methods_lists_ic_settings():
    ic = next(m for m in penumbra.methods() if m["id"] == "ic")
    assert ic["built"]
    names = {p["name"]: p for p in ic["params"]}
    for k in ("rays", "secondary", "kappa", "r_min", "r_max", "gradients", "cache_file"):
        assert k in names
    assert names["secondary"]["type"] == "choice" and names["secondary"]["default"] == "path"
    assert names["secondary"]["choices"] == ["direct", "path", "cache", "photon"]
    assert names["radius"]["type"] == "choice" and names["radius"]["default"] == "harmonic"
    assert names["radius"]["choices"] == ["harmonic", "minimum"]
    assert len(names["radius"]["choice_docs"]) == 2 and all(names["radius"]["choice_docs"])


def test_photon_secondary_renders_and_bad_secondary_is_refused():
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "cornell-box.usda"))
    res = penumbra.render(scene, "ic", spp=1, size=(8, 8), settings={"secondary": "photon", "photons": 2000,
                                                                        "rays": 64})
    assert np.isfinite(res.image).all() and res.image.mean() > 0.01
    with pytest.raises(ValueError, match="ic: setting 'secondary' = \"nope\" is not one of direct, path, cache, photon"):
        penumbra.render(scene, "ic", spp=1, size=(8, 8), settings={"secondary": "nope"})


def test_cli_cache_file_and_exr(tmp_path):
    cache = tmp_path / "room.ic"
    out = tmp_path / "room.exr"
    cmd = [sys.executable, "-m", "penumbra", "render", os.path.join(SCENES, "cornell-box.usda"), "-m", "ic",
           "--spp", "2", "--size", "24x24", "--set", "rays=64", "--set", "secondary=cache",
           "--set", f"cache_file={cache}", "-o", str(out), "--report", str(tmp_path / "r.json")]
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    for loaded in (False, True):
        p = subprocess.run(cmd, capture_output=True, text=True, env=env)
        assert p.returncode == 0, p.stderr
        import json
        rep = json.load(open(tmp_path / "r.json"))
        assert rep["method_stats"]["loaded"] is loaded
    assert cache.exists() and out.exists()


if __name__ == "__main__" and "--make-ref" in sys.argv:
    make_sunlit_reference()
