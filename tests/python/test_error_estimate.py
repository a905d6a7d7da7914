"""The render's own error estimate (report["error_estimate"], the `variance` AOV) against the
true rel_mse from committed 16384-spp pt references, and `target_error` stopping where the
estimate says it may.

Measured (64x64, 4 seeds, estimate ÷ truth): cornell-box-principled pt 0.78 (16 spp) / 0.90
(64), lt 0.98 / 0.98, bdpt 0.96 / 0.97; sunlit-room-principled pt 1.02 / 0.95, lt 1.17 / 0.88,
bdpt 0.94 / 0.99; mlt (max_depth 64, halves by chain) 1.00 (16 mutations per pixel) / 0.95 (64)
over 6 seeds, per seed 0.88-1.04. Per seed the ratio varies by about ±0.05.
"""

import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIZE = (64, 64)


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    ref = np.load(os.path.join(ROOT, "tests", "refs", f"{name}-64-pt.npz"))["mean"]
    return scene, ref


def true_rel_mse(img, ref):
    img = np.asarray(img, dtype=np.float64)[..., :3]
    return float(np.mean((img - ref) ** 2 / (ref.astype(np.float64) ** 2 + 1e-2)))


CASES = [("cornell-box-principled", "pt", 64), ("cornell-box-principled", "lt", 16),
         ("cornell-box-principled", "bdpt", 16), ("sunlit-room-principled", "pt", 16),
         ("sunlit-room-principled", "pt", 64), ("sunlit-room-principled", "bdpt", 16),
         ("sunlit-room-principled", "lt", 64), ("cornell-box-principled", "mlt", 16),
         ("cornell-box-principled", "mlt", 64)]
# mlt: paths as long as pt's reference has them (its default max_depth 8 loses light in the
# bright box), a small bootstrap (its b error is shared by both halves)
SETTINGS = {"mlt": {"max_depth": 64, "bootstrap": 20000}}


@pytest.mark.parametrize("name,method,spp", CASES)
def test_estimate_is_within_25_percent_of_the_truth(name, method, spp):
    scene, ref = load(name)
    est, truth = [], []
    for seed in (21, 22):
        res = penumbra.render(scene, method, spp=spp, size=SIZE, seed=seed, threads=2,
                              settings=SETTINGS.get(method, {}))
        e = res.report["error_estimate"]
        assert e["kind"] == "variance" and e["rel_mse"] > 0
        est.append(e["rel_mse"])
        truth.append(true_rel_mse(res.image, ref))
        var = res.aovs["variance"]
        assert var.shape == (SIZE[1], SIZE[0], 3) and np.isfinite(var).all() and var.min() >= 0
    ratio = np.mean(est) / np.mean(truth)
    assert abs(ratio - 1) < 0.25, (name, method, spp, est, truth)


@pytest.mark.parametrize("name,target", [("cornell-box-principled", 4e-3), ("sunlit-room-principled", 0.05)])
def test_target_error_stops_near_the_target(name, target):
    scene, ref = load(name)
    res = penumbra.render(scene, "pt", target_error=target, size=SIZE, seed=5, threads=2)
    rep = res.report
    est = rep["error_estimate"]["rel_mse"]
    assert est <= target, rep["error_estimate"]
    # the pass before did not reach it: the stop is the first pass that did
    curve = rep["error_estimate"]["curve"]
    assert len(curve) >= 2 and curve[-2][2] > target, curve
    truth = true_rel_mse(res.image, ref)
    assert target / 1.5 <= truth <= target * 1.5, (truth, target, rep["spp"])


def test_target_error_with_a_sample_limit_stops_at_the_limit(usda):
    scene, _ = load("cornell-box-principled")
    res = penumbra.render(scene, "pt", spp=8, target_error=1e-9, size=(16, 16), seed=1)
    assert res.report["spp"] == 8 and res.report["error_estimate"]["rel_mse"] > 1e-9


def test_target_error_is_checked():
    scene, _ = load("cornell-box-principled")
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="target error"):
            penumbra.render(scene, "pt", target_error=bad, size=(8, 8))


def test_adaptive_sampling_stops_converged_pixels_and_keeps_the_error():
    """Measured (64x64, pt, seed 3), samples per pixel to the target and the true rel_mse:
    Principled Cornell box at target 1e-3, uniform 128 / 1.05e-3, adaptive (threshold = target)
    121.4 / 1.14e-3, threshold target/4 127.1 / 1.06e-3; Principled sunlit room at 1e-2,
    uniform 288 / 9.96e-3, adaptive 267 / 1.07e-2, target/4 278 / 9.99e-3. It saves 3-7 % of the
    samples at about equal error here, so it is off by default."""
    scene, ref = load("cornell-box-principled")
    st = {"adaptive": True, "adaptive_min_spp": 8, "adaptive_threshold": 2e-3}
    one = penumbra.render(scene, "pt", target_error=2e-3, size=(32, 32), seed=3, threads=1, settings=st)
    two = penumbra.render(scene, "pt", target_error=2e-3, size=(32, 32), seed=3, threads=2, settings=st)
    assert np.array_equal(one.image, two.image)
    rep = one.report
    ad = rep["method_stats"]["adaptive"]
    assert rep["spp"] >= 8 and rep["spp"] < rep["spp_max"], (rep["spp"], rep["spp_max"])
    counts = ad["active_pixels_after_passes"]
    assert all(a >= b for a, b in zip(counts, counts[1:])) and counts[-1] < 32 * 32
    assert ad["samples"] < rep["spp_max"] * 32 * 32
    assert np.isfinite(one.image).all()
