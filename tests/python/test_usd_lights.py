"""UsdLux lights: unit conversions, the r -> 0 limit, dome orientation, Blender 5.0.1's exporter quirks."""

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pxr")
from penumbra.textures import write_hdr  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402
from penumbra.light_units import blackbody_rgb  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
LIGHTS = DATA / "blender-5.0.1-lights.usda"  # see data/make_blender_lights_fixture.py
WORLD_COLOR = DATA / "blender-5.0.1-world-color.usda"
UNITS = DATA / "blender-5.0.1-light-units.usda"  # see data/cycles_light_units.py
UNITS_CYCLES = DATA / "blender-5.0.1-light-units-cycles.json"
LIGHTS_CYCLES = DATA / "blender-5.0.1-lights-cycles.json"


def lights_of(d):
    return dict(d.lights)


def other_warnings(d):
    return [w for w in d.warnings if not w.startswith("stage has no camera")]


def light_usda(usda, body, **kw):
    return read_usd(usda(body, **kw))


# -- unit conversions ------------------------------------------------------------------


def test_rect_disk_normalize_exposure_color(usda):
    d = light_usda(usda, """
def RectLight "rect_norm"
{
    float inputs:width = 2
    float inputs:height = 0.5
    float inputs:intensity = 10
    float inputs:exposure = 2
    color3f inputs:color = (1, 0.5, 0.25)
    bool inputs:normalize = true
}
def RectLight "rect_raw"
{
    float inputs:width = 2
    float inputs:height = 0.5
    float inputs:intensity = 10
    float inputs:exposure = -1
}
def DiskLight "disk_norm"
{
    float inputs:radius = 0.5
    float inputs:intensity = 3
    bool inputs:normalize = true
    double3 xformOp:scale = (2, 2, 1)
    uniform token[] xformOpOrder = ["xformOp:scale"]
}""")
    lights = lights_of(d)
    np.testing.assert_allclose(lights["/rect_norm"]["radiance"], np.array([1, 0.5, 0.25]) * 10 * 4 / 1.0)
    np.testing.assert_allclose(lights["/rect_raw"]["radiance"], [5.0] * 3)  # 10 * 2^-1, no area division
    area = math.pi * 0.25 * 4  # radius 0.5 scaled by 2 in x and y
    np.testing.assert_allclose(lights["/disk_norm"]["radiance"], [3 / area] * 3)
    assert other_warnings(d) == []


def test_sphere_and_point_normalize_on_off(usda):
    d = light_usda(usda, """
def SphereLight "sphere_norm"
{
    float inputs:radius = 0.5
    float inputs:intensity = 8
    bool inputs:normalize = true
}
def SphereLight "sphere_raw"
{
    float inputs:radius = 0.5
    float inputs:intensity = 8
}
def SphereLight "point_norm"
{
    float inputs:radius = 0
    float inputs:intensity = 8
    bool inputs:normalize = true
}
def SphereLight "point_raw"
{
    float inputs:radius = 0.5
    bool treatAsPoint = 1
    float inputs:intensity = 8
    float inputs:exposure = 1
}""")
    lights = lights_of(d)
    np.testing.assert_allclose(lights["/sphere_norm"]["radiance"], [8 / (4 * math.pi * 0.25)] * 3)
    np.testing.assert_allclose(lights["/sphere_raw"]["radiance"], [8.0] * 3)
    # The normalized sphere's intensity, radiance * pi r^2, is I/4 at any radius; the point keeps it.
    assert lights["/sphere_norm"]["radiance"][0] * math.pi * 0.25 == pytest.approx(2.0)
    assert lights["/point_norm"] == {"type": "point", "position": [0.0, 0.0, 0.0], "intensity": [2.0] * 3}
    assert lights["/point_raw"]["intensity"] == [16.0] * 3  # not normalized: I 2^E W/sr


