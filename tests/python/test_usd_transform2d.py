"""UsdTransform2d on a UsdUVTexture's st: st' = translation + R(rotation) · (scale · st), the
UsdPreviewSurface spec's order. The loader maps it onto the engine's Mapping node; a quad with
the transform renders like the same quad whose st primvar holds the transformed coordinates
(the map is affine, so per-vertex and per-hit transforms agree)."""

import math

import numpy as np
import pytest

pytest.importorskip("pxr")
PIL = pytest.importorskip("PIL")
from PIL import Image  # noqa: E402

from penumbra.usd import read_usd  # noqa: E402

SCALE, ROT, TRANS = (2.0, 0.5), 30.0, (0.1, 0.2)

STAGE = """
def Material "M"
{{
    token outputs:surface.connect = </M/Preview.outputs:surface>
    def Shader "Preview"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/Tex.outputs:rgb>
        float inputs:roughness.connect = </M/Rough.outputs:r>
        token outputs:surface
    }}
    def Shader "Tex"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @tex.png@
        float2 inputs:st.connect = </M/{st}.outputs:result>
        float3 outputs:rgb
    }}
    def Shader "Rough"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @tex.png@
        token inputs:sourceColorSpace = "raw"
        float2 inputs:st.connect = </M/uv.outputs:result>
        float outputs:r
    }}
    def Shader "xf"
    {{
        uniform token info:id = "UsdTransform2d"
        float2 inputs:in.connect = </M/uv.outputs:result>
        float2 inputs:scale = ({sx}, {sy})
        float inputs:rotation = {rot}
        float2 inputs:translation = ({tx}, {ty})
        float2 outputs:result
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
    texCoord2f[] primvars:st = [{uvs}] (interpolation = "vertex")
    rel material:binding = </M>
}}
"""

UV = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], float)


def _stage(usda, tmp_path, st, uv):
    rng = np.random.default_rng(3)
    Image.fromarray(rng.integers(0, 256, (6, 6, 3), dtype=np.uint8)).save(tmp_path / "tex.png")
    body = STAGE.format(st=st, sx=SCALE[0], sy=SCALE[1], rot=ROT, tx=TRANS[0], ty=TRANS[1],
                        uvs=", ".join(f"({u!r}, {v!r})" for u, v in uv))
    return read_usd(usda(body, name=f"{st}.usda"))


def _render(d):
    import penumbra

    d.lights = [("sun", {"type": "distant", "direction": [0.3, 0.4, -0.866], "irradiance": [3.0] * 3})]
    d.environment = {"color": [0.3, 0.3, 0.3]}
    m = np.eye(4)
    m[:3, 3] = [1.0, 0.5, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 2.0, "fov_axis": "x"}
    return penumbra.render(d.build(), "pt", spp=8, size=(40, 20), seed=2).image[..., :3]


def _transformed(uv):
    a = math.radians(ROT)
    s = uv * np.array(SCALE)
    r = np.stack([math.cos(a) * s[:, 0] - math.sin(a) * s[:, 1], math.sin(a) * s[:, 0] + math.cos(a) * s[:, 1]], 1)
    return r + np.array(TRANS)


def test_transform2d_becomes_a_mapping_node(usda, tmp_path):
    d = _stage(usda, tmp_path, "xf", UV)
    (_, mat), = d.materials
    assert not any("Transform2d" in w for w in d.warnings), d.warnings
    maps = [n for n in mat["nodes"] if n["type"] == "mapping"]
    assert len(maps) == 1, mat["nodes"]
    i = maps[0]["inputs"]
    assert i["scale"] == [2.0, 0.5, 1.0] and i["location"] == pytest.approx([0.1, 0.2, 0.0])
    assert i["rotation"][2] == pytest.approx(math.radians(30.0))
    # the image node reads the mapped st
    images = [n for n in mat["nodes"] if n["type"] == "tex_image"]
    assert len(images) == 1 and images[0]["inputs"]["vector"][0] == mat["nodes"].index(maps[0])
    assert mat["inputs"] == {"base_color": [mat["nodes"].index(images[0]), "color"]}


def test_transform2d_renders_like_transformed_coordinates(usda, tmp_path):
    img = _render(_stage(usda, tmp_path, "xf", UV))
    # the roughness texture must keep the untransformed st: feed the reference that through
    # a second primvar-free route — the same texture on st, base colour on transformed st
    ref_d = _stage(usda, tmp_path, "uv", _transformed(UV))
    (_, ref_mat), = ref_d.materials
    d2 = _stage(usda, tmp_path, "xf", UV)
    (_, mat), = d2.materials
    # the reference: roughness read at the original st (program of the transformed stage,
    # with its roughness image's coordinates moved back): simplest is to compare base colour
    # with a constant roughness on both sides
    for m in (mat, ref_mat):
        m.get("inputs", {}).pop("roughness", None)
        m.pop("roughness_texture", None)
    ref = _render(ref_d)
    out = _render(d2)
    assert np.isfinite(img).all() and img.std() > 0.01
    print("max |difference|", np.abs(out - ref).max(), "of", ref.max())
    np.testing.assert_allclose(out, ref, rtol=2e-4, atol=2e-5)
    # and the transform matters
    plain = _stage(usda, tmp_path, "uv", UV)
    (_, pm), = plain.materials
    pm.pop("roughness_texture", None)
    assert np.abs(_render(plain) - ref).mean() > 0.02
