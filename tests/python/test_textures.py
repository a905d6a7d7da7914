"""Texture decoding (penumbra.textures) and base colour textures through the USD loader."""

import copy
import struct
from pathlib import Path

import numpy as np
import pytest

from penumbra import textures
from penumbra.textures import (TextureError, linear_to_srgb, load_texture, normalize_colorspace, read_hdr,
                               srgb_to_linear, write_hdr)

PIL = pytest.importorskip("PIL")
from PIL import Image, PngImagePlugin  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
LIGHTS = DATA / "blender-5.0.1-lights.usda"  # see data/make_blender_lights_fixture.py


def png(path, array, **chunks):
    info = PngImagePlugin.PngInfo()
    for k, v in chunks.items():
        info.add(k.encode(), v)
    Image.fromarray(array).save(path, pnginfo=info)
    return path


RAMP = np.arange(0, 256, 17, dtype=np.uint8)  # 16 levels


# -- LDR, colour spaces ---------------------------------------------------------------


def test_srgb_curve_round_trip():
    x = np.linspace(0, 1, 1001, dtype=np.float32)
    np.testing.assert_allclose(linear_to_srgb(srgb_to_linear(x)), x, atol=2e-6)
    assert srgb_to_linear(np.float32(0.5)) == pytest.approx(0.21404114, rel=1e-6)
    assert srgb_to_linear(np.float32(0.04)) == pytest.approx(0.04 / 12.92)


def test_png_srgb_and_raw(tmp_path):
    rgb = np.stack([RAMP, RAMP[::-1], np.full_like(RAMP, 128)], axis=1)[None]  # [1, 16, 3]
    path = png(tmp_path / "ramp.png", rgb)
    srgb = load_texture(path, "sRGB")
    raw = load_texture(path, "raw")
    assert srgb.shape == raw.shape == (1, 16, 3) and srgb.dtype == np.float32
    np.testing.assert_allclose(raw, rgb / 255.0, atol=1e-7)
    np.testing.assert_allclose(srgb, srgb_to_linear(rgb / 255.0), atol=1e-7)
    np.testing.assert_allclose(load_texture(path), srgb)  # auto: 8-bit RGB is sRGB
    np.testing.assert_array_equal(np.round(linear_to_srgb(srgb) * 255), rgb)  # back to the bytes


def test_auto_colour_space_rules(tmp_path):
    grey = RAMP[None, :]
    np.testing.assert_allclose(load_texture(png(tmp_path / "grey.png", grey)), grey[..., None] / 255.0)  # raw
    tagged = png(tmp_path / "grey_srgb.png", grey, sRGB=b"\x00")  # the PNG sRGB chunk says sRGB
    np.testing.assert_allclose(load_texture(tagged), srgb_to_linear(grey[..., None] / 255.0), atol=1e-7)
    rgb = np.repeat(grey[..., None], 3, axis=2)
    linear = png(tmp_path / "rgb_linear.png", rgb, gAMA=struct.pack(">I", 100000))  # gAMA 1.0: linear
    np.testing.assert_allclose(load_texture(linear), rgb / 255.0, atol=1e-7)
    sixteen = (np.arange(4, dtype=np.uint16) * 20000).reshape(2, 2)
    Image.fromarray(sixteen).save(tmp_path / "b16.png")
    np.testing.assert_allclose(load_texture(tmp_path / "b16.png")[..., 0], sixteen / 65535.0, atol=1e-7)


def test_alpha_is_not_colour_converted(tmp_path):
    rgba = np.zeros((1, 4, 4), np.uint8)
    rgba[..., :3] = 128
    rgba[..., 3] = [0, 64, 128, 255]
    px = load_texture(png(tmp_path / "a.png", rgba), "sRGB")
    assert px.shape == (1, 4, 4)
    np.testing.assert_allclose(px[0, :, 3], [0, 64 / 255, 128 / 255, 1.0], atol=1e-7)
    np.testing.assert_allclose(px[0, :, 0], srgb_to_linear(128 / 255), atol=1e-7)