def test_spot_from_shaping_api(usda):
    d = light_usda(usda, """
def SphereLight "spot" (prepend apiSchemas = ["ShapingAPI"])
{
    float inputs:radius = 0
    float inputs:intensity = 20
    bool inputs:normalize = true
    float inputs:shaping:cone:angle = 30
    float inputs:shaping:cone:softness = 0.5
    double3 xformOp:translate = (1, 2, 3)
    float xformOp:rotateX = 90
    double3 xformOp:scale = (3, 3, 3)
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateX", "xformOp:scale"]
}
def SphereLight "hard" (prepend apiSchemas = ["ShapingAPI"])
{
    float inputs:radius = 0
    bool treatAsPoint = 1
    float inputs:intensity = 20
    float inputs:shaping:cone:angle = 45
}
def SphereLight "big" (prepend apiSchemas = ["ShapingAPI"])
{
    float inputs:radius = 0.2
    float inputs:intensity = 20
    float inputs:shaping:cone:angle = 45
}
def SphereLight "wide" (prepend apiSchemas = ["ShapingAPI"])
{
    float inputs:radius = 0.2
    float inputs:intensity = 20
    float inputs:shaping:cone:angle = 180
}""")
    lights = lights_of(d)
    spot = lights["/spot"]
    assert spot["type"] == "spot" and spot["cone_angle"] == 30.0
    assert spot["intensity"] == [5.0] * 3  # normalized: I/4 on the axis
    # UsdLux fades over angles [30 (1 - 0.5), 30] degrees; the engine's blend starts at the same angle.
    c15, c30 = math.cos(math.radians(15)), math.cos(math.radians(30))
    assert spot["blend"] == pytest.approx((c15 - c30) / (1 - c30))
    m = np.asarray(spot["transform"])
    np.testing.assert_allclose(m[:3, 3], [1, 2, 3])
    np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-12)  # scale removed
    np.testing.assert_allclose(-m[:3, 2], [0, 1, 0], atol=1e-12)  # -Z rotated 90 deg about X: +Y
    hard = lights["/hard"]
    assert hard["intensity"] == [20.0] * 3 and hard["blend"] == 0.0 and hard["cone_angle"] == 45.0
    big = lights["/big"]  # not normalized: radiance I on a sphere of projected area pi r^2
    assert big["intensity"] == pytest.approx([20 * math.pi * 0.04] * 3)
    assert lights["/wide"]["type"] == "sphere"  # a 180 degree cone is no cone
    (w,) = other_warnings(d)
    assert w.startswith("/big:") and "radius 0.2" in w


def test_distant_light_irradiance_angle_direction(usda):
    d = light_usda(usda, """
def DistantLight "sun"
{
    float inputs:intensity = 3
    float inputs:exposure = 1
    color3f inputs:color = (1, 0.5, 0.5)
    float inputs:angle = 2
    float xformOp:rotateX = 90
    uniform token[] xformOpOrder = ["xformOp:rotateX"]
}
def DistantLight "sun_norm"
{
    float inputs:intensity = 3
    bool inputs:normalize = true
}
def DistantLight "default"
{
}
def DistantLight "wide"
{
    float inputs:angle = 200
}""", up="Y")
    lights = lights_of(d)
    sun = lights["/sun"]
    assert sun["type"] == "distant" and sun["irradiance"] == [6.0, 3.0, 3.0] and sun["angle"] == 2.0
    # local -Z turned 90 deg about X is +Y (Y-up stage), which is +Z in the engine's Z-up world.
    np.testing.assert_allclose(sun["direction"], [0, 0, 1], atol=1e-12)
    assert lights["/sun_norm"]["irradiance"] == [3.0] * 3  # normalize does not change a distant light
    assert lights["/default"]["irradiance"] == [50000.0] * 3  # UsdLux's fallback intensity
    assert lights["/default"]["angle"] == pytest.approx(0.53)
    np.testing.assert_allclose(lights["/default"]["direction"], [0, 1, 0], atol=1e-12)  # -Z (Y-up) -> +Y
    assert lights["/wide"]["angle"] == 179.9
    (w,) = other_warnings(d)
    assert w.startswith("/wide:") and "angle 200" in w


