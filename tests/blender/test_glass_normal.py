"""The Glass BSDF's Normal input (session 10: it was dropped): a Normal Map into a Glass BSDF
reaches the glass's node program, and the map changes the image. A glass slab (a closed box,
so no single-surface η² question arises) seen from above over a checker floor under a white
sky; the slab's tangent-space Normal Map tilts the normal 60°. Penumbra only: the converted
dict carries the program's normal, the tilted slab's image differs from the flat one's by far
more than the noise between two seeds (4×4-pixel block means), and no pixel is NaN/Inf."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32
SPP = 64


def _scene(mapped, seed):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0, 0, 0))
    floor = bpy.context.active_object
    fm = bpy.data.materials.new("floor")
    if bpy.app.version < (5, 0, 0):
        fm.use_nodes = True
    ft = fm.node_tree
    ck = ft.nodes.new("ShaderNodeTexChecker")
    ck.inputs["Scale"].default_value = 8.0
    ft.links.new(ck.outputs["Color"], ft.nodes["Principled BSDF"].inputs["Base Color"])
    floor.data.materials.append(fm)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0, 0, 0.5))
    slab = bpy.context.active_object
    slab.scale = (1.6, 1.6, 0.3)
    mat = bpy.data.materials.new("glass")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    g = tree.nodes.new("ShaderNodeBsdfGlass")
    g.inputs["Roughness"].default_value = 0.05
    g.inputs["IOR"].default_value = 1.5
    tree.links.new(g.outputs[0], out.inputs["Surface"])
    if mapped:
        rgb = tree.nodes.new("ShaderNodeRGB")
        t = math.radians(60.0)
        rgb.outputs[0].default_value = (0.5 + 0.5 * math.sin(t), 0.5, 0.5 + 0.5 * math.cos(t), 1.0)
        nm = tree.nodes.new("ShaderNodeNormalMap")
        tree.links.new(rgb.outputs[0], nm.inputs["Color"])
        tree.links.new(nm.outputs["Normal"], g.inputs["Normal"])
    slab.data.materials.append(mat)
    scenes.ortho_top_view(scene, "PENUMBRA", N, SPP)
    scene.penumbra.seed = seed
    return mat


def test_a_normal_map_into_glass_reaches_its_program_and_changes_the_image(addon, tmp_path):
    import penumbra
    from blender_addon.materials import MaterialConverter

    mat = _scene(True, 1)
    notes = []
    d = MaterialConverter(penumbra.Scene(), notes.append).convert(mat)
    assert d["type"] == "dielectric" and set(d.get("inputs", {})) == {"normal"}, (d, notes)
    imgs = {}
    for mapped, seed in ((False, 1), (False, 2), (True, 1)):
        _scene(mapped, seed)
        imgs[(mapped, seed)] = scenes.render_exr(tmp_path / f"{mapped}{seed}.exr")[..., :3]
    for im in imgs.values():
        assert np.isfinite(im).all()
    # 4×4-pixel block means (the glass's per-pixel noise is large at this sample count)
    blocks = {k: v.reshape(N // 4, 4, N // 4, 4, 3).mean(axis=(1, 3)) for k, v in imgs.items()}
    noise = np.abs(blocks[(False, 1)] - blocks[(False, 2)]).mean()
    change = np.abs(blocks[(True, 1)] - blocks[(False, 1)]).mean()
    print(f"glass normal map: mean |tilted − flat| {change:.4f}, between seeds {noise:.4f}")
    assert change > 4 * noise, (change, noise)
