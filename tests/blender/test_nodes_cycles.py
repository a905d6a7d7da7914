"""Procedural nodes evaluate like Cycles: each case feeds a node graph into an Emission
shader on a camera-filling plane (orthographic camera, 1 sample, a 0.01-pixel filter, so
each pixel is the graph at the pixel centre), renders it with Cycles, and compares every
pixel with penumbra's evaluation of the program the add-on's converter makes of the same
graph (``penumbra.eval_nodes`` at the same coordinates).

Measured (bpy 5.0.1): every case within 8e-6 of Cycles per pixel (noise, Voronoi, checker,
gradients, Wave, math and vector math, the Normal Map output), the 12-node chain within
6e-4 (Color Ramp's table). Pixels on a discontinuity (checker / Voronoi cell borders, the
jumps of modulo / snap / compare) can fall on either side in the two renderers: the bound
allows 1 % of them (5 % for the jumping math ops). Errors are relative above 1. White Noise hashes the coordinates' float
bits, so it is compared for determinism only in tests/shader.rs, not here."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 40


def _graph(build):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2, location=(0, 0, 0))
    plane = bpy.context.active_object
    mat = bpy.data.materials.new("graph")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    em = tree.nodes.new("ShaderNodeEmission")
    em.inputs["Strength"].default_value = 1.0
    tc = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(build(tree, tc), em.inputs["Color"])
    tree.links.new(em.outputs[0], out.inputs["Surface"])
    plane.data.materials.append(mat)
    cd = bpy.data.cameras.new("cam")
    cd.type = "ORTHO"
    cd.ortho_scale = 2.0
    co = bpy.data.objects.new("cam", cd)
    co.location = (0, 0, 5)
    scene.collection.objects.link(co)
    scene.camera = co
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = r.resolution_y = N
    r.resolution_percentage = 100
    scenes.exr_output(r)
    scene.cycles.samples = 1
    scene.cycles.filter_width = 0.01
    scene.cycles.max_bounces = 0
    scene.cycles.use_denoising = False
    scene.cycles.device = "CPU"
    scene.view_settings.view_transform = "Standard"
    return em


def _ours(em, warnings):
    import penumbra
    from penumbra.node_program import ProgramBuilder, program_input

    b = ProgramBuilder("graph", warnings.append)
    link = program_input(b, em.inputs["Color"])
    assert link is not None, warnings
    mat = {"type": "diffuse", "nodes": b.nodes, "inputs": {"base_color": link}}
    c = (np.arange(N) + 0.5) / N * 2 - 1
    x, y = np.meshgrid(c, -c)  # row 0 on top
    obj = np.stack([x, y, np.zeros_like(x)], -1).reshape(-1, 3)
    gen = np.stack([(x + 1) / 2, (y + 1) / 2, np.full_like(x, 0.5)], -1).reshape(-1, 3)
    uv = gen[:, :2].copy()
    nrm = np.tile([0.0, 0.0, 1.0], (N * N, 1))
    r = penumbra.eval_nodes(mat, uv, generated=gen, object=obj, normal=nrm,
                            dpdu=np.tile([2.0, 0.0, 0.0], (N * N, 1)), dpdv=np.tile([0.0, 2.0, 0.0], (N * N, 1)))
    return np.asarray(r["base_color"]).reshape(N, N, 3)


def _noise(dims="3D", coord="Generated", out="Fac", **inputs):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexNoise")
        n.noise_dimensions = dims
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        tree.links.new(tc.outputs[coord], n.inputs["Vector"])
        return n.outputs[out]
    return build


def _voronoi(dims="3D", feature="F1", distance="EUCLIDEAN", out="Distance", **inputs):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexVoronoi")
        n.voronoi_dimensions = dims
        n.feature = feature
        n.distance = distance
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
        return n.outputs[out]
    return build


def _checker(tree, tc):
    m = tree.nodes.new("ShaderNodeMapping")
    m.vector_type = "TEXTURE"
    m.inputs["Rotation"].default_value = (0, 0, math.radians(30))
    m.inputs["Location"].default_value = (0.1, 0.2, 0)
    tree.links.new(tc.outputs["UV"], m.inputs["Vector"])
    n = tree.nodes.new("ShaderNodeTexChecker")
    n.inputs["Scale"].default_value = 3.0
    n.inputs["Color1"].default_value = (0.9, 0.5, 0.1, 1)
    tree.links.new(m.outputs[0], n.inputs["Vector"])
    return n.outputs["Color"]


def _gradient(kind):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexGradient")
        n.gradient_type = kind
        tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
        return n.outputs["Color"]
    return build


def _chain(tree, tc):
    """noise → power → map range → color ramp → hue/saturation → mix (multiply) with a
    checker → gamma → bright/contrast, and a separate/combine round trip."""
    n = tree.nodes.new("ShaderNodeTexNoise")
    n.inputs["Scale"].default_value = 4.0
    tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
    p = tree.nodes.new("ShaderNodeMath")
    p.operation = "POWER"
    p.inputs[1].default_value = 2.0
    tree.links.new(n.outputs["Fac"], p.inputs[0])
    mr = tree.nodes.new("ShaderNodeMapRange")
    mr.inputs["From Min"].default_value = 0.1
    mr.inputs["From Max"].default_value = 0.6
    tree.links.new(p.outputs[0], mr.inputs["Value"])
    cr = tree.nodes.new("ShaderNodeValToRGB")
    cr.color_ramp.elements[0].color = (0.1, 0.2, 0.6, 1)
    cr.color_ramp.elements[1].color = (0.9, 0.8, 0.2, 1)
    e = cr.color_ramp.elements.new(0.5)
    e.color = (0.7, 0.1, 0.1, 1)
    tree.links.new(mr.outputs[0], cr.inputs["Fac"])
    hs = tree.nodes.new("ShaderNodeHueSaturation")
    hs.inputs["Hue"].default_value = 0.6
    hs.inputs["Saturation"].default_value = 0.8
    tree.links.new(cr.outputs["Color"], hs.inputs["Color"])
    ck = tree.nodes.new("ShaderNodeTexChecker")
    tree.links.new(tc.outputs["Generated"], ck.inputs["Vector"])
    mx = tree.nodes.new("ShaderNodeMix")
    mx.data_type = "RGBA"
    mx.blend_type = "MULTIPLY"
    mx.inputs["Factor"].default_value = 0.7
    tree.links.new(hs.outputs[0], mx.inputs[6])
    tree.links.new(ck.outputs["Color"], mx.inputs[7])
    g = tree.nodes.new("ShaderNodeGamma")
    g.inputs["Gamma"].default_value = 1.4
    tree.links.new(mx.outputs[2], g.inputs["Color"])
    bc = tree.nodes.new("ShaderNodeBrightContrast")
    bc.inputs["Contrast"].default_value = 0.2
    tree.links.new(g.outputs[0], bc.inputs["Color"])
    sep = tree.nodes.new("ShaderNodeSeparateColor")
    sep.mode = "HSV"
    tree.links.new(bc.outputs[0], sep.inputs[0])
    comb = tree.nodes.new("ShaderNodeCombineColor")
    comb.mode = "HSV"
    for k in range(3):
        tree.links.new(sep.outputs[k], comb.inputs[k])
    return comb.outputs[0]


def _math(op, vector=False):
    """|op(3x, 3y − 1, 0.7)| on the object coordinates (Separate XYZ → Math → Absolute), or
    the Vector Math op on (object, (0.3, −0.5, 0.8)) through Map Range / Clamp / Invert."""
    def build(tree, tc):
        if vector:
            vm = tree.nodes.new("ShaderNodeVectorMath")
            vm.operation = op
            tree.links.new(tc.outputs["Object"], vm.inputs[0])
            vm.inputs[1].default_value = (0.3, -0.5, 0.8)
            vm.inputs[2].default_value = (0.2, 0.1, -0.4)
            vm.inputs[3].default_value = 1.3
            out = vm.outputs["Value"] if op in ("DOT_PRODUCT", "DISTANCE", "LENGTH") else vm.outputs[0]
            mr = tree.nodes.new("ShaderNodeMapRange")
            mr.interpolation_type = "SMOOTHSTEP"
            mr.inputs["From Min"].default_value = -1.0
            tree.links.new(out, mr.inputs["Value"])
            cl = tree.nodes.new("ShaderNodeClamp")
            cl.inputs["Min"].default_value = 0.1
            cl.inputs["Max"].default_value = 0.8
            tree.links.new(mr.outputs[0], cl.inputs["Value"])
            inv = tree.nodes.new("ShaderNodeInvert")
            inv.inputs["Fac"].default_value = 0.7
            tree.links.new(cl.outputs[0], inv.inputs["Color"])
            return inv.outputs[0]
        sep = tree.nodes.new("ShaderNodeSeparateXYZ")
        tree.links.new(tc.outputs["Object"], sep.inputs[0])
        ax = tree.nodes.new("ShaderNodeMath")
        ax.operation = "MULTIPLY"
        ax.inputs[1].default_value = 3.0
        tree.links.new(sep.outputs[0], ax.inputs[0])
        ay = tree.nodes.new("ShaderNodeMath")
        ay.operation = "MULTIPLY_ADD"
        ay.inputs[1].default_value = 3.0
        ay.inputs[2].default_value = -1.0
        tree.links.new(sep.outputs[1], ay.inputs[0])
        m = tree.nodes.new("ShaderNodeMath")
        m.operation = op
        tree.links.new(ax.outputs[0], m.inputs[0])
        tree.links.new(ay.outputs[0], m.inputs[1])
        m.inputs[2].default_value = 0.7
        a = tree.nodes.new("ShaderNodeMath")
        a.operation = "ABSOLUTE"
        tree.links.new(m.outputs[0], a.inputs[0])
        return a.outputs[0]
    return build


def _normal_map(strength, bump=False):
    """The shading normal (Normal Map of a noise colour, or Bump of a noise height) shown as
    colour n / 2 + 1 / 2."""
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexNoise")
        n.inputs["Scale"].default_value = 3.0
        tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
        if bump:
            nm = tree.nodes.new("ShaderNodeBump")
            nm.inputs["Distance"].default_value = 0.1
            nm.inputs["Strength"].default_value = strength
            tree.links.new(n.outputs[0], nm.inputs["Height"])
        else:
            nm = tree.nodes.new("ShaderNodeNormalMap")
            nm.inputs["Strength"].default_value = strength
            tree.links.new(n.outputs["Color"], nm.inputs["Color"])
        vm = tree.nodes.new("ShaderNodeVectorMath")
        vm.operation = "MULTIPLY_ADD"
        vm.inputs[1].default_value = (0.5, 0.5, 0.5)
        vm.inputs[2].default_value = (0.5, 0.5, 0.5)
        tree.links.new(nm.outputs[0], vm.inputs[0])
        return vm.outputs[0]
    return build


def _wave(kind="BANDS", direction="X", profile="SIN", **inputs):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexWave")
        n.wave_type = kind
        if kind == "BANDS":
            n.bands_direction = direction
        else:
            n.rings_direction = direction
        n.wave_profile = profile
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
        return n.outputs["Fac"]
    return build


def _magic(depth, out="Color", **inputs):
    def build(tree, tc):
        n = tree.nodes.new("ShaderNodeTexMagic")
        n.turbulence_depth = depth
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
        return n.outputs[out]
    return build


MATH_OPS = ["POWER", "LOGARITHM", "SQRT", "EXPONENT", "SMOOTH_MIN", "SMOOTH_MAX", "COMPARE",
            "FLOORED_MODULO", "MODULO", "WRAP", "SNAP", "PINGPONG", "ARCTAN2", "SINE", "TANH",
            "INVERSE_SQRT", "ROUND", "FRACT", "DIVIDE"]
VECTOR_OPS = ["CROSS_PRODUCT", "PROJECT", "REFLECT", "REFRACT", "FACEFORWARD", "DOT_PRODUCT",
              "DISTANCE", "LENGTH", "NORMALIZE", "WRAP", "SNAP", "MODULO", "SCALE"]

#: ops whose result jumps (a/b, a mod b where b = 3y − 1 crosses 0; |a − b| ≤ c; steps): a
#: pixel on a jump can fall on either side (one or two per row, and the row where b ≈ 0)
DISCONTINUOUS = {f"math_{op}" for op in ("power", "compare", "floored_modulo", "modulo", "wrap",
                                          "snap", "divide", "pingpong", "round", "fract")}

CASES = {
    "noise_fac": _noise(),
    "noise_color": _noise(out="Color"),
    "noise_object_distorted": _noise(coord="Object", Scale=3.0, Detail=4.3, Roughness=0.6, Distortion=0.5),
    "noise_2d": _noise(dims="2D", Scale=7.0),
    "noise_4d": _noise(dims="4D", W=0.3, Detail=1.0),
    "voronoi_f1": _voronoi(Scale=4.0),
    "voronoi_f1_color": _voronoi(Scale=4.0, out="Color"),
    "voronoi_2d_f2_manhattan": _voronoi(dims="2D", feature="F2", distance="MANHATTAN", Scale=3.0),
    "checker_mapping": _checker,
    "gradient_radial": _gradient("RADIAL"),
    "gradient_spherical": _gradient("SPHERICAL"),
    "chain": _chain,
    "wave_bands_sin": _wave(Scale=1.0),
    "magic_depth2": _magic(2, Scale=1.5),
    "magic_depth10_fac": _magic(10, out="Fac", Scale=0.8, Distortion=1.7),
    "wave_bands_diagonal_saw_distorted": _wave(direction="DIAGONAL", profile="SAW", Scale=0.7,
                                               Distortion=3.0, Detail=2.5),
    "wave_rings_spherical_tri": _wave(kind="RINGS", direction="SPHERICAL", profile="TRI", Scale=0.5),
    "normal_map_0.6": _normal_map(0.6),
    "normal_map_0.2": _normal_map(0.2),
    **{f"math_{op.lower()}": _math(op) for op in MATH_OPS},
    **{f"vector_{op.lower()}": _math(op, vector=True) for op in VECTOR_OPS},
}


@pytest.mark.parametrize("name", list(CASES))
def test_node_matches_cycles(name, tmp_path):
    em = _graph(CASES[name])
    cyc = scenes.render_exr(tmp_path / f"{name}.exr")[..., :3]
    warnings = []
    ours = _ours(em, warnings)
    assert not warnings, warnings
    err = (np.abs(ours - cyc) / np.maximum(1.0, np.abs(cyc))).max(axis=-1)
    bad = (err > 2e-3).mean()
    print(f"{name}: max {err.max():.2e}, median {np.median(err):.2e}, >2e-3 {bad:.1%}")
    assert np.isfinite(ours).all()
    assert np.median(err) < 1e-5, f"{name}: median error {np.median(err):.2e}"
    assert np.quantile(err, 0.9) < 1e-4, f"{name}: 90th percentile error {np.quantile(err, 0.9):.2e}"
    allowed = 0.05 if name in DISCONTINUOUS else 0.01
    assert bad <= allowed, f"{name}: {bad:.1%} of pixels differ by more than 2e-3 (max {err.max():.3f})"


def test_an_unsupported_node_warns_once_and_keeps_the_socket_default(addon):
    """A Gabor Texture (not evaluated by the engine) into a Mix with a checker, into the
    Principled Base Color: one warning names the node; the Mix's B input keeps its own
    default colour, the rest of the graph stays (not the whole material to grey)."""
    import penumbra
    from blender_addon.materials import MaterialConverter

    bpy.ops.wm.read_factory_settings(use_empty=True)
    mat = bpy.data.materials.new("waves")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    tree.links.new(p.outputs[0], out.inputs["Surface"])
    wave = tree.nodes.new("ShaderNodeTexGabor")
    wave.name = "Waves"
    ck = tree.nodes.new("ShaderNodeTexChecker")
    mx = tree.nodes.new("ShaderNodeMix")
    mx.data_type = "RGBA"
    mx.inputs[7].default_value = (0.1, 0.6, 0.2, 1.0)
    tree.links.new(ck.outputs["Color"], mx.inputs[6])
    tree.links.new(wave.outputs["Value"], mx.inputs[7])
    tree.links.new(mx.outputs[2], p.inputs["Base Color"])
    tree.links.new(wave.outputs["Intensity"], p.inputs["Roughness"])
    warnings = []
    d = MaterialConverter(penumbra.Scene(), warnings.append).convert(mat)
    wave_warnings = [w for w in warnings if "Waves" in w]
    assert len(wave_warnings) == 1 and "ShaderNodeTexGabor" in wave_warnings[0], warnings
    assert d["type"] == "principled" and set(d["inputs"]) == {"base_color"}
    mix = next(n for n in d["nodes"] if n["type"] == "mix")
    assert mix["inputs"]["b"] == pytest.approx([0.1, 0.6, 0.2, 1.0])
    assert [n["type"] for n in d["nodes"]] == ["tex_checker", "mix"]
