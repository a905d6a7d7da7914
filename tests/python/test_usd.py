"""The USD loader: generated scenes, conversions, and bad input."""

import importlib.util
import math
from pathlib import Path
from typing import Optional

import numpy as np
import pytest

pytest.importorskip("pxr")
from penumbra.usd import read_usd, triangulate  # noqa: E402


def world_points(data, mesh_name):
    """World-space positions [V, 3] and triangles [T, 3, 3] of the named mesh."""
    i = next(k for k, m in enumerate(data.meshes) if m.name.endswith(mesh_name))
    m, inst = data.meshes[i], next(x for x in data.instances if x.mesh == i)
    p = (inst.transform @ np.c_[m.positions, np.ones(len(m.positions))].T).T[:, :3]
    return p, p[m.indices]


def face_normals(tris):
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def material(data, mesh_name):
    i = next(k for k, m in enumerate(data.meshes) if m.name.endswith(mesh_name))
    ids = set(data.meshes[i].material_ids.tolist())
    assert len(ids) == 1
    return data.materials[ids.pop()][1]


# -- the generated scenes -----------------------------------------------------


@pytest.fixture(scope="module")
def cornell(scenes_dir):
    return read_usd(scenes_dir / "cornell-box.usda")


@pytest.fixture(scope="module")
def furnace(scenes_dir):
    return read_usd(scenes_dir / "furnace.usda")


def test_cornell_counts(cornell):
    assert cornell.warnings == []
    assert len(cornell.meshes) == len(cornell.instances) == 8
    tris = {m.name.rsplit("/", 1)[1]: len(m.indices) for m in cornell.meshes}
    assert tris == {"floor": 2, "ceiling": 2, "back_wall": 2, "left_wall": 2, "right_wall": 2,
                    "short_block": 10, "tall_block": 10, "light": 2}  # 16 quads -> 32 triangles
    assert len(cornell.materials) == 4  # white, red, green, light; no default needed
    assert cornell.resolution == (256, 256)
    for m in cornell.meshes:
        assert m.positions.dtype == np.float32 and m.indices.dtype == np.uint32
        assert m.material_ids.dtype == np.uint32 and m.material_ids.shape == (len(m.indices),)


def test_cornell_is_z_up_metres(cornell):
    floor, _ = world_points(cornell, "floor")
    ceiling, _ = world_points(cornell, "ceiling")
    np.testing.assert_allclose(floor[:, 2], 0.0, atol=1e-6)
    np.testing.assert_allclose(ceiling[:, 2], 0.5488, atol=1e-6)
    everything = np.vstack([world_points(cornell, m.name)[0] for m in cornell.meshes])
    np.testing.assert_allclose(everything.min(0), [0.0, -0.5592, 0.0], atol=1e-6)
    np.testing.assert_allclose(everything.max(0), [0.556, 0.0, 0.5488], atol=1e-6)
    # Walls face into the box; the floor faces up.
    _, tris = world_points(cornell, "floor")
    np.testing.assert_allclose(face_normals(tris), [[0, 0, 1]] * 2, atol=1e-6)


def test_cornell_light(cornell):
    light = material(cornell, "light")
    assert light["emission"] == [17.0, 12.0, 4.0]
    assert light["base_color"] == [0.0, 0.0, 0.0]
    pts, tris = world_points(cornell, "light")
    np.testing.assert_allclose(pts[:, 2], 0.5487, atol=1e-6)
    np.testing.assert_allclose(face_normals(tris), [[0, 0, -1]] * 2, atol=1e-6)  # CCW side faces down
    assert material(cornell, "left_wall")["base_color"] == [0.63, 0.065, 0.05]
    assert material(cornell, "right_wall")["base_color"] == [0.14, 0.45, 0.091]
    assert material(cornell, "floor")["base_color"] == [0.725, 0.71, 0.68]
    assert "emission" not in material(cornell, "floor")


def test_cornell_camera(cornell):
    cam = cornell.camera
    assert cam["type"] == "pinhole" and cam["fov_axis"] == "x"
    assert cam["fov"] == pytest.approx(math.degrees(2 * math.atan(25 / 70)), abs=1e-6)
    assert cam["fov"] == pytest.approx(39.31, abs=0.01)
    m = np.asarray(cam["transform"])
    assert m.shape == (4, 4) and m.dtype == np.float64
    np.testing.assert_allclose(m[:3, 3], [0.278, 0.8, 0.273], atol=1e-9)  # (278, 273, -800) mm, Y-up
    np.testing.assert_allclose(-m[:3, 2], [0, -1, 0], atol=1e-9)  # looks into the box (+z in Y-up)
    np.testing.assert_allclose(m[:3, 1], [0, 0, 1], atol=1e-9)  # up is +Z
    np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-9)  # no scale
    assert cam["shift"] == [0.0, 0.0]


