"""Emission driven by nodes gives the same program by both transfers of a Blender material:
the add-on's bpy route (blender_addon.materials → node_program.emission_input) and Blender
5.0.1's USD export with a MaterialX network (Principled → OpenPBR emission_color ×
emission_luminance; an Emission shader → ND_surface ← ND_uniform_edf), read by penumbra.usd;
the program's `emission` evaluated with penumbra.eval_nodes at the same UVs."""

import warnings

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")


def _checker(nt, tc):
    ck = nt.nodes.new("ShaderNodeTexChecker")
    ck.inputs["Scale"].default_value = 3.0
    ck.inputs["Color1"].default_value = (0.9, 0.5, 0.1, 1.0)
    ck.inputs["Color2"].default_value = (0.1, 0.3, 0.8, 1.0)
    nt.links.new(tc.outputs["UV"], ck.inputs["Vector"])
    return ck


def _principled(nt, tc):
    p = nt.nodes["Principled BSDF"]
    p.inputs["Emission Strength"].default_value = 2.5
    nt.links.new(_checker(nt, tc).outputs["Color"], p.inputs["Emission Color"])
    return 2.5


def _emission(nt, tc):
    nt.nodes.remove(nt.nodes["Principled BSDF"])
    e = nt.nodes.new("ShaderNodeEmission")
    e.inputs["Strength"].default_value = 3.0
    nt.links.new(_checker(nt, tc).outputs["Color"], e.inputs["Color"])
    nt.links.new(e.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    return 3.0


@pytest.mark.parametrize("build", [_principled, _emission], ids=["principled", "emission"])
def test_blender_usd_export_gives_the_same_emission_program(tmp_path, build):
    import penumbra
    from blender_addon.deps import ensure_pxr
    from blender_addon.materials import MaterialConverter

    ensure_pxr()
    from penumbra.usd import read_usd

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_plane_add(size=2)
    plane = bpy.context.active_object
    mat = bpy.data.materials.new("Glow")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    strength = build(nt, nt.nodes.new("ShaderNodeTexCoord"))
    plane.data.materials.append(mat)
    path = str(tmp_path / "glow.usda")
    assert "FINISHED" in bpy.ops.wm.usd_export(filepath=path, generate_materialx_network=True)
    notes = []
    bpy_route = MaterialConverter(penumbra.Scene(), notes.append).convert(mat)
    assert "emission" in bpy_route.get("inputs", {}), (bpy_route, notes)
    with warnings.catch_warnings():
        d = read_usd(path)
    usd_route = next(m for name, m in d.materials if "Glow" in name)
    assert "emission" in usd_route.get("inputs", {}), (usd_route, d.warnings)
    uv = np.random.default_rng(3).uniform(0.02, 0.98, (2000, 2)).astype(np.float32)
    a = penumbra.eval_nodes(bpy_route, uv)["emission"]
    b = penumbra.eval_nodes(usd_route, uv)["emission"]
    assert np.ptp(a) > 0.5 and abs(a.max() - 0.9 * strength) < 1e-5
    err = np.abs(a - b).max(axis=1)
    assert np.mean(err > 1e-5) < 0.005, np.mean(err > 1e-5)  # checker borders either side
