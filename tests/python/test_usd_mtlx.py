"""MaterialX `.mtlx` files referenced from USD (usd-core has no MaterialX plugin): read with the
`materialx` package, their networks mapped onto the engine's node program."""

import copy

import numpy as np
import pytest

pytest.importorskip("pxr")
pytest.importorskip("MaterialX")
from PIL import Image  # noqa: E402

import penumbra  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402

MTLX = """<?xml version="1.0"?>
<materialx version="1.39" colorspace="lin_rec709">
  <standard_surface name="SR_red" type="surfaceshader">
    <input name="base" type="float" value="1"/>
    <input name="base_color" type="color3" value="0.8, 0.1, 0.1"/>
    <input name="specular_roughness" type="float" value="0.4"/>
  </standard_surface>
  <surfacematerial name="M_red" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR_red"/>
  </surfacematerial>
  <nodegraph name="NG_ramp">
    <ramplr name="ramp" type="color3">
      <input name="valuel" type="color3" value="1, 0, 0"/>
      <input name="valuer" type="color3" interfacename="right"/>
    </ramplr>
    <multiply name="half" type="color3">
      <input name="in1" type="color3" nodename="ramp"/>
      <input name="in2" type="float" value="0.5"/>
    </multiply>
    <noise3d name="noise" type="float">
      <input name="amplitude" type="float" value="0.25"/>
      <input name="pivot" type="float" value="0.5"/>
    </noise3d>
    <input name="right" type="color3" value="0, 0, 1"/>
    <output name="color" type="color3" nodename="half"/>
    <output name="rough" type="float" nodename="noise"/>
  </nodegraph>
  <standard_surface name="SR_ramp" type="surfaceshader">
    <input name="base" type="float" value="1"/>
    <input name="base_color" type="color3" nodegraph="NG_ramp" output="color"/>
    <input name="specular_roughness" type="float" nodegraph="NG_ramp" output="rough"/>
  </standard_surface>
  <surfacematerial name="M_ramp" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR_ramp"/>
  </surfacematerial>
  <tiledimage name="tex" type="color3">
    <input name="file" type="filename" value="checker.png" colorspace="srgb_texture"/>
    <input name="uvtiling" type="vector2" value="2, 2"/>
  </tiledimage>
  <open_pbr_surface name="SR_tex" type="surfaceshader">
    <input name="base_color" type="color3" nodename="tex"/>
  </open_pbr_surface>
  <surfacematerial name="M_tex" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR_tex"/>
  </surfacematerial>
</materialx>
"""

QUAD = """
    def Mesh "{name}" (prepend apiSchemas = ["MaterialBindingAPI"])
    {{
        point3f[] points = [({x}, 0, 0), ({x1}, 0, 0), ({x1}, 1, 0), ({x}, 1, 0)]
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
        rel material:binding = </World/Looks/Materials/{mat}>
    }}
"""


def write_stage(tmp_path, mtlx_name="looks.mtlx", mtlx=MTLX):
    if mtlx is not None:
        (tmp_path / mtlx_name).write_text(mtlx)
    Image.fromarray(np.array([[[255, 255, 255], [0, 0, 0]], [[0, 0, 0], [255, 255, 255]]], np.uint8)).save(
        tmp_path / "checker.png")
    quads = "".join(QUAD.format(name=n, x=x, x1=x + 1, mat=m)
                    for n, x, m in (("red", 0, "M_red"), ("ramp", 2, "M_ramp"), ("tex", 4, "M_tex")))
    path = tmp_path / "scene.usda"
    path.write_text(f"""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Xform "World"
{{
    def Scope "Looks" (prepend references = @./{mtlx_name}@</MaterialX>)
    {{
    }}
{quads}
}}
""")
    return path


