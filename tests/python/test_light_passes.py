"""Light passes: Blender's (Cycles' definitions; Direct/Indirect divided by their Color) sum to
the combined image, `max_depth` 2 leaves only the Direct passes, the lecture's path classes
and user light-path expressions select what they say, and bad expressions are refused."""

import os

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIZE = (24, 24)


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    return scene


# pbgi's gathers cost ~3 ms per sample at its defaults on 2 shared cores: coarser ones here
FAST_PBGI = {"max_solid_angle": 0.3, "raster_res": 8}


def recombine(a):
    """Blender's compositor set-up: (Dir + Ind) x Col per class, plus Emit and Env."""
    out = a["Emit"] + a["Env"]
    for cls in ("Diff", "Gloss", "Trans"):
        out = out + (a[f"{cls}Dir"] + a[f"{cls}Ind"]) * a[f"{cls}Col"]
    return out


@pytest.mark.parametrize("method", ["pt", "lt", "bdpt", "mlt", "pm", "ppm", "sppm", "ic", "vpl", "pbgi"])
@pytest.mark.parametrize("name", ["cornell-box-principled", "sunlit-room-principled", "pool", "glass-sphere"])
def test_passes_sum_to_the_combined_image(name, method):
    spp, settings = (1, FAST_PBGI) if method == "pbgi" else (8, {})
    res = penumbra.render(load(name), method, spp=spp, size=SIZE, seed=2, light_passes=True, settings=settings)
    img = res.image[..., :3].astype(np.float64)
    tot = recombine({k: v.astype(np.float64) for k, v in res.aovs.items()})
    assert np.abs(tot - img).max() <= 1e-5 * max(1.0, img.max()), np.abs(tot - img).max()
    for k in ("DiffDir", "DiffInd", "GlossDir", "GlossInd", "TransDir", "TransInd", "Emit", "Env",
              "DiffCol", "GlossCol", "TransCol", "lpe_direct", "lpe_caustics", "lpe_sds"):
        assert res.aovs[k].shape == (SIZE[1], SIZE[0], 3) and np.isfinite(res.aovs[k]).all(), k
        assert res.aovs[k].min() >= 0, k


TOL = {"DiffDir": 0.03, "DiffInd": 0.03, "Emit": 0.01, "GlossDir": 0.06, "GlossInd": 0.08}
# sppm at 16 passes of 20k photons is biased itself (its radius): DiffInd -8.5 %, GlossInd
# -7.5 % over seeds 1-5, and its emission is 16 samples per pixel (Emit within 4.2 %)
TOL_SPPM = {**TOL, "DiffInd": 0.12, "GlossInd": 0.12, "Emit": 0.06}


# pm (16 spp, 16 gather rays, 200k photons) over seeds 1-5: DiffDir, GlossDir within 0.7 %,
# DiffInd -1.4 … -2.5 %, GlossInd -1.2 … -2.7 % (the photon map's blur); ic (16 spp): DiffDir
# 0.6 %, DiffInd +0.5 … +1.6 %, GlossDir 1.0 %, GlossInd 1.6 %; both Emit within 4.2 % (16
# camera samples per pixel see the lamp); vpl (32 passes of 64 VPLs): DiffDir 0.1 %, DiffInd
# 2.5 %, GlossDir 0.7 %, GlossInd 2.6 %, Emit 1.3 %. pbgi classifies its paths with ic's code
# (transport::passes); at test budgets its own bias dominates (DiffInd -5 … -7 %), so it is
# checked by the sum and thread tests only.
TOL_16 = {**TOL, "DiffInd": 0.05, "GlossInd": 0.06, "Emit": 0.06}


@pytest.mark.parametrize("method, spp, tol", [("lt", 64, TOL), ("bdpt", 16, TOL), ("sppm", 16, TOL_SPPM),
                                              ("pm", 16, TOL_16), ("ic", 16, TOL_16),
                                              ("vpl", 32, TOL_16)])
def test_light_tracing_passes_are_path_tracings(method, spp, tol):
    """`lt` and `bdpt` classify their paths as `pt` does: a vertex the camera sees, or one a
    connection joins, is split by its lobes' shares of f (as pt splits its first vertex, and
    Cycles its passes). Measured over seeds 1-5 against pt at 1024 spp, 24x24 (lt 64 spp,
    bdpt 16): lt DiffDir, DiffInd within 1.5 %, GlossDir 2.2 %, GlossInd 3.6 %; bdpt all within
    2.2 %. Labelling pt's first vertex by its sampled lobe instead put lt's GlossInd 7-13 % low."""
    scene = load("cornell-box-principled")
    pt = penumbra.render(scene, "pt", spp=1024, size=SIZE, seed=9, light_passes=True).aovs
    settings = {"photons_per_pass": 20000} if method == "sppm" else {}
    other = penumbra.render(scene, method, spp=spp, size=SIZE, seed=2, light_passes=True, settings=settings).aovs

    def light(a, k):
        col = {"Diff": "DiffCol", "Glos": "GlossCol"}.get(k[:4])
        return (a[k] * a[col] if col else a[k]).mean()

    for k, t in tol.items():
        assert abs(light(other, k) / light(pt, k) - 1) < t, (k, light(other, k), light(pt, k))


