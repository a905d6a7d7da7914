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
3. `bdpt`, whose s = 1 strategy chooses its light by place too (its MIS weights count that
   choice against the light subpaths' choice by power): the same z-test at 16 spp (measured
   |z| < 3.29 on 99.0 % of the pixels, mean ratio 0.989-0.991), and its rel_mse at 16 spp
   below 0.22 on average over seeds 1-3 (measured 0.138-0.173; with s = 1 by power
   0.20-0.38, mean 0.27).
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


def _render(scene, spp, seed, method="pt"):
    img = np.asarray(penumbra.render(scene, method, spp=spp, size=SIZE, seed=seed).image, dtype=np.float64)
    assert np.isfinite(img).all()
    return img[..., :3]


@pytest.mark.parametrize("method,spp", [("pt", 64), ("bdpt", 16)])
def test_interior_matches_mitsuba(setup, method, spp):
    scene, ref, ref_var = setup
    a = np.stack([_render(scene, spp, 100 + k, method) for k in range(16)])
    mean, var = a.mean(0), a.var(0, ddof=1) / len(a)
    z = (mean - ref) / np.sqrt(np.maximum(var + ref_var, 1e-30))
    frac = (np.abs(z) < 3.29).mean(axis=(0, 1))
    ratio = mean.mean(axis=(0, 1)) / ref.mean(axis=(0, 1))
    print(f"\nblender-interior {method}: |z| < 3.29 on {np.round(frac, 4).tolist()}; mean ratio {np.round(ratio, 4).tolist()}")
    assert np.all(frac >= 0.97), frac
    assert np.all(np.abs(ratio - 1) < 0.02), ratio


def test_light_choice_by_place_pays(setup):
    scene, ref, _ = setup
    rel = [float(np.mean((_render(scene, 64, s) - ref) ** 2 / (ref**2 + 1e-2))) for s in (1, 2, 3)]
    print(f"\nblender-interior rel_mse at 64 spp: {np.round(rel, 4).tolist()}")
    assert np.mean(rel) < 0.35, rel


def test_bdpt_light_choice_by_place_pays(setup):
    scene, ref, _ = setup
    rel = [float(np.mean((_render(scene, 16, s, "bdpt") - ref) ** 2 / (ref**2 + 1e-2))) for s in (1, 2, 3)]
    print(f"\nblender-interior bdpt rel_mse at 16 spp: {np.round(rel, 4).tolist()}")
    assert np.mean(rel) < 0.22, rel