def test_referenced_mtlx_keeps_its_materials(tmp_path):
    d = read_usd(write_stage(tmp_path))
    mats = dict(d.materials)
    assert set(mats) == {f"/World/Looks/Materials/{m}" for m in ("M_red", "M_ramp", "M_tex")}, d.warnings
    red = mats["/World/Looks/Materials/M_red"]
    assert red["base_color"] == [0.8, 0.1, 0.1] and red["roughness"] == 0.4
    assert not [w for w in d.warnings if "not supported" in w or "Looks" in w], d.warnings

    ramp = mats["/World/Looks/Materials/M_ramp"]
    assert set(ramp["inputs"]) == {"base_color", "roughness"}
    u = np.linspace(0.0, 1.0, 5, dtype=np.float32)
    uv = np.stack([u, np.full_like(u, 0.5)], axis=1)
    rng = np.random.default_rng(1)
    obj = rng.uniform(-3, 3, (5, 3)).astype(np.float32)
    out = penumbra.eval_nodes(ramp, uv, object=obj)
    # ramplr: mix(valuel, valuer, u), then × 0.5
    want = 0.5 * ((1 - u)[:, None] * np.array([1, 0, 0]) + u[:, None] * np.array([0, 0, 1]))
    np.testing.assert_allclose(out["base_color"], want, atol=1e-6)
    # noise3d at object positions: amplitude 0.25 around pivot 0.5, not constant
    r = out["roughness"][:, 0]
    assert (r >= 0.25 - 1e-6).all() and (r <= 0.75 + 1e-6).all() and np.ptp(r) > 0.01

    tex = mats["/World/Looks/Materials/M_tex"]
    types = [n["type"] for n in tex["nodes"]]
    assert "tex_image" in types and "vector_math" in types  # uvtiling 2 → texcoord × 2
    assert len(d.textures) == 1 and d.textures[0][0].endswith("checker.png")


def test_referenced_mtlx_renders_its_colours(tmp_path):
    d = copy.copy(read_usd(write_stage(tmp_path)))
    d.lights = [("sun", {"type": "distant", "direction": [0, 0, -1], "irradiance": [np.pi] * 3})]
    d.environment = None
    m = np.eye(4)
    m[:3, 3] = [2.5, 0.5, 2.0]
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": 5.0, "fov_axis": "x"}
    img = penumbra.render(d.build(), "pt", spp=4, size=(50, 10), settings={"max_depth": 2}).image[..., :3]
    assert np.isfinite(img).all()
    red = img[3:7, 2:8].mean(axis=(0, 1))
    # not the default grey (the specular highlight of the sun adds the same to every channel)
    assert red[0] - red[1] > 0.5 and abs(red[1] - red[2]) < 0.05, red
    left, right = img[3:7, 21].mean(axis=0), img[3:7, 28].mean(axis=0)
    assert left[0] > left[2] and right[2] > right[0], (left, right)  # the ramp goes red → blue


def test_missing_mtlx_is_a_warning(tmp_path):
    d = read_usd(write_stage(tmp_path, "gone.mtlx", mtlx=None))
    assert any("gone.mtlx" in w and "not found" in w and "/World/Looks" in w for w in d.warnings), d.warnings
    assert [name for name, _ in d.materials] == ["default"]


def test_corrupt_mtlx_is_a_warning(tmp_path):
    d = read_usd(write_stage(tmp_path, "bad.mtlx", mtlx="<materialx version='1.39'><oops"))
    assert any("bad.mtlx" in w and "cannot be read" in w for w in d.warnings), d.warnings
    assert [name for name, _ in d.materials] == ["default"]


# --- MaterialX's noise against the program it maps to ------------------------------------------
# A numpy port of MaterialX 1.39's reference GLSL (libraries/stdlib/genglsl/lib/mx_noise.glsl):
# mx_perlin_noise_float (2D, 3D) and mx_fractal3d_noise_float.

def _rotl(x, k):
    return ((x << np.uint32(k)) | (x >> np.uint32(32 - k))).astype(np.uint32)


def _bjfinal(a, b, c):
    with np.errstate(over="ignore"):
        c ^= b; c -= _rotl(b, 14)  # noqa: E702
        a ^= c; a -= _rotl(c, 11)  # noqa: E702
        b ^= a; b -= _rotl(a, 25)  # noqa: E702
        c ^= b; c -= _rotl(b, 16)  # noqa: E702
        a ^= c; a -= _rotl(c, 4)  # noqa: E702
        b ^= a; b -= _rotl(a, 14)  # noqa: E702
        c ^= b; c -= _rotl(b, 24)  # noqa: E702
    return c