def test_color_temperature(usda):
    d = light_usda(usda, """
def SphereLight "d65"
{
    float inputs:radius = 0
    bool inputs:enableColorTemperature = 1
}
def SphereLight "warm"
{
    float inputs:radius = 0
    bool inputs:enableColorTemperature = 1
    float inputs:colorTemperature = 3000
    color3f inputs:color = (0.5, 1, 1)
}
def SphereLight "off"
{
    float inputs:radius = 0
    float inputs:colorTemperature = 3000
}
def SphereLight "hot"
{
    float inputs:radius = 0
    bool inputs:enableColorTemperature = 1
    float inputs:colorTemperature = 20000
}""")
    lights = lights_of(d)
    np.testing.assert_allclose(lights["/d65"]["intensity"], [1.0] * 3, atol=1e-12)  # UsdLux: 6500 K is white
    warm = np.asarray(lights["/warm"]["intensity"])
    np.testing.assert_allclose(warm, np.array([0.5, 1, 1]) * blackbody_rgb(3000))
    assert lights["/off"]["intensity"] == [1.0] * 3
    np.testing.assert_allclose(lights["/hot"]["intensity"], blackbody_rgb(10000))  # clamped to 10000 K
    (w,) = other_warnings(d)
    assert w.startswith("/hot:") and "20000 K" in w


def test_dome_colour_and_unsupported_bits(usda):
    d = light_usda(usda, """
def DomeLight "sky"
{
    float inputs:intensity = 2
    float inputs:exposure = 1
    color3f inputs:color = (0.1, 0.2, 0.3)
    float inputs:diffuse = 0.5
}
def DomeLight "second"
{
}""")
    assert d.environment == {"color": pytest.approx([0.4, 0.8, 1.2])}
    w = other_warnings(d)
    assert len(w) == 2
    assert w[0].startswith("/sky:") and "inputs:diffuse 0.5" in w[0]
    assert w[1].startswith("/second:") and "second DomeLight" in w[1]


# -- the r -> 0 limit of a normalized SphereLight, rendered ------------------------------


def test_sphere_light_radius_to_zero_limit(usda):
    """A floor under normalized SphereLights of radius 0.1, 0.01, 0 (same intensity): the same
    brightness, (I/4)/h^2 * albedo/pi, as the point light they tend to."""
    import penumbra

    height, intensity, albedo = 2.0, 40.0, 0.5
    expected = intensity / 4 / height**2 * albedo / math.pi
    values = []
    for r in (0.1, 0.01, 0.0):
        path = usda(f"""
def Material "grey"
{{
    token outputs:surface.connect = </grey/pbr.outputs:surface>
    def Shader "pbr"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = ({albedo}, {albedo}, {albedo})
        token outputs:surface
    }}
}}
def Mesh "floor" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    point3f[] points = [(-5, -5, 0), (5, -5, 0), (5, 5, 0), (-5, 5, 0)]
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    rel material:binding = </grey>
}}
def SphereLight "bulb"
{{
    float inputs:radius = {r}
    float inputs:intensity = {intensity}
    bool inputs:normalize = true
    double3 xformOp:translate = (0, 0, {height})
    uniform token[] xformOpOrder = ["xformOp:translate"]
}}
def Camera "cam"
{{
    token projection = "orthographic"
    float horizontalAperture = 0.5
    float verticalAperture = 0.5
    double3 xformOp:translate = (0, 0, 1)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}}""", name=f"r{r}.usda")
        scene, warnings = penumbra.load_usd(path)
        assert warnings == []
        res = penumbra.render(scene, "pt", spp=64, size=(4, 4), settings={"max_depth": 2})
        values.append(float(res.image[..., 0].mean()))  # a 5 cm square at the centre
    # Over the 5 cm patch the irradiance varies by < 0.1 %; sphere sampling noise stays well below 1 %.
    assert values == pytest.approx([expected] * 3, rel=0.01), values
    assert max(values) / min(values) < 1.01


# -- dome orientation ---------------------------------------------------------------------


def sky_file(tmp_path, row, col, w=32, h=16, value=(50.0, 40.0, 30.0)):
    img = np.full((h, w, 3), 0.1, np.float32)
    img[row, col] = value
    write_hdr(tmp_path / "sky.hdr", img)
    return "sky.hdr"