def test_furnace(furnace):
    assert furnace.warnings == []
    (m,) = furnace.meshes
    assert len(m.indices) == 64 * 2 + 64 * 30 * 2  # pole fans + quads, triangulated
    p, tris = world_points(furnace, "sphere")
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-6)
    inward = np.einsum("ij,ij->i", face_normals(tris), tris.mean(1))
    assert (inward < 0).all()
    (name, mat), = furnace.materials
    assert mat == {"type": "diffuse", "base_color": [0.8] * 3, "emission": [0.5] * 3}
    assert furnace.camera["fov"] == pytest.approx(60.0, abs=1e-5)
    np.testing.assert_allclose(np.asarray(furnace.camera["transform"])[:3, 3], 0.0, atol=1e-12)


def test_furnace_documents_the_answer(scenes_dir):
    from pxr import Usd

    stage = Usd.Stage.Open(str(scenes_dir / "furnace.usda"))
    assert stage.GetRootLayer().customLayerData["penumbra:analytic_radiance"] == 2.5
    assert "2.5" in stage.GetRootLayer().documentation


def test_generated_scenes_are_up_to_date(scenes_dir, tmp_path):
    spec = importlib.util.spec_from_file_location("generate", scenes_dir / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    for name, write in (("cornell-box.usda", gen.write_cornell), ("furnace.usda", gen.write_furnace)):
        write(tmp_path / name)
        assert (tmp_path / name).read_text() == (scenes_dir / name).read_text(), f"run `make scenes` ({name})"


# -- triangulation and primvars -----------------------------------------------


def test_triangulate_fans():
    tri_face, corners = triangulate(np.array([3, 4, 5]))
    assert tri_face.tolist() == [0, 1, 1, 2, 2, 2]
    assert corners.tolist() == [[0, 1, 2], [3, 4, 5], [3, 5, 6], [7, 8, 9], [7, 9, 10], [7, 10, 11]]
    _, flipped = triangulate(np.array([4]), flip=True)
    assert flipped.tolist() == [[0, 2, 1], [0, 3, 2]]
    tri_face, _ = triangulate(np.array([3, 4, 3]), holes=[1])
    assert tri_face.tolist() == [0, 2]


PENTAGON = """
def Mesh "poly"
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1.5, 1, 0), (0.5, 1.5, 0), (-0.5, 1, 0), (0, -1, 0)]
    int[] faceVertexCounts = [5, 3]
    int[] faceVertexIndices = [0, 1, 2, 3, 4, 1, 0, 5]
    normal3f[] normals = [(0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1)] (
        interpolation = "faceVarying"
    )
    texCoord2f[] primvars:st = [(0, 0), (1, 1)] (
        interpolation = "uniform"
    )
    uniform token orientation = "%s"
}
"""


@pytest.mark.parametrize("orientation", ["rightHanded", "leftHanded"])
def test_polygons_and_primvars(usda, orientation):
    d = read_usd(usda(PENTAGON % orientation))
    (m,) = d.meshes
    assert m.indices.shape == (4, 3)  # pentagon -> 3, triangle -> 1
    assert m.normals.shape == (4, 3, 3) and m.uvs.shape == (4, 3, 2)
    np.testing.assert_array_equal(m.uvs[:3], 0.0)  # uniform: the pentagon's value on every corner
    np.testing.assert_array_equal(m.uvs[3], 1.0)
    tris = m.positions[m.indices]
    nz = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])[:, 2]
    # Pentagon is CCW seen from +z; leftHanded flips the winding so the front stays consistent.
    assert (nz[:3] > 0).all() if orientation == "rightHanded" else (nz[:3] < 0).all()


def test_vertex_normals_primvar_and_indexed_st(usda):
    d = read_usd(usda("""
def Mesh "quad"
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    normal3f[] primvars:normals = [(0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1)] (interpolation = "vertex")
    texCoord2f[] primvars:st = [(0, 0), (1, 0)] (interpolation = "faceVarying")
    int[] primvars:st:indices = [0, 1, 1, 0]
}"""))
    (m,) = d.meshes
    assert m.normals.shape == (4, 3) and m.uvs.shape == (2, 3, 2)
    np.testing.assert_array_equal(m.uvs[0], [[0, 0], [1, 0], [1, 0]])


def test_units_up_axis_and_xforms(usda):
    d = read_usd(usda("""
def Xform "parent"
{
    double3 xformOp:translate = (0, 0, 100)
    uniform token[] xformOpOrder = ["xformOp:translate"]
    def Mesh "tri"
    {
        point3f[] points = [(0, 0, 0), (100, 0, 0), (0, 100, 0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
    }
}""", up="Y", mpu=0.01))
    p, tris = world_points(d, "tri")
    # cm -> m; Y-up (x, y, z) -> Z-up (x, -z, y): translate (0, 0, 1 m) -> (0, -1, 0).
    np.testing.assert_allclose(p, [[0, -1, 0], [1, -1, 0], [0, -1, 1]], atol=1e-12)
    np.testing.assert_allclose(face_normals(tris), [[0, -1, 0]], atol=1e-12)  # +Z(Y-up) -> -Y
    assert d.meshes[0].positions.max() == 100  # meshes stay in local space


def test_missing_meters_per_unit_is_a_warning(tmp_path):
    path = tmp_path / "nounits.usda"
    path.write_text('#usda 1.0\n(\n    upAxis = "Z"\n)\n')
    assert any("metersPerUnit" in w for w in read_usd(path).warnings)


# -- materials ----------------------------------------------------------------


