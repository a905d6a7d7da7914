"""UsdPreviewSurface `opacity` is cut-out coverage: constant, or from a texture's alpha."""

import numpy as np
import pytest

pytest.importorskip("pxr")
from penumbra.usd import read_usd  # noqa: E402

PLANE = """
def Mesh "plane" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </leaf>
}}
def Material "leaf"
{{
    token outputs:surface.connect = </leaf/s.outputs:surface>
    def Shader "s"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0, 0, 0)
        float inputs:roughness = 1
        float inputs:opacity{opacity}
        token outputs:surface
    }}
    def Shader "tex"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @{file}@
        token inputs:wrapS = "clamp"
        token inputs:wrapT = "clamp"
        float2 inputs:st.connect = </leaf/st.outputs:result>
        float outputs:a
        float outputs:r
        float3 outputs:rgb
    }}
    def Shader "st"
    {{
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "st"
        float2 outputs:result
    }}
}}
def DomeLight "sky"
{{
    float inputs:intensity = 1
}}
def Camera "cam"
{{
    token projection = "orthographic"
    float horizontalAperture = 20
    float verticalAperture = 20
    double3 xformOp:translate = (0, 0, 3)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}}"""


@pytest.fixture
def mask_png(tmp_path):
    from PIL import Image

    px = np.zeros((1, 2, 4), np.uint8)
    px[..., :3] = 255
    px[0, 0, 3] = 255  # left texel opaque, right transparent
    path = tmp_path / "mask.png"
    Image.fromarray(px, "RGBA").save(path)
    return path


def test_constant_opacity_is_alpha(usda, mask_png):
    d = read_usd(usda(PLANE.format(opacity=" = 0.25", file=mask_png)))
    m = dict(d.materials)["/leaf"]
    assert m["alpha"] == pytest.approx(0.25) and "alpha_texture" not in m


def test_textured_opacity_is_an_alpha_texture(usda, mask_png):
    d = read_usd(usda(PLANE.format(opacity=".connect = </leaf/tex.outputs:a>", file=mask_png)))
    assert not [w for w in d.warnings if "/leaf" in w], d.warnings
    m = dict(d.materials)["/leaf"]
    assert "alpha" not in m
    name, px, wrap = d.textures[m["alpha_texture"]]
    assert px.shape == (1, 2, 1) and wrap == "clamp"
    np.testing.assert_allclose(px[0, :, 0], [1.0, 0.0])


def test_textured_opacity_renders_as_a_cutout(usda, mask_png):
    pytest.importorskip("penumbra._core")
    import penumbra

    d = read_usd(usda(PLANE.format(opacity=".connect = </leaf/tex.outputs:a>", file=mask_png)))
    img = penumbra.render(d.build(), "pt", spp=64, size=(32, 32), seed=1).image[..., :3]
    # the aperture (20 tenths of a metre = 2 m) is the plane's width: the left quarter is
    # opaque black, the right quarter sky, the mean about 1/2
    assert img[:, :6].mean() < 0.02 and img[:, -6:].mean() > 0.98
    assert abs(img.mean() - 0.5) < 0.03


def test_textured_roughness(usda, mask_png):
    body = PLANE.format(opacity=" = 1", file=mask_png).replace(
        "float inputs:roughness = 1", "float inputs:roughness.connect = </leaf/tex.outputs:r>\n"
        "        float inputs:metallic = 1")
    d = read_usd(usda(body))
    m = dict(d.materials)["/leaf"]
    assert m["type"] in ("conductor", "principled") and "roughness_texture" in m, (m, d.warnings)
    name, px, wrap = d.textures[m["roughness_texture"]]
    assert px.shape == (1, 2, 1)
    np.testing.assert_allclose(px[0, :, 0], [1.0, 1.0])  # the mask's red channel, raw
