"""Write the USD test scenes next to this file (``make scenes``).

* ``cornell-box.usda``: the measured Cornell box (Cornell University Program of
  Computer Graphics, "Cornell Box Data", millimetres), written as a Y-up stage
  with metersPerUnit = 0.001 so that the loader's unit and axis conversion is
  exercised. Every quad stays a 4-sided face (the loader triangulates).
* ``furnace.usda``: a white-furnace test. A closed sphere of radius 1 m, faces
  facing inward, diffuse albedo 0.8 and emission 0.5 on the inner side, camera at
  the centre. Every pixel's radiance is exactly 0.5 / (1 - 0.8) = 2.5.
* ``light-box.usda``: a 5 x 4 x 3 m diffuse room (albedo 0.75) whose only lamp is
  a 0.5 x 0.5 m quad 30 cm under the ceiling, emitting radiance 100 upward only
  (78.5 W), its back black; the camera is inside. All visible light has bounced.
* ``pool.usda``: a basin 4 x 4 m, 1.5 m deep, floor and walls a 25 cm checker of
  diffuse tiles 0.8 / 0.5 (one mesh, two GeomSubsets); water 0.2 m below the rim,
  a 128 x 128-cell grid with waves (two crossing sines of wavelength 0.5 m, peak
  amplitude 2 cm), smooth dielectric IOR 1.33; a 200 W point light 2.5 m above
  the water, off-centre; a pinhole camera above the water looking down at the
  floor through it. ``pool-sphere.usda`` sublayers it and makes the light a sphere
  of radius 5 cm, same power.
* ``glass-sphere.usda``: a glass sphere (IOR 1.5, radius 0.5 m) on a diffuse floor
  (0.8), a 200 W point light; ``glass-sphere-small-light.usda`` sublayers it with
  a sphere light of radius 5 cm, same power.
* ``sunlit-room.usda``: a 6 x 4 x 3 m diffuse room (floor 0.6, walls 0.7, ceiling
  0.8, boxes 0.65 and one 0.8 / 0.65 / 0.6) with a 1.5 x 1.2 m window in the +y
  wall; a sun (DistantLight, angle 0.5 deg, 8 W/m2, 38 deg above the horizon) shines
  through it onto the floor, and a dim constant sky (DomeLight, radiance 0.4)
  lights the window; three boxes make tight corners against the walls beside open
  floor (irradiance caching: record density adapts).
* ``bathroom.usda``: a 3 x 3 x 2.5 m room, diffuse walls and floor, a mirror
  (smooth conductor, reflectance 0.95) on one wall; the only light a 10 W sphere
  light of radius 1 cm inside a glass shell (outer radius 10 cm, 5 mm thick, IOR
  1.5) hanging from the ceiling on a cord; the camera looks at the mirror.
* ``lamp-fixture.usda``: a 4 x 4 x 2.5 m room lit only by a 40 W sphere light
  inside a closed diffuse box under the ceiling with a 5 mm slit in its bottom;
  the camera looks at a far corner (Metropolis photon tracing's case).
* ``materials.usda``: six spheres (radius 0.42 m) in a 3 x 2 grid — diffuse,
  rough (0.3) and smooth (0.02) metal, rough (0.2, IOR 1.45) and smooth (IOR 1.5)
  glass, OpenPBR defaults as Blender's Principled defaults — under a constant
  white sky (DomeLight, radiance 1), a grey floor below them, an orthographic
  camera 3.2 m wide, 64 x 64: the Blender scene of
  ``tests/blender/scenes.py: materials_scene``, whose Cycles render is
  committed (``tests/refs/materials-64-cycles.exr``).

Glass, water and the mirror are OpenPBR MaterialX shaders
(``outputs:mtlx:surface``) with a UsdPreviewSurface fallback on
``outputs:surface`` for viewers without MaterialX; diffuse and emissive
materials are UsdPreviewSurface only.

Lights. Every light is a ``SphereLight`` with ``inputs:normalize = true`` and
``inputs:intensity = P / pi`` for a power of P watts: normalized, its radiance is
I / (4 pi r^2), so its power is pi * radiance * 4 pi r^2 = pi I = P whatever its
radius; a point light (``radius = 0``, ``treatAsPoint = true``) is the r -> 0
limit, intensity I / 4 = P / (4 pi) W/sr (penumbra.usd reads both so). This is
also how Blender 5 writes a P W point light.

Needs pxr (usd-core). Output is deterministic text meant to be committed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdRender, UsdShade

HERE = Path(__file__).resolve().parent

# --- Cornell box: Cornell's published vertex data (mm, Y up), one list of quads per object.
CORNELL = {
    "floor": [[(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)]],
    "ceiling": [[(556.0, 548.8, 0), (556.0, 548.8, 559.2), (0, 548.8, 559.2), (0, 548.8, 0)]],
    "back_wall": [[(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556.0, 548.8, 559.2)]],
    "right_wall": [[(0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)]],
    "left_wall": [[(552.8, 0, 0), (549.6, 0, 559.2), (556.0, 548.8, 559.2), (556.0, 548.8, 0)]],
    "short_block": [
        [(130.0, 165.0, 65.0), (82.0, 165.0, 225.0), (240.0, 165.0, 272.0), (290.0, 165.0, 114.0)],
        [(290.0, 0, 114.0), (290.0, 165.0, 114.0), (240.0, 165.0, 272.0), (240.0, 0, 272.0)],
        [(130.0, 0, 65.0), (130.0, 165.0, 65.0), (290.0, 165.0, 114.0), (290.0, 0, 114.0)],
        [(82.0, 0, 225.0), (82.0, 165.0, 225.0), (130.0, 165.0, 65.0), (130.0, 0, 65.0)],
        [(240.0, 0, 272.0), (240.0, 165.0, 272.0), (82.0, 165.0, 225.0), (82.0, 0, 225.0)],
    ],
    "tall_block": [
        [(423.0, 330.0, 247.0), (265.0, 330.0, 296.0), (314.0, 330.0, 456.0), (472.0, 330.0, 406.0)],
        [(423.0, 0, 247.0), (423.0, 330.0, 247.0), (472.0, 330.0, 406.0), (472.0, 0, 406.0)],
        [(472.0, 0, 406.0), (472.0, 330.0, 406.0), (314.0, 330.0, 456.0), (314.0, 0, 456.0)],
        [(314.0, 0, 456.0), (314.0, 330.0, 456.0), (265.0, 330.0, 296.0), (265.0, 0, 296.0)],
        [(265.0, 0, 296.0), (265.0, 330.0, 296.0), (423.0, 330.0, 247.0), (423.0, 0, 247.0)],
    ],
    # Just below the ceiling (548.8); CCW seen from below: its normal points down.
    "light": [[(343.0, 548.7, 227.0), (343.0, 548.7, 332.0), (213.0, 548.7, 332.0), (213.0, 548.7, 227.0)]],
}
CORNELL_MATERIAL = {
    "floor": "white", "ceiling": "white", "back_wall": "white", "short_block": "white",
    "tall_block": "white", "left_wall": "red", "right_wall": "green", "light": "light",
}
# name: (diffuseColor, emissiveColor)
CORNELL_LOOKS = {
    "white": ((0.725, 0.71, 0.68), (0, 0, 0)),
    "red": ((0.63, 0.065, 0.05), (0, 0, 0)),
    "green": ((0.14, 0.45, 0.091), (0, 0, 0)),
    "light": ((0, 0, 0), (17, 12, 4)),
}
FURNACE_ALBEDO, FURNACE_EMISSION = 0.8, 0.5
FURNACE_RADIANCE = 2.5  # = FURNACE_EMISSION / (1 - FURNACE_ALBEDO)
assert abs(FURNACE_RADIANCE - FURNACE_EMISSION / (1.0 - FURNACE_ALBEDO)) < 1e-12


def new_stage(path: Path, up: str, meters_per_unit: float, doc: str, data: dict) -> Usd.Stage:
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, up)
    UsdGeom.SetStageMetersPerUnit(stage, meters_per_unit)
    layer = stage.GetRootLayer()
    layer.documentation = doc
    layer.customLayerData = data
    root = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(root.GetPrim())
    return stage


def preview_material(stage, path: str, diffuse, emissive) -> UsdShade.Material:
    """A UsdPreviewSurface that is pure Lambert (specular workflow, no specular)."""
    mat = UsdShade.Material.Define(stage, path)
    sh = UsdShade.Shader.Define(stage, path + "/Surface")
    sh.CreateIdAttr("UsdPreviewSurface")
    sh.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*diffuse))
    sh.CreateInput("emissiveColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*emissive))
    sh.CreateInput("useSpecularWorkflow", Sdf.ValueTypeNames.Int).Set(1)
    sh.CreateInput("specularColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0, 0, 0))
    sh.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(1.0)
    mat.CreateSurfaceOutput().ConnectToSource(sh.ConnectableAPI(), "surface")
    return mat


def define_mesh(stage, path: str, points, counts, indices, material) -> UsdGeom.Mesh:
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr([Gf.Vec3f(*map(float, p)) for p in points])
    mesh.CreateFaceVertexCountsAttr([int(c) for c in counts])
    mesh.CreateFaceVertexIndicesAttr([int(i) for i in indices])
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    pts = np.asarray(points, dtype=float)
    mesh.CreateExtentAttr([Gf.Vec3f(*pts.min(0)), Gf.Vec3f(*pts.max(0))])
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(material)
    return mesh


def camera(stage, path: str, focal_length: float, aperture: float, translate, rotate_xyz):
    cam = UsdGeom.Camera.Define(stage, path)
    cam.CreateFocalLengthAttr(focal_length)
    cam.CreateHorizontalApertureAttr(aperture)
    cam.CreateVerticalApertureAttr(aperture)
    cam.AddTranslateOp().Set(Gf.Vec3d(*translate))
    cam.AddRotateXYZOp().Set(Gf.Vec3f(*rotate_xyz))
    return cam


def render_settings(stage, cam, width: int, height: int):
    settings = UsdRender.Settings.Define(stage, "/Render/Settings")
    settings.CreateResolutionAttr(Gf.Vec2i(width, height))
    settings.CreateCameraRel().SetTargets([cam.GetPath()])
    stage.SetMetadata("renderSettingsPrimPath", "/Render/Settings")


def principled_material(stage, path: str, color, roughness: float = 0.5, metallic: float = 0.0):
    """Blender's Principled defaults (IOR 1.5, specular level 0.5) with this colour, roughness, metalness."""
    return openpbr_material(
        stage, path,
        {"base_color": tuple(color), "specular_roughness": roughness, "specular_ior": 1.5, "base_metalness": metallic},
        {"diffuseColor": tuple(color), "roughness": roughness, "ior": 1.5, "metallic": metallic})