def test_default_material_created_once(usda):
    tri = """
def Mesh "%s"
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
}"""
    d = read_usd(usda(tri % "a" + tri % "b"))
    assert d.materials == [("default", {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]})]
    assert [m.material_ids.tolist() for m in d.meshes] == [[0], [0]]


def test_double_sided_meshes_emit_from_both_faces(usda):
    d = read_usd(usda("""
def Material "glow"
{
    token outputs:surface.connect = </glow/pbr.outputs:surface>
    def Shader "pbr"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:emissiveColor = (1, 2, 3)
        token outputs:surface
    }
}
def Mesh "one" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    rel material:binding = </glow>
}
def Mesh "two" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    uniform bool doubleSided = 1
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    rel material:binding = </glow>
}"""))
    mats = [d.materials[int(m.material_ids[0])] for m in d.meshes]
    assert [name for name, _ in mats] == ["/glow", "/glow:two_sided"]
    assert "emission_two_sided" not in mats[0][1] and mats[1][1]["emission_two_sided"] is True
    assert {k: v for k, v in mats[1][1].items() if k != "emission_two_sided"} == mats[0][1]
    only_two = read_usd(usda("""
def Material "glow"
{
    token outputs:surface.connect = </glow/pbr.outputs:surface>
    def Shader "pbr"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:emissiveColor = (1, 2, 3)
        token outputs:surface
    }
}
def Mesh "two" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    uniform bool doubleSided = 1
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    rel material:binding = </glow>
}""", name="two.usda"))
    assert [name for name, _ in only_two.materials] == ["/glow:two_sided"]  # the unused one-sided original goes
    assert only_two.meshes[0].material_ids.tolist() == [0]


def test_geom_subset_materials(usda):
    d = read_usd(usda("""
def Material "red"
{
    token outputs:surface.connect = </red/pbr.outputs:surface>
    def Shader "pbr"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (1, 0, 0)
        token outputs:surface
    }
}
def Material "glow"
{
    token outputs:surface.connect = </glow/pbr.outputs:surface>
    def Shader "pbr"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:emissiveColor = (2, 3, 4)
        float inputs:metallic = 1
        token outputs:surface
    }
}
def Mesh "strip" (prepend apiSchemas = ["MaterialBindingAPI"])
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0), (2, 1, 0)]
    int[] faceVertexCounts = [4, 4]
    int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 5, 2]
    rel material:binding = </red>
    def GeomSubset "second" (prepend apiSchemas = ["MaterialBindingAPI"])
    {
        uniform token elementType = "face"
        uniform token familyName = "materialBind"
        int[] indices = [1]
        rel material:binding = </glow>
    }
}"""))
    (m,) = d.meshes
    names = [d.materials[i][0] for i in m.material_ids]
    assert names == ["/red", "/red", "/glow", "/glow"]
    glow = dict(d.materials)["/glow"]
    assert glow["emission"] == [2.0, 3.0, 4.0]
    assert glow["base_color"] == pytest.approx([0.18] * 3)  # UsdPreviewSurface default
    assert glow["type"] == "conductor" and glow["roughness"] == 0.5  # metallic 1, default roughness
    assert dict(d.materials)["/red"] == {"type": "diffuse", "base_color": [1.0, 0.0, 0.0]}
    assert len(d.warnings) == 1 and d.warnings[0].startswith("stage has no camera; rendering from a camera framing")


# -- materials: MaterialX (OpenPBR, Standard Surface) and UsdPreviewSurface ---------

DATA = Path(__file__).resolve().parent / "data"
BLENDER = DATA / "blender-5.0.1-principled.usda"  # bpy 5.0.1 export, see data/make_blender_fixture.py

BLENDER_MATERIALS = {
    "/root/_materials/Metal": {"type": "conductor", "base_color": [0.9, 0.6, 0.2], "roughness": 0.2},
    "/root/_materials/Plastic": {
        "type": "principled", "base_color": [0.8, 0.8, 0.8], "metallic": 0.0, "roughness": 0.5, "ior": 1.5,
        "specular_ior_level": 0.5, "transmission": 0.0, "coat": 0.0, "coat_roughness": 0.03, "anisotropic": 0.0},
    "/root/_materials/Glass": {
        "type": "dielectric", "ior": 1.45, "roughness": 0.0, "thin_walled": False,
        "transmission_color": [1.0, 1.0, 1.0]},
    # Blender meshes are doubleSided: their emission is two-sided, as in Cycles.
    "/root/_materials/Glow:two_sided": {
        "type": "principled", "base_color": [0.1, 0.2, 0.3], "metallic": 0.0, "roughness": 0.7, "ior": 1.5,
        "specular_ior_level": 0.25, "transmission": 0.0, "coat": 0.5, "coat_roughness": 0.1, "anisotropic": 0.0,
        "emission": [4.0, 2.0, 1.0], "alpha": 0.5, "emission_two_sided": True},
}