def exr_direction(row, col, w=32, h=16):
    """UsdLux / OpenEXR lat-long: top row latitude +pi/2 on +Y, longitude pi at the left, 0 toward +Z."""
    lat = math.pi / 2 - math.pi * (row + 0.5) / h
    lon = math.pi * (1 - 2 * (col + 0.5) / w)
    return np.array([math.cos(lat) * math.sin(lon), math.sin(lat), math.cos(lat) * math.cos(lon)])


def look_at(v):
    z = -np.asarray(v, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = x, np.cross(z, x), z
    return m


def seen(d, direction):
    """The environment radiance at the centre of a narrow camera at the origin looking along ``direction``."""
    import penumbra

    d = copy.copy(d)
    d.camera = {"type": "pinhole", "transform": look_at(direction), "fov": 2.0}
    res = penumbra.render(d.build(), "pt", spp=4, size=(5, 5))
    return res.image[2, 2, :3]


Y_UP = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)  # stage (Y-up) -> engine (Z-up)
ROT_X_90 = Y_UP  # the same +90 deg turn about X


@pytest.mark.parametrize("up, kind, pole, xform, to_world", [
    # DomeLight: the texture's top is the dome's +Y whatever the stage's up axis.
    ("Y", "DomeLight", None, None, Y_UP),
    ("Z", "DomeLight", None, None, np.eye(3)),
    # DomeLight_1: poleAxis "scene" follows the stage; "Z" turns the dome +90 deg about X first.
    ("Y", "DomeLight_1", "scene", None, Y_UP),
    ("Z", "DomeLight_1", "scene", None, ROT_X_90),
    ("Y", "DomeLight_1", "Y", None, Y_UP),
    ("Y", "DomeLight_1", "Z", None, Y_UP @ ROT_X_90),
    ("Z", "DomeLight_1", "Y", None, np.eye(3)),
    # The dome's own transform turns it (about the stage's up axis here).
    ("Y", "DomeLight", None, 90.0, Y_UP @ np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float)),
])
def test_dome_orientation(usda, tmp_path, up, kind, pole, xform, to_world):
    """A bright texel lands where UsdLux says: rendered, the brightest view is the predicted one."""
    row, col = 4, 22
    tex = sky_file(tmp_path, row, col)
    extra = f'    uniform token poleAxis = "{pole}"\n' if pole else ""
    if xform is not None:
        extra += (f"    float xformOp:rotateY = {xform}\n"
                  '    uniform token[] xformOpOrder = ["xformOp:rotateY"]\n')
    d = read_usd(usda(f"""
def {kind} "sky"
{{
    asset inputs:texture:file = @{tex}@
{extra}}}""", up=up))
    assert other_warnings(d) == [] and d.environment["texture"] == 0
    predicted = to_world @ exr_direction(row, col)
    bright = seen(d, predicted)
    np.testing.assert_allclose(bright, [50, 40, 30], rtol=0.05)
    for other in (-predicted, predicted * [1, -1, 1], predicted * [-1, 1, 1]):
        if np.linalg.norm(other - predicted) > 0.6:  # > 35 degrees away: beyond the bilinear tail
            np.testing.assert_allclose(seen(d, other), [0.1] * 3, rtol=0.05)


def test_constant_dome_texture_is_a_colour(usda, tmp_path):
    img = np.full((4, 8, 3), [0.5, 0.25, 0.125], np.float32)
    write_hdr(tmp_path / "flat.hdr", img)
    d = read_usd(usda('def DomeLight "sky"\n{\n    asset inputs:texture:file = @flat.hdr@\n'
                      '    float inputs:intensity = 2\n}'))
    assert d.environment == {"color": pytest.approx([1.0, 0.5, 0.25])} and d.textures == []


def test_missing_dome_texture_warns_and_keeps_the_colour(usda):
    d = read_usd(usda('def DomeLight "sky"\n{\n    asset inputs:texture:file = @nowhere.hdr@\n'
                      '    color3f inputs:color = (0.2, 0.2, 0.2)\n}'))
    assert d.environment == {"color": pytest.approx([0.2, 0.2, 0.2])}
    (w,) = other_warnings(d)
    assert w.startswith("/sky:") and "nowhere.hdr" in w and "not found" in w