def write_cornell(path: Path, principled: bool = False):
    doc = (
        "The Cornell box, measured data from Cornell University's Program of Computer Graphics "
        "(mm, Y up). Light: emissive quad, radiance (17, 12, 4). Camera at (278, 273, -800) "
        "looking +z, 35 mm lens, 25 x 25 mm film (fov 39.31 deg). Generated by scenes/generate.py."
    )
    if principled:
        doc += " Variant: every surface but the light is Principled with Blender's defaults (roughness 0.5, IOR 1.5)."
    name = "cornell-box-principled" if principled else "cornell-box"
    stage = new_stage(path, UsdGeom.Tokens.y, 0.001, doc, {"penumbra:scene": name})

    def look(n, d, e):
        if principled and max(e) == 0:
            return principled_material(stage, f"/World/Looks/{n}", d)
        return preview_material(stage, f"/World/Looks/{n}", d, e)
    looks = {n: look(n, d, e) for n, (d, e) in CORNELL_LOOKS.items()}
    for name, quads in CORNELL.items():
        points = [p for quad in quads for p in quad]
        define_mesh(stage, f"/World/Geometry/{name}", points, [4] * len(quads),
                    range(len(points)), looks[CORNELL_MATERIAL[name]])
    # Lens and film in tenths of a scene unit (USD): 350 = 35 mm, 250 = 25 mm at 1 mm units.
    # The USD camera looks along its -Z; turning 180 deg about Y makes it look along +Z.
    cam = camera(stage, "/World/Camera", 350.0, 250.0, (278.0, 273.0, -800.0), (0.0, 180.0, 0.0))
    cam.CreateClippingRangeAttr(Gf.Vec2f(10.0, 100000.0))
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


def uv_sphere(radius: float, segments: int, rings: int):
    """A UV sphere whose faces point inward: triangle fans at the poles, quads between."""
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack(
        [np.outer(np.sin(theta), np.cos(phi)), np.outer(np.sin(theta), np.sin(phi)),
         np.repeat(np.cos(theta)[:, None], segments, 1)], axis=-1).reshape(-1, 3)
    points = np.vstack([[0, 0, 1], ring, [0, 0, -1]]) * radius
    top, bottom = 0, len(points) - 1
    j = np.arange(segments)
    jn = (j + 1) % segments
    faces = [[top, 1 + jn[k], 1 + j[k]] for k in range(segments)]  # clockwise seen from outside
    for r in range(rings - 2):
        a, b = 1 + r * segments, 1 + (r + 1) * segments
        faces += [[a + j[k], a + jn[k], b + jn[k], b + j[k]] for k in range(segments)]
    last = 1 + (rings - 2) * segments
    faces += [[bottom, last + j[k], last + jn[k]] for k in range(segments)]
    for f in faces:  # inward: (p1 - p0) x (p2 - p0) points to the centre
        p = points[f]
        assert np.dot(np.cross(p[1] - p[0], p[2] - p[0]), p.mean(0)) < 0
    return points, [len(f) for f in faces], [i for f in faces for i in f]