def test_blender_export_reads_openpbr():
    """Blender 5.0.1's export (OpenPBR next to UsdPreviewSurface): the OpenPBR side is read."""
    d = read_usd(BLENDER)
    assert dict(d.materials) == BLENDER_MATERIALS
    # The only warning is Blender's colour-temperature flag on every light (an exporter quirk, undone).
    assert len(d.warnings) == 1 and d.warnings[0].startswith("Blender v5.0.1 export: every light has "
                                                             "enableColorTemperature = 1")
    by_name = {m.name: [d.materials[i][0].rsplit("/", 1)[1] for i in m.material_ids] for m in d.meshes}
    assert by_name["/root/MetalObj/Cube"] == ["Metal"] * 6 + ["Plastic"] * 6  # Blender's GeomSubsets
    assert set(by_name["/root/GlassObj/Cube_001"]) == {"Glass"}
    (name, light), = d.lights
    assert light["type"] == "sphere" and light["radius"] == pytest.approx(0.1)
    # Blender's 100 W point light: normalized SphereLight of intensity 100/pi.
    power = math.pi * light["radiance"][0] * 4 * math.pi * light["radius"] ** 2
    assert power == pytest.approx(100.0, rel=1e-5)


def test_blender_export_without_materialx(tmp_path):
    """Blender's default export (UsdPreviewSurface only): what survives of the same materials."""
    text = "\n".join(ln for ln in BLENDER.read_text().splitlines() if "outputs:mtlx:surface" not in ln)
    path = tmp_path / "preview.usda"
    path.write_text(text)
    mats = dict(read_usd(path).materials)
    assert mats["/root/_materials/Metal"] == BLENDER_MATERIALS["/root/_materials/Metal"]
    assert mats["/root/_materials/Glow:two_sided"] == BLENDER_MATERIALS["/root/_materials/Glow:two_sided"]
    glass = mats["/root/_materials/Glass"]  # no transmission in UsdPreviewSurface: a glossy white surface
    assert glass["type"] == "principled" and glass["transmission"] == 0.0 and glass["ior"] == 1.45
    assert glass["roughness"] == 0.0
    # roughness 0.5 / ior 1.5 are UsdPreviewSurface's defaults: nothing says "specular", so Lambert.
    assert mats["/root/_materials/Plastic"] == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}


def _material_scene(usda, shaders: str, mtlx: Optional[str] = "OpenPBR", preview: Optional[str] = None):
    """One triangle bound to /M, whose shaders are given as USD text."""
    outputs = ""
    if mtlx:
        outputs += f"    token outputs:mtlx:surface.connect = </M/{mtlx}.outputs:out>\n"
    if preview:
        outputs += f"    token outputs:surface.connect = </M/{preview}.outputs:surface>\n"
    return usda(f"""
def Material "M"
{{
{outputs}{shaders}
}}
def Mesh "tri" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    rel material:binding = </M>
}}""")


def _read_one(path):
    d = read_usd(path)
    (name, mat), = d.materials
    return mat, [w for w in d.warnings if not w.startswith("stage has no camera")]


def _openpbr(inputs: str, name="OpenPBR") -> str:
    return f"""
    def Shader "{name}"
    {{
        uniform token info:id = "ND_open_pbr_surface_surfaceshader"
{inputs}
        token outputs:out
    }}"""


PREVIEW_RED = """
    def Shader "Preview"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (1, 0, 0)
        token outputs:surface
    }"""


def test_openpbr_defaults(usda):
    mat, warnings = _read_one(_material_scene(usda, _openpbr("")))
    assert warnings == []
    assert mat == {"type": "principled", "base_color": [0.8, 0.8, 0.8], "metallic": 0.0, "roughness": 0.3,
                   "ior": 1.5, "specular_ior_level": 0.5, "transmission": 0.0, "coat": 0.0, "coat_roughness": 0.0,
                   "anisotropic": 0.0}


@pytest.mark.parametrize("inputs, expected", [
    # base_weight scales base_color; full metalness is a conductor
    ("float inputs:base_weight = 0.5\n color3f inputs:base_color = (1, 0.8, 0.6)\n float inputs:base_metalness = 1\n"
     "float inputs:specular_roughness = 0.1\n float inputs:specular_roughness_anisotropy = 0.5",
     {"type": "conductor", "base_color": [0.5, 0.4, 0.3], "roughness": 0.1, "anisotropic": 0.5}),
    # full transmission is a dielectric; the tint is per crossing (square root)
    ("float inputs:transmission_weight = 1\n color3f inputs:transmission_color = (0.81, 0.64, 1)\n"
     "float inputs:specular_ior = 1.33\n float inputs:specular_roughness = 0",
     {"type": "dielectric", "ior": 1.33, "roughness": 0.0, "thin_walled": False,
      "transmission_color": [0.9, 0.8, 1.0]}),
    # thin-walled: one crossing, the colour itself
    ("float inputs:transmission_weight = 1\n color3f inputs:transmission_color = (0.81, 0.64, 1)\n"
     "bool inputs:geometry_thin_walled = 1",
     {"type": "dielectric", "ior": 1.5, "roughness": 0.3, "thin_walled": True,
      "transmission_color": [0.81, 0.64, 1.0]}),
    # no specular at all: Lambert; emission = luminance x colour; opacity = coverage
    ("float inputs:specular_weight = 0\n color3f inputs:base_color = (0.5, 0.5, 0.5)\n"
     "float inputs:emission_luminance = 3\n color3f inputs:emission_color = (1, 0.5, 0)\n"
     "float inputs:geometry_opacity = 0.25",
     {"type": "diffuse", "base_color": [0.5, 0.5, 0.5], "emission": [3.0, 1.5, 0.0], "alpha": 0.25}),
    # partial metal + transmission + coat: principled; coat_ior kept when not 1.5
    ("float inputs:base_metalness = 0.5\n float inputs:transmission_weight = 0.25\n"
     "color3f inputs:transmission_color = (0.8, 0.8, 0.8)\n float inputs:coat_weight = 1\n"
     "float inputs:coat_roughness = 0.2\n float inputs:coat_ior = 1.6\n float inputs:specular_weight = 1.5",
     {"type": "principled", "base_color": [0.8, 0.8, 0.8], "metallic": 0.5, "roughness": 0.3, "ior": 1.5,
      "specular_ior_level": 0.75, "transmission": 0.25, "coat": 1.0, "coat_roughness": 0.2, "anisotropic": 0.0,
      "coat_ior": 1.6}),
])
def test_openpbr_mapping(usda, inputs, expected):
    body = "\n".join("        " + ln.strip() for ln in inputs.splitlines())
    mat, warnings = _read_one(_material_scene(usda, _openpbr(body)))
    assert warnings == []
    assert mat == expected


