"""Emission from a node program through the USD route: a UsdPreviewSurface whose
emissiveColor is a UsdUVTexture becomes the program's ``emission`` input; the camera sees the
texels as radiance (a 2 × 1 texture, clamped: the outer quarters are its two texels)."""

import copy

import numpy as np
import pytest

pytest.importorskip("pxr")
pytest.importorskip("PIL")
from PIL import Image  # noqa: E402

from penumbra.usd import read_usd  # noqa: E402

STAGE = """
def Material "M"
{
    token outputs:surface.connect = </M/Preview.outputs:surface>
    def Shader "Preview"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0, 0, 0)
        color3f inputs:emissiveColor.connect = </M/Glow.outputs:rgb>
        token outputs:surface
    }
    def Shader "Glow"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @glow.png@
        token inputs:sourceColorSpace = "raw"
        token inputs:wrapS = "clamp"
        token inputs:wrapT = "clamp"
        float4 inputs:scale = (3, 3, 3, 1)
        float2 inputs:st.connect = </M/uv.outputs:result>
        float3 outputs:rgb
    }
    def Shader "uv"
    {
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "st"
        float2 outputs:result
    }
}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </M>
}
"""

TEXELS = np.array([[[0, 0, 0], [255, 128, 64]]], np.uint8)


def test_textured_emissive_color_is_emitted_per_point(usda, tmp_path):
    import penumbra

    Image.fromarray(TEXELS).save(tmp_path / "glow.png")
    d = read_usd(usda(STAGE))
    (_, mat), = d.materials
    assert "emission" in mat["inputs"], mat
    assert [n["type"] for n in mat["nodes"]] == ["tex_image"]
    assert not any("emissiveColor" in w for w in d.warnings), d.warnings
    d = copy.copy(d)
    m = np.eye(4)
    m[:3, 3] = [1.0, 0.5, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 2.0, "fov_axis": "x"}
    img = penumbra.render(d.build(), "pt", spp=4, size=(40, 20), seed=1).image[..., :3]
    assert np.isfinite(img).all()
    right = 3.0 * TEXELS[0, 1] / 255.0
    np.testing.assert_allclose(img[:, 1:9], 0.0, atol=1e-6)
    np.testing.assert_allclose(img[:, 31:39].reshape(-1, 3), np.broadcast_to(right, (160, 3)), rtol=1e-4)


class _Sock:
    def __init__(self, name, value, link=None):
        self.name = self.identifier = name
        self.default_value = value
        self.links = [link] if link else []
        self.is_linked = link is not None
        self.enabled = True


class _Link:
    def __init__(self, node, sock):
        self.from_node, self.from_socket = node, sock


class _Checker:
    bl_idname = "ShaderNodeTexChecker"
    name = "Checker"

    def __init__(self):
        self.inputs = [_Sock("Scale", 3.0)]
        self.outputs = [_Sock("Color", (0, 0, 0, 1)), _Sock("Fac", 0.0)]


def test_emission_input_is_color_times_strength_unless_zero():
    from penumbra.node_program import ProgramBuilder, emission_input

    ck = _Checker()
    linked = _Sock("Color", (1, 1, 1, 1), _Link(ck, ck.outputs[0]))
    b = ProgramBuilder("m", print)
    v = emission_input(b, linked, _Sock("Strength", 2.5))
    assert v == [1, "vector"] and b.nodes[0]["type"] == "tex_checker"
    assert b.nodes[1]["operation"] == "multiply" and b.nodes[1]["inputs"] == {"vector": [0, "color"],
                                                                               "vector_001": 2.5}
    # nothing linked, or an unlinked zero: no program emission (no light is made)
    assert emission_input(ProgramBuilder("m", print), _Sock("Color", (1, 1, 1, 1)), _Sock("Strength", 1.0)) is None
    assert emission_input(ProgramBuilder("m", print), linked, _Sock("Strength", 0.0)) is None
    fac = _Sock("Strength", 1.0, _Link(ck, ck.outputs[1]))
    assert emission_input(ProgramBuilder("m", print), _Sock("Color", (0, 0, 0, 1)), fac) is None
    b = ProgramBuilder("m", print)
    assert emission_input(b, _Sock("Color", (0.5, 1, 1, 1)), fac) == [1, "vector"]
    assert b.nodes[1]["inputs"] == {"vector": [0.5, 1.0, 1.0], "vector_001": [0, "fac"]}


ND_STAGE = """
def Material "Lamp"
{
    token outputs:mtlx:surface.connect = </Lamp/node.outputs:surface>
    def Shader "node"
    {
        uniform token info:id = "ND_surface"
        token inputs:edf.connect = </Lamp/Graph.outputs:edf>
        token outputs:surface
    }
    def NodeGraph "Graph"
    {
        token outputs:edf.connect = </Lamp/Graph/edf.outputs:out>
        def Shader "coords"
        {
            uniform token info:id = "ND_geompropvalue_vector2"
            string inputs:geomprop = "st"
            float2 outputs:out
        }
        def Shader "image"
        {
            uniform token info:id = "ND_image_color3"
            asset inputs:file = @glow.png@ (colorSpace = "lin_rec709")
            string inputs:uaddressmode = "clamp"
            string inputs:vaddressmode = "clamp"
            float2 inputs:texcoord.connect = </Lamp/Graph/coords.outputs:out>
            color3f outputs:out
        }
        def Shader "edf"
        {
            uniform token info:id = "ND_uniform_edf"
            color3f inputs:color.connect = </Lamp/Graph/image.outputs:out>
            token outputs:out
        }
    }
}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </Lamp>
}
"""


def test_materialx_emission_shader_with_an_image_is_emitted_per_point(usda, tmp_path):
    """Blender's Emission shader as USD writes it (ND_surface ← ND_uniform_edf) with an image
    on its colour: the program's emission input."""
    import penumbra

    Image.fromarray(TEXELS).save(tmp_path / "glow.png")
    d = read_usd(usda(ND_STAGE))
    (_, mat), = d.materials
    assert "emission" in mat.get("inputs", {}), (mat, d.warnings)
    assert not any("emission" in w for w in d.warnings), d.warnings
    d = copy.copy(d)
    m = np.eye(4)
    m[:3, 3] = [1.0, 0.5, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 2.0, "fov_axis": "x"}
    img = penumbra.render(d.build(), "pt", spp=4, size=(40, 20), seed=1).image[..., :3]
    np.testing.assert_allclose(img[:, 1:9], 0.0, atol=1e-6)
    right = TEXELS[0, 1] / 255.0
    np.testing.assert_allclose(img[:, 31:39].reshape(-1, 3), np.broadcast_to(right, (160, 3)), rtol=1e-4)
