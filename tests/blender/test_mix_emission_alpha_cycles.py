"""A textured Alpha on an emitting shader inside a Mix Shader renders like Cycles (session 10:
the emitter's transparent share passes rays straight through and its emission is weighed by
the alpha; before, the emitting shader stayed opaque). One plane under a white sky, seen from
above: Mix Shader 0.5 of a black Principled BSDF emitting 2 (Emission Strength) whose Alpha
is an Image Texture's alpha (0.2 on the left half, 1 on the right) and a Diffuse BSDF.
Penumbra (the add-on's export, pt) against Cycles: each half's mean within 2 % per channel;
the halves differ (the alpha shows)."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32
SPP = 64


def _scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0, 0, 0))
    obj = bpy.context.active_object
    img = bpy.data.images.new("alpha", 64, 8, alpha=True, float_buffer=True)
    px = np.ones((8, 64, 4), np.float32)
    px[:, :32, 3] = 0.2
    img.pixels.foreach_set(px.ravel())
    img.pack()
    mat = bpy.data.materials.new("m")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = img
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1)
    p.inputs["Roughness"].default_value = 0.5
    p.inputs["Emission Color"].default_value = (1.0, 0.6, 0.3, 1)
    p.inputs["Emission Strength"].default_value = 2.0
    tree.links.new(tex.outputs["Alpha"], p.inputs["Alpha"])
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (0.1, 0.3, 0.8, 1)
    m = tree.nodes.new("ShaderNodeMixShader")
    m.inputs[0].default_value = 0.5
    tree.links.new(p.outputs[0], m.inputs[1])
    tree.links.new(d.outputs[0], m.inputs[2])
    tree.links.new(m.outputs[0], out.inputs["Surface"])
    obj.data.materials.append(mat)
    scenes.ortho_top_view(scene, engine, N, SPP, seed=3)


def test_textured_alpha_on_an_emitter_inside_a_mix_matches_cycles(addon, tmp_path):
    out = scenes.render_both(_scene, tmp_path)
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    inner = np.abs(y) < 0.8
    means = {}
    for side, m in (("left", inner & (x < -0.1) & (x > -0.9)), ("right", inner & (x > 0.1) & (x < 0.9))):
        ours, cyc = out["PENUMBRA"][m].mean(axis=0), out["CYCLES"][m].mean(axis=0)
        print(side, ours, cyc, ours / cyc - 1)
        assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{side}: penumbra {ours} vs Cycles {cyc}"
        means[side] = cyc
    # the alpha shows: the left half emits less (0.2 of it) and lets the sky through
    assert np.abs(means["left"] - means["right"]).max() > 0.1, means
