"""Blender's light passes (pt): the view layer's Diffuse / Glossy / Transmission × Direct /
Indirect / Color, Emission and Environment toggles land as render passes named as Cycles names
them, and the compositor's usual recombination (Dir + Ind) × Col + Emit + Env is Combined."""

import numpy as np
import pytest

import bpy
import scenes
from test_passes import render_exr

LIGHT = ["DiffDir", "DiffInd", "DiffCol", "GlossDir", "GlossInd", "GlossCol", "TransDir", "TransInd",
         "TransCol", "Emit", "Env"]


def render(path, method="pt"):
    sc = scenes.basic_scene(engine="PENUMBRA", spp=8)
    sc.penumbra.method = method
    vl = sc.view_layers[0]
    for kind in ("diffuse", "glossy", "transmission"):
        for part in ("direct", "indirect", "color"):
            setattr(vl, f"use_pass_{kind}_{part}", True)
    vl.use_pass_emit = True
    vl.use_pass_environment = True
    return render_exr(sc, path)


def test_light_passes_recombine_to_combined(addon, tmp_path):
    p = render(tmp_path / "light.exr")
    assert set(LIGHT) <= set(p), sorted(p)
    tot = p["Emit"] + p["Env"]
    for cls in ("Diff", "Gloss", "Trans"):
        tot = tot + (p[f"{cls}Dir"] + p[f"{cls}Ind"]) * p[f"{cls}Col"]
    img = p["Combined"][..., :3]
    assert img.mean() > 0.01 and p["DiffDir"].mean() > 0 and p["Env"].mean() > 0
    np.testing.assert_allclose(tot, img, rtol=1e-4, atol=1e-5)


def test_other_methods_leave_them_black(addon, tmp_path):
    p = render(tmp_path / "ao.exr", method="ao")
    assert p["Combined"][..., :3].mean() > 0.01
    assert all(p[k].max() == 0 for k in LIGHT if k in p)