def test_jpeg_and_palette(tmp_path):
    img = np.full((8, 8, 3), 200, np.uint8)
    Image.fromarray(img).save(tmp_path / "x.jpg", quality=95)
    np.testing.assert_allclose(load_texture(tmp_path / "x.jpg"), srgb_to_linear(200 / 255), atol=0.01)
    Image.fromarray(img).convert("P").save(tmp_path / "p.png")
    assert load_texture(tmp_path / "p.png").shape == (8, 8, 3)


def test_colorspace_names():
    assert normalize_colorspace("srgb_texture") == ("sRGB", None)
    assert normalize_colorspace("sRGB") == ("sRGB", None)
    assert normalize_colorspace("raw") == ("raw", None)
    assert normalize_colorspace("lin_rec709") == ("raw", None)
    assert normalize_colorspace(None) == ("auto", None)
    space, note = normalize_colorspace("acescg")
    assert space == "raw" and "gamut" in note
    space, note = normalize_colorspace("weird_space")
    assert space == "raw" and "weird_space" in note


def test_cache(tmp_path):
    path = png(tmp_path / "c.png", np.full((2, 2, 3), 100, np.uint8))
    a, b = load_texture(path), load_texture(str(path))
    assert a is b and not a.flags.writeable
    assert load_texture(path, "raw") is not a
    png(path, np.full((2, 2, 3), 50, np.uint8))  # rewritten: a new modification time
    import os

    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert load_texture(path)[0, 0, 0] == pytest.approx(srgb_to_linear(50 / 255))


# -- HDR and EXR ------------------------------------------------------------------------


@pytest.mark.parametrize("rle", [True, False])
def test_hdr_round_trip(tmp_path, rle):
    rng = np.random.default_rng(1)
    img = (rng.random((5, 37, 3)) * np.array([1, 10, 1000])).astype(np.float32)
    img[0, :9] = 0.25  # runs for the RLE
    img[2, 3] = 0.0
    write_hdr(tmp_path / "x.hdr", img, rle=rle)
    back = load_texture(tmp_path / "x.hdr")
    assert back.shape == img.shape
    # RGBE keeps 8 bits of mantissa for the largest channel of each pixel.
    assert (np.abs(back - img) <= img.max(axis=2, keepdims=True) / 128).all()
    assert (back[2, 3] == 0).all()


def test_hdr_written_by_blender():
    sky = load_texture(DATA / "textures" / "sky.hdr")  # 16x8, run-length encoded by Blender 5.0.1
    assert sky.shape == (8, 16, 3)
    np.testing.assert_allclose(sky[1, 4], [50, 40, 30])  # row 1 from the top, column 4
    others = np.delete(sky.reshape(-1, 3), 1 * 16 + 4, axis=0)
    np.testing.assert_allclose(others, 0.1, rtol=0.01)


def test_hdr_header_variants():
    flat = bytes([128, 64, 32, 129])  # (1, 0.5, 0.25) * 2 at exponent 129
    body = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=2\n\n-Y 2 +X 1\n" + flat + bytes([0, 0, 0, 0])
    img = read_hdr(body)
    np.testing.assert_allclose(img[0, 0], [0.5, 0.25, 0.125])  # EXPOSURE undone
    up = read_hdr(body.replace(b"-Y 2", b"+Y 2"))  # bottom row first
    np.testing.assert_allclose(up[1, 0], [0.5, 0.25, 0.125])
    with pytest.raises(ValueError, match="resolution"):
        read_hdr(body.replace(b"-Y 2 +X 1", b"+X 1 -Y 2"))
    with pytest.raises(ValueError, match="FORMAT"):
        read_hdr(body.replace(b"32-bit_rle_rgbe", b"32-bit_rle_xyze"))
    np.testing.assert_array_equal(read_hdr(body.replace(b"#?RADIANCE", b"#?RGBE")), img)  # any "#?" signature
    with pytest.raises(ValueError, match="signature"):
        read_hdr(b"P6\n1 1\n255\n\0\0\0")


