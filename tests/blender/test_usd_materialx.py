"""Both transfers of a Blender node graph give the same engine program: the add-on's bpy route
(node_program via blender_addon.materials) and Blender's USD export with a MaterialX network
(read by penumbra.usd → materials_usd → mtlx_program), evaluated with penumbra.eval_nodes at
the same UVs. Blender 5.0.1 writes a Checker as texcoord · scale, modulo 2, floors and an
ifequal; Math and Mix as MaterialX multiply / mix; Mapping as multiply, rotate3d (amount 0),
add; Invert, Gamma, Bright/Contrast as arithmetic, Hue/Saturation as hsvadjust, Map Range as
remap + clamp. Measured: every slot within 3e-8 at 2000 random UVs, no border mismatch.
(This found Blender 5's Bright/Contrast socket renamed "Brightness": the bpy route had dropped
the brightness; node_program now maps it.)"""

import warnings

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")


def _checker_mix_math(nt, bsdf, tc):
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
    return ("base_color", "roughness")


def _colour_chain(nt, bsdf, tc):
    """Mapping → Checker → Invert → Hue/Saturation → Gamma → Bright/Contrast; Separate Color →
    Map Range → Clamp → Power; Sine → Metallic."""
    n = nt.nodes.new
    mp = n("ShaderNodeMapping")
    mp.inputs["Location"].default_value = (0.13, 0.21, 0.0)
    mp.inputs["Scale"].default_value = (1.5, 2.5, 1.0)
    nt.links.new(tc.outputs["UV"], mp.inputs["Vector"])
    checker = n("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 2.0
    checker.inputs["Color1"].default_value = (0.8, 0.5, 0.2, 1.0)
    checker.inputs["Color2"].default_value = (0.1, 0.4, 0.6, 1.0)
    nt.links.new(mp.outputs["Vector"], checker.inputs["Vector"])
    inv = n("ShaderNodeInvert")
    inv.inputs["Fac"].default_value = 0.7
    nt.links.new(checker.outputs["Color"], inv.inputs["Color"])
    hs = n("ShaderNodeHueSaturation")
    hs.inputs["Hue"].default_value = 0.6
    hs.inputs["Saturation"].default_value = 0.8
    hs.inputs["Value"].default_value = 0.9
    nt.links.new(inv.outputs["Color"], hs.inputs["Color"])
    gam = n("ShaderNodeGamma")
    gam.inputs["Gamma"].default_value = 1.8
    nt.links.new(hs.outputs["Color"], gam.inputs["Color"])
    bc = n("ShaderNodeBrightContrast")
    bc.inputs["Bright"].default_value = 0.05
    bc.inputs["Contrast"].default_value = 0.2
    nt.links.new(gam.outputs["Color"], bc.inputs["Color"])
    nt.links.new(bc.outputs["Color"], bsdf.inputs["Base Color"])
    sep = n("ShaderNodeSeparateColor")
    nt.links.new(checker.outputs["Color"], sep.inputs["Color"])
    mr = n("ShaderNodeMapRange")
    mr.inputs["From Min"].default_value = 0.1
    mr.inputs["From Max"].default_value = 0.6
    mr.inputs["To Min"].default_value = 0.2
    mr.inputs["To Max"].default_value = 0.9
    nt.links.new(sep.outputs["Green"], mr.inputs["Value"])
    cl = n("ShaderNodeClamp")
    cl.inputs["Min"].default_value = 0.25
    cl.inputs["Max"].default_value = 0.8
    nt.links.new(mr.outputs["Result"], cl.inputs["Value"])
    pw = n("ShaderNodeMath")
    pw.operation = "POWER"
    pw.inputs[1].default_value = 1.5
    nt.links.new(cl.outputs["Result"], pw.inputs[0])
    nt.links.new(pw.outputs[0], bsdf.inputs["Roughness"])
    sn = n("ShaderNodeMath")
    sn.operation = "SINE"
    nt.links.new(sep.outputs["Blue"], sn.inputs[0])
    nt.links.new(sn.outputs[0], bsdf.inputs["Metallic"])
    return ("base_color", "roughness", "metallic")


def _scene(tmp_path, build):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_plane_add(size=2)
    plane = bpy.context.active_object
    mat = bpy.data.materials.new("Graph")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    slots = build(nt, nt.nodes["Principled BSDF"], nt.nodes.new("ShaderNodeTexCoord"))
    plane.data.materials.append(mat)
    path = str(tmp_path / "graph.usda")
    res = bpy.ops.wm.usd_export(filepath=path, generate_materialx_network=True, export_subdivision="TESSELLATE")
    assert "FINISHED" in res
    return mat, path, slots


@pytest.mark.parametrize("build", [_checker_mix_math, _colour_chain], ids=["checker-mix-math", "colour-chain"])
def test_blender_materialx_export_matches_the_bpy_route(tmp_path, build):
    import penumbra
    from blender_addon.deps import ensure_pxr
    from blender_addon.materials import MaterialConverter

    ensure_pxr()  # Blender's own pxr and MaterialX (the bpy module keeps them off sys.path)
    from penumbra.usd import read_usd

    mat, path, slots = _scene(tmp_path, build)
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
    assert set(slots) <= set(usd_route["inputs"]), usd_route["inputs"]
    for slot in slots:
        err = np.abs(a[slot] - b[slot]).max(axis=1)
        # pixels on a checker border may fall either side (Cycles' checker nudges p by 1e-6)
        assert np.mean(err > 1e-5) < 0.005, (slot, np.mean(err > 1e-5))
    assert np.ptp(a["roughness"]) > 0.1  # the checker drives it