def test_materialx_preferred_and_preview_fallback(usda):
    both = _material_scene(usda, _openpbr("        float inputs:base_metalness = 1") + PREVIEW_RED,
                           preview="Preview")
    mat, warnings = _read_one(both)
    assert mat["type"] == "conductor" and warnings == []
    only_preview = _material_scene(usda, PREVIEW_RED, mtlx=None, preview="Preview")
    assert _read_one(only_preview) == ({"type": "diffuse", "base_color": [1.0, 0.0, 0.0]}, [])


def test_unknown_materialx_shader_falls_back_with_a_warning(usda):
    gltf = """
    def Shader "Gltf"
    {
        uniform token info:id = "ND_gltf_pbr_surfaceshader"
        token outputs:out
    }"""
    mat, warnings = _read_one(_material_scene(usda, gltf + PREVIEW_RED, mtlx="Gltf", preview="Preview"))
    assert mat == {"type": "diffuse", "base_color": [1.0, 0.0, 0.0]}
    assert len(warnings) == 1 and "ND_gltf_pbr_surfaceshader" in warnings[0] and "UsdPreviewSurface" in warnings[0]
    d = read_usd(_material_scene(usda, gltf, mtlx="Gltf"))
    assert d.materials[0][1] == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}  # the default grey
    assert any("/M:" in w and "default grey" in w for w in d.warnings)


def test_standard_surface(usda):
    shader = """
    def Shader "Std"
    {
        uniform token info:id = "ND_standard_surface_surfaceshader"
        float inputs:base = 1
        color3f inputs:base_color = (0.2, 0.4, 0.6)
        float inputs:specular_roughness = 0.4
        float inputs:specular_IOR = 1.4
        float inputs:coat = 0.5
        float inputs:emission = 2
        color3f inputs:emission_color = (1, 1, 0.5)
        color3f inputs:opacity = (0.5, 0.5, 0.5)
        token outputs:out
    }"""
    mat, warnings = _read_one(_material_scene(usda, shader, mtlx="Std"))
    assert warnings == []
    assert mat == {"type": "principled", "base_color": [0.2, 0.4, 0.6], "metallic": 0.0, "roughness": 0.4,
                   "ior": 1.4, "specular_ior_level": 0.5, "transmission": 0.0, "coat": 0.5, "coat_roughness": 0.1,
                   "anisotropic": 0.0, "emission": [2.0, 2.0, 1.0], "alpha": 0.5}
    glass = shader.replace("float inputs:coat = 0.5", "float inputs:transmission = 1")
    mat, _ = _read_one(_material_scene(usda, glass, mtlx="Std"))
    assert mat["type"] == "dielectric" and mat["ior"] == 1.4 and mat["alpha"] == 0.5


def test_connections_through_node_graphs_and_constants(usda):
    """Values reached through a NodeGraph interface input and an ND_constant node are read; textures warn."""
    shaders = _openpbr("""        color3f inputs:base_color.connect = </M/Graph.outputs:color>
        float inputs:base_metalness.connect = </M.inputs:metal>
        float inputs:specular_roughness.connect = </M/Tex.outputs:out>
        float3 inputs:geometry_tangent.connect = </M/Graph.outputs:tangent>""") + """
    float inputs:metal = 1
    def NodeGraph "Graph"
    {
        color3f outputs:color.connect = </M/Graph/const.outputs:out>
        float3 outputs:tangent.connect = </M/Graph/tangent.outputs:out>
        def Shader "const"
        {
            uniform token info:id = "ND_constant_color3"
            color3f inputs:value = (0.25, 0.5, 0.75)
            color3f outputs:out
        }
        def Shader "tangent"
        {
            uniform token info:id = "ND_tangent_vector3"
            float3 outputs:out
        }
    }
    def Shader "Tex"
    {
        uniform token info:id = "ND_image_float"
        asset inputs:file = @rough.png@
        float outputs:out
    }"""
    mat, warnings = _read_one(_material_scene(usda, shaders))
    assert mat == {"type": "conductor", "base_color": [0.25, 0.5, 0.75], "roughness": 0.3}  # default roughness
    # the roughness texture is read (its file is missing here: one warning naming it)
    assert len(warnings) == 1 and "rough.png" in warnings[0] and "not found" in warnings[0], warnings
    assert "keeps its constant specular_roughness" in warnings[0]