def test_hdr_old_rle_and_paths(tmp_path):
    """The engine's decoder (the image crate) also reads old-RLE scanlines: (1, 1, 1, n) repeats the last pixel n times."""
    px = bytes([128, 64, 32, 129]) + bytes([1, 1, 1, 3]) + bytes([0, 0, 0, 0]) * 4
    path = tmp_path / "old.hdr"
    path.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n" + px)
    img = read_hdr(path)
    assert img.shape == (2, 4, 3) and img.dtype == np.float32
    np.testing.assert_array_equal(img[0], [[1, 0.5, 0.25]] * 4)
    assert (img[1] == 0).all()


def test_exr(tmp_path):
    import penumbra

    img = np.zeros((3, 5, 4), np.float32)
    img[..., 0] = np.arange(15).reshape(3, 5)
    img[..., 3] = 1.0
    penumbra.write_exr(tmp_path / "x.exr", img)
    back = load_texture(tmp_path / "x.exr")
    assert back.shape == (3, 5, 3)  # alpha 1 everywhere is dropped
    np.testing.assert_array_equal(back[..., 0], img[..., 0])
    img[0, 0, 3] = 0.5
    penumbra.write_exr(tmp_path / "y.exr", img)
    assert load_texture(tmp_path / "y.exr").shape == (3, 5, 4)


# -- bad files ---------------------------------------------------------------------------


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.png"):
        load_texture(tmp_path / "nope.png")
    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(50)))
    with pytest.raises(TextureError, match="bad.png"):
        load_texture(tmp_path / "bad.png")
    (tmp_path / "bad.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 16\n\x02\x02\x00\x10\x90")
    with pytest.raises(TextureError, match="bad.hdr"):
        load_texture(tmp_path / "bad.hdr")
    (tmp_path / "bad.exr").write_bytes(b"not an exr")
    with pytest.raises(TextureError, match="bad.exr"):
        load_texture(tmp_path / "bad.exr")
    textures.clear_cache()


# -- base colour textures through the USD loader ----------------------------------------

pytest.importorskip("pxr")
from penumbra.usd import read_usd  # noqa: E402

QUAD = """
def Material "M"
{{
    token outputs:surface.connect = </M/Preview.outputs:surface>
    def Shader "Preview"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/Tex.outputs:{output}>
        token outputs:surface
    }}
    def Shader "Tex"
    {{
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @{file}@
        float2 inputs:st.connect = </M/uv.outputs:result>
{tex}
        float3 outputs:rgb
        float outputs:r
    }}
    def Shader "uv"
    {{
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "{varname}"
        float2 outputs:result
    }}
}}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(0, 0, 0), ({w}, 0, 0), ({w}, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:{uvname} = [({u0}, 0), ({u1}, 0), ({u1}, 1), ({u0}, 1)] (interpolation = "vertex")
    rel material:binding = </M>
}}
"""


def quad(usda, file="tex.png", tex="", output="rgb", varname="st", uvname="st", u0=0.0, u1=1.0, w=1.0):
    return read_usd(usda(QUAD.format(file=file, tex=tex, output=output, varname=varname, uvname=uvname,
                                     u0=u0, u1=u1, w=w)))


def warnings_of(d):
    return [x for x in d.warnings if not x.startswith("stage has no camera")]


