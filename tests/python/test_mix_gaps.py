"""Mix gaps closed in session 9 (issue #18): an alpha texture or a programmed alpha on a
shader inside a mix becomes a per-hit mix with transparent, and a connected MaterialX
``ND_mix_surfaceshader`` factor becomes a node program (both through penumbra.closures)."""

import numpy as np

import penumbra
from penumbra import closures
from penumbra.usd import read_usd
from test_closures import _one, _stage, _std

A = {"type": "diffuse", "base_color": [0.8, 0.2, 0.1]}
B = {"type": "diffuse", "base_color": [0.1, 0.3, 0.8]}


def test_an_alpha_texture_inside_a_mix_is_a_driven_mix_with_transparent():
    d = closures.mix(dict(A, alpha_texture=3, alpha=0.5), B, 0.4)
    left = d["shaders"][0]
    assert left["type"] == "mix" and left["shaders"] == [closures.TRANSPARENT, A]
    assert left["nodes"][0] == {"type": "tex_image", "texture": 3}
    assert left["inputs"] == {"fac": [1, "value"]}  # texture alpha × 0.5
    # a programmed alpha: the program's nodes drive the factor, the leaf keeps its other inputs
    nodes = [{"type": "tex_coord"}, {"type": "tex_checker", "inputs": {"vector": [0, "uv"]}}]
    prog = dict(A, nodes=nodes, inputs={"alpha": [1, "fac"], "base_color": [1, "color"]})
    left = closures.mix(prog, B, 0.4)["shaders"][0]
    assert left["inputs"] == {"fac": [1, "fac"]} and left["nodes"] == nodes
    assert left["shaders"][1]["inputs"] == {"base_color": [1, "color"]}
    notes = []
    closures.mix(prog, B, 0.4, note=notes.append)
    assert not notes


def _coverage_scene(material, tex):
    s = penumbra.Scene()
    t = s.add_texture("a", np.array([[tex]], np.float32))
    s.add_material("m", material(t))
    p = np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], np.float32)
    mid = s.add_mesh("q", p, np.array([[0, 1, 2], [0, 2, 3]], np.uint32))
    s.add_instance(mid, np.eye(4), name="q")
    s.set_environment({"color": [1.0, 1.0, 1.0]})
    m = np.eye(4)
    m[2, 3] = 2.0
    s.set_camera({"type": "pinhole", "transform": m.tolist(), "fov": 40.0})
    return s


def test_the_mix_renders_as_the_leaf_with_its_alpha_texture():
    # mix(A with alpha texture 0.3, A with it too) = A with alpha 0.3: 0.3·(A under the sky) + 0.7·sky
    plain = _coverage_scene(lambda t: dict(A, alpha_texture=t), 0.3)
    mixed = _coverage_scene(lambda t: closures.mix(dict(A, alpha_texture=t), dict(A, alpha_texture=t), 0.5), 0.3)
    opaque = _coverage_scene(lambda t: dict(A), 0.3)
    img = {k: np.asarray(penumbra.render(s, "pt", spp=64, size=(16, 16), seed=2).image)[..., :3].mean(axis=(0, 1))
           for k, s in (("plain", plain), ("mixed", mixed), ("opaque", opaque))}
    assert np.allclose(img["mixed"], img["plain"], rtol=0.03), img
    # and it is not the opaque leaf (the alpha was applied)
    assert np.abs(img["mixed"] - img["opaque"]).max() > 0.2, img


def test_a_connected_materialx_mix_factor_is_a_program(usda):
    red, blue = _std("Red", "(0.8, 0.1, 0.1)", 0.4), _std("Blue", "(0.1, 0.2, 0.8)", 0.6)
    mix = """
    def Shader "Mix"
    {
        uniform token info:id = "ND_mix_surfaceshader"
        token inputs:fg.connect = </M/Red.outputs:out>
        token inputs:bg.connect = </M/Blue.outputs:out>
        float inputs:mix = 0.25
        float inputs:mix.connect = </M/Scale.outputs:out>
        token outputs:out
    }
    def Shader "Scale"
    {
        uniform token info:id = "ND_multiply_float"
        float inputs:in1 = 0.5
        float inputs:in2.connect = </M/Pos.outputs:out>
        float outputs:out
    }
    def Shader "Pos"
    {
        uniform token info:id = "ND_position_vector3"
        float3 outputs:out
    }"""
    path = _stage(usda, "Mix", mix + red + blue)
    d, mat = _one(path)
    assert mat["type"] == "mix" and "nodes" in mat and "fac" in mat["inputs"], mat
    assert not [w for w in d.warnings if "mix factor" in w], d.warnings
    res = penumbra.render(d.build(), "pt", spp=2, size=(8, 8), seed=1)
    assert np.isfinite(np.asarray(res.image)).all()


