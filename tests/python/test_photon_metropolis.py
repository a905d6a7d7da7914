"""Metropolis photon tracing for ``sppm`` (``photon_sampler = metropolis``, Hachisuka & Jensen
2011) through the Python API, at equal work (passes, photons), never wall time:

* pool and bathroom: over 10 seeds the image mean equals uniform photon tracing's (paired by
  seed: both take the same camera samples, so only the photon part differs) and so do the
  4x4-block means (mean squared paired t ≤ 3; measured 1.2–2.1 over seed bases 0–300), with
  α = 1 (fixed radii: both samplers then estimate the same blurred image);
* the report fields; cancellation keeps the finished passes; the time budget stops it.
"""

import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")
BASE = int(os.environ.get("PENUMBRA_SEED_BASE", "0"))
SEEDS = 10


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(SCENES, f"{name}.usda"))
    return scene


def images(scene, sampler, size=24, passes=4):
    out = []
    for k in range(SEEDS):
        r = penumbra.render(scene, "sppm", spp=passes, size=(size, size), seed=BASE + k + 1,
                            settings={"photons_per_pass": 5000, "photon_sampler": sampler, "alpha": 1.0,
                                      "chains": 16})
        assert r.report["bad_samples"] == 0
        img = r.image[..., :3].astype(np.float64)
        assert np.isfinite(img).all()
        out.append(img.mean(axis=-1))
    return np.array(out)


@pytest.mark.parametrize("name", ["pool", "bathroom"])
def test_mean_equals_uniform_photon_tracing(name):
    scene = load(name)
    u, m = images(scene, "uniform"), images(scene, "metropolis")
    d = m - u
    dm = d.mean(axis=(1, 2))
    z = dm.mean() / (dm.std(ddof=1) / np.sqrt(SEEDS))
    rel = dm.mean() / u.mean()
    blocks = d.reshape(SEEDS, 6, 4, 6, 4).mean(axis=(2, 4))
    zb = blocks.mean(0) / (blocks.std(0, ddof=1) / np.sqrt(SEEDS) + 1e-30)
    print(f"{name}: uniform {u.mean():.5f} metropolis {m.mean():.5f} ({rel:+.4f}), paired z {z:.2f}, "
          f"blocks: max |t| {np.abs(zb).max():.2f}, mean t^2 {np.mean(zb ** 2):.2f}")
    # measured over seed bases 0, 100, 200, 300: |z| <= 1.4, |rel| <= 1.3 %, mean t^2 <= 2.06
    assert abs(z) <= 3.5, z
    assert abs(rel) <= 0.03, rel
    assert np.mean(zb ** 2) <= 3.0, np.mean(zb ** 2)


def test_report_and_choices():
    ms = {m["id"]: m for m in penumbra.methods()}
    params = {p["name"]: p for p in ms["sppm"]["params"]}
    assert params["photon_sampler"]["choices"] == ["uniform", "metropolis"]
    assert params["photon_sampler"]["default"] == "uniform"
    assert params["chains"]["default"] == 64
    r = penumbra.render(load("bathroom"), "sppm", spp=3, size=(16, 16), seed=2,
                        settings={"photons_per_pass": 3000, "photon_sampler": "metropolis"})
    m = r.report["method_stats"]["metropolis"]
    for key in ["acceptance", "mutation_size", "visible_fraction", "uniform_photons", "metropolis_photons"]:
        assert key in m, m
    assert m["uniform_photons"] == 9000 and 0 < m["visible_fraction"] < 1, m
    assert 0 < m["metropolis_photons"] <= 9000 and 0 <= m["acceptance"] <= 1, m
    assert "metropolis" not in penumbra.render(load("bathroom"), "sppm", spp=1, size=(8, 8),
                                               settings={"photons_per_pass": 1000}).report["method_stats"]


def test_cancel_and_time_budget():
    scene = load("bathroom")
    seen = []

    def on_progress(fraction, info):
        if "photons" in info:
            seen.append(info["pass"])
        return len(seen) < 2  # cancel after the second pass

    settings = {"photons_per_pass": 2000, "photon_sampler": "metropolis"}
    r = penumbra.render(scene, "sppm", spp=50, size=(16, 16), seed=1, settings=settings, on_progress=on_progress)
    assert r.report["cancelled"] and 2 <= r.report["passes"] < 50
    assert np.isfinite(r.image).all() and r.image[..., :3].mean() > 0
    t = penumbra.render(scene, "sppm", time=0.5, spp=100000, size=(16, 16), settings=settings)
    assert 1 <= t.report["passes"] < 100000
