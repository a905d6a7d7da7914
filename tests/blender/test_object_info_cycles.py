"""Object Info through the add-on's export: two Diffuse planes sharing one material whose
colour is Object Info Color × (0.5 + Random) + Object Index / 10 (and the material's pass
index), under a white sky, seen from above: penumbra (pt) against Cycles, each plane's mean
within 2 % per channel — per-object data reaches the hit in the engine."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32
SPP = 32


def _scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mat = bpy.data.materials.new("shared")
    mat.pass_index = 3
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    oi = tree.nodes.new("ShaderNodeObjectInfo")
    rnd = tree.nodes.new("ShaderNodeMath")
    rnd.operation = "ADD"
    rnd.inputs[1].default_value = 0.5
    tree.links.new(oi.outputs["Random"], rnd.inputs[0])
    mul = tree.nodes.new("ShaderNodeMix")
    mul.data_type = "RGBA"
    mul.blend_type = "MULTIPLY"
    mul.inputs["Factor"].default_value = 1.0
    tree.links.new(oi.outputs["Color"], mul.inputs[6])
    tree.links.new(rnd.outputs[0], mul.inputs[7])
    idx = tree.nodes.new("ShaderNodeMath")
    idx.operation = "MULTIPLY_ADD"
    idx.inputs[1].default_value = 0.1
    tree.links.new(oi.outputs["Object Index"], idx.inputs[0])
    tree.links.new(oi.outputs["Material Index"], idx.inputs[2])
    idx2 = tree.nodes.new("ShaderNodeMath")
    idx2.operation = "MULTIPLY"
    idx2.inputs[1].default_value = 0.05
    tree.links.new(idx.outputs[0], idx2.inputs[0])
    add = tree.nodes.new("ShaderNodeMix")
    add.data_type = "RGBA"
    add.blend_type = "ADD"
    add.inputs["Factor"].default_value = 1.0
    tree.links.new(mul.outputs[2], add.inputs[6])
    tree.links.new(idx2.outputs[0], add.inputs[7])
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(add.outputs[2], d.inputs["Color"])
    tree.links.new(d.outputs[0], out.inputs["Surface"])
    for name, x, color, index in (("left", -0.55, (0.6, 0.2, 0.1, 1), 2), ("right", 0.55, (0.1, 0.3, 0.5, 1), 5)):
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=(x, 0, 0))
        ob = bpy.context.active_object
        ob.name = name
        ob.color = color
        ob.pass_index = index
        ob.data.materials.append(mat)
    scenes.ortho_top_view(scene, engine, N, SPP)


def test_object_info_renders_like_cycles(addon, tmp_path):
    out = scenes.render_both(_scene, tmp_path)
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    inner = np.abs(y) < 0.4
    means = {}
    for side, m in (("left", inner & (np.abs(x + 0.55) < 0.4)), ("right", inner & (np.abs(x - 0.55) < 0.4))):
        ours, cyc = out["PENUMBRA"][m].mean(axis=0), out["CYCLES"][m].mean(axis=0)
        print(side, ours, cyc, ours / cyc - 1)
        assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{side}: penumbra {ours} vs Cycles {cyc}"
        means[side] = cyc
    # the planes differ (colour, random, index all per object)
    assert np.abs(means["left"] - means["right"]).max() > 0.1