def top_down(d, width, height, w=1.0, h=1.0):
    """Render ``d`` lit straight down by irradiance pi (a Lambert albedo a then has radiance a), seen from
    above by an orthographic camera framing [0, w] x [0, h]."""
    import penumbra

    d = copy.copy(d)
    d.lights = [("sun", {"type": "distant", "direction": [0, 0, -1], "irradiance": [np.pi] * 3})]
    d.environment = None
    m = np.eye(4)
    m[:3, 3] = [w / 2, h / 2, 1.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": w, "fov_axis": "x"}
    return penumbra.render(d.build(), "pt", spp=16, size=(width, height), settings={"max_depth": 2}).image[..., :3]


def test_textured_quad_renders_the_texture(usda, tmp_path):
    """A 4x2 sRGB texture on a unit quad: the render, lit to show albedo, is the decoded texture, its first
    row at the top (UV (0, 0) is the image's bottom-left)."""
    tex = np.array([[[10, 200, 30], [60, 60, 60], [250, 0, 0], [0, 0, 250]],
                    [[128, 128, 128], [255, 255, 255], [0, 128, 0], [20, 20, 20]]], np.uint8)
    png(tmp_path / "tex.png", tex)
    d = quad(usda, tex='        token inputs:wrapS = "clamp"\n        token inputs:wrapT = "clamp"', w=2.0)
    assert warnings_of(d) == []
    (name, mat), = d.materials
    assert mat["base_color_texture"] == 0 and mat["type"] == "diffuse"
    (tname, pixels, wrap), = d.textures
    assert wrap == "clamp" and pixels.shape == (2, 4, 3)
    img = top_down(d, 60, 30, w=2.0)  # each texel is 15 x 15 pixels
    centres = img[7::15, 7::15]  # the pixels at each texel's centre
    expected = srgb_to_linear(tex / 255.0)
    np.testing.assert_allclose(centres, expected, atol=0.03)


@pytest.mark.parametrize("wrap, pattern", [
    ("repeat", "ABABAB"),  # u from -1 to 2 over a 2-texel image A B
    ("clamp", "AAABBB"),
    ("mirror", "BAABBA"),
])
def test_wrap_modes(usda, tmp_path, wrap, pattern):
    png(tmp_path / "ab.png", np.array([[[51, 51, 51], [204, 204, 204]]], np.uint8))
    d = quad(usda, file="ab.png", tex=f'        token inputs:wrapS = "{wrap}"\n        token inputs:wrapT = "{wrap}"\n'
             '        token inputs:sourceColorSpace = "raw"', u0=-1.0, u1=2.0, w=3.0)
    assert warnings_of(d) == [] and d.textures[0][2] == wrap
    img = top_down(d, 90, 30, w=3.0)  # 15 pixels per texel
    row = img[15, 7::15, 0]  # texel centres
    expected = np.array([{"A": 0.2, "B": 0.8}[c] for c in pattern])
    np.testing.assert_allclose(row, expected, atol=0.02)


def test_wrap_s_and_t_differ(usda, tmp_path):
    png(tmp_path / "tex.png", np.full((2, 2, 3), 128, np.uint8))
    d = quad(usda, tex='        token inputs:wrapS = "mirror"\n        token inputs:wrapT = "clamp"')
    assert d.textures[0][2] == "mirror"
    (w,) = warnings_of(d)
    assert w.startswith("/M:") and "mirror / clamp differ" in w


def test_channel_scale_bias_and_raw(usda, tmp_path):
    tex = np.zeros((1, 2, 3), np.uint8)
    tex[0, :, 0] = [51, 102]
    png(tmp_path / "tex.png", tex)
    d = quad(usda, output="r", tex='        token inputs:sourceColorSpace = "raw"\n'
             '        float4 inputs:scale = (2, 2, 2, 1)\n        float4 inputs:bias = (0.1, 0.1, 0.1, 0)')
    (_, px, _), = d.textures
    assert px.shape == (1, 2, 1)
    np.testing.assert_allclose(px[0, :, 0], [2 * 0.2 + 0.1, 2 * 0.4 + 0.1], atol=1e-6)


def test_missing_texture_falls_back_to_the_constant_colour(usda):
    d = quad(usda, file="missing.png", tex="        float4 inputs:fallback = (0.25, 0.5, 0.75, 1)")
    (_, mat), = d.materials
    assert mat == {"type": "diffuse", "base_color": [0.25, 0.5, 0.75]}  # the texture node's fallback
    assert d.textures == []
    (w,) = warnings_of(d)
    assert w.startswith("/M: texture file missing.png") and "not found" in w and "keeps its constant diffuseColor" in w
    d = quad(usda, file="missing.png")
    assert d.materials[0][1] == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}  # no fallback: 0.8 grey


def test_corrupt_texture_warns_naming_the_file(usda, tmp_path):
    (tmp_path / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    d = quad(usda, file="broken.png")
    assert d.materials[0][1] == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}
    (w,) = warnings_of(d)
    assert w.startswith("/M: cannot decode texture") and "broken.png" in w


