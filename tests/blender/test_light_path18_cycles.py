"""Light Path's Transparent Depth and Is Singular Ray against Cycles 5.0.1 (session 10).

An emitting ground plane (Emission strength 0.25 + the output, world black) seen from above
by the orthographic comparison camera through:
- transparent depth: two cut-out planes (Mix Shader of Transparent 0.6 and a black Diffuse),
  one over x < 0, one over y < 0. A quadrant behind k of them shows 0.6^k · (0.25 + k):
  0.25, 0.75, 0.75, 0.81 (0.25, 0.15, 0.15, 0.09 if the pass-throughs were not counted);
- is singular ray: a smooth glass slab (IOR 1.45) over x < 0, seen head-on. The ground
  seen through it (delta transmissions) emits 1.25, elsewhere 0.25.
Penumbra (the add-on's export, pt) against Cycles: each region's mean within 2 %."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32
SPP = 256  # our cut-outs pass or stop per ray: a region's mean has 0.4 % noise here


def _material(name):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    return mat, tree, tree.nodes.new("ShaderNodeOutputMaterial")


def _plane(name, size, loc, mat, scale=(1.0, 1.0, 1.0)):
    bpy.ops.mesh.primitive_plane_add(size=size, location=loc)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = scale
    obj.data.materials.append(mat)
    return obj


def _ground(output):
    """An emitter of strength 0.25 + Light Path `output`."""
    mat, tree, out = _material("ground")
    lp = tree.nodes.new("ShaderNodeLightPath")
    add = tree.nodes.new("ShaderNodeMath")
    add.operation = "ADD"
    add.inputs[1].default_value = 0.25
    tree.links.new(lp.outputs[output], add.inputs[0])
    em = tree.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = (1, 1, 1, 1)
    tree.links.new(add.outputs[0], em.inputs["Strength"])
    tree.links.new(em.outputs[0], out.inputs["Surface"])
    _plane("ground", 2.0, (0, 0, 0), mat)


def _black_world(scene):
    w = bpy.data.worlds.new("black")
    if bpy.app.version < (5, 0, 0):
        w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = w


def _set_up(engine):
    scene = bpy.context.scene
    scenes.ortho_top_camera(scene)
    _black_world(scene)
    scenes.comparison_render(scene, engine, N, SPP, seed=5)
    scene.cycles.transparent_max_bounces = 8
    scene.cycles.max_bounces = 8
    scene.cycles.transmission_bounces = 8


def _transparent(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    _ground("Transparent Depth")
    mat, tree, out = _material("cutout")
    t = tree.nodes.new("ShaderNodeBsdfTransparent")
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (0, 0, 0, 1)
    m = tree.nodes.new("ShaderNodeMixShader")
    m.inputs[0].default_value = 0.4  # 0.6 transparent
    tree.links.new(t.outputs[0], m.inputs[1])
    tree.links.new(d.outputs[0], m.inputs[2])
    tree.links.new(m.outputs[0], out.inputs["Surface"])
    # over x < 0 and over y < 0 (planes 3 m long, half the frame wide)
    _plane("left", 1.0, (-0.75, 0, 0.5), mat, scale=(1.5, 3.0, 1.0))
    _plane("bottom", 1.0, (0, -0.75, 0.25), mat, scale=(3.0, 1.5, 1.0))
    _set_up(engine)


def _singular(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    _ground("Is Singular Ray")
    mat, tree, out = _material("glass")
    g = tree.nodes.new("ShaderNodeBsdfGlass")
    g.inputs["Roughness"].default_value = 0.0
    g.inputs["IOR"].default_value = 1.45
    g.inputs["Color"].default_value = (1, 1, 1, 1)
    tree.links.new(g.outputs[0], out.inputs["Surface"])
    # a closed slab (a single glass plane would put the ground inside the glass: our
    # radiance carries the η² of crossing, Cycles' does not)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(-0.75, 0, 0.5))
    slab = bpy.context.active_object
    slab.scale = (1.5, 3.0, 0.1)
    slab.data.materials.append(mat)
    _set_up(engine)


def _regions():
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    # inside the ground, away from the planes' edges (x = 0, y = 0) by two pixels
    inner = (np.abs(x) < 0.9) & (np.abs(y) < 0.9)
    far = 0.15
    return {
        "none": inner & (x > far) & (y > far),
        "x<0": inner & (x < -far) & (y > far),
        "y<0": inner & (x > far) & (y < -far),
        "both": inner & (x < -far) & (y < -far),
    }


def _compare(out, want):
    for name, m in _regions().items():
        if name not in want:
            continue
        ours, cyc = out["PENUMBRA"][m].mean(axis=0), out["CYCLES"][m].mean(axis=0)
        print(name, ours, cyc, ours / cyc - 1, "expected", want[name])
        assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{name}: penumbra {ours} vs Cycles {cyc}"
        assert np.all(np.abs(cyc / want[name] - 1) < 0.03), f"{name}: Cycles {cyc}, expected {want[name]}"


def test_transparent_depth_matches_cycles(addon, tmp_path):
    out = scenes.render_both(_transparent, tmp_path)
    _compare(out, {"none": 0.25, "x<0": 0.6 * 1.25, "y<0": 0.6 * 1.25, "both": 0.36 * 2.25})


def test_is_singular_ray_matches_cycles(addon, tmp_path):
    out = scenes.render_both(_singular, tmp_path)
    # through the slab: the transmitted share of 1.25, (1 − F) / (1 + F) over its
    # reflections at normal incidence (F = 0.034): 1.168 (0.234 if the rays were not singular)
    f = ((1.45 - 1) / (1.45 + 1)) ** 2
    _compare(out, {"none": 0.25, "x<0": (1 - f) / (1 + f) * 1.25})