@pytest.mark.parametrize("inputs, expected", [
    ("float inputs:opacity = 0.3", {"type": "diffuse", "base_color": [0.18] * 3, "alpha": 0.3}),
    ("float inputs:opacity = 0.3\n float inputs:opacityThreshold = 0.5",
     {"type": "diffuse", "base_color": [0.18] * 3, "alpha": 0.0}),
    ("float inputs:opacity = 0.7\n float inputs:opacityThreshold = 0.5", {"type": "diffuse", "base_color": [0.18] * 3}),
    ("float inputs:opacity = 0.1\n float inputs:ior = 1.5\n float inputs:roughness = 0.5",  # defaults: no specular
     {"type": "diffuse", "base_color": [0.18] * 3, "alpha": 0.1}),
    ("float inputs:roughness = 0.2",
     {"type": "principled", "base_color": [0.18] * 3, "metallic": 0.0, "roughness": 0.2, "ior": 1.5,
      "specular_ior_level": 0.5, "transmission": 0.0, "coat": 0.0, "coat_roughness": 0.01, "anisotropic": 0.0}),
    ("float inputs:metallic = 0.5\n float inputs:clearcoat = 1\n float inputs:clearcoatRoughness = 0.2",
     {"type": "principled", "base_color": [0.18] * 3, "metallic": 0.5, "roughness": 0.5, "ior": 1.5,
      "specular_ior_level": 0.5, "transmission": 0.0, "coat": 1.0, "coat_roughness": 0.2, "anisotropic": 0.0}),
    # specular workflow: black specular is Lambert (the Cornell box); F0 0.04 at ior 1.5 is level 0.5
    ("int inputs:useSpecularWorkflow = 1\n color3f inputs:specularColor = (0, 0, 0)\n float inputs:roughness = 1",
     {"type": "diffuse", "base_color": [0.18] * 3}),
    ("int inputs:useSpecularWorkflow = 1\n color3f inputs:specularColor = (0.04, 0.04, 0.04)",
     {"type": "principled", "base_color": [0.18] * 3, "metallic": 0.0, "roughness": 0.5, "ior": 1.5,
      "specular_ior_level": 0.5, "transmission": 0.0, "coat": 0.0, "coat_roughness": 0.01, "anisotropic": 0.0}),
])
def test_preview_surface_mapping(usda, inputs, expected):
    body = "\n".join("        " + ln.strip() for ln in inputs.splitlines())
    shader = f"""
    def Shader "Preview"
    {{
        uniform token info:id = "UsdPreviewSurface"
{body}
        token outputs:surface
    }}"""
    mat, warnings = _read_one(_material_scene(usda, shader, mtlx=None, preview="Preview"))
    assert warnings == []
    assert mat == expected


def test_preview_texture_and_unsupported_warn(usda):
    shader = """
    def Shader "Preview"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/Tex.outputs:rgb>
        normal3f inputs:normal.connect = </M/Tex.outputs:rgb>
        token outputs:surface
    }
    def Shader "Tex"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @albedo.png@
        float3 outputs:rgb
    }"""
    mat, warnings = _read_one(_material_scene(usda, shader, mtlx=None, preview="Preview"))
    assert mat == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}  # missing texture: mid grey
    assert len(warnings) == 2
    assert warnings[0].startswith("/M: texture file albedo.png") and "not found" in warnings[0]
    assert "/M:" in warnings[1] and "normal map" in warnings[1]


def test_out_of_range_values_are_clamped_and_named(usda):
    mat, warnings = _read_one(_material_scene(usda, _openpbr(
        "        color3f inputs:base_color = (2, 0.5, -1)\n        float inputs:specular_roughness = 1.5\n"
        "        float inputs:subsurface_weight = 0.5")))
    assert mat["base_color"] == [1.0, 0.5, 0.0] and mat["roughness"] == 1.0
    (w,) = warnings
    assert "base_color" in w and "roughness" in w and "subsurface_weight" in w


# -- lights and cameras -------------------------------------------------------