def test_unsupported_dome_format(usda, tmp_path):
    sky_file(tmp_path, 0, 0)
    d = read_usd(usda('def DomeLight "sky"\n{\n    asset inputs:texture:file = @sky.hdr@\n'
                      '    token inputs:texture:format = "mirroredBall"\n}'))
    assert "texture" not in d.environment
    (w,) = other_warnings(d)
    assert "mirroredBall" in w


# -- Blender 5.0.1's exporter quirks, on real exports ------------------------------------------

QUIRKS = ("every light has enableColorTemperature", "spots are SphereLight + ShapingAPI",
          "sun lights are written with intensity = Strength / 4",
          "a world with an Environment Texture is written without its Background Strength",
          "a world without a Mapping node is written without the dome rotation")


@pytest.fixture(scope="module")
def blender_lights():
    return read_usd(LIGHTS)


def test_blender_quirks_one_warning_each(blender_lights):
    w = blender_lights.warnings
    assert len(w) == len(QUIRKS), w
    for text in QUIRKS:
        assert sum(x.startswith(f"Blender v5.0.1 export: {text}") for x in w) == 1, text


def test_blender_lights_corrected(blender_lights):
    lights = lights_of(blender_lights)
    sun = lights["/root/Sun/Sun"]  # Strength 3 W/m^2, angle 0.2 rad: written as 0.75 and 0.1 rad
    assert sun["irradiance"] == pytest.approx([3.0] * 3)
    assert sun["angle"] == pytest.approx(math.degrees(0.2), rel=1e-6)
    spot = lights["/root/Spot/Spot"]  # 500 W, spot size 60 deg, blend 0.25
    assert spot["type"] == "spot" and spot["cone_angle"] == pytest.approx(30.0)
    assert spot["blend"] == 0.25  # Blender's Spot Blend, not converted as a UsdLux softness
    assert spot["intensity"] == pytest.approx([500 / (4 * math.pi)] * 3)  # as a 500 W Cycles spot
    point = lights["/root/Point/Point"]  # 100 W, radius 0.1: no colour-temperature tint
    assert point["radiance"] == pytest.approx([100 / math.pi / (4 * math.pi * 0.01)] * 3)
    area = lights["/root/Area/Area"]  # 50 W, 0.5 x 0.25 m: one-sided radiance P / (pi A)
    assert area["radiance"] == pytest.approx([50 / (math.pi * 0.125)] * 3)


def test_blender_world_texture_lands_where_cycles_puts_it(blender_lights):
    """Cycles' render of the same world (bpy 5.0.1, data/blender-5.0.1-lights-cycles.json): the bright
    texel is seen along 'bright', not along the opposite or Y-mirrored directions. The exporter drops the
    Background Strength (2), so the loaded world is half as bright (warned)."""
    cycles = json.loads(LIGHTS_CYCLES.read_text())
    env = blender_lights.environment
    np.testing.assert_allclose(np.asarray(env["transform"])[:3, :3], np.eye(3), atol=1e-6)  # Cycles' frame
    d = copy.copy(blender_lights)
    d.lights, d.meshes, d.instances, d.materials = [], [], [], []
    for name, view in cycles["views"].items():
        ours = seen(d, view["direction"])
        np.testing.assert_allclose(ours * cycles["strength"], view["centre"], rtol=0.05, err_msg=name)


def test_blender_world_colour():
    d = read_usd(WORLD_COLOR)
    assert d.environment == {"color": pytest.approx([0.3, 0.45, 0.6])}  # (0.2, 0.3, 0.4) x Strength 1.5
    assert d.textures == []
    assert other_warnings(d) == ["Blender v5.0.1 export: a world colour is written as a DomeLight whose texture "
                                 "is a constant EXR (color_334C66.exr); read as that colour"]


