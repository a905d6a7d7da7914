"""A Normal Map on one shader of a Mix Shader renders like Cycles (session 10: each leaf of a
mix is evaluated about its own normal; before, a leaf's normal map was ignored). One plane
seen from above, lit by a sun 40° off the zenith toward +x and a dim white sky: Mix Shader
0.5 of a Diffuse BSDF and a Principled BSDF; one of them (the parameter) has a tangent-space
Normal Map tilted 20° toward the sun on the left half of the plane and 20° away from it on
the right half (a procedural colour: UV x > 0.5 picks the colour). Penumbra (the add-on's
export, pt) against Cycles 5.0.1: each half's mean within 2 % per channel; the halves differ
by far more (the normal maps matter).

The tilt is kept at 20°: at 35° the mix is +1.4 … +3.2 % off Cycles with the normal map on
the diffuse side (+0.5 … +1.5 % on the principled side), and so is the same normal-mapped
Diffuse BSDF as a whole material, outside any mix (+2.6 / +4.9 %): that is the engine's
normal-map path itself (Cycles darkens a bumped diffuse closure with its bump shadowing
term; Penumbra has none), not the mix. Without a normal map the mix is within 0.05 %."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32
SPP = 64
TILT = math.radians(20.0)


def _tilt_color(deg_sign):
    s, c = math.sin(deg_sign * TILT), math.cos(TILT)
    return (0.5 + 0.5 * s, 0.5, 0.5 + 0.5 * c, 1.0)


def _scene(engine, mapped, seed):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0, 0, 0))
    obj = bpy.context.active_object
    mat = bpy.data.materials.new("m")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1)
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Base Color"].default_value = (0.2, 0.4, 0.8, 1)
    p.inputs["Roughness"].default_value = 0.4
    # left half (u < 0.5): tilted toward the sun (+x); right half: away from it
    tc = tree.nodes.new("ShaderNodeTexCoord")
    sep = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(tc.outputs["UV"], sep.inputs[0])
    gt = tree.nodes.new("ShaderNodeMath")
    gt.operation = "GREATER_THAN"
    gt.inputs[1].default_value = 0.5
    tree.links.new(sep.outputs["X"], gt.inputs[0])
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs[6].default_value = _tilt_color(+1)
    mix.inputs[7].default_value = _tilt_color(-1)
    tree.links.new(gt.outputs[0], mix.inputs[0])
    if mapped == "none":
        mapped = None
    nm = tree.nodes.new("ShaderNodeNormalMap")
    tree.links.new(mix.outputs[2], nm.inputs["Color"])
    if mapped is not None:
        tree.links.new(nm.outputs["Normal"], (p if mapped == "principled" else d).inputs["Normal"])
    m = tree.nodes.new("ShaderNodeMixShader")
    m.inputs[0].default_value = 0.5
    tree.links.new(d.outputs[0], m.inputs[1])
    tree.links.new(p.outputs[0], m.inputs[2])
    tree.links.new((d if mapped == "single" else m).outputs[0], out.inputs["Surface"])
    obj.data.materials.append(mat)
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = 3.0
    so = bpy.data.objects.new("sun", sun)
    so.rotation_euler = (0.0, math.radians(40.0), 0.0)  # toward +x
    scene.collection.objects.link(so)
    scenes.ortho_top_camera(scene)
    scenes.white_sky(scene, 0.3)
    scenes.comparison_render(scene, engine, N, SPP, seed)


@pytest.mark.parametrize("mapped", ["diffuse", "principled"])
def test_a_normal_map_on_one_side_of_a_mix_matches_cycles(addon, tmp_path, mapped):
    out = scenes.render_both(lambda engine: _scene(engine, mapped, 3), tmp_path)
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    inner = np.abs(y) < 0.8
    means = {}
    for side, m in (("left", inner & (x < -0.1) & (x > -0.9)), ("right", inner & (x > 0.1) & (x < 0.9))):
        ours, cyc = out["PENUMBRA"][m].mean(axis=0), out["CYCLES"][m].mean(axis=0)
        print(mapped, side, ours, cyc, ours / cyc - 1)
        assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{mapped} {side}: penumbra {ours} vs Cycles {cyc}"
        means[side] = cyc
    # the normal maps show: the half tilted toward the sun is lighter
    assert means["left"].mean() > 1.05 * means["right"].mean(), means