def _hash(*ks):
    seed = np.uint32(0xDEADBEEF + (len(ks) << 2) + 13)
    abc = [np.full(ks[0].shape, seed, np.uint32) for _ in range(3)]
    with np.errstate(over="ignore"):
        for i, k in enumerate(ks):
            abc[i] = abc[i] + k.astype(np.int64).astype(np.uint32)
    return _bjfinal(*abc)


def _fade(t):
    return t * t * t * (t * (t * 6 - 15) + 10)


def _grad3(h, x, y, z):
    h = h & np.uint32(15)
    u = np.where(h < 8, x, y)
    v = np.where(h < 4, y, np.where((h == 12) | (h == 14), x, z))
    return np.where(h & 1, -u, u) + np.where(h & 2, -v, v)


def _grad2(h, x, y):
    h = h & np.uint32(7)
    u = np.where(h < 4, x, y)
    v = 2.0 * np.where(h < 4, y, x)
    return np.where(h & 1, -u, u) + np.where(h & 2, -v, v)


def mx_perlin(p):
    p = np.asarray(p, np.float32)
    i = np.floor(p).astype(np.int64)
    f = (p - i).astype(np.float32)
    w = _fade(f)
    if p.shape[1] == 2:
        g = {(a, b): _grad2(_hash(i[:, 0] + a, i[:, 1] + b), f[:, 0] - a, f[:, 1] - b)
             for a in (0, 1) for b in (0, 1)}
        x0 = g[0, 0] * (1 - w[:, 0]) + g[1, 0] * w[:, 0]
        x1 = g[0, 1] * (1 - w[:, 0]) + g[1, 1] * w[:, 0]
        return 0.6616 * (x0 * (1 - w[:, 1]) + x1 * w[:, 1])
    g = {(a, b, c): _grad3(_hash(i[:, 0] + a, i[:, 1] + b, i[:, 2] + c), f[:, 0] - a, f[:, 1] - b, f[:, 2] - c)
         for a in (0, 1) for b in (0, 1) for c in (0, 1)}
    lx = {(b, c): g[0, b, c] * (1 - w[:, 0]) + g[1, b, c] * w[:, 0] for b in (0, 1) for c in (0, 1)}
    ly = {c: lx[0, c] * (1 - w[:, 1]) + lx[1, c] * w[:, 1] for c in (0, 1)}
    return 0.9820 * (ly[0] * (1 - w[:, 2]) + ly[1] * w[:, 2])


NOISE_MTLX = """<?xml version="1.0"?>
<materialx version="1.39">
  <{kind} name="n" type="float">
    {inputs}
  </{kind}>
  <standard_surface name="SR" type="surfaceshader">
    <input name="specular_roughness" type="float" nodename="n"/>
  </standard_surface>
  <surfacematerial name="M_n" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR"/>
  </surfacematerial>
</materialx>
"""


@pytest.mark.parametrize("kind, inputs", [
    ("noise3d", '<input name="amplitude" type="float" value="0.4"/><input name="pivot" type="float" value="0.5"/>'),
    ("noise2d", '<input name="amplitude" type="float" value="0.3"/><input name="pivot" type="float" value="0.45"/>'),
    ("fractal3d", '<input name="amplitude" type="float" value="0.35"/><input name="octaves" type="integer" '
                  'value="4"/><input name="lacunarity" type="float" value="2.1"/>'
                  '<input name="diminish" type="float" value="0.6"/>'),
])
def test_mtlx_noise_is_blenders_perlin_noise(tmp_path, kind, inputs):
    """The engine's (Blender's) Perlin noise evaluates MaterialX's noise nodes exactly: both are
    OSL's (lookup3 hash, the same gradients and scale)."""
    from penumbra.mtlx import mtlx_layer
    from penumbra.materials_usd import read_material
    from pxr import Usd, UsdShade

    (tmp_path / "n.mtlx").write_text(NOISE_MTLX.format(kind=kind, inputs=inputs))
    stage = Usd.Stage.Open(mtlx_layer(str(tmp_path / "n.mtlx")))
    warnings = []
    mat = read_material(UsdShade.Material(stage.GetPrimAtPath("/MaterialX/Materials/M_n")),
                        Usd.TimeCode.Default(), warnings.append, texture=lambda ref, key: None)
    assert not warnings, warnings
    rng = np.random.default_rng(7)
    obj = rng.uniform(-20, 20, (400, 3)).astype(np.float32)
    uv = rng.uniform(-20, 20, (400, 2)).astype(np.float32)
    got = penumbra.eval_nodes(mat, uv, object=obj)["roughness"][:, 0]
    if kind == "noise3d":
        want = mx_perlin(obj) * 0.4 + 0.5
    elif kind == "noise2d":
        want = mx_perlin(uv) * 0.3 + 0.45
    else:
        want = sum(0.6 ** i * mx_perlin(obj * np.float32(2.1 ** i)) for i in range(4)) * 0.35
    assert np.ptp(want) > 0.2
    print("max error", kind, np.abs(got - want).max())
    np.testing.assert_allclose(got, want, atol=2e-5)


