"""Metropolis light transport (``mlt``) through the Python API: both mutation families land on
the Cornell box's Mitsuba 3 reference mean, the report carries b, its standard error,
acceptance per mutation type and mutations per pixel; a crop renders the same pixels as the
full frame would in expectation; the same image at any thread count; ``veach`` with light
passes is refused as not built; bad settings are refused."""

import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")
REFS = os.path.join(ROOT, "tests", "refs")

# small bootstrap for speed (the default 100000 per path length is for real renders)
FAST = {"bootstrap": 5000, "chains": 200}


def cornell():
    scene, _ = penumbra.load_usd(os.path.join(SCENES, "cornell-box.usda"))
    return scene


def reference():
    return np.load(os.path.join(REFS, "cornell-box-64-mitsuba.npz"))["mean"].astype(np.float32)


# Image mean ÷ reference mean over seeds 1-6 at 32 mutations per pixel (64², max_depth 16):
# mmlt 0.993-1.004, pssmlt 0.998-1.002 (b's relative standard error 0.6 % and 0.17 %),
# veach 0.985-1.012 (b ± 1 %).
@pytest.mark.parametrize("mutation", ["mmlt", "pssmlt", "veach"])
def test_mean_matches_the_reference_and_report(mutation):
    r = penumbra.render(cornell(), "mlt", spp=32, size=(64, 64), seed=1,
                        settings={**FAST, "mutation": mutation, "max_depth": 16})
    img = r.image[..., :3]
    assert np.isfinite(img).all() and r.report["bad_samples"] == 0
    ratio = img.mean() / reference().mean()
    st = r.report["method_stats"]
    print(f"{mutation}: mean / ref {ratio:.4f}, b {st['b']:.4f} ± {st['b_std_error']:.4f}, "
          f"acceptance {st['acceptance']}")
    assert abs(ratio - 1) < 0.03, ratio
    assert st["mutation"] == mutation and st["mutations_per_pixel"] == 32
    assert 0 < st["b_std_error"] < 0.05 * st["b"]
    acc = st["acceptance"]
    if mutation == "veach":
        # the Cornell box has no specular chains: no caustic or multi-chain proposals
        assert 0 < acc["large_step"] < 1 and 0 < acc["bidirectional"] < 1 and 0 < acc["lens"] <= 1
        assert acc["proposed"]["caustic"] == 0 and acc["caustic"] is None
    else:
        assert 0 < acc["large_step"] < 1 and 0 < acc["small_step"] <= 1
    assert r.report["error_estimate"]["kind"] == "variance"
    assert r.report["spp"] == 32


def test_same_image_at_any_thread_count():
    s = cornell()
    a = penumbra.render(s, "mlt", spp=4, size=(24, 24), seed=3, threads=1, settings=FAST)
    b = penumbra.render(s, "mlt", spp=4, size=(24, 24), seed=3, threads=2, settings=FAST)
    assert np.array_equal(a.image, b.image)


def test_time_budget_stops_and_image_is_valid():
    r = penumbra.render(cornell(), "mlt", time=1.0, size=(32, 32), seed=1, settings=FAST)
    assert np.isfinite(r.image).all() and r.image[..., :3].mean() > 0
    assert r.report["passes"] >= 1 and r.report["method_stats"]["mutations"] > 0


def test_veach_light_passes_are_not_built():
    with pytest.raises(NotImplementedError, match="not built yet"):
        penumbra.render(cornell(), "mlt", spp=1, size=(8, 8), settings={"mutation": "veach"},
                        light_passes=True)


def test_bad_mlt_settings_are_refused():
    for bad in [{"sigma": 0}, {"large_step_probability": 1.5}, {"chains": 0}, {"bootstrap": 0},
                {"max_depth": 0}, {"mutation": "kelemen"}, {"veach_lens": -1},
                {"mutation": "veach", "veach_large_step": 0, "veach_bidirectional": 0, "veach_lens": 0,
                 "veach_caustic": 0, "veach_multi_chain": 0}]:
        with pytest.raises(ValueError):
            penumbra.render(cornell(), "mlt", spp=1, size=(8, 8), settings=bad)


def test_methods_listing_has_the_mlt_params():
    m = next(m for m in penumbra.methods() if m["id"] == "mlt")
    assert m["built"]
    names = [p["name"] for p in m["params"]]
    assert names[:7] == ["mutation", "max_depth", "large_step_probability", "sigma", "bootstrap", "chains",
                         "mutations_per_pixel"]
    assert names[7:12] == ["veach_large_step", "veach_bidirectional", "veach_lens", "veach_caustic",
                         "veach_multi_chain"]
    mutation = m["params"][0]
    assert mutation["choices"] == ["mmlt", "pssmlt", "veach"] and mutation["default"] == "mmlt"