def write_furnace(path: Path):
    doc = (
        "White furnace: closed sphere, radius 1 m, faces inward, diffuse albedo 0.8, emission 0.5 "
        "(one-sided, into the sphere); camera at the centre, fov 60 deg. Analytic answer: every "
        "pixel has radiance 0.5 / (1 - 0.8) = 2.5. Generated by scenes/generate.py."
    )
    data = {"penumbra:scene": "furnace", "penumbra:analytic_radiance": FURNACE_RADIANCE}
    stage = new_stage(path, UsdGeom.Tokens.z, 1.0, doc, data)
    look = preview_material(stage, "/World/Looks/furnace", (FURNACE_ALBEDO,) * 3, (FURNACE_EMISSION,) * 3)
    points, counts, indices = uv_sphere(1.0, 64, 32)
    define_mesh(stage, "/World/Geometry/sphere", points, counts, indices, look)
    # fov 60 deg: aperture / focal length = 2 tan 30 deg. Looking along +Y (rotate 90 about X).
    focal = 50.0
    cam = camera(stage, "/World/Camera", focal, 2 * focal * math.tan(math.radians(30)),
                 (0.0, 0.0, 0.0), (90.0, 0.0, 0.0))
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.01, 100.0))
    render_settings(stage, cam, 64, 64)
    stage.GetRootLayer().Save()


# --- shared pieces for the new scenes -------------------------------------------------------------


def openpbr_material(stage, path: str, openpbr: dict, preview: dict) -> UsdShade.Material:
    """An OpenPBR MaterialX surface on ``outputs:mtlx:surface`` plus a UsdPreviewSurface fallback.

    ``openpbr``/``preview``: input name -> value (tuples are colours, bools stay bools, else floats).
    """
    mat = UsdShade.Material.Define(stage, path)
    mtlx = UsdShade.Shader.Define(stage, path + "/OpenPBR")
    mtlx.CreateIdAttr("ND_open_pbr_surface_surfaceshader")
    for name, value in sorted(openpbr.items()):
        _set_input(mtlx, name, value)
    mat.CreateSurfaceOutput("mtlx").ConnectToSource(mtlx.CreateOutput("out", Sdf.ValueTypeNames.Token))
    fallback = UsdShade.Shader.Define(stage, path + "/PreviewSurface")
    fallback.CreateIdAttr("UsdPreviewSurface")
    for name, value in sorted(preview.items()):
        _set_input(fallback, name, value)
    mat.CreateSurfaceOutput().ConnectToSource(fallback.ConnectableAPI(), "surface")
    return mat


def _set_input(shader, name, value):
    if isinstance(value, tuple):
        shader.CreateInput(name, Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*map(float, value)))
    elif isinstance(value, bool):
        shader.CreateInput(name, Sdf.ValueTypeNames.Bool).Set(value)
    elif isinstance(value, int):
        shader.CreateInput(name, Sdf.ValueTypeNames.Int).Set(value)
    else:
        shader.CreateInput(name, Sdf.ValueTypeNames.Float).Set(float(value))


def glass_material(stage, path: str, ior: float) -> UsdShade.Material:
    """Clear smooth glass / water: OpenPBR full transmission; the fallback is a glossy see-through surface."""
    return openpbr_material(
        stage, path,
        {"base_color": (1, 1, 1), "base_weight": 1.0, "specular_roughness": 0.0, "specular_ior": ior,
         "specular_weight": 1.0, "transmission_weight": 1.0, "transmission_color": (1, 1, 1)},
        {"diffuseColor": (1, 1, 1), "roughness": 0.0, "ior": ior, "opacity": 0.2},
    )


def mirror_material(stage, path: str, reflectance: float) -> UsdShade.Material:
    return openpbr_material(
        stage, path,
        {"base_color": (reflectance,) * 3, "base_weight": 1.0, "base_metalness": 1.0, "specular_roughness": 0.0,
         "specular_weight": 1.0},
        {"diffuseColor": (reflectance,) * 3, "metallic": 1.0, "roughness": 0.0},
    )


def point_light(stage, path: str, position, power: float, radius: float = 0.0) -> UsdLux.SphereLight:
    """A P W SphereLight: normalize on, intensity P / pi (module doc); radius 0 is a point light."""
    light = UsdLux.SphereLight.Define(stage, path)
    light.CreateIntensityAttr(power / math.pi)
    light.CreateNormalizeAttr(True)
    light.CreateRadiusAttr(float(radius))
    light.CreateTreatAsPointAttr(radius == 0.0)
    light.AddTranslateOp().Set(Gf.Vec3d(*position))
    return light


def look_at(stage, path: str, eye, target, fov_deg: float, up=(0.0, 0.0, 1.0)) -> UsdGeom.Camera:
    """A pinhole camera at ``eye`` looking at ``target`` (horizontal fov), 50 mm lens in metres (mpu 1)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = eye - target
    z /= np.linalg.norm(z)  # the camera looks along its -Z
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    cam = UsdGeom.Camera.Define(stage, path)
    focal = 0.5  # tenths of a scene unit: 50 mm
    aperture = 2.0 * focal * math.tan(math.radians(fov_deg) / 2.0)
    cam.CreateFocalLengthAttr(focal)
    cam.CreateHorizontalApertureAttr(aperture)
    cam.CreateVerticalApertureAttr(aperture)
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.01, 1000.0))
    rows = [[*x, 0.0], [*y, 0.0], [*z, 0.0], [*eye, 1.0]]
    rows = [[round(float(v), 9) + 0.0 for v in r] for r in rows]
    cam.AddTransformOp().Set(Gf.Matrix4d(rows))
    return cam


def quad(corners):
    """One face: 4 points, CCW seen from the side its normal points to."""
    return [tuple(map(float, c)) for c in corners]


def box_faces(lo, hi, inward: bool):
    """The 6 quads of an axis-aligned box; normals point inward (a room) or outward (a block)."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    faces = [  # outward CCW
        [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],  # bottom (-z)
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],  # top (+z)
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],  # front (-y)
        [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],  # back (+y)
        [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],  # left (-x)
        [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],  # right (+x)
    ]
    if inward:
        faces = [f[::-1] for f in faces]
    return [quad(f) for f in faces]


def define_quads(stage, path: str, quads, material) -> UsdGeom.Mesh:
    points = [p for q in quads for p in q]
    return define_mesh(stage, path, points, [4] * len(quads), range(len(points)), material)


def sphere_mesh(stage, path: str, center, radius: float, segments: int, rings: int, material,
                inward: bool = False) -> UsdGeom.Mesh:
    """A UV sphere with smooth (analytic) vertex normals; outward unless ``inward``."""
    points, counts, indices = uv_sphere(1.0, segments, rings)  # faces inward
    points = np.asarray(points, dtype=float)
    if not inward:
        indices = _reverse_faces(counts, indices)
    normals = points if not inward else -points
    mesh = define_mesh(stage, path, np.round(points * radius + np.asarray(center, float), 7), counts, indices,
                       material)
    mesh.CreateNormalsAttr([Gf.Vec3f(*map(float, n)) for n in np.round(normals, 6)])
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    return mesh