def test_uv_set_names(usda, tmp_path):
    png(tmp_path / "tex.png", np.full((2, 2, 3), 128, np.uint8))
    d = quad(usda, varname="uv", uvname="uv", u1=0.5)  # the mesh has the primvar the reader names
    assert warnings_of(d) == []
    assert d.meshes[0].uvs[:, 0].max() == pytest.approx(0.5)
    d = quad(usda, varname="uv", uvname="st")  # it does not: its st is used
    (w,) = warnings_of(d)
    assert "'uv'" in w and "using its st" in w and w.startswith("/quad:")
    d = quad(usda, varname="st", uvname="other")  # no texture coordinates at all
    (w,) = warnings_of(d)
    assert w.startswith("/quad:") and "UV (0, 0)" in w


def test_other_textured_inputs_still_warn(usda, tmp_path):
    png(tmp_path / "tex.png", np.full((2, 2, 3), 128, np.uint8))
    body = QUAD.format(file="tex.png", tex="", output="rgb", varname="st", uvname="st", u0=0, u1=1, w=1)
    body = body.replace("color3f inputs:diffuseColor.connect = </M/Tex.outputs:rgb>",
                        "float inputs:roughness.connect = </M/Tex.outputs:r>")
    d = read_usd(usda(body))
    assert "base_color_texture" not in d.materials[0][1] and d.textures == []
    (w,) = warnings_of(d)
    assert "textures" in w and "roughness" in w


def test_materialx_image_node(usda, tmp_path):
    png(tmp_path / "tex.png", np.array([[[255, 0, 0], [0, 255, 0]]], np.uint8))
    d = read_usd(usda("""
def Material "M"
{
    token outputs:mtlx:surface.connect = </M/OpenPBR.outputs:out>
    def Shader "OpenPBR"
    {
        uniform token info:id = "ND_open_pbr_surface_surfaceshader"
        float inputs:base_weight = 0.5
        color3f inputs:base_color.connect = </M/Graph.outputs:c>
        token outputs:out
    }
    def NodeGraph "Graph"
    {
        color3f outputs:c.connect = </M/Graph/convert.outputs:out>
        def Shader "coords"
        {
            uniform token info:id = "ND_geompropvalue_vector2"
            string inputs:geomprop = "uvmap"
            float2 outputs:out
        }
        def Shader "image"
        {
            uniform token info:id = "ND_image_color4"
            asset inputs:file = @tex.png@ (colorSpace = "lin_rec709")
            string inputs:uaddressmode = "mirror"
            string inputs:vaddressmode = "mirror"
            float2 inputs:texcoord.connect = </M/Graph/coords.outputs:out>
            color4f outputs:out
        }
        def Shader "convert"
        {
            uniform token info:id = "ND_convert_color4_color3"
            color4f inputs:in.connect = </M/Graph/image.outputs:out>
            color3f outputs:out
        }
    }
}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:uvmap = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </M>
}"""))
    assert warnings_of(d) == []
    (_, mat), = d.materials
    assert mat["base_color_texture"] == 0
    (_, px, wrap), = d.textures
    assert wrap == "mirror"
    np.testing.assert_allclose(px[0], [[0.5, 0, 0], [0, 0.5, 0]])  # linear (lin_rec709) x base_weight 0.5
    assert d.meshes[0].uvs is not None  # read from primvars:uvmap


@pytest.fixture(scope="module")
def blender_floor():
    return read_usd(LIGHTS)


CHECKER = np.array([[[(x + 1) / 8, (y + 1) / 4, 0.5] for x in range(8)] for y in range(4)])  # sRGB values