def test_quirks_need_blenders_doc(tmp_path):
    """The same file without Blender's doc is read as plain UsdLux: the sun is 4x dimmer, half as wide."""
    text = LIGHTS.read_text().replace('doc = "Blender v5.0.1"', 'doc = "somebody else"')
    (tmp_path / "textures").mkdir()
    for f in (DATA / "textures").iterdir():
        (tmp_path / "textures" / f.name).write_bytes(f.read_bytes())
    path = tmp_path / "other.usda"
    path.write_text(text)
    d = read_usd(path)
    assert not any(w.startswith("Blender") for w in d.warnings)
    lights = lights_of(d)
    assert lights["/root/Sun/Sun"]["irradiance"] == pytest.approx([0.75] * 3)
    assert lights["/root/Sun/Sun"]["angle"] == pytest.approx(math.degrees(0.1), rel=1e-6)
    c = math.cos(math.radians(30))
    blend = (math.cos(math.radians(30 * 0.75)) - c) / (1 - c)
    assert lights["/root/Spot/Spot"]["blend"] == pytest.approx(blend)
    # No Mapping-node fix: the dome follows UsdLux (pole on +Y), not Cycles.
    # env -> world = C, Cycles' frame -> OpenEXR's: the zenith goes to +Y, the image centre to +Z.
    np.testing.assert_allclose(np.asarray(d.environment["transform"])[:3, :3],
                               [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-6)


@pytest.fixture(scope="module")
def units_scene():
    return read_usd(UNITS), json.loads(UNITS_CYCLES.read_text())


def test_light_units_warnings(units_scene):
    d, _ = units_scene
    expected = QUIRKS[:3] + ("a world colour is written as a DomeLight",)
    assert len(d.warnings) == len(expected) + 1 and any(w.startswith("stage has no camera") for w in d.warnings)  # no ortho cameras
    for text in expected:
        assert sum(w.startswith(f"Blender v5.0.1 export: {text}") for w in d.warnings) == 1, text


@pytest.mark.parametrize("name", ["Point", "Spot", "Area", "AreaRaw", "Sun", "Warm", "World"])
def test_light_units_match_cycles(units_scene, name):
    """Each Blender light alone on a Lambert floor (albedo 0.8), rendered by the engine from the exported USD,
    against Cycles' render of the Blender scene (data/cycles_light_units.py): mean within 1 %."""
    import penumbra

    d0, cycles = units_scene
    p = cycles["passes"][name]
    d = copy.copy(d0)
    d.lights = [lt for lt in d0.lights if lt[0].split("/")[2] == name]  # /root/<object>/<light data>
    d.environment = d0.environment if name == "World" else None
    assert len(d.lights) == (0 if name == "World" else 1)
    m = np.eye(4)
    m[2, 3] = 1.0  # below the lights (the engine's light shapes are seen by the camera; Cycles' are not)
    d.camera = {"type": "orthographic", "transform": m, "ortho_size": p["ortho_scale"]}
    n = p["resolution"]
    res = penumbra.render(d.build(), "pt", spp=64, size=(n, n), settings={"max_depth": 2})
    ours, ref = res.image[..., :3].astype(np.float64), np.asarray(p["image"])
    # Warm (3000 K) too: the blackbody is UsdLux's table, which is Cycles' (within 0.3 % here).
    np.testing.assert_allclose(ours.reshape(-1, 3).mean(0), ref.reshape(-1, 3).mean(0), rtol=0.01)
    if name == "Spot":
        # Inside the blend the pixels agree to 1 %; at the cone's edge Cycles' 5 cm spot radius softens it
        # (the engine's spot is a point), which moves a few per cent of the light between edge pixels.
        core = ref[..., 0] > 2.0
        assert core.sum() > 50
        np.testing.assert_allclose(ours[core], ref[core], rtol=0.01)
        assert (ours[ref[..., 0] == 0] < 0.01).all()


def test_blender_world_with_a_mapping_node():
    """With a Mapping node Blender writes the dome's rotation: read per UsdLux (no fix, no warning about it),
    the texel lands where Cycles puts it (data/blender-5.0.1-world-mapping.usda, Mapping rotation (0.3, 0, 90°))."""
    d = read_usd(DATA / "blender-5.0.1-world-mapping.usda")
    assert [w for w in d.warnings if "rotation" in w] == []
    assert sum("without its Background Strength" in w for w in d.warnings) == 1
    cycles = json.loads(LIGHTS_CYCLES.read_text())
    for name, view in cycles["mapping_views"].items():  # Strength 1 here: nothing is lost
        np.testing.assert_allclose(seen(d, view["direction"]), view["centre"], rtol=0.05, err_msg=name)