def _tilted(color, deg):
    s, c = np.sin(np.radians(deg)), np.cos(np.radians(deg))
    return dict(color, nodes=[{"type": "normal_map", "inputs": {"color": [0.5 + 0.5 * s, 0.5, 0.5 + 0.5 * c]}}],
                inputs={"normal": [0, "normal"]})


def _sky_plane(material):
    s = penumbra.Scene()
    s.add_material("m", material)
    p = np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    mid = s.add_mesh("q", p, np.array([[0, 1, 2], [0, 2, 3]], np.uint32), uvs=uv)
    s.add_instance(mid, np.eye(4), name="q")
    s.set_environment({"color": [1.0, 1.0, 1.0]})
    m = np.eye(4)
    m[2, 3] = 2.0
    s.set_camera({"type": "pinhole", "transform": m.tolist(), "fov": 40.0})
    return s


def test_a_normal_map_on_one_shader_of_a_mix_is_that_shaders_own():
    # the converter keeps the leaf's normal input on the leaf
    d = closures.mix(_tilted(A, 60), B, 0.5)
    assert d["shaders"][0]["inputs"] == {"normal": [0, "normal"]} and "inputs" not in d["shaders"][1]

    def mean(mat, seed=3):
        return np.asarray(penumbra.render(_sky_plane(mat), "pt", spp=32, size=(16, 16), seed=seed,
                                          threads=1).image)[..., :3].mean(axis=(0, 1))
    alone, twice = mean(_tilted(A, 60)), mean(closures.mix(_tilted(A, 60), _tilted(A, 60), 0.5))
    flat = mean(closures.mix(A, B, 0.5))
    half = mean(closures.mix(_tilted(A, 60), B, 0.5))
    # mix(X, X) is X (same paths), and the tilt shows (a tilted leaf loses the sky below the horizon)
    assert np.allclose(alone, twice, rtol=1e-3), (alone, twice)
    assert np.all(alone < 0.9 * mean(A)), (alone, mean(A))
    # only the tilted side changes: mix(X_tilted, B) − mix(X, B) = (X_tilted − X) / 2
    assert np.allclose(half - flat, 0.5 * (alone - mean(A)), atol=0.01), (half, flat, alone)


def test_a_textured_alpha_on_an_emitting_shader_inside_a_mix_lets_the_sky_through():
    # the converter makes the same per-hit mix with transparent as for a plain shader …
    glow = {"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "emission": [2.0, 2.0, 2.0],
            "emission_two_sided": True}
    notes = []
    d = closures.mix(dict(glow, alpha_texture=0, alpha=1.0), dict(glow), 0.0, note=notes.append)
    left = d["shaders"][0]
    assert left["type"] == "mix" and left["shaders"][0] == closures.TRANSPARENT and not notes

    # … and the engine passes rays straight through the emitter's transparent share:
    # α·Le + (1 − α)·sky = 0.3·2 + 0.7·1 = 1.3 (before: opaque, 0.6)
    s = penumbra.Scene()
    t = s.add_texture("a", np.array([[0.3]], np.float32))
    s.add_material("m", closures.mix(dict(glow, alpha_texture=t), B, 0.0))
    p = np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], np.float32)
    mid = s.add_mesh("q", p, np.array([[0, 1, 2], [0, 2, 3]], np.uint32))
    s.add_instance(mid, np.eye(4), name="q")
    s.set_environment({"color": [1.0, 1.0, 1.0]})
    m = np.eye(4)
    m[2, 3] = 2.0
    s.set_camera({"type": "pinhole", "transform": m.tolist(), "fov": 40.0})
    img = np.asarray(penumbra.render(s, "pt", spp=16, size=(16, 16), seed=2, threads=1).image)[..., :3]
    assert np.allclose(img.mean(axis=(0, 1)), 1.3, rtol=0.01), img.mean(axis=(0, 1))


def test_a_materialx_normal_map_on_one_side_of_a_mix_stays_on_that_side(usda):
    red = _std("Red", "(0.8, 0.1, 0.1)", 0.4).replace(
        "        token outputs:out", "        float3 inputs:normal.connect = </M/NM.outputs:out>\n        token outputs:out")
    nm = """
    def Shader "NM"
    {
        uniform token info:id = "ND_normalmap_float"
        float3 inputs:in = (0.7, 0.5, 0.9)
        float3 outputs:out
    }"""
    mix = """
    def Shader "Mix"
    {
        uniform token info:id = "ND_mix_surfaceshader"
        token inputs:fg.connect = </M/Red.outputs:out>
        token inputs:bg.connect = </M/Blue.outputs:out>
        float inputs:mix = 0.25
        token outputs:out
    }"""
    d, mat = _one(_stage(usda, "Mix", mix + red + _std("Blue", "(0.1, 0.2, 0.8)", 0.6) + nm))
    bg, fg = mat["shaders"]
    assert "inputs" not in bg
    assert fg["inputs"] == {"normal": [0, "normal"]} and fg["nodes"][0]["type"] == "normal_map"
    assert not [w for w in d.warnings if "normal" in w.lower()], d.warnings