def test_mtlx_referenced_from_a_referenced_layer_and_per_material(tmp_path):
    """A piece file references one material of the .mtlx (the chess-set layout); the scene
    references the piece twice: both keep the material, read once per path."""
    (tmp_path / "looks.mtlx").write_text(MTLX)
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "checker.png")
    (tmp_path / "piece.usda").write_text("""#usda 1.0
(
    defaultPrim = "Piece"
    metersPerUnit = 1
    upAxis = "Z"
)
def Xform "Piece"
{
    def Material "Red" (prepend references = @./looks.mtlx@</MaterialX/Materials/M_red>)
    {
    }
    def Mesh "body" (prepend apiSchemas = ["MaterialBindingAPI"])
    {
        point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        rel material:binding = </Piece/Red>
    }
}
""")
    (tmp_path / "scene.usda").write_text("""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Xform "A" (prepend references = @./piece.usda@) {}
def Xform "B" (prepend references = @./piece.usda@)
{
    double3 xformOp:translate = (2, 0, 0)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}
""")
    d = read_usd(tmp_path / "scene.usda")
    assert sorted(name for name, _ in d.materials) == ["/A/Red", "/B/Red"], d.warnings
    for _, m in d.materials:
        assert m["base_color"] == [0.8, 0.1, 0.1] and m["roughness"] == 0.4


UNSUPPORTED = """<?xml version="1.0"?>
<materialx version="1.39">
  <cellnoise3d name="cells" type="float"/>
  <mix name="m" type="color3">
    <input name="fg" type="color3" value="1, 1, 0"/>
    <input name="bg" type="color3" value="0, 0, 1"/>
    <input name="mix" type="float" nodename="cells"/>
  </mix>
  <image name="bump" type="vector3">
    <input name="file" type="filename" value="normal.png"/>
  </image>
  <normalmap name="nm" type="vector3">
    <input name="in" type="vector3" nodename="bump"/>
  </normalmap>
  <standard_surface name="SR" type="surfaceshader">
    <input name="base_color" type="color3" nodename="m"/>
    <input name="normal" type="vector3" nodename="nm"/>
  </standard_surface>
  <surfacematerial name="M_u" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR"/>
  </surfacematerial>
</materialx>
"""