def test_lights(usda):
    d = read_usd(usda("""
def RectLight "rect"
{
    float inputs:width = 2
    float inputs:height = 0.5
    float inputs:intensity = 10
    float inputs:exposure = 1
    color3f inputs:color = (1, 0.5, 0.25)
    bool inputs:normalize = true
    double3 xformOp:scale = (2, 2, 2)
    uniform token[] xformOpOrder = ["xformOp:scale"]
}
def DiskLight "disk"
{
    float inputs:radius = 0.5
    float inputs:intensity = 3
}
def SphereLight "ball"
{
    float inputs:radius = 0.25
    float inputs:intensity = 4
    bool inputs:normalize = true
    double3 xformOp:translate = (1, 2, 3)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}
def SphereLight "bulb"
{
    float inputs:radius = 0.25
    float inputs:intensity = 5
    bool treatAsPoint = true
}
def SphereLight "bulb_normalized"
{
    float inputs:intensity = 5
    bool inputs:normalize = true
    float inputs:radius = 0
}"""))
    lights = dict(d.lights)
    rect = lights["/rect"]
    assert rect["type"] == "rect" and (rect["width"], rect["height"]) == (2.0, 0.5)
    np.testing.assert_allclose(rect["radiance"], np.array([1, 0.5, 0.25]) * 20 / (2 * 0.5 * 4))  # world area
    np.testing.assert_allclose(np.asarray(rect["transform"])[:3, :3], 2 * np.eye(3))
    assert rect["two_sided"] is False
    assert lights["/disk"]["type"] == "disk" and lights["/disk"]["radiance"] == [3.0, 3.0, 3.0]
    ball = lights["/ball"]
    assert ball["type"] == "sphere" and ball["position"] == [1, 2, 3] and ball["radius"] == 0.25
    np.testing.assert_allclose(ball["radiance"], [4 / (4 * math.pi * 0.0625)] * 3)
    assert lights["/bulb"] == {"type": "point", "position": [0, 0, 0], "intensity": [5.0, 5.0, 5.0]}
    # Normalized: the r -> 0 limit of a normalized sphere, whose intensity is I/4 W/sr at any radius.
    assert lights["/bulb_normalized"]["intensity"] == [1.25] * 3
    assert ball["radiance"][0] * math.pi * 0.25**2 == pytest.approx(4 / 4)  # the same I/4 W/sr for the sphere


def test_normalized_sphere_light_power_is_pi_intensity(usda):
    """A normalized SphereLight of intensity P/pi emits P watts at any radius (Blender's P W point light)."""
    body = "".join(f"""
def SphereLight "s{i}"
{{
    float inputs:intensity = {200 / math.pi!r}
    bool inputs:normalize = true
    float inputs:radius = {r}
    double3 xformOp:scale = (2, 2, 2)
    uniform token[] xformOpOrder = ["xformOp:scale"]
}}""" for i, r in enumerate([0, 0.01, 0.5]))
    d = read_usd(usda(body))
    powers = []
    for _, light in d.lights:
        if light["type"] == "point":
            powers.append(4 * math.pi * light["intensity"][0])
        else:
            powers.append(math.pi * light["radiance"][0] * 4 * math.pi * light["radius"] ** 2)
    assert [light["type"] for _, light in d.lights] == ["point", "sphere", "sphere"]
    assert powers == pytest.approx([200.0] * 3, rel=1e-6)


def test_cameras_thin_lens_ortho_and_render_settings(usda):
    cams = """
def Camera "persp"
{
    float focalLength = 50
    float horizontalAperture = 36
    float horizontalApertureOffset = 3.6
    float fStop = 2.8
    float focusDistance = 400
}
def Camera "ortho"
{
    token projection = "orthographic"
    float horizontalAperture = 100
}
"""
    d = read_usd(usda(cams, mpu=0.01))
    cam = d.camera
    assert any("2 cameras" in w for w in d.warnings)
    assert cam["type"] == "thin_lens"
    assert cam["fov"] == pytest.approx(math.degrees(2 * math.atan(18 / 50)))
    assert cam["focal_length"] == pytest.approx(0.05) and cam["fstop"] == pytest.approx(2.8)
    assert cam["focus_distance"] == pytest.approx(4.0)
    assert cam["shift"] == pytest.approx([0.1, 0.0])
    settings = """
def Scope "Render"
{
    def RenderSettings "main"
    {
        rel camera = </ortho>
        uniform int2 resolution = (320, 200)
    }
}"""
    d = read_usd(usda(cams + settings, mpu=0.01))
    assert d.resolution == (320, 200)
    assert d.camera["type"] == "orthographic" and d.camera["ortho_size"] == pytest.approx(0.1)


# -- bad input ----------------------------------------------------------------

TRI = """
def Mesh "tri"
{
    point3f[] points = %s
    int[] faceVertexCounts = %s
    int[] faceVertexIndices = %s
}"""


def test_missing_file(tmp_path):
    path = tmp_path / "nope.usda"
    with pytest.raises(FileNotFoundError, match="nope.usda"):
        read_usd(path)


@pytest.mark.parametrize("text", ["this is not USD {", "#usda 1.0\ndef Mesh \"x\" {\n    point3f[] points = [(\n}\n"])
def test_garbage(tmp_path, text):
    path = tmp_path / "bad.usda"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"cannot open USD file .*bad\.usda: "):
        read_usd(path)


def test_binary_garbage(tmp_path):
    path = tmp_path / "bad.usdc"
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match="cannot open USD file"):
        read_usd(path)


