"""Ray visibility, holdout, light options and the transparent film render like Cycles: each
variant of tests/blender/visibility_scenes.py (one Blender toggle each) against a committed
Cycles 5.0.1 render (tests/refs/visibility-48-cycles.npz, made by `make refs`; the shadow
catcher on the floor with an opaque and a transparent film among them): the mean
(over R, G, B) of every 12 x 12 region within 2 %, each channel's within 3 % (or 0.003
absolute where Cycles' region is nearly black), alpha within 0.01."""

import json
import os

import numpy as np
import pytest

import visibility_scenes as vs

REFS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "refs")
SPP = 256
#: the spot light's soft-edged cone is the noisiest variant: at 256 spp its worst 12 x 12
#: region is 1.5-3.4 % from Cycles' over seeds 0-2 (either sampler), so it gets 4x the samples
SPP_OF = {"spot_soft_on": 1024, "spot_soft_off": 1024}
#: variants also rendered through the USD route
USD_VARIANTS = ("light_camera_off", "cube_shadow_off", "cube_holdout", "light_no_shadow",
                "floor_catcher_transparent")


@pytest.fixture(scope="module")
def refs():
    path = os.path.join(REFS, "visibility-48-cycles.npz")
    if not os.path.exists(path):
        pytest.skip("no Cycles references (make refs)")
    return dict(np.load(path))


def render(tmp_path, variant, transfer="BPY"):
    import scenes

    scene = vs.build(variant, engine="PENUMBRA", spp=SPP_OF.get(variant, SPP))
    scene.penumbra.transfer = transfer
    img = scenes.render_exr(tmp_path / f"{variant}-{transfer}.exr")
    report = json.loads(scene.penumbra.last_report)
    return img, report


def compare(img, ref):
    """(worst relative difference of the RGB mean over the bright regions, worst relative
    difference of a channel there, worst absolute RGB difference over the dark regions,
    worst alpha difference)."""
    a, b = vs.region_means(img), vs.region_means(ref)
    bright = b[..., :3].mean(axis=-1) > 0.03
    rel = np.abs(a[..., :3].mean(axis=-1) / np.maximum(b[..., :3].mean(axis=-1), 1e-9) - 1)
    chan = np.abs(a[..., :3] / np.maximum(b[..., :3], 1e-9) - 1)
    worst_rel = float(rel[bright].max()) if bright.any() else 0.0
    worst_chan = float(chan[bright].max()) if bright.any() else 0.0
    worst_abs = float(np.abs(a[..., :3] - b[..., :3])[~bright].max()) if (~bright).any() else 0.0
    return worst_rel, worst_chan, worst_abs, float(np.abs(a[..., 3] - b[..., 3]).max())


def check(label, img, ref):
    rel, chan, ab, alpha = compare(img, ref)
    print(f"{label}: region means vs Cycles: max rel {rel:.4f} (channel {chan:.4f}), "
          f"max abs (dark) {ab:.4f}, alpha {alpha:.4f}")
    assert rel < 0.02 and chan < 0.03 and ab < 0.003 and alpha < 0.01, (label, rel, chan, ab, alpha)


@pytest.mark.parametrize("variant", list(vs.VARIANTS))
def test_variant_matches_cycles(addon, refs, tmp_path, variant):
    if variant not in refs:
        pytest.skip(f"no reference for {variant}")
    img, report = render(tmp_path, variant)
    assert report["spp"] == SPP_OF.get(variant, SPP)
    check(variant, img, refs[variant])


@pytest.mark.parametrize("variant", USD_VARIANTS)
def test_usd_route_matches_cycles(addon, refs, tmp_path, variant):
    img, report = render(tmp_path, variant, transfer="USD")
    assert report["blender"]["transfer"] == "USD"
    check(f"{variant} (USD)", img, refs[variant])


def test_toggles_change_the_image(refs):
    """The references themselves differ where each toggle acts (the test is not vacuous)."""
    base = vs.region_means(refs["base"])
    for v in ("light_camera_off", "light_no_shadow", "cube_camera_off", "cube_shadow_off", "cube_holdout",
              "transparent", "light_diffuse_off", "cube_diffuse_off", "light_max_bounces_0", "world_camera_off",
              "floor_catcher", "floor_catcher_transparent"):
        d = np.abs(vs.region_means(refs[v]) - base).max()
        assert d > 0.005, (v, d)