def test_what_each_scene_lights():
    cornell = penumbra.render(load("cornell-box-principled"), "pt", spp=8, size=SIZE, seed=1, light_passes=True).aovs
    # a closed box of Principled surfaces: diffuse and glossy light, no transmission, no world
    for k in ("DiffDir", "DiffInd", "GlossDir", "GlossInd", "Emit"):
        assert cornell[k].mean() > 1e-3, k
    for k in ("TransDir", "TransInd", "Env", "lpe_caustics", "lpe_sds"):
        assert cornell[k].max() == 0, k
    pool = penumbra.render(load("pool"), "pt", spp=8, size=SIZE, seed=1, light_passes=True).aovs
    # the basin is seen through the water (transmission): L D S E paths, S D S among them
    assert pool["TransInd"].mean() > 1e-3 and pool["lpe_sds"].mean() > 0
    # the caustic under a glass sphere lit by a 5 cm sphere light: a few pixels, rare for pt
    glass = penumbra.render(load("glass-sphere-small-light"), "pt", spp=512, size=(16, 16), seed=1,
                            light_passes=True).aovs
    assert (glass["lpe_caustics"].max(axis=2) > 0).sum() >= 1 and glass["DiffDir"].mean() > 0.1


def test_pm_and_sppm_agree_on_what_a_caustic_is():
    """The glass sphere's caustic (L S+ D E) reaches pm through its caustic map and its final
    gather (global map photons behind glass): the share of its indirect diffuse light that
    is caustic must be sppm's. Measured: pm 0.94, sppm 0.93 (their absolute caustics differ
    by their biases, 17-45 % at these budgets)."""
    scene = load("glass-sphere")

    def share(a):
        return a["lpe_caustics"].mean() / (a["DiffInd"] * a["DiffCol"]).mean()

    pm = penumbra.render(scene, "pm", spp=4, size=SIZE, seed=1, light_passes=True).aovs
    sppm = penumbra.render(scene, "sppm", spp=16, size=SIZE, seed=1, light_passes=True).aovs
    assert 0.5 < share(pm) <= 1.0 + 1e-6 and abs(share(pm) / share(sppm) - 1) < 0.1, (share(pm), share(sppm))
    # and nothing else of pm's image is caustic: its direct light is pt's
    assert pm["lpe_caustics"].mean() > 0.01


def test_max_depth_two_is_direct_light_only():
    res = penumbra.render(load("cornell-box-principled"), "pt", spp=8, size=SIZE, seed=3, light_passes=True,
                          settings={"max_depth": 2})
    a = res.aovs
    for k in ("DiffInd", "GlossInd", "TransInd", "lpe_indirect_diffuse"):
        assert a[k].max() == 0, k
    direct = a["Emit"] + a["Env"] + a["DiffDir"] * a["DiffCol"] + a["GlossDir"] * a["GlossCol"]
    np.testing.assert_allclose(direct, res.image[..., :3], rtol=1e-5, atol=1e-6)


def test_user_expressions_select_their_paths():
    scene = load("cornell-box-principled")
    res = penumbra.render(scene, "pt", spp=8, size=SIZE, seed=4, light_passes=True,
                          lpes={"mine": "C D L", "all": "C .* [LB]", "gloss_then_diffuse": "C G D+ L"})
    a = res.aovs
    # no world in the box: C D L is Blender's diffuse direct light, undivided
    np.testing.assert_allclose(a["mine"], a["DiffDir"] * a["DiffCol"], rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(a["mine"], a["lpe_direct"], rtol=0, atol=0)
    # every path: the image itself
    np.testing.assert_allclose(a["all"], res.image[..., :3], rtol=1e-5, atol=1e-6)
    assert 0 < a["gloss_then_diffuse"].mean() < a["GlossInd"].mean() * a["GlossCol"].mean() * 10


@pytest.mark.parametrize("method", ["pt", "lt", "bdpt", "mlt", "pm", "ppm", "sppm", "ic", "vpl", "pbgi"])
def test_passes_do_not_depend_on_threads_or_change_the_image(method):
    scene = load("cornell-box-principled")
    spp, st = (1, FAST_PBGI) if method == "pbgi" else (4, {})
    one = penumbra.render(scene, method, spp=spp, size=(16, 16), seed=5, threads=1, light_passes=True, settings=st)
    two = penumbra.render(scene, method, spp=spp, size=(16, 16), seed=5, threads=2, light_passes=True, settings=st)
    # pm's passes read each photon's path: its gather rays then do without precomputed irradiance
    plain_settings = {**st, "precompute_irradiance": False} if method == "pm" else st
    plain = penumbra.render(scene, method, spp=spp, size=(16, 16), seed=5, threads=2, settings=plain_settings)
    assert np.array_equal(one.image, two.image) and np.array_equal(one.image, plain.image)
    for k in ("DiffDir", "GlossInd", "DiffCol"):
        assert np.array_equal(one.aovs[k], two.aovs[k]), k


def test_bad_requests_are_refused():
    scene = load("cornell-box-principled")
    with pytest.raises(ValueError, match="every method but ao"):
        penumbra.render(scene, "ao", spp=1, size=(8, 8), light_passes=True)
    with pytest.raises(ValueError, match="unknown symbol 'X'.*"):
        penumbra.render(scene, "pt", spp=1, size=(8, 8), lpes={"bad": "C X L"})
    with pytest.raises(ValueError, match="defined twice"):
        penumbra.render(scene, "pt", spp=1, size=(8, 8), light_passes=True, lpes={"DiffDir": "C D L"})
