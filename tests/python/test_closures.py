"""Shader mixes through the shared converter (penumbra.closures): the dicts it makes, and the
MaterialX route (ND_mix_surfaceshader / ND_add_surfaceshader in USD) giving the same dict as
the Blender route would for the same surfaces; the engine accepts and renders them."""

import numpy as np

import penumbra
from penumbra import closures
from penumbra.materials_usd import _read_surface  # noqa: F401  (the one surface reader)
from penumbra.usd import read_usd

A = {"type": "diffuse", "base_color": [0.8, 0.2, 0.1]}
B = {"type": "conductor", "base_color": [0.9, 0.9, 0.9], "roughness": 0.3}


def test_mix_add_transparent_dicts():
    assert closures.mix(A, B, 0.3) == {"type": "mix", "shaders": [A, B], "fac": 0.3}
    assert closures.mix(A, B, 1.7)["fac"] == 1.0
    assert closures.add(A, B) == {"type": "add", "shaders": [A, B]}
    # a driven factor carries the program
    d = closures.mix(A, B, 0.5, [{"type": "tex_checker"}], [0, "fac"])
    assert d["nodes"] == [{"type": "tex_checker"}] and d["inputs"] == {"fac": [0, "fac"]}
    # ... over an emitting side too (the emission is weighed per point), with no note
    notes = []
    e = {"type": "diffuse", "base_color": [0, 0, 0], "emission": [1, 1, 1]}
    d = closures.mix(e, B, 0.5, [{"type": "tex_checker"}], [0, "fac"], note=notes.append)
    assert d["inputs"] == {"fac": [0, "fac"]} and not notes
    assert closures.emits(d)
    # a constant alpha on a side becomes a mix with transparent
    d = closures.mix(dict(A, alpha=0.25), B, 0.5)
    assert d["shaders"][0] == {"type": "mix", "shaders": [closures.TRANSPARENT, A], "fac": 0.25}


def _stage(usda, top: str, shaders: str):
    return usda(f"""
def Material "M"
{{
    token outputs:mtlx:surface.connect = </M/{top}.outputs:out>
{shaders}
}}
def Mesh "tri" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    rel material:binding = </M>
}}""")


def _std(name, color, rough):
    return f"""
    def Shader "{name}"
    {{
        uniform token info:id = "ND_standard_surface_surfaceshader"
        color3f inputs:base_color = {color}
        float inputs:specular_roughness = {rough}
        token outputs:out
    }}"""


def _one(path):
    d = read_usd(path)
    (name, mat), = d.materials
    return d, mat


def test_materialx_mix_is_the_converter_mix(usda):
    red, blue = _std("Red", "(0.8, 0.1, 0.1)", 0.4), _std("Blue", "(0.1, 0.2, 0.8)", 0.6)
    alone_r = _one(_stage(usda, "Red", red))[1]
    alone_b = _one(_stage(usda, "Blue", blue))[1]
    mix = """
    def Shader "Mix"
    {
        uniform token info:id = "ND_mix_surfaceshader"
        token inputs:fg.connect = </M/Red.outputs:out>
        token inputs:bg.connect = </M/Blue.outputs:out>
        float inputs:mix = 0.25
        token outputs:out
    }"""
    d, mat = _one(_stage(usda, "Mix", mix + red + blue))
    # mix·fg + (1 − mix)·bg
    assert mat == closures.mix(alone_b, alone_r, 0.25)
    add = """
    def Shader "Add"
    {
        uniform token info:id = "ND_add_surfaceshader"
        token inputs:in1.connect = </M/Red.outputs:out>
        token inputs:in2.connect = </M/Mix.outputs:out>
        token outputs:out
    }"""
    d, mat = _one(_stage(usda, "Add", add + mix + red + blue))
    assert mat == closures.add(alone_r, closures.mix(alone_b, alone_r, 0.25))
    scene = d.build()  # the engine takes it
    res = penumbra.render(scene, "pt", spp=2, size=(8, 8), seed=1)
    assert np.isfinite(np.asarray(res.image)).all()


def test_engine_takes_a_driven_mix_and_names_bad_ones():
    s = penumbra.Scene()
    m = closures.mix(A, closures.TRANSPARENT, 0.5,
                     [{"type": "tex_coord"}, {"type": "tex_checker", "inputs": {"vector": [0, "uv"]}}], [1, "fac"])
    s.add_material("m", m)
    import pytest

    with pytest.raises(Exception, match="glass/shader 1"):
        s.add_material("glass", {"type": "mix", "shaders": [A, {"type": "wood"}]})
