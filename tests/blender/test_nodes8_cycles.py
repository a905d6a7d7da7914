"""Brick, Blackbody, Wavelength, RGB Curves, Geometry and Object Info evaluate like Cycles
(the harness of test_nodes_cycles.py: an Emission of the node on a camera-filling plane,
orthographic, 1 sample, a 0.01-pixel filter, against ``penumbra.eval_nodes`` at the pixel
centres). Geometry / Object Info get the hit data Blender defines (world position, object
data through the add-on's ``object_info``); tests/shader_nodes8.rs checks that the engine's
hits carry them."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402
from test_nodes_cycles import N, _graph  # noqa: E402

#: the plane object: moved up, turned 90° about z (so world ≠ object coordinates)
LOC = (0.0, 0.0, 0.4)
ROT_Z = math.pi / 2


def _place_plane():
    ob = next(o for o in bpy.context.scene.objects if o.type == "MESH")
    ob.location = LOC
    ob.rotation_euler = (0.0, 0.0, ROT_Z)
    ob.color = (0.3, 0.6, 0.9, 0.5)
    ob.pass_index = 4
    ob.active_material.pass_index = 2
    bpy.context.view_layer.update()
    return ob


def _ours(em, warnings, ob):
    import penumbra
    from blender_addon.object_info import object_info
    from penumbra.node_program import ProgramBuilder, program_input

    b = ProgramBuilder("graph", warnings.append, material_index=ob.active_material.pass_index)
    link = program_input(b, em.inputs["Color"])
    assert link is not None, warnings
    mat = {"type": "diffuse", "nodes": b.nodes, "inputs": {"base_color": link}}
    c = (np.arange(N) + 0.5) / N * 2 - 1
    x, y = np.meshgrid(c, -c)  # row 0 on top
    world = np.stack([x, y, np.full_like(x, LOC[2])], -1).reshape(-1, 3)
    # object = Rz(-90°) · (world − location)
    cz, sz = math.cos(-ROT_Z), math.sin(-ROT_Z)
    ox, oy = cz * x - sz * y, sz * x + cz * y
    obj = np.stack([ox, oy, np.zeros_like(x)], -1).reshape(-1, 3)
    gen = np.stack([(ox + 1) / 2, (oy + 1) / 2, np.full_like(x, 0.5)], -1).reshape(-1, 3)
    nrm = np.tile([0.0, 0.0, 1.0], (N * N, 1))
    # Cycles' Geometry tangent: the generated circle about z, as a normal into world space
    # (a rotation about z), made perpendicular to N
    r_obj = np.stack([-(gen[:, 1] - 0.5), gen[:, 0] - 0.5, np.zeros(N * N)], -1)
    cw, sw = math.cos(ROT_Z), math.sin(ROT_Z)
    r = np.stack([cw * r_obj[:, 0] - sw * r_obj[:, 1], sw * r_obj[:, 0] + cw * r_obj[:, 1], r_obj[:, 2]], -1)
    t = np.cross(r, nrm)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    tangent = np.cross(nrm, t)
    dg = bpy.context.evaluated_depsgraph_get()
    info = next(object_info(ob, i) for i in dg.object_instances if i.object.name == ob.name)
    info["location"] = list(LOC)
    res = penumbra.eval_nodes(mat, gen[:, :2].copy(), generated=gen, object=obj, normal=nrm,
                              dpdu=np.tile([2.0, 0.0, 0.0], (N * N, 1)), dpdv=np.tile([0.0, 2.0, 0.0], (N * N, 1)),
                              position=world, true_normal=nrm, tangent=tangent, object_info=info)
    return np.asarray(res["base_color"]).reshape(N, N, 3)


def _brick(out="Color", coord="Object", props=None, **inputs):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexBrick")
        for k, v in (props or {}).items():
            setattr(n, k, v)
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        tree.links.new(tc.outputs[coord], n.inputs["Vector"])
        return n.outputs[out]
    return build


def _of_x(node, socket, scale, offset, out="Color"):
    """`node` with `socket` = scale · object x + offset."""
    def build(tree, tc):
        sep = tree.nodes.new("ShaderNodeSeparateXYZ")
        tree.links.new(tc.outputs["Object"], sep.inputs[0])
        m = tree.nodes.new("ShaderNodeMath")
        m.operation = "MULTIPLY_ADD"
        m.inputs[1].default_value = scale
        m.inputs[2].default_value = offset
        tree.links.new(sep.outputs[0], m.inputs[0])
        n = tree.nodes.new(node)
        tree.links.new(m.outputs[0], n.inputs[socket])
        return n.outputs[out]
    return build


def _curves(coord_scale, extend="EXTRAPOLATED", fac=1.0):
    def build(tree, tc):
        vm = tree.nodes.new("ShaderNodeVectorMath")
        vm.operation = "SCALE"
        vm.inputs["Scale"].default_value = coord_scale
        tree.links.new(tc.outputs["Object"], vm.inputs[0])
        n = tree.nodes.new("ShaderNodeRGBCurve")
        m = n.mapping
        m.extend = extend
        c = m.curves[3]
        c.points.new(0.3, 0.6)
        m.curves[0].points[0].location = (0.1, 0.2)
        m.curves[0].points.new(0.6, 0.3)
        p = m.curves[2].points.new(0.5, 0.9)
        p.handle_type = "VECTOR"
        m.update()
        n.inputs["Fac"].default_value = fac
        tree.links.new(vm.outputs[0], n.inputs["Color"])
        return n.outputs["Color"]
    return build


def _shown(output, node="ShaderNodeNewGeometry", scale=0.5):
    """A vector output shown as colour v · scale + 1/2, a float output as grey."""
    def build(tree, tc):
        g = tree.nodes.new(node)
        vm = tree.nodes.new("ShaderNodeVectorMath")
        vm.operation = "MULTIPLY_ADD"
        vm.inputs[1].default_value = (scale,) * 3
        vm.inputs[2].default_value = (0.5, 0.5, 0.5)
        tree.links.new(g.outputs[output], vm.inputs[0])
        return vm.outputs[0]
    return build


CASES = {
    "brick_default": _brick(Scale=3.0),
    "brick_fac": _brick(out="Fac", Scale=3.0, **{"Mortar Size": 0.08, "Mortar Smooth": 0.6}),
    "brick_offset_squash": _brick(props=dict(offset=0.3, offset_frequency=3, squash=0.7, squash_frequency=2),
                                  Scale=2.0, **{"Mortar Smooth": 0.4, "Mortar Size": 0.05, "Bias": 0.2,
                                                "Brick Width": 0.7, "Row Height": 0.3}),
    "brick_hard_mortar": _brick(out="Fac", coord="Generated", Scale=4.0, **{"Mortar Smooth": 0.0}),
    "blackbody_1000_13000": _of_x("ShaderNodeBlackbody", "Temperature", 6000.0, 7000.0),
    "blackbody_500_3000": _of_x("ShaderNodeBlackbody", "Temperature", 1250.0, 1750.0),
    "wavelength": _of_x("ShaderNodeWavelength", "Wavelength", 220.0, 560.0),
    "rgb_curves": _curves(0.5),
    "rgb_curves_extrapolated": _curves(1.5, fac=0.8),
    "rgb_curves_horizontal": _curves(1.5, extend="HORIZONTAL"),
    "geometry_position": _shown("Position"),
    "geometry_normal": _shown("Normal"),
    "geometry_true_normal": _shown("True Normal"),
    "geometry_tangent": _shown("Tangent"),
    "object_location": _shown("Location", node="ShaderNodeObjectInfo"),
    "object_color": lambda tree, tc: tree.nodes.new("ShaderNodeObjectInfo").outputs["Color"],
    "object_alpha": lambda tree, tc: tree.nodes.new("ShaderNodeObjectInfo").outputs["Alpha"],
    "object_index": _shown("Object Index", node="ShaderNodeObjectInfo", scale=0.1),
    "material_index": _shown("Material Index", node="ShaderNodeObjectInfo", scale=0.1),
    "object_random": lambda tree, tc: tree.nodes.new("ShaderNodeObjectInfo").outputs["Random"],
}

#: cases with jumps (mortar edges with a hard edge; the brick pattern's cell borders)
DISCONTINUOUS = {"brick_default", "brick_fac", "brick_offset_squash", "brick_hard_mortar", "rgb_curves"}


@pytest.mark.parametrize("name", list(CASES))
def test_node_matches_cycles(name, tmp_path):
    em = _graph(CASES[name])
    ob = _place_plane()
    cyc = scenes.render_exr(tmp_path / f"{name}.exr")[..., :3]
    warnings = []
    ours = _ours(em, warnings, ob)
    assert not warnings, warnings
    err = (np.abs(ours - cyc) / np.maximum(1.0, np.abs(cyc))).max(axis=-1)
    bad = (err > 2e-3).mean()
    print(f"{name}: max {err.max():.2e}, median {np.median(err):.2e}, >2e-3 {bad:.1%}")
    assert np.isfinite(ours).all()
    assert cyc.std() > 0 or name.startswith(("object", "material", "geometry_normal", "geometry_true")), \
        "the case should vary across the image"
    assert np.median(err) < 1e-5, f"{name}: median error {np.median(err):.2e}"
    assert np.quantile(err, 0.9) < 1e-4, f"{name}: 90th percentile error {np.quantile(err, 0.9):.2e}"
    allowed = 0.02 if name in DISCONTINUOUS else 0.0
    assert bad <= allowed, f"{name}: {bad:.1%} of pixels differ by more than 2e-3 (max {err.max():.3f})"
