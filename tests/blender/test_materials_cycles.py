"""Each material the add-on exports renders like Cycles: the `materials` scene (six spheres
under a constant sky, tests/blender/scenes.py) against a committed Cycles render
(tests/refs/materials-64-cycles.exr, made by `make refs`; see tests/refs/README.md)."""

import json
import os

import numpy as np
import pytest

import scenes

REFS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "refs")


@pytest.fixture(scope="module")
def rendered(addon, tmp_path_factory):
    import penumbra

    ref = penumbra.read_exr(os.path.join(REFS, "materials-64-cycles.exr"))
    meta = json.load(open(os.path.join(REFS, "materials-64-cycles.json")))
    scenes.materials_scene(engine="PENUMBRA", spp=512)
    img = scenes.render_exr(tmp_path_factory.mktemp("materials") / "ours.exr")
    return img, ref, meta


def test_reference_matches_its_metadata(rendered):
    _, ref, meta = rendered
    for name, m in scenes.sphere_masks().items():
        np.testing.assert_allclose(ref[m, :3].mean(axis=0), meta["sphere_means"][name], rtol=1e-5)


@pytest.mark.parametrize("name", [m[0] for m in scenes.MATERIALS])
def test_sphere_mean_within_3_percent_of_cycles(rendered, name):
    """Mean over the inner 80 % disc of each sphere (~150 pixels), per channel. Measured at
    512 spp: every ratio within 0.5 % (noise of the mean about 0.2 %)."""
    img, ref, _ = rendered
    m = scenes.sphere_masks()[name]
    ours, cycles = img[m, :3].mean(axis=0), ref[m, :3].mean(axis=0)
    assert np.all(np.abs(ours / cycles - 1) < 0.03), (name, ours, cycles)


def test_pixels_agree_with_cycles(rendered):
    """Per pixel inside the spheres: relative differences are noise, not structure — the 4x4
    block means agree within 5 % (a mirrored or misplaced lobe would not)."""
    img, ref, _ = rendered
    inside = np.any(np.stack(list(scenes.sphere_masks().values())), axis=0)
    a = np.where(inside[..., None], img[..., :3], 0).reshape(16, 4, 16, 4, 3).sum(axis=(1, 3))
    b = np.where(inside[..., None], ref[..., :3], 0).reshape(16, 4, 16, 4, 3).sum(axis=(1, 3))
    n = inside.reshape(16, 4, 16, 4).sum(axis=(1, 3))
    full = n == 16
    assert full.sum() >= 30
    rel = np.abs(a[full] / b[full] - 1)
    assert rel.max() < 0.05, rel.max()
    assert np.isfinite(img).all()
