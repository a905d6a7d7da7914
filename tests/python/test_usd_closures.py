"""Blender 5.0.1's USD export of shader nodes other than the Principled BSDF (MaterialX
``ND_surface`` of closures, `data/blender-5.0.1-closures.usda`, made by
`data/make_blender_closures_fixture.py`): each material reads as the add-on's bpy route reads the
same node (blender_addon/materials.py), not as the UsdPreviewSurface Blender writes next to it
(which turns a Diffuse BSDF into a mirror-coated principled of roughness 0 and drops an Emission
shader altogether)."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pxr")
import penumbra  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402

DATA = Path(__file__).parent / "data"
FIXTURE = DATA / "blender-5.0.1-closures.usda"


@pytest.fixture(scope="module")
def sd():
    return read_usd(str(FIXTURE))


def _mat(sd, name):
    (d,) = [d for k, d in sd.materials if k.split("/")[-1].split(":")[0] == name]
    return d


def test_diffuse_bsdf_is_lambert(sd):
    assert _mat(sd, "Diffuse") == {"type": "diffuse", "base_color": [0.7, 0.6, 0.5]}


def test_rough_diffuse_is_lambert_and_says_so(sd):
    assert _mat(sd, "RoughDiffuse") == {"type": "diffuse", "base_color": [0.2, 0.4, 0.6]}
    (w,) = [w for w in sd.warnings if "RoughDiffuse" in w]
    assert "diffuse roughness 0.5" in w


def test_textured_diffuse_keeps_its_image(sd):
    d = _mat(sd, "TexturedDiffuse")
    assert d["type"] == "diffuse" and "base_color_texture" in d
    name, texels, wrap = sd.textures[d["base_color_texture"]]
    assert name.endswith("checker.png") and texels.shape[:2] == (4, 8) and wrap == "repeat"


def test_emission_shader_emits_two_sided(sd):
    d = _mat(sd, "Lamp")
    assert d == {"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "emission": [4.0, 2.0, 1.0],
                 "emission_two_sided": True}


def test_glossy_bsdf_is_a_conductor_with_blenders_roughness(sd):
    assert _mat(sd, "Glossy") == {"type": "conductor", "base_color": [0.9, 0.9, 0.9], "roughness": 0.3}


def test_only_the_roughness_warns(sd):
    assert [w for w in sd.warnings if "_materials" in w and "RoughDiffuse" not in w] == []


def test_the_lamp_lights_the_scene(sd):
    """The Emission plane is the scene's only emitter: without it the engine would warn "no
    emitters" and render black; lit, the diffuse planes next to it are not black."""
    scene = sd.build()
    r = penumbra.render(scene, "pt", spp=64, size=(32, 16), seed=1)
    a = np.asarray(r.image)[..., :3]
    assert not [w for w in r.report["warnings"] if "emitter" in w], r.report["warnings"]
    assert np.isfinite(a).all() and a.mean() > 0.01