def _reverse_faces(counts, indices):
    out, k = [], 0
    for c in counts:
        out += list(indices[k:k + c])[::-1]
        k += c
    return out


def stage_for(path: Path, name: str, doc: str, data: Optional[dict] = None, sublayer: Optional[str] = None):
    """A Z-up, metre stage with the scene name in customLayerData; ``sublayer`` composes another file under it."""
    stage = Usd.Stage.CreateNew(str(path))
    layer = stage.GetRootLayer()
    if sublayer:
        layer.subLayerPaths.append(sublayer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    layer.documentation = doc + " Generated by scenes/generate.py."
    layer.customLayerData = {"penumbra:scene": name, **(data or {})}
    root = stage.OverridePrim("/World") if sublayer else UsdGeom.Xform.Define(stage, "/World").GetPrim()
    stage.SetDefaultPrim(root)
    return stage


# --- light-box ------------------------------------------------------------------------------------

LIGHT_BOX = {"size": (5.0, 4.0, 3.0), "albedo": 0.75, "lamp_size": 0.5, "lamp_below_ceiling": 0.3,
             "lamp_radiance": 100.0}


def write_light_box(path: Path):
    sx, sy, sz = LIGHT_BOX["size"]
    h, lamp_z = LIGHT_BOX["lamp_size"] / 2, sz - LIGHT_BOX["lamp_below_ceiling"]
    radiance = LIGHT_BOX["lamp_radiance"]
    power = math.pi * radiance * LIGHT_BOX["lamp_size"] ** 2
    doc = (f"Light box: a {sx:g} x {sy:g} x {sz:g} m diffuse room (albedo {LIGHT_BOX['albedo']:g}); the only "
           f"lamp is a {2 * h:g} x {2 * h:g} m quad {LIGHT_BOX['lamp_below_ceiling']:g} m under the ceiling "
           f"emitting radiance {radiance:g} upward only ({power:.1f} W), its back black. Every visible "
           "light path has bounced at least once (off the ceiling).")
    stage = stage_for(path, "light-box", doc, {"penumbra:light_power": round(power, 6)})
    walls = preview_material(stage, "/World/Looks/walls", (LIGHT_BOX["albedo"],) * 3, (0, 0, 0))
    lamp = preview_material(stage, "/World/Looks/lamp", (0, 0, 0), (radiance,) * 3)
    define_quads(stage, "/World/Geometry/room", box_faces((-sx / 2, -sy / 2, 0), (sx / 2, sy / 2, sz), True), walls)
    define_quads(stage, "/World/Geometry/lamp", [quad([(-h, -h, lamp_z), (h, -h, lamp_z), (h, h, lamp_z),
                                                       (-h, h, lamp_z)])], lamp)
    cam = look_at(stage, "/World/Camera", (2.1, -1.7, 1.3), (-1.2, 1.0, 2.0), 75.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


# --- pool -----------------------------------------------------------------------------------------

POOL = {"size": 4.0, "depth": 1.5, "tile": 0.25, "tiles": (0.8, 0.5), "water_below_rim": 0.2, "cells": 128,
        "amplitude": 0.02, "wavelength": 0.5, "ior": 1.33, "power": 200.0, "light_xy": (0.9, 0.6),
        "light_above_water": 2.5, "sphere_radius": 0.05}
# Two crossing waves (direction angle, phase), each of half the peak amplitude.
POOL_WAVES = ((0.35, 0.5), (1.9, 1.7))


def pool_height(x, y):
    """Water height relative to its mean level, and its gradient (dh/dx, dh/dy)."""
    k = 2 * math.pi / POOL["wavelength"]
    a = POOL["amplitude"] / len(POOL_WAVES)
    h, gx, gy = 0.0, 0.0, 0.0
    for angle, phase in POOL_WAVES:
        dx, dy = math.cos(angle), math.sin(angle)
        arg = k * (dx * x + dy * y) + phase
        h = h + a * np.sin(arg)
        gx = gx + a * k * dx * np.cos(arg)
        gy = gy + a * k * dy * np.cos(arg)
    return h, gx, gy


def pool_basin_quads():
    """The floor and four walls as tile quads facing into the basin, and whether each tile is light."""
    half, depth, t = POOL["size"] / 2, POOL["depth"], POOL["tile"]
    n, m = round(POOL["size"] / t), round(depth / t)
    quads, light = [], []
    for i in range(n):  # floor, facing up
        for j in range(n):
            x0, y0 = -half + i * t, -half + j * t
            quads.append(quad([(x0, y0, -depth), (x0 + t, y0, -depth), (x0 + t, y0 + t, -depth), (x0, y0 + t, -depth)]))
            light.append((i + j) % 2 == 0)
    for wall in range(4):  # walls, facing inward; u runs along the wall, v up from the floor
        for u in range(n):
            for v in range(m):
                a, b = -half + u * t, -half + (u + 1) * t
                z0, z1 = -depth + v * t, -depth + (v + 1) * t
                if wall == 0:  # y = -half, faces +y
                    q = [(a, -half, z0), (a, -half, z1), (b, -half, z1), (b, -half, z0)]
                elif wall == 1:  # y = +half, faces -y
                    q = [(a, half, z0), (a, half, z1), (b, half, z1), (b, half, z0)][::-1]
                elif wall == 2:  # x = -half, faces +x
                    q = [(-half, a, z0), (-half, a, z1), (-half, b, z1), (-half, b, z0)][::-1]
                else:  # x = +half, faces -x
                    q = [(half, a, z0), (half, a, z1), (half, b, z1), (half, b, z0)]
                quads.append(quad(q))
                light.append((u + v + wall) % 2 == 0)
    return quads, light


def pool_water_grid():
    """Points [V, 3], normals [V, 3] and quads [F, 4] of the water surface (CCW from above)."""
    n, half = POOL["cells"], POOL["size"] / 2
    level = -POOL["water_below_rim"]
    g = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(g, g, indexing="xy")  # x varies fastest
    h, gx, gy = pool_height(x, y)
    points = np.stack([x, y, level + h], -1).reshape(-1, 3)
    normals = np.stack([-gx, -gy, np.ones_like(h)], -1).reshape(-1, 3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    v0 = (j * (n + 1) + i).ravel()
    faces = np.stack([v0, v0 + 1, v0 + n + 2, v0 + n + 1], -1)
    return np.round(points, 5), np.round(normals, 5), faces


def write_pool(path: Path):
    p = POOL
    water_z = -p["water_below_rim"]
    light_pos = (*p["light_xy"], water_z + p["light_above_water"])
    doc = (f"Pool: basin {p['size']:g} x {p['size']:g} m, {p['depth']:g} m deep, floor and walls a {p['tile']:g} m "
           f"checker of diffuse tiles {p['tiles'][0]:g} / {p['tiles'][1]:g}; water {p['water_below_rim']:g} m below "
           f"the rim, a {p['cells']} x {p['cells']} grid with waves (wavelength {p['wavelength']:g} m, peak "
           f"amplitude {p['amplitude']:g} m), smooth dielectric IOR {p['ior']:g}; a {p['power']:g} W point light "
           f"{p['light_above_water']:g} m above the water at {light_pos}; a pinhole camera above the water looks "
           "down at the floor through it. The floor caustic is an L S D S E path: with the point light neither "
           "pt nor bdpt can sample it.")
    stage = stage_for(path, "pool", doc, {"penumbra:light_power": p["power"]})
    light_tile = preview_material(stage, "/World/Looks/tile_light", (p["tiles"][0],) * 3, (0, 0, 0))
    dark_tile = preview_material(stage, "/World/Looks/tile_dark", (p["tiles"][1],) * 3, (0, 0, 0))
    water = glass_material(stage, "/World/Looks/water", p["ior"])
    quads, light = pool_basin_quads()
    basin = define_quads(stage, "/World/Geometry/basin", quads, light_tile)
    binding = UsdShade.MaterialBindingAPI(basin.GetPrim())
    for name, mat, want in (("light_tiles", light_tile, True), ("dark_tiles", dark_tile, False)):
        subset = binding.CreateMaterialBindSubset(name, [k for k, f in enumerate(light) if f == want])
        UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(mat)
    binding.SetMaterialBindSubsetsFamilyType(UsdGeom.Tokens.partition)
    points, normals, faces = pool_water_grid()
    mesh = define_mesh(stage, "/World/Geometry/water", points, [4] * len(faces), faces.ravel(), water)
    mesh.CreateNormalsAttr([Gf.Vec3f(*map(float, nv)) for nv in normals])
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    point_light(stage, "/World/Light", light_pos, p["power"])
    cam = look_at(stage, "/World/Camera", (-0.5, -0.8, 1.5), (0.2, 0.3, -p["depth"]), 45.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


def write_pool_sphere(path: Path):
    r = POOL["sphere_radius"]
    doc = (f"Pool with a sphere light: pool.usda (sublayered; it must sit next to this file) with its light made a "
           f"sphere of radius {r:g} m and the same {POOL['power']:g} W, so pt and bdpt can render the caustic.")
    stage = stage_for(path, "pool-sphere", doc, {"penumbra:light_power": POOL["power"]}, sublayer="./pool.usda")
    _make_sphere_light(stage, "/World/Light", r)
    stage.SetMetadata("renderSettingsPrimPath", "/Render/Settings")
    stage.GetRootLayer().Save()


def _make_sphere_light(stage, path: str, radius: float):
    light = UsdLux.SphereLight(stage.OverridePrim(path))
    light.CreateRadiusAttr(float(radius))
    light.CreateTreatAsPointAttr(False)


# --- glass sphere ---------------------------------------------------------------------------------

GLASS_SPHERE = {"radius": 0.5, "ior": 1.5, "floor": 0.8, "floor_size": 8.0, "power": 200.0,
                "light": (-1.2, -0.3, 2.2), "small_light_radius": 0.05, "segments": 96, "rings": 48}


def write_glass_sphere(path: Path):
    g = GLASS_SPHERE
    doc = (f"Glass sphere: radius {g['radius']:g} m, IOR {g['ior']:g}, resting on a diffuse floor "
           f"({g['floor']:g}, {g['floor_size']:g} m square); a {g['power']:g} W point light at {g['light']}. "
           "With direct light only (no caustic paths) the sphere is black and its caustic missing: the lecture's quiz.")
    stage = stage_for(path, "glass-sphere", doc, {"penumbra:light_power": g["power"]})
    floor = preview_material(stage, "/World/Looks/floor", (g["floor"],) * 3, (0, 0, 0))
    glass = glass_material(stage, "/World/Looks/glass", g["ior"])
    h = g["floor_size"] / 2
    define_quads(stage, "/World/Geometry/floor", [quad([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)])], floor)
    sphere_mesh(stage, "/World/Geometry/sphere", (0.0, 0.0, g["radius"]), g["radius"], g["segments"], g["rings"],
                glass)
    point_light(stage, "/World/Light", g["light"], g["power"])
    cam = look_at(stage, "/World/Camera", (0.6, -3.2, 1.6), (0.15, 0.0, 0.3), 40.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


def write_glass_sphere_small_light(path: Path):
    r = GLASS_SPHERE["small_light_radius"]
    doc = (f"Glass sphere with a small sphere light: glass-sphere.usda (sublayered; it must sit next to this file) "
           f"with its light made a sphere of radius {r:g} m and the same {GLASS_SPHERE['power']:g} W.")
    stage = stage_for(path, "glass-sphere-small-light", doc, {"penumbra:light_power": GLASS_SPHERE["power"]},
                      sublayer="./glass-sphere.usda")
    _make_sphere_light(stage, "/World/Light", r)
    stage.SetMetadata("renderSettingsPrimPath", "/Render/Settings")
    stage.GetRootLayer().Save()


# --- bathroom -------------------------------------------------------------------------------------

BATHROOM = {"size": (3.0, 3.0, 2.5), "walls": 0.8, "floor": 0.45, "cabinet": 0.7, "cord": 0.1,
            "mirror": 0.95, "mirror_x": (-0.6, 0.6), "mirror_z": (0.9, 2.0), "mirror_gap": 0.01,
            "cabinet_box": ((-0.5, 1.0, 0.0), (0.5, 1.5, 0.85)),
            "fixture": (0.0, 0.0, 2.0), "shell_outer": 0.1, "shell_thickness": 0.005, "ior": 1.5,
            "bulb_radius": 0.01, "power": 10.0, "cord_half_width": 0.002, "segments": 64, "rings": 32}


def write_bathroom(path: Path):
    b = BATHROOM
    sx, sy, sz = b["size"]
    cx, cy, cz = b["fixture"]
    outer, inner = b["shell_outer"], b["shell_outer"] - b["shell_thickness"]
    doc = (f"Bathroom (the PPM paper's showcase): a {sx:g} x {sy:g} x {sz:g} m room, diffuse walls "
           f"({b['walls']:g}) and floor ({b['floor']:g}), a cabinet, a mirror (smooth conductor, reflectance "
           f"{b['mirror']:g}) on the +y wall; the only light a {b['power']:g} W sphere light of radius "
           f"{b['bulb_radius']:g} m inside a glass shell (outer radius {outer:g} m, {b['shell_thickness']:g} m thick, "
           f"IOR {b['ior']:g}) hanging on a cord from the ceiling at {b['fixture']}; the camera looks at the mirror, "
           "which shows the lit room and the fixture. All light leaves the fixture through glass (L S S ...).")
    stage = stage_for(path, "bathroom", doc, {"penumbra:light_power": b["power"]})
    walls = preview_material(stage, "/World/Looks/walls", (b["walls"],) * 3, (0, 0, 0))
    floor = preview_material(stage, "/World/Looks/floor", (b["floor"],) * 3, (0, 0, 0))
    cabinet = preview_material(stage, "/World/Looks/cabinet", (b["cabinet"],) * 3, (0, 0, 0))
    cord = preview_material(stage, "/World/Looks/cord", (b["cord"],) * 3, (0, 0, 0))
    mirror = mirror_material(stage, "/World/Looks/mirror", b["mirror"])
    glass = glass_material(stage, "/World/Looks/glass", b["ior"])
    room = box_faces((-sx / 2, -sy / 2, 0.0), (sx / 2, sy / 2, sz), True)
    define_quads(stage, "/World/Geometry/floor", room[:1], floor)
    define_quads(stage, "/World/Geometry/walls", room[1:], walls)
    define_quads(stage, "/World/Geometry/cabinet", box_faces(*b["cabinet_box"], False)[1:], cabinet)
    (x0, x1), (z0, z1), my = b["mirror_x"], b["mirror_z"], sy / 2 - b["mirror_gap"]
    define_quads(stage, "/World/Geometry/mirror", [quad([(x0, my, z0), (x1, my, z0), (x1, my, z1), (x0, my, z1)])],
                 mirror)  # CCW seen from -y: faces into the room
    w, top = b["cord_half_width"], cz + outer + 0.0005
    define_quads(stage, "/World/Geometry/cord", box_faces((cx - w, cy - w, top), (cx + w, cy + w, sz), False)[:1]
                 + box_faces((cx - w, cy - w, top), (cx + w, cy + w, sz), False)[2:], cord)
    sphere_mesh(stage, "/World/Geometry/shell_outer", b["fixture"], outer, b["segments"], b["rings"], glass)
    sphere_mesh(stage, "/World/Geometry/shell_inner", b["fixture"], inner, b["segments"], b["rings"], glass,
                inward=True)
    point_light(stage, "/World/Light", b["fixture"], b["power"], b["bulb_radius"])
    cam = look_at(stage, "/World/Camera", (0.5, -1.3, 1.45), (-0.05, sy / 2, 1.5), 55.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()

# --- lamp-fixture ---------------------------------------------------------------------------------

LAMP_FIXTURE = {"size": (4.0, 4.0, 2.5), "walls": 0.75, "floor": 0.5, "fixture": 0.8,
                "box": ((-0.25, -0.25, 2.0), (0.25, 0.25, 2.3)), "slit": 0.005, "power": 40.0,
                "bulb_radius": 0.01}


def write_lamp_fixture(path: Path):
    f = LAMP_FIXTURE
    sx, sy, sz = f["size"]
    (x0, y0, z0), (x1, y1, z1) = f["box"]
    w = f["slit"] / 2
    doc = (f"Lamp in a closed fixture (Metropolis photon tracing's case): a {sx:g} x {sy:g} x {sz:g} m room, "
           f"diffuse walls ({f['walls']:g}) and floor ({f['floor']:g}); the only light a {f['power']:g} W sphere "
           f"light (radius {f['bulb_radius']:g} m) inside a closed diffuse box ({f['fixture']:g}, both sides) "
           f"under the ceiling whose bottom has a {f['slit']:g} m slit: light leaves only through it, onto the "
           "floor below; the camera looks at a corner away from the fixture.")
    stage = stage_for(path, "lamp-fixture", doc, {"penumbra:light_power": f["power"]})
    walls = preview_material(stage, "/World/Looks/walls", (f["walls"],) * 3, (0, 0, 0))
    floor = preview_material(stage, "/World/Looks/floor", (f["floor"],) * 3, (0, 0, 0))
    fixture = preview_material(stage, "/World/Looks/fixture", (f["fixture"],) * 3, (0, 0, 0))
    room = box_faces((-sx / 2, -sy / 2, 0.0), (sx / 2, sy / 2, sz), True)
    define_quads(stage, "/World/Geometry/floor", room[:1], floor)
    define_quads(stage, "/World/Geometry/walls", room[1:], walls)
    outer = box_faces((x0, y0, z0), (x1, y1, z1), False)
    # the bottom in two halves with the slit between them (along y), seen from below and above
    halves = [[(x0, y0, z0), (x0, y1, z0), (-w, y1, z0), (-w, y0, z0)],
              [(w, y0, z0), (w, y1, z0), (x1, y1, z0), (x1, y0, z0)]]
    shell = outer[1:] + [quad(h) for h in halves]
    define_quads(stage, "/World/Geometry/fixture_outside", shell, fixture)
    define_quads(stage, "/World/Geometry/fixture_inside", [q[::-1] for q in shell], fixture)
    point_light(stage, "/World/Light", ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), f["power"], f["bulb_radius"])
    cam = look_at(stage, "/World/Camera", (1.2, -1.2, 1.3), (-sx / 2, sy / 2, 0.9), 50.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


# --- sunlit-room ----------------------------------------------------------------------------------

SUNLIT = {"size": (6.0, 4.0, 3.0), "floor": 0.6, "walls": 0.7, "ceiling": 0.8, "boxes": 0.65,
          "window": (1.5, 1.2), "window_sill": 1.0, "sun_irradiance": 8.0, "sun_angle": 0.5,
          "sun_elevation": 38.0, "sun_azimuth": -15.0, "sky": 0.4,
          "box_list": [((-3.0, -0.7, 0.0), (-2.3, 0.3, 1.0)),  # against the -x wall
                       ((0.9, 1.3, 0.0), (1.6, 2.0, 0.6)),  # against the window wall
                       ((-1.3, -2.0, 0.0), (-0.6, -1.4, 0.5))]}  # against the -y wall


def wall_with_window(y: float, sx: float, sz: float, wx: float, z0: float, z1: float):
    """The +y wall (facing -y, into the room) as 4 quads around a window [-wx, wx] x [z0, z1]."""
    x0, x1 = -sx / 2, sx / 2

    def face(xa, xb, za, zb):  # CCW seen from -y
        return quad([(xa, y, za), (xa, y, zb), (xb, y, zb), (xb, y, za)])

    return [face(x0, -wx, 0, sz), face(wx, x1, 0, sz), face(-wx, wx, 0, z0), face(-wx, wx, z1, sz)]


def write_sunlit_room(path: Path, principled: bool = False):
    c = SUNLIT
    sx, sy, sz = c["size"]
    ww, wh = c["window"]
    z0, z1 = c["window_sill"], c["window_sill"] + wh
    el, az = math.radians(c["sun_elevation"]), math.radians(c["sun_azimuth"])
    # direction the sunlight travels: from +y outside, down into the room
    d = np.array([math.sin(az) * math.cos(el), -math.cos(az) * math.cos(el), -math.sin(el)])
    doc = (f"Sunlit room: a {sx:g} x {sy:g} x {sz:g} m diffuse room (floor {c['floor']:g}, walls {c['walls']:g}, "
           f"ceiling {c['ceiling']:g}) with a {ww:g} x {wh:g} m window; a sun ({c['sun_irradiance']:g} W/m2, "
           f"angle {c['sun_angle']:g} deg, {c['sun_elevation']:g} deg high) shines through it onto the floor, "
           f"a constant sky of radiance {c['sky']:g} outside; boxes make tight corners beside open floor.")
    if principled:
        doc += (" Variant: every surface Principled with Blender's defaults (roughness 0.5, IOR 1.5), "
                "the warm box rough metal (metallic 1, roughness 0.35).")
    stage = stage_for(path, "sunlit-room-principled" if principled else "sunlit-room", doc)

    def look(n, v, roughness=0.5, metallic=0.0):
        if principled:
            return principled_material(stage, f"/World/Looks/{n}", v, roughness, metallic)
        return preview_material(stage, f"/World/Looks/{n}", v, (0, 0, 0))
    floor = look("floor", (c["floor"],) * 3)
    walls = look("walls", (c["walls"],) * 3)
    ceiling = look("ceiling", (c["ceiling"],) * 3)
    boxes = look("boxes", (c["boxes"],) * 3)
    warm = look("warm_box", (0.8, 0.65, 0.6), 0.35, 1.0)
    room = box_faces((-sx / 2, -sy / 2, 0), (sx / 2, sy / 2, sz), True)
    # inward faces: 0 floor, 1 ceiling, 2 -y, 3 +y (replaced by the window wall), 4 -x, 5 +x
    define_quads(stage, "/World/Geometry/floor", [room[0]], floor)
    define_quads(stage, "/World/Geometry/ceiling", [room[1]], ceiling)
    define_quads(stage, "/World/Geometry/walls",
                 [room[2], room[4], room[5]] + wall_with_window(sy / 2, sx, sz, ww / 2, z0, z1), walls)
    for i, (lo, hi) in enumerate(c["box_list"]):
        define_quads(stage, f"/World/Geometry/box{i}", box_faces(lo, hi, False), warm if i == 1 else boxes)
    sun = UsdLux.DistantLight.Define(stage, "/World/Sun")
    sun.CreateIntensityAttr(c["sun_irradiance"])
    sun.CreateAngleAttr(c["sun_angle"])
    # the light travels along its local -Z: local +Z = -d (USD rows = images of the basis vectors)
    zl = -d / np.linalg.norm(d)
    xl = np.cross((0.0, 0.0, 1.0), zl)
    xl /= np.linalg.norm(xl)
    yl = np.cross(zl, xl)
    m = Gf.Matrix4d(*[round(float(v), 9) for v in (*xl, 0.0, *yl, 0.0, *zl, 0.0, 0.0, 0.0, 0.0, 1.0)])
    UsdGeom.Xformable(sun.GetPrim()).AddTransformOp().Set(m)
    sky = UsdLux.DomeLight.Define(stage, "/World/Sky")
    sky.CreateIntensityAttr(c["sky"])
    cam = look_at(stage, "/World/Camera", (2.6, -1.8, 1.7), (-0.6, 0.9, 0.5), 80.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


# Order matters: a sublayering variant comes after the file it sublayers.
# --- materials -------------------------------------------------------------------------------------

MATERIALS = {
    "radius": 0.42, "view": 3.2, "size": 64, "floor_z": -0.95, "floor": 0.3,
    # name, (x, z), OpenPBR inputs (colours as tuples), UsdPreviewSurface fallback
    "spheres": [
        ("diffuse", (-1.0, 0.5), None, {"diffuseColor": (0.8, 0.3, 0.2), "roughness": 1.0}),
        ("rough_metal", (0.0, 0.5), {"base_color": (0.9, 0.6, 0.3), "base_metalness": 1.0, "specular_roughness": 0.3},
         {"diffuseColor": (0.9, 0.6, 0.3), "metallic": 1.0, "roughness": 0.3}),
        ("smooth_metal", (1.0, 0.5), {"base_color": (0.9, 0.9, 0.9), "base_metalness": 1.0, "specular_roughness": 0.02},
         {"diffuseColor": (0.9, 0.9, 0.9), "metallic": 1.0, "roughness": 0.02}),
        ("rough_glass", (-1.0, -0.5), {"base_color": (1, 1, 1), "specular_roughness": 0.2, "specular_ior": 1.45,
                                       "transmission_weight": 1.0, "transmission_color": (1, 1, 1)},
         {"diffuseColor": (1, 1, 1), "roughness": 0.2, "ior": 1.45, "opacity": 0.2}),
        ("smooth_glass", (0.0, -0.5), {"base_color": (1, 1, 1), "specular_roughness": 0.0, "specular_ior": 1.5,
                                       "transmission_weight": 1.0, "transmission_color": (1, 1, 1)},
         {"diffuseColor": (1, 1, 1), "roughness": 0.0, "ior": 1.5, "opacity": 0.2}),
        ("principled_default", (1.0, -0.5), {"base_color": (0.8, 0.8, 0.8), "specular_roughness": 0.5,
                                             "specular_ior": 1.5},
         {"diffuseColor": (0.8, 0.8, 0.8), "roughness": 0.5, "ior": 1.5}),
    ],
}


def write_materials(path: Path):
    m = MATERIALS
    doc = ("Materials: six spheres (diffuse, rough/smooth metal, rough/smooth glass, Principled defaults) "
           "under a constant white sky, a grey floor below, an orthographic camera; Blender's "
           "tests/blender/scenes.py materials_scene, rendered by Cycles in tests/refs/materials-64-cycles.exr.")
    stage = stage_for(path, "materials", doc)
    for name, (x, z), openpbr, preview in m["spheres"]:
        look = (openpbr_material(stage, f"/World/Looks/{name}", openpbr, preview) if openpbr
                else preview_material(stage, f"/World/Looks/{name}", preview["diffuseColor"], (0, 0, 0)))
        sphere_mesh(stage, f"/World/Geometry/{name}", (x, 0.0, z), m["radius"], 96, 48, look)
    floor = preview_material(stage, "/World/Looks/floor", (m["floor"],) * 3, (0, 0, 0))
    h, fz = 20.0, m["floor_z"]
    define_quads(stage, "/World/Geometry/floor", [quad([(-h, -h, fz), (h, -h, fz), (h, h, fz), (-h, h, fz)])], floor)
    sky = UsdLux.DomeLight.Define(stage, "/World/Sky")
    sky.CreateIntensityAttr(1.0)
    cam = UsdGeom.Camera.Define(stage, "/World/Camera")
    cam.CreateProjectionAttr(UsdGeom.Tokens.orthographic)
    cam.CreateHorizontalApertureAttr(m["view"] * 10.0)  # tenths of a scene unit
    cam.CreateVerticalApertureAttr(m["view"] * 10.0)
    cam.AddTranslateOp().Set(Gf.Vec3d(0.0, -10.0, 0.0))
    cam.AddRotateXYZOp().Set(Gf.Vec3f(90.0, 0.0, 0.0))
    render_settings(stage, cam, m["size"], m["size"])
    stage.GetRootLayer().Save()


# --- door-ajar -------------------------------------------------------------------------------------

DOOR_AJAR = {"near": (-4.0, 0.0), "far": (0.12, 3.6), "y": (-2.0, 2.0), "height": 2.6,
             "wall": 0.12, "door_y": (0.3, 1.2), "door_height": 2.1, "door_thickness": 0.04,
             "door_angle": 3.0, "walls": 0.7, "floor": 0.5, "door": 0.6, "table": 0.45,
             "table_top": ((-2.2, -0.6, 0.72), (-1.2, 0.2, 0.77)), "leg": 0.05,
             "glass_radius": 0.16, "ior": 1.5, "lamp": ((2.8, -1.8), (3.4, -1.2)), "lamp_radiance": 8000.0}


def _rotate_z(points, pivot, deg):
    a = math.radians(deg)
    c, s_ = math.cos(a), math.sin(a)
    px, py = pivot
    return [(px + c * (x - px) - s_ * (y - py), py + s_ * (x - px) + c * (y - py), z) for x, y, z in points]


def write_door_ajar(path: Path):
    d = DOOR_AJAR
    (nx0, nx1), (fx0, fx1), (y0, y1), h = d["near"], d["far"], d["y"], d["height"]
    dy0, dy1 = d["door_y"]
    dh, lamp = d["door_height"], d["lamp"]
    doc = (f"Door ajar (Veach's MLT scene, simplified): two diffuse rooms (walls {d['walls']:g}, floor "
           f"{d['floor']:g}) side by side along x, {h:g} m high, joined by a {dy1 - dy0:g} x {dh:g} m doorway in a "
           f"{d['wall']:g} m wall; the door (albedo {d['door']:g}) opens {d['door_angle']:g} deg into the far room, "
           f"so light enters the near room only through the narrow gap at its free edge. The only light is a "
           f"{lamp[1][0] - lamp[0][0]:g} m square ceiling lamp (radiance {d['lamp_radiance']:g}) in the far room, "
           f"not visible from the near room. In the near room a table carries a glass sphere (radius "
           f"{d['glass_radius']:g} m, IOR {d['ior']:g}); the camera looks from the near room toward the door.")
    stage = stage_for(path, "door-ajar", doc)
    walls = preview_material(stage, "/World/Looks/walls", (d["walls"],) * 3, (0, 0, 0))
    floor = preview_material(stage, "/World/Looks/floor", (d["floor"],) * 3, (0, 0, 0))
    door = preview_material(stage, "/World/Looks/door", (d["door"],) * 3, (0, 0, 0))
    table = preview_material(stage, "/World/Looks/table", (d["table"],) * 3, (0, 0, 0))
    lamp_m = preview_material(stage, "/World/Looks/lamp", (0, 0, 0), (d["lamp_radiance"],) * 3)
    glass = glass_material(stage, "/World/Looks/glass", d["ior"])
    for name, (x0, x1) in [("near", (nx0, nx1)), ("far", (fx0, fx1))]:
        room = box_faces((x0, y0, 0.0), (x1, y1, h), True)
        # inward faces: 0 floor, 1 ceiling, 2 -y, 3 +y, 4 -x, 5 +x; the shared wall is built below
        define_quads(stage, f"/World/Geometry/{name}_floor", room[:1], floor)
        shared = 5 if name == "near" else 4
        define_quads(stage, f"/World/Geometry/{name}_walls", [f for i, f in enumerate(room[1:], 1) if i != shared],
                     walls)
    # the shared wall: x in [nx1, fx0], both faces and the doorway's jambs and lintel
    wx0, wx1 = nx1, fx0
    wall = []
    for ya, yb, za, zb in [(y0, dy0, 0, h), (dy1, y1, 0, h), (dy0, dy1, dh, h)]:
        blk = box_faces((wx0, ya, za), (wx1, yb, zb), False)
        wall += [f for i, f in enumerate(blk) if not (i == 0 and za == 0)]  # no bottom on the floor
    define_quads(stage, "/World/Geometry/door_wall", wall, walls)
    # the door: a slab in the doorway's far-side plane, hinged at its +y edge, turned into the far room
    t = d["door_thickness"]
    slab = box_faces((wx1, dy0 + 0.01, 0.005), (wx1 + t, dy1 - 0.005, dh - 0.005), False)
    slab = [quad(_rotate_z(f, (wx1, dy1), d["door_angle"])) for f in slab]
    define_quads(stage, "/World/Geometry/door", slab, door)
    # the lamp: a square just under the far room's ceiling, facing down
    (lx0, ly0), (lx1, ly1) = lamp
    lz = h - 0.01
    define_quads(stage, "/World/Geometry/lamp", [quad([(lx0, ly0, lz), (lx0, ly1, lz), (lx1, ly1, lz), (lx1, ly0, lz)])],
                 lamp_m)
    # the table and the glass sphere on it
    (tx0, ty0, tz0), (tx1, ty1, tz1) = d["table_top"]
    parts = box_faces((tx0, ty0, tz0), (tx1, ty1, tz1), False)
    lg = d["leg"]
    for lx, ly in [(tx0, ty0), (tx1 - lg, ty0), (tx0, ty1 - lg), (tx1 - lg, ty1 - lg)]:
        parts += box_faces((lx, ly, 0.0), (lx + lg, ly + lg, tz0), False)[1:]
    define_quads(stage, "/World/Geometry/table", parts, table)
    r = d["glass_radius"]
    sphere_mesh(stage, "/World/Geometry/glass", ((tx0 + tx1) / 2, (ty0 + ty1) / 2, tz1 + r), r, 64, 32, glass)
    cam = look_at(stage, "/World/Camera", (-3.7, -1.7, 1.55), (-0.4, 0.45, 0.9), 62.0)
    render_settings(stage, cam, 256, 256)
    stage.GetRootLayer().Save()


SCENES = {
    "cornell-box.usda": write_cornell,
    "furnace.usda": write_furnace,
    "light-box.usda": write_light_box,
    "pool.usda": write_pool,
    "pool-sphere.usda": write_pool_sphere,
    "glass-sphere.usda": write_glass_sphere,
    "glass-sphere-small-light.usda": write_glass_sphere_small_light,
    "bathroom.usda": write_bathroom,
    "sunlit-room.usda": write_sunlit_room,
    "cornell-box-principled.usda": lambda p: write_cornell(p, principled=True),
    "sunlit-room-principled.usda": lambda p: write_sunlit_room(p, principled=True),
    "materials.usda": write_materials,
    "door-ajar.usda": write_door_ajar,
    "lamp-fixture.usda": write_lamp_fixture,
}


def main():
    for name, write in SCENES.items():
        out = HERE / name
        out.unlink(missing_ok=True)
        write(out)
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