@pytest.mark.parametrize(
    "points, counts, indices, message",
    [
        ("[(0, 0, 0), (1, 0, 0), (nan, 1, 0)]", "[3]", "[0, 1, 2]", "NaN or Inf"),
        ("[(0, 0, 0), (1, 0, 0), (0, inf, 0)]", "[3]", "[0, 1, 2]", "NaN or Inf"),
        ("[(0, 0, 0), (1, 0, 0), (0, 1, 0)]", "[3]", "[0, 1, 3]", "out of range"),
        ("[(0, 0, 0), (1, 0, 0), (0, 1, 0)]", "[3]", "[0, -1, 2]", "out of range"),
        ("[(0, 0, 0), (1, 0, 0), (0, 1, 0)]", "[4]", "[0, 1, 2]", "faceVertexCounts sum to 4"),
        ("[(0, 0, 0), (1, 0, 0), (0, 1, 0)]", "[3, 2]", "[0, 1, 2, 0, 1]", "need >= 3"),
    ],
)
def test_bad_meshes_raise_naming_the_prim(usda, points, counts, indices, message):
    with pytest.raises(ValueError, match=message) as e:
        read_usd(usda(TRI % (points, counts, indices)))
    assert "/tri" in str(e.value)


@pytest.mark.parametrize("points, counts", [("[]", "[]"), ("[(0, 0, 0)]", "[]"), ("[]", "[3]")])
def test_empty_mesh_is_a_warning(usda, points, counts):
    d = read_usd(usda(TRI % (points, counts, "[]")))
    assert d.meshes == [] and d.instances == []
    assert any("/tri" in w and "empty" in w for w in d.warnings)


def test_unsupported_prims_warn(usda):
    d = read_usd(usda("""
def Cube "box"
{
}
def CylinderLight "tube"
{
}
def PortalLight "portal"
{
}
def PointInstancer "scatter"
{
    def Mesh "proto"
    {
    }
}
def Xform "proto"
{
    def Mesh "m"
    {
        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
    }
}
def Xform "copy" (instanceable = true
    references = </proto>)
{
}
def Sphere "hidden"
{
    token visibility = "invisible"
}
def Sphere "guide"
{
    uniform token purpose = "guide"
}"""))
    for prim in ("/box", "/tube", "/portal", "/scatter"):
        assert sum(w.startswith(prim + ":") for w in d.warnings) == 1, (prim, d.warnings)
    assert not any("/hidden" in w or "/guide" in w or "/scatter/proto" in w or "/copy" in w for w in d.warnings)
    assert [m.name for m in d.meshes] == ["/proto/m", "/copy/m"]  # the instance reads its prototype
    assert any(w.startswith("stage has no camera") for w in d.warnings)


# -- building the engine scene --------------------------------------------------


def test_load_usd_builds_scene(scenes_dir):
    pytest.importorskip("penumbra._core")
    import penumbra

    scene, warnings = penumbra.load_usd(scenes_dir / "cornell-box.usda")
    assert warnings == []
    info = scene.info()
    assert isinstance(info, dict)
    got = {k: info[k] for k in ("meshes", "instances", "triangles", "materials", "lights", "camera")}
    assert got == {"meshes": 8, "instances": 8, "triangles": 32, "materials": 4, "lights": 0, "camera": True}
    scene, warnings = penumbra.load_usd(scenes_dir / "furnace.usda")
    assert warnings == []


@pytest.mark.parametrize("camera", ['float fStop = 2.8\n    float focusDistance = 4', 'token projection = "orthographic"'])
def test_engine_accepts_every_dict(usda, camera):
    """Lights, thin-lens / ortho cameras, per-vertex and per-corner primvars all build and render."""
    pytest.importorskip("penumbra._core")
    import penumbra

    path = usda("""
def RectLight "rect"
{
    float inputs:width = 2
    float inputs:height = 0.5
    bool inputs:normalize = true
    double3 xformOp:translate = (0, 0, 3)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}
def DiskLight "disk"
{
    float inputs:radius = 0.5
}
def SphereLight "ball"
{
    float inputs:radius = 0.25
}
def SphereLight "bulb"
{
    bool treatAsPoint = true
}
def Mesh "quad"
{
    point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    normal3f[] primvars:normals = [(0, 0, 1), (0, 0, 1), (0, 0, 1), (0, 0, 1)] (interpolation = "vertex")
    texCoord2f[] primvars:st = [(0, 0), (1, 0)] (interpolation = "faceVarying")
    int[] primvars:st:indices = [0, 1, 1, 0]
}
def Camera "cam"
{
    %s
    double3 xformOp:translate = (0.5, 0.5, 5)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}""" % camera)
    scene, warnings = penumbra.load_usd(path)
    assert warnings == []
    info = scene.info()
    assert (info["lights"], info["meshes"], info["triangles"]) == (4, 1, 2)
    res = penumbra.render(scene, "pt", spp=2, size=(8, 8))
    assert res.image.shape == (8, 8, 4) and np.isfinite(res.image).all()


def test_blender_export_renders():
    """Every engine material dict of the Blender fixture builds and renders."""
    import penumbra

    d = read_usd(BLENDER)
    probe = penumbra.Scene()
    for name, mat in d.materials:
        probe.add_material(name, mat)
    res = penumbra.render(d.build(), "pt", spp=2, size=(16, 12))
    assert res.image.shape == (12, 16, 4) and np.isfinite(res.image).all()
