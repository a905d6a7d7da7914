"""Both transfers of a Blender node graph give the same engine program: the add-on's bpy route
(node_program via blender_addon.materials) and Blender's USD export with a MaterialX network
(read by penumbra.usd → materials_usd → mtlx_program), evaluated with penumbra.eval_nodes at
the same UVs. Blender 5.0.1 writes a Checker as texcoord · scale, modulo 2, floors and an
ifequal; Math and Mix as MaterialX multiply / mix."""

import warnings

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")


def _scene(tmp_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_plane_add(size=2)
    plane = bpy.context.active_object
    mat = bpy.data.materials.new("Graph")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    tc = nt.nodes.new("ShaderNodeTexCoord")
    checker = nt.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 3.0
    checker.inputs["Color1"].default_value = (0.9, 0.2, 0.1, 1.0)
    checker.inputs["Color2"].default_value = (0.1, 0.3, 0.7, 1.0)
    nt.links.new(tc.outputs["UV"], checker.inputs["Vector"])
    mix = nt.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs["Factor"].default_value = 0.25
    mix.inputs[6].default_value = (1.0, 1.0, 0.0, 1.0)  # A
    nt.links.new(checker.outputs["Color"], mix.inputs[7])  # B
    nt.links.new(mix.outputs[2], bsdf.inputs["Base Color"])
    math = nt.nodes.new("ShaderNodeMath")
    math.operation = "MULTIPLY_ADD"
    math.inputs[1].default_value = 0.5
    math.inputs[2].default_value = 0.2
    nt.links.new(checker.outputs["Fac"], math.inputs[0])
    nt.links.new(math.outputs[0], bsdf.inputs["Roughness"])
    plane.data.materials.append(mat)
    path = str(tmp_path / "graph.usda")
    res = bpy.ops.wm.usd_export(filepath=path, generate_materialx_network=True, export_subdivision="TESSELLATE")
    assert "FINISHED" in res
    return mat, path


def test_blender_materialx_export_matches_the_bpy_route(tmp_path):
    import penumbra
    from blender_addon.deps import ensure_pxr
    from blender_addon.materials import MaterialConverter

    ensure_pxr()  # Blender's own pxr and MaterialX (the bpy module keeps them off sys.path)
    from penumbra.usd import read_usd

    mat, path = _scene(tmp_path)
    notes = []
    bpy_route = MaterialConverter(penumbra.Scene(), notes.append).convert(mat)
    assert "nodes" in bpy_route, (bpy_route, notes)
    with warnings.catch_warnings():
        d = read_usd(path)
    usd_route = next(m for name, m in d.materials if name.endswith("/Graph"))
    assert "nodes" in usd_route, (usd_route, d.warnings)
    assert not [w for w in d.warnings if "not supported" in w], d.warnings
    rng = np.random.default_rng(5)
    uv = rng.uniform(0.02, 0.98, (2000, 2)).astype(np.float32)
    a = penumbra.eval_nodes(bpy_route, uv)
    b = penumbra.eval_nodes(usd_route, uv)
    for slot in ("base_color", "roughness"):
        err = np.abs(a[slot] - b[slot]).max(axis=1)
        # pixels on a checker border may fall either side (Cycles' checker nudges p by 1e-6)
        print(slot, "max error off borders", np.sort(err)[int(0.995 * len(err))], "share > 1e-5", np.mean(err > 1e-5))
        assert np.mean(err > 1e-5) < 0.005, (slot, np.mean(err > 1e-5))
    assert np.ptp(a["roughness"]) > 0.4  # the checker drives it (0.2 | 0.7)
