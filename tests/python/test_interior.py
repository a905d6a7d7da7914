"""`pt` on the Blender-modelled interior (scenes/blender-interior.usda, Blender 5.0.1's own USD
export; see README "Scenes") against Mitsuba 3's reference of the same arrays
(tests/refs/blender-interior-48-mitsuba.npz, `make refs`: 8 seeds x 1024 spp, llvm_ad_rgb).

1. Convergence: Penumbra's mean over N seeds against the reference, per pixel
   z = (ours - ref) / sqrt(var_ours + var_ref); the scene's light is mostly indirect and
   heavy-tailed (a small bright lamp in a shade), so the bound is |z| < 3.29 on >= 97 % of the
   pixels of each channel, and the image mean within 2 %.
2. Next-event estimation picks lights by where the shading point is (src/lights/spatial.rs):
   at 64 spp its rel_mse against the reference is below 0.35 (measured 0.13-0.17 over seeds
   1-3; the choice by power alone, which gave the lamp by the camera 5 % of the shadow rays,
   measured 0.63-0.74).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

penumbra = pytest.importorskip("penumbra")
from penumbra.usd import read_usd  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "scenes", "blender-interior.usda")
REF = os.path.join(ROOT, "tests", "refs", "blender-interior-48-mitsuba.npz")
SIZE = (64, 48)


@pytest.fixture(scope="module")
def setup():
    assert os.path.exists(REF), f"missing {REF}: run `make refs` (tests/refs/interior_mitsuba.py)"
    ref = np.load(REF)
    sd = read_usd(SCENE)
    assert not sd.warnings, sd.warnings
    return sd.build(), ref["mean"].astype(np.float64), ref["var_of_mean"].astype(np.float64)


def _render(scene, spp, seed):
    img = np.asarray(penumbra.render(scene, "pt", spp=spp, size=SIZE, seed=seed).image, dtype=np.float64)
    assert np.isfinite(img).all()
    return img[..., :3]


def test_interior_matches_mitsuba(setup):
    scene, ref, ref_var = setup
    a = np.stack([_render(scene, 64, 100 + k) for k in range(16)])
    mean, var = a.mean(0), a.var(0, ddof=1) / len(a)
    z = (mean - ref) / np.sqrt(np.maximum(var + ref_var, 1e-30))
    frac = (np.abs(z) < 3.29).mean(axis=(0, 1))
    ratio = mean.mean(axis=(0, 1)) / ref.mean(axis=(0, 1))
    print(f"\nblender-interior: |z| < 3.29 on {np.round(frac, 4).tolist()}; mean ratio {np.round(ratio, 4).tolist()}")
    assert np.all(frac >= 0.97), frac
    assert np.all(np.abs(ratio - 1) < 0.02), ratio


def test_light_choice_by_place_pays(setup):
    scene, ref, _ = setup
    rel = [float(np.mean((_render(scene, 64, s) - ref) ** 2 / (ref**2 + 1e-2))) for s in (1, 2, 3)]
    print(f"\nblender-interior rel_mse at 64 spp: {np.round(rel, 4).tolist()}")
    assert np.mean(rel) < 0.35, rel