def test_unsupported_node_is_named_and_normal_map_is_read(tmp_path):
    """cellnoise3d has no Blender equivalent: one warning names it, the mix keeps its factor's
    own value (0: the bg colour); the image → normalmap chain becomes a tangent-space Normal Map."""
    (tmp_path / "u.mtlx").write_text(UNSUPPORTED)
    Image.fromarray(np.full((2, 2, 3), (128, 128, 255), np.uint8)).save(tmp_path / "normal.png")
    (tmp_path / "scene.usda").write_text("""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Scope "Looks" (prepend references = @./u.mtlx@</MaterialX>) {}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (interpolation = "vertex")
    rel material:binding = </Looks/Materials/M_u>
}
""")
    d = read_usd(tmp_path / "scene.usda")
    (name, mat), = d.materials
    w = [x for x in d.warnings if "cellnoise3d" in x]
    assert len(w) == 1 and name in w[0] and "/cells" in w[0], d.warnings
    types = [n["type"] for n in mat["nodes"]]
    assert "normal_map" in types and "tex_image" in types and set(mat["inputs"]) == {"base_color", "normal"}
    # the normal texture is data (raw), not sRGB-decoded
    assert abs(float(d.textures[0][1][0, 0, 0]) - 128 / 255) < 1e-3
    out = penumbra.eval_nodes({k: v for k, v in mat.items() if k != "inputs"} | {
        "inputs": {"base_color": mat["inputs"]["base_color"]}}, np.zeros((1, 2), np.float32))
    np.testing.assert_allclose(out["base_color"][0], [0, 0, 1], atol=1e-6)


def test_mtlx_as_a_sublayer(tmp_path):
    (tmp_path / "looks.mtlx").write_text(MTLX)
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "checker.png")
    (tmp_path / "scene.usda").write_text("""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
    subLayers = [@./looks.mtlx@]
)
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    rel material:binding = </MaterialX/Materials/M_red>
}
""")
    d = read_usd(tmp_path / "scene.usda")
    assert [name for name, _ in d.materials] == ["/MaterialX/Materials/M_red"], d.warnings


BAD_VALUES = """<?xml version="1.0"?>
<materialx version="1.39">
  <standard_surface name="SR_a" type="surfaceshader">
    <input name="base_color" type="color3" value="abc, x"/>
  </standard_surface>
  <surfacematerial name="M_a" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR_a"/>
  </surfacematerial>
  <standard_surface name="SR_b" type="surfaceshader">
    <input name="base_color" type="color3" value="0.1, 0.2, 0.3"/>
    <input name="specular_roughness" type="float" nodename="nope"/>
  </standard_surface>
  <surfacematerial name="M_b" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR_b"/>
  </surfacematerial>
</materialx>
"""


def test_bad_values_in_a_mtlx_are_named(tmp_path):
    (tmp_path / "v.mtlx").write_text(BAD_VALUES)
    (tmp_path / "scene.usda").write_text("""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Scope "Looks" (prepend references = @./v.mtlx@</MaterialX>) {}
def Mesh "quad" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    rel material:binding = </Looks/Materials/M_b>
}
""")
    d = read_usd(tmp_path / "scene.usda")
    w = [x for x in d.warnings if "v.mtlx" in x]
    assert len(w) == 1 and "SR_a.base_color" in w[0] and "'abc, x'" in w[0] and "missing node 'nope'" in w[0], w
    (name, mat), = d.materials
    # Standard Surface: base (default 0.8) × base_color; specular_roughness keeps its default 0.2
    assert name == "/Looks/Materials/M_b" and mat["roughness"] == 0.2
    np.testing.assert_allclose(mat["base_color"], [0.08, 0.16, 0.24], rtol=1e-6)


def test_mtlx_inside_an_instance_prototype(tmp_path):
    """Instanceable pieces whose prototype references a .mtlx: the instances become plain prims
    (warned) so the reference can be attached; both keep the material."""
    test_mtlx_referenced_from_a_referenced_layer_and_per_material(tmp_path)  # writes the files
    scene = (tmp_path / "scene.usda").read_text()
    scene = scene.replace('def Xform "A" (prepend references = @./piece.usda@)',
                          'def Xform "A" (instanceable = true\n    prepend references = @./piece.usda@)')
    scene = scene.replace('def Xform "B" (prepend references = @./piece.usda@)',
                          'def Xform "B" (instanceable = true\n    prepend references = @./piece.usda@)')
    (tmp_path / "scene.usda").write_text(scene)
    d = read_usd(tmp_path / "scene.usda")
    w = [x for x in d.warnings if "instanceable prim made a plain prim" in x]
    assert len(w) == 2 and "/A" in w[0] and "looks.mtlx" in w[0], d.warnings
    assert sorted(name for name, _ in d.materials) == ["/A/Red", "/B/Red"], d.warnings
    assert len(d.instances) == 2
