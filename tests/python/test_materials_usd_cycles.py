"""scenes/materials.usda (OpenPBR spheres under a constant sky) through the USD loader renders
like Cycles rendered the same scene built in Blender (tests/refs/materials-64-cycles.*): each
sphere's mean within 3 %. Measured at 512 spp: every ratio within 0.6 % (rough glass 0.995)."""

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pxr")
penumbra = pytest.importorskip("penumbra._core") and __import__("penumbra")

ROOT = Path(__file__).resolve().parents[2]
VIEW, RADIUS, SIZE = 3.2, 0.42, 64
CENTERS = {"diffuse": (-1.0, 0.5), "rough_metal": (0.0, 0.5), "smooth_metal": (1.0, 0.5),
           "rough_glass": (-1.0, -0.5), "smooth_glass": (0.0, -0.5), "principled_default": (1.0, -0.5)}


def masks(shrink=0.8):
    """As tests/blender/scenes.py sphere_masks: pixel centres within shrink·r of a sphere's centre."""
    px = (np.arange(SIZE) + 0.5) / SIZE * VIEW - VIEW / 2
    pz = VIEW / 2 - (np.arange(SIZE) + 0.5) / SIZE * VIEW
    X, Z = np.meshgrid(px, pz)
    return {k: (X - x) ** 2 + (Z - z) ** 2 < (shrink * RADIUS) ** 2 for k, (x, z) in CENTERS.items()}


@pytest.fixture(scope="module")
def rendered():
    scene, warnings = penumbra.load_usd(ROOT / "scenes" / "materials.usda")
    assert warnings == []
    img = penumbra.render(scene, "pt", spp=512, size=(SIZE, SIZE), seed=1).image[..., :3]
    meta = json.loads((ROOT / "tests" / "refs" / "materials-64-cycles.json").read_text())
    return img, meta


@pytest.mark.parametrize("name", list(CENTERS))
def test_sphere_within_3_percent_of_cycles(rendered, name):
    img, meta = rendered
    ours = img[masks()[name]].mean(axis=0)
    cycles = np.asarray(meta["sphere_means"][name])
    assert np.all(np.abs(ours / cycles - 1) < 0.03), (name, ours, cycles)


def test_the_cycles_reference_matches_the_scene(rendered):
    """The committed EXR has the scene's size and its spheres where the masks expect them."""
    ref = penumbra.read_exr(str(ROOT / "tests" / "refs" / "materials-64-cycles.exr"))
    assert ref.shape[:2] == (SIZE, SIZE)
    m = masks()
    for name in CENTERS:
        np.testing.assert_allclose(ref[m[name], :3].mean(axis=0), rendered[1]["sphere_means"][name], rtol=1e-5)
