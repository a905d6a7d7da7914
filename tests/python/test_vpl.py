"""Instant radiosity (``vpl``) through the Python API: its defaults (clamp 0.1 with bias
compensation) land within 2 % of the reference image mean on the Cornell box (Mitsuba 3
reference) and the sunlit room (pt reference); the report's method stats and the debug AOVs;
lightcuts; bad settings refused."""

import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")
REFS = os.path.join(ROOT, "tests", "refs")


def reference(name):
    f = "cornell-box-64-mitsuba.npz" if name == "cornell-box" else f"{name}-64-pt.npz"
    return np.load(os.path.join(REFS, f))["mean"].astype(np.float32)


# The sunlit room's VPL light comes mostly from the few light paths (of ~1000 per pass) that
# enter through the window and land in the sun patch: its image mean varies by ~3 % between
# 64-pass renders (measured, seeds 1-3: +3.2, -0.5, +5.9 %), so it gets more passes.
@pytest.mark.parametrize("name,spp,size", [("cornell-box", 16, 64), ("sunlit-room", 256, 32)])
def test_defaults_are_within_two_percent_of_the_reference_mean(name, spp, size):
    scene, _ = penumbra.load_usd(os.path.join(SCENES, f"{name}.usda"))
    r = penumbra.render(scene, "vpl", spp=spp, size=(size, size), seed=1)
    img = r.image[..., :3]
    assert np.isfinite(img).all() and r.report["bad_samples"] == 0
    bias = img.mean() / reference(name).mean() - 1
    print(f"{name}: vpl defaults mean bias {bias * 100:+.2f} %")
    assert abs(bias) < 0.02, bias
    st = r.report["method_stats"]
    for k in ["vpls_per_pass", "light_paths_per_pass", "clamped_fraction", "clamped_radiance",
              "vpl_seconds", "tree_build_seconds", "mean_evaluated", "g_max"]:
        assert k in st, k
    assert 32 < st["vpls_per_pass"] < 128  # light_paths = 0 aims at vpls = 64 per pass
    assert r.report["error_estimate"]["kind"] == "variance"  # compensated: unbiased
    for a, ch in [("vpl_clamped", 3), ("vpl_cut", 1), ("vpl_positions", 1)]:
        assert r.aovs[a].shape == (size, size, ch), a
    assert r.aovs["vpl_positions"].sum() > 0


def test_lightcuts_and_show_vpls_render_and_report():
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "cornell-box.usda"))
    r = penumbra.render(scene, "vpl", spp=2, size=(24, 24), seed=1,
                        settings={"lightcuts": True, "light_paths": 500, "clamp": 0.0, "show_vpls": True})
    st = r.report["method_stats"]
    assert 1 <= st["mean_cut_size"] < st["vpls_per_pass"]
    assert st["clamped_fraction"] == 0.0
    assert r.report["error_estimate"]["kind"] == "variance only (biased method)"  # lightcuts
    assert np.isfinite(r.image).all()


def test_bad_vpl_settings_are_refused():
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "cornell-box.usda"))
    for bad in [{"light_paths": -1}, {"vpls": 0}, {"clamp": -1}, {"error_ratio": 2}, {"lightcuts": "yes"}]:
        with pytest.raises(ValueError):
            penumbra.render(scene, "vpl", spp=1, size=(8, 8), settings=bad)
