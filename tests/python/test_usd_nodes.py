"""UsdPreviewSurface textures on metallic and normal become a node program (the one Blender's
node graphs use): the loader writes `nodes` / `inputs`, the metallic texture switches the
lobe set across the quad, a flat normal map (scale 2, bias −1, as authored by DCCs) changes
nothing, a tilted one changes the shading."""

import copy

import numpy as np
import pytest

pytest.importorskip("pxr")
PIL = pytest.importorskip("PIL")
from PIL import Image  # noqa: E402

from penumbra.usd import read_usd  # noqa: E402

STAGE = """
def Material "M"
{{
    token outputs:surface.connect = </M/Preview.outputs:surface>
    def Shader "Preview"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0.8, 0.5, 0.3)
        float inputs:roughness = 0.3
        float inputs:metallic.connect = </M/Metal.outputs:r>
        normal3f inputs:normal.connect = </M/Normal.outputs:rgb>
        token outputs:surface
    }}
    def Shader "Metal"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @metal.png@
        token inputs:sourceColorSpace = "raw"
        token inputs:wrapS = "clamp"
        token inputs:wrapT = "clamp"
        float2 inputs:st.connect = </M/uv.outputs:result>
        float outputs:r
    }}
    def Shader "Normal"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @{normal}@
        token inputs:sourceColorSpace = "raw"
        float4 inputs:scale = (2, 2, 2, 1)
        float4 inputs:bias = (-1, -1, -1, 0)
        float2 inputs:st.connect = </M/uv.outputs:result>
        float3 outputs:rgb
    }}
    def Shader "uv"
    {{
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "st"
        float2 outputs:result
    }}
}}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </M>
}}
"""


def stage(usda, tmp_path, normal_rgb):
    Image.fromarray(np.array([[[0, 0, 0], [255, 255, 255]]], np.uint8)).save(tmp_path / "metal.png")
    Image.fromarray(np.full((2, 2, 3), normal_rgb, np.uint8)).save(tmp_path / "n.png")
    return read_usd(usda(STAGE.format(normal="n.png")))


def render(d):
    import penumbra

    d = copy.copy(d)
    d.lights = [("sun", {"type": "distant", "direction": [0.3, 0.4, -0.866], "irradiance": [3.0] * 3})]
    d.environment = {"color": [0.3, 0.3, 0.3]}
    m = np.eye(4)
    m[:3, 3] = [1.0, 0.5, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 2.0, "fov_axis": "x"}
    return penumbra.render(d.build(), "pt", spp=16, size=(40, 20), seed=2).image[..., :3]


def test_metallic_and_normal_textures_become_a_program(usda, tmp_path):
    d = stage(usda, tmp_path, (128, 128, 255))
    (name, mat), = d.materials
    assert mat["type"] == "principled"
    assert set(mat["inputs"]) == {"metallic", "normal"}
    types = [n["type"] for n in mat["nodes"]]
    assert types.count("tex_image") == 2 and "normal_map" in types
    assert not any("normal" in w or "metallic" in w for w in d.warnings), d.warnings
    # the normal texture is stored raw (not clamped through scale / bias)
    assert all(px.min() >= 0.0 and px.max() <= 1.0 for _, px, _ in d.textures)

    img = render(d)
    ref = copy.deepcopy(d)
    for metallic, cols in ((0.0, slice(1, 9)), (1.0, slice(31, 39))):
        # the metallic texture's left texel is 0, its right texel 1 (clamped; bilinear in
        # between): each outer quarter renders as the same program with a constant metallic
        m = dict(mat, metallic=metallic, inputs={"normal": mat["inputs"]["normal"]})
        ref.materials = [(name, m)]
        np.testing.assert_allclose(img[:, cols], render(ref)[:, cols], rtol=1e-5, atol=1e-6)
    assert abs(img[:, 1:9].mean() - img[:, 31:39].mean()) > 0.02
    # the normal map of 128/255 (0.3° from flat) renders the dielectric quarter as no map
    m = {k: v for k, v in mat.items() if k not in ("nodes", "inputs")}
    ref.materials = [(name, m)]
    np.testing.assert_allclose(img[:, 1:9].mean(axis=(0, 1)), render(ref)[:, 1:9].mean(axis=(0, 1)), rtol=0.01)


def test_a_tilted_normal_map_changes_the_shading(usda, tmp_path):
    flat = render(stage(usda, tmp_path, (128, 128, 255)))
    tilted = render(stage(usda, tmp_path, (200, 128, 200)))
    assert np.isfinite(tilted).all() and tilted.min() > 0.0
    assert np.abs(tilted - flat).mean() > 0.01


DISPLAY_COLOR = """
def Material "M"
{{
    token outputs:surface.connect = </M/Preview.outputs:surface>
    def Shader "Preview"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/Reader.outputs:result>
        token outputs:surface
    }}
    def Shader "Reader"
    {{
        uniform token info:id = "UsdPrimvarReader_float3"
        string inputs:varname = "displayColor"
        float3 outputs:result
    }}
}}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    color3f[] primvars:displayColor = [{colors}] (interpolation = "{interp}")
    rel material:binding = </M>
}}
"""


@pytest.mark.parametrize("interp, colors, left, right", [
    ("constant", "(0.6, 0.3, 0.1)", (0.6, 0.3, 0.1), (0.6, 0.3, 0.1)),
    ("vertex", "(0.9, 0.1, 0.1), (0.1, 0.1, 0.9), (0.1, 0.1, 0.9), (0.9, 0.1, 0.1)", (0.9, 0.1, 0.1),
     (0.1, 0.1, 0.9)),
])
def test_display_color_through_a_primvar_reader(usda, interp, colors, left, right):
    """diffuseColor ← UsdPrimvarReader_float3 "displayColor": the mesh carries the primvar as
    its colour attribute and the material reads it (lit to show albedo: radiance = colour)."""
    import penumbra

    d = read_usd(usda(DISPLAY_COLOR.format(colors=colors, interp=interp)))
    (name, mat), = d.materials
    assert mat["nodes"] == [{"type": "color_attribute", "attribute_name": "displayColor"}]
    assert d.meshes[0].colors is not None
    assert not [w for w in d.warnings if "displayColor" in w or "Reader" in w], d.warnings
    d = copy.copy(d)
    d.lights = [("sun", {"type": "distant", "direction": [0, 0, -1], "irradiance": [np.pi] * 3})]
    d.environment = None
    m = np.eye(4)
    m[:3, 3] = [1.0, 0.5, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 2.0, "fov_axis": "x"}
    img = penumbra.render(d.build(), "pt", spp=4, size=(40, 20), settings={"max_depth": 2}).image[..., :3]
    np.testing.assert_allclose(img[8:12, 0:2].mean(axis=(0, 1)), left, atol=0.03)
    np.testing.assert_allclose(img[8:12, 38:40].mean(axis=(0, 1)), right, atol=0.03)
