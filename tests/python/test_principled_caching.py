"""The caching methods on Principled scenes (Blender's defaults everywhere: roughness
0.5, IOR 1.5, specular 0.5; the sunlit room's warm box rough metal): `ic` makes and
reads records on Principled surfaces and beats `pt` at equal rays; `ic` and
`sppm` keep their mean within 1 % and 3.5 % of committed 16384-spp pt references
(tests/refs/principled_refs.py, `make refs`)."""

import math
import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIZE = (64, 64)
NAMES = ["cornell-box-principled", "sunlit-room-principled"]


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    ref = np.load(os.path.join(ROOT, "tests", "refs", f"{name}-64-pt.npz"))["mean"]
    return scene, ref


# Measured (64x64, seed 1; deterministic), with the session-9 defaults (rr_depth 2,
# secondary_rr_depth 3):
#   cornell-box-principled: mean -0.05 %; sunlit-room-principled: mean -1.2 %.
# One seed's mean moves with the records' noise (seeds 1-6 at 16 spp: cornell -0.7 … +1.5 %,
# sunlit -2.1 … +1.1 %; main before session 9: -0.8 … +1.2 % and -1.7 … +1.0 %), so one
# seed is held to 2 % here and the bias to 1 % over six seeds below.
RATIO = {"cornell-box-principled": 0.7, "sunlit-room-principled": 0.4}


@pytest.mark.parametrize("name", NAMES)
def test_ic_reads_the_cache_on_principled_and_beats_pt(name):
    scene, ref = load(name)
    ic = penumbra.render(scene, "ic", spp=16, size=SIZE, seed=1, settings={"rays": 512})
    ms = ic.report["method_stats"]
    assert ms["records"][0] > 20 and ms["lookups"] > 0.5 * SIZE[0] * SIZE[1] * 16, ms
    # the specular layer's paths read the cache where they reach a diffuse lobe
    assert ms["lookups_after_glossy"] > 0, ms
    e_ic = penumbra.error_metrics(ic.image[..., :3], ref)
    rays_ic = ic.report["rays"]["total"]
    probe = penumbra.render(scene, "pt", spp=4, size=SIZE, seed=1).report["rays"]["total"] / 4
    spp = math.ceil(rays_ic / probe)
    pt = penumbra.render(scene, "pt", spp=spp, size=SIZE, seed=1)
    e_pt = penumbra.error_metrics(pt.image[..., :3], ref)
    print(name, "ic", rays_ic, e_ic["rel_mse"], e_ic["mean_ratio"], "pt", spp, e_pt["rel_mse"])
    assert pt.report["rays"]["total"] >= rays_ic
    assert e_ic["rel_mse"] < RATIO[name] * e_pt["rel_mse"]
    assert all(abs(r - 1) <= 0.02 for r in e_ic["mean_ratio"]), e_ic["mean_ratio"]


# The defaults' bias: the mean ratio over seeds 1-6 (16 spp) within 1 % of the reference.
# Measured: cornell-box-principled 0.9995 0.9970 0.9931 1.0145 1.0096 1.0079 (+0.36 %);
# sunlit-room-principled 0.9883 1.0027 0.9842 0.9791 1.0105 0.9923 (-0.71 %; main before
# session 9: -0.49 %).
@pytest.mark.parametrize("name", NAMES)
def test_ic_defaults_keep_the_mean_within_1_percent(name):
    scene, ref = load(name)
    means = []
    for seed in range(1, 7):
        out = penumbra.render(scene, "ic", spp=16, size=SIZE, seed=seed)
        assert np.isfinite(out.image).all()
        means.append(float(np.mean(penumbra.error_metrics(out.image[..., :3], ref)["mean_ratio"])))
    print(name, "ic defaults, mean ratio per seed", means)
    assert abs(np.mean(means) - 1) <= 0.01, means


# sppm's mean moves with its photons: over seeds 1-4 at 16 passes, -1.3 % to -0.1 % on the
# Cornell box and -2.8 % to +1.2 % on the sunlit room (its sunlight enters by a small window;
# at 64 passes -1.8 % to -0.4 %), so 3.5 % here, not the 1 % of ic.
@pytest.mark.parametrize("name", NAMES)
def test_sppm_mean_on_principled(name):
    scene, ref = load(name)
    out = penumbra.render(scene, "sppm", spp=16, size=SIZE, seed=1)
    e = penumbra.error_metrics(out.image[..., :3], ref)
    print(name, "sppm", e["rel_mse"], e["mean_ratio"])
    assert np.isfinite(out.image).all()
    assert abs(np.mean(e["mean_ratio"]) - 1) <= 0.035, e["mean_ratio"]


def test_smooth_chains_path_trace_and_the_setting_is_exposed():
    scene, ref = load("cornell-box-principled")
    ic = next(m for m in penumbra.methods() if m["id"] == "ic")
    info = {p["name"]: p for p in ic["params"]}
    assert info["cache_roughness"]["default"] == pytest.approx(0.3)
    # with every glossy chain "too smooth", later endpoints path trace: no reads after glossy
    out = penumbra.render(scene, "ic", spp=2, size=(32, 32), seed=1, settings={"rays": 128, "cache_roughness": 1.0})
    ms = out.report["method_stats"]
    assert ms["lookups_after_glossy"] == 0 and ms["path_traced_smooth_chain"] > 0, ms


# Points the fill finds only after a glossy bounce come after the directly seen ones and get
# `glossy_rays` (128) instead of `rays`: measured on the sunlit room at 32x32, most records.
def test_records_seen_only_through_a_glossy_bounce_get_fewer_rays():
    scene, _ = load("sunlit-room-principled")
    stats = {}
    for g in (0, 128):
        out = penumbra.render(scene, "ic", spp=1, size=(32, 32), seed=1, settings={"glossy_rays": g})
        ms = out.report["method_stats"]
        stats[g] = (ms["record_rays"], ms["fill"][0]["computed"], ms["rays_per_record"])
    print(stats)
    rays, computed, per = stats[0]
    assert rays == computed * per, stats  # 0 = `rays` for every record
    rays, computed, per = stats[128]
    assert rays < 0.7 * computed * per, stats