def test_blender_texture_materialx_and_preview(blender_floor, tmp_path):
    """Blender 5.0.1's Image Texture on Base Color: read from the OpenPBR network (ND_image_color4, srgb_texture)
    and, with MaterialX stripped, from UsdPreviewSurface's UsdUVTexture: the same texture."""
    (_, mat), = blender_floor.materials
    (_, px, wrap), = blender_floor.textures[:1]
    assert mat["base_color_texture"] == 0 and wrap == "repeat"
    np.testing.assert_allclose(px, srgb_to_linear(np.round(CHECKER * 255) / 255), atol=1e-6)
    text = "\n".join(ln for ln in LIGHTS.read_text().splitlines() if "outputs:mtlx:surface" not in ln)
    (tmp_path / "textures").mkdir()
    for f in (DATA / "textures").iterdir():
        (tmp_path / "textures" / f.name).write_bytes(f.read_bytes())
    (tmp_path / "preview.usda").write_text(text)
    d = read_usd(tmp_path / "preview.usda")
    (_, mat2), = d.materials
    assert mat2["base_color_texture"] == 0 and not any("texture" in w for w in d.warnings)
    np.testing.assert_array_equal(d.textures[0][1], px)


def test_blender_floor_renders_its_texture(blender_floor):
    d = copy.copy(blender_floor)
    d.materials = [(n, {"type": "diffuse", "base_color": [0.8] * 3, "base_color_texture": m["base_color_texture"]})
                   for n, m in blender_floor.materials]  # Lambert, to read albedo off the image
    # The floor spans [-2, 2]^2: shift it into the framing [0, 4]^2 used by top_down.
    d.instances = [copy.copy(i) for i in blender_floor.instances]
    for inst in d.instances:
        inst.transform = inst.transform.copy()
        inst.transform[:2, 3] += 2.0
    img = top_down(d, 120, 120, w=4.0, h=4.0)  # each texel 15 x 30 pixels
    centres = img[15::30, 7::15]
    np.testing.assert_allclose(centres, srgb_to_linear(np.round(CHECKER * 255) / 255), atol=0.03)


def test_scene_data_adds_textures_first():
    pytest.importorskip("penumbra._core")
    from penumbra.scene_data import SceneData

    d = SceneData()
    d.textures = [("a", np.zeros((2, 2, 3), np.float32), "repeat"), ("b", np.ones((1, 1), np.float32), "clamp")]
    d.materials = [("m", {"type": "diffuse", "base_color_texture": 1})]
    d.environment = {"texture": 0}
    info = d.build().info()
    assert info["textures"] == 2 and info["environment"] is True


def test_fallback_from_the_inputs_own_value(usda):
    body = QUAD.format(file="missing.png", tex="", output="rgb", varname="st", uvname="st", u0=0, u1=1, w=1)
    body = body.replace("color3f inputs:diffuseColor.connect = </M/Tex.outputs:rgb>",
                        "color3f inputs:diffuseColor = (0.1, 0.2, 0.3)\n"
                        "        color3f inputs:diffuseColor.connect = </M/Tex.outputs:rgb>")
    d = read_usd(usda(body))
    assert d.materials[0][1] == {"type": "diffuse", "base_color": [0.1, 0.2, 0.3]}
    assert len(warnings_of(d)) == 1


def test_st_transform_becomes_a_mapping(usda, tmp_path):
    """A UsdTransform2d on st (once only warned) maps onto a Mapping node before the image
    (tests/python/test_usd_transform2d.py renders it)."""
    png(tmp_path / "tex.png", np.full((2, 2, 3), 128, np.uint8))
    body = QUAD.format(file="tex.png", tex="", output="rgb", varname="st", uvname="st", u0=0, u1=1, w=1)
    body = body.replace("float2 inputs:st.connect = </M/uv.outputs:result>",
                        "float2 inputs:st.connect = </M/xf.outputs:result>")
    body = body.replace('    def Shader "uv"', '''    def Shader "xf"
    {
        uniform token info:id = "UsdTransform2d"
        float2 inputs:in.connect = </M/uv.outputs:result>
        float2 inputs:scale = (2, 2)
        float2 outputs:result
    }
    def Shader "uv"''')
    d = read_usd(usda(body))
    m = d.materials[0][1]
    assert "base_color_texture" not in m and not warnings_of(d)
    assert [n["type"] for n in m["nodes"]] == ["tex_coord", "mapping", "tex_image"]
    assert m["nodes"][1]["inputs"]["scale"] == [2.0, 2.0, 1.0] and m["nodes"][2]["texture"] == 0
