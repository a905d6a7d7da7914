"""penumbra.light_units: Blender's and UsdLux's light units, and the blackbody (UsdLux's table)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from penumbra import light_units as lu

Y709 = np.array([0.2126, 0.7152, 0.0722])

# The hand-written blackbody this module replaced (Planck's law through the Wyman-Sloan-Shirley CIE 1931
# fit to linear Rec.709, luminance 1), white_point "cycles" and "usd", as it gave them.
PLANCK_CIE = {
    1000: ([4.290924, 0.122692, 0.0], [4.268896, 0.12924, 0.0]),
    1500: ([3.160477, 0.458729, 0.0], [3.100657, 0.476511, 0.0]),
    2000: ([2.47784, 0.659733, 0.01898], [2.410923, 0.679663, 0.018597]),
    3000: ([1.754773, 0.849216, 0.271133], [1.694037, 0.868033, 0.263581]),
    4000: ([1.405983, 0.926491, 0.532713], [1.352902, 0.943938, 0.516189]),
    5000: ([1.209245, 0.961844, 0.761824], [1.161801, 0.978448, 0.737057]),
    6500: ([1.041908, 0.984043, 1.034667], [1.0, 1.0, 1.0]),
    8000: ([0.94719, 0.991754, 1.237193], [0.908719, 1.007424, 1.19525]),
    10000: ([0.872957, 0.994286, 1.430696], [0.837337, 1.009798, 1.381923]),
}


@pytest.mark.parametrize("kelvin", sorted(PLANCK_CIE))
def test_blackbody_against_the_planck_cie_fit(kelvin):
    """UsdLux's table (Cycles') agrees with the old Planck x CIE fit within 0.5 % from 5000 K up; below, the
    fit drifted from Cycles: up to 1.7 % on red and 2 % on green at 1500-2000 K (3.5 % on the dim green at
    1000 K, 7.5 % on the blue of 0.02 at 2000 K), under 0.07 of luminance 1 anywhere."""
    pytest.importorskip("pxr")
    for white_point, old in zip(("cycles", "usd"), PLANCK_CIE[kelvin]):
        new = lu.blackbody_rgb(kelvin, white_point)
        assert float(Y709 @ new) == pytest.approx(1.0, rel=1e-9)
        if kelvin >= 5000:
            np.testing.assert_allclose(new, old, rtol=0.005, err_msg=white_point)
        else:
            np.testing.assert_allclose(new, old, atol=0.07, err_msg=white_point)
            bright = np.asarray(old) > 0.2
            np.testing.assert_allclose(new[bright], np.asarray(old)[bright], rtol=0.025, err_msg=white_point)


@pytest.mark.parametrize("kelvin", [2000, 3000, 6500, 10000])
def test_blackbody_white_points(kelvin):
    """"cycles" is UsdLux.BlackbodyTemperatureAsRgb; "usd" divides by its 6500 K colour (6500 K is white)."""
    pxr = pytest.importorskip("pxr")
    table = np.array(pxr.UsdLux.BlackbodyTemperatureAsRgb(kelvin), dtype=np.float64)
    np.testing.assert_allclose(lu.blackbody_rgb(kelvin, "cycles"), table / (Y709 @ table), rtol=1e-12)
    expected = table / np.array(pxr.UsdLux.BlackbodyTemperatureAsRgb(6500), dtype=np.float64)
    np.testing.assert_allclose(lu.blackbody_rgb(kelvin), expected / (Y709 @ expected), rtol=1e-12)
    np.testing.assert_allclose(lu.blackbody_rgb(20000), lu.blackbody_rgb(10000))  # clamped
    with pytest.raises(ValueError, match="white_point"):
        lu.blackbody_rgb(kelvin, "d65")


def test_blackbody_known_values():
    pytest.importorskip("pxr")
    # Blender 5.0.1's Light.temperature_color (measured with bpy): 3000 K and 6500 K.
    np.testing.assert_allclose(lu.blackbody_rgb(3000, "cycles"), [1.77084, 0.84428, 0.27222], rtol=0.002)
    np.testing.assert_allclose(lu.blackbody_rgb(6500, "cycles"), [1.04255, 0.98405, 1.03527], rtol=0.002)
    warm = lu.blackbody_rgb(2000)
    assert warm[0] > warm[1] > warm[2] > 0  # warm is red
    cool = lu.blackbody_rgb(10000)
    assert cool[2] > cool[1] > cool[0]


# -- Blender ------------------------------------------------------------------------------


def blender(type_, **kw):
    base = dict(type=type_, energy=100.0, exposure=1.0, color=(1.0, 0.5, 0.25), shadow_soft_size=0.0)
    return SimpleNamespace(**{**base, **kw})


def convert(light, m=None, scale=(1.0, 1.0, 1.0), unit=1.0):
    warnings = []
    m = np.eye(4) if m is None else m
    d = lu.blender_light(light, m, np.asarray(scale), unit, warnings.append, "L")
    return d, warnings


C = np.array([1.0, 0.5, 0.25])
P = 200.0  # 100 W at exposure 1


def test_blender_point_and_sphere():
    m = np.eye(4)
    m[:3, 3] = [1, 2, 3]
    d, w = convert(blender("POINT"), m)
    assert d == {"type": "point", "position": [1, 2, 3], "intensity": (C * P / (4 * math.pi)).tolist()} and not w
    d, _ = convert(blender("POINT", shadow_soft_size=0.25), m, unit=2.0)
    assert d["type"] == "sphere" and d["radius"] == 0.5 and d["intensity"] == (C * P / (4 * math.pi)).tolist()


def test_blender_spot():
    d, _ = convert(blender("SPOT", spot_size=math.radians(60), spot_blend=1.5, shadow_soft_size=0.1))
    assert d["type"] == "spot" and d["transform"] == np.eye(4).tolist()
    assert d["cone_angle"] == pytest.approx(30.0) and d["blend"] == 1.0  # clamped
    assert d["intensity"] == (C * P / (4 * math.pi)).tolist()  # a point: the soft size is dropped


def test_blender_area_shapes():
    d, w = convert(blender("AREA", shape="RECTANGLE", size=2.0, size_y=0.5), scale=(3.0, 1.0, 1.0))
    assert (d["type"], d["width"], d["height"], d["two_sided"]) == ("rect", 6.0, 0.5, False) and not w
    np.testing.assert_allclose(d["radiance"], C * P / (math.pi * 3.0))
    d, w = convert(blender("AREA", shape="ELLIPSE", size=2.0, size_y=0.5))
    assert d["type"] == "disk" and d["radius"] == pytest.approx(0.5) and "ellipse" in w[0]
    np.testing.assert_allclose(d["radiance"], C * P / (math.pi * math.pi * 0.25))
    d, w = convert(blender("AREA", shape="SQUARE", size=0.0))
    assert d is None and "zero area" in w[0]


def test_blender_sun_and_unknown():
    m = np.diag([1.0, 1.0, 2.0, 1.0])  # the direction is normalised
    d, _ = convert(blender("SUN", energy=3.0, exposure=-1.0, angle=math.radians(2.0)), m)
    assert d["direction"] == [0, 0, -1] and d["angle"] == pytest.approx(2.0)
    np.testing.assert_allclose(d["irradiance"], C * 1.5)  # strength · 2^exposure, W/m²
    d, w = convert(blender("HEMI"))
    assert d is None and "HEMI" in w[0]


# -- UsdLux -------------------------------------------------------------------------------


def test_usd_emission_and_notes():
    notes = []
    np.testing.assert_allclose(lu.usd_emission((1, 0.5, 0), 3.0, 2.0, None, "usd", notes), [12, 6, 0])
    assert notes == []
    assert (lu.usd_emission((-1, 0, 0), -1.0, 0.0, 20000.0, "usd", notes) == 0).all()
    assert [n.split(" ")[0] for n in notes] == ["color", "intensity", "colorTemperature"]
    notes.clear()
    lu.usd_emission((1, 1, 1), 1.0, 0.0, 20000.0, "cycles", notes)  # Blender's: clamped without a note
    assert notes == []


def test_usd_point_spot_and_area():
    e = np.array([4.0, 8.0, 12.0])
    np.testing.assert_allclose(lu.usd_point_intensity(e, True), e / 4)
    np.testing.assert_allclose(lu.usd_point_intensity(e, False), e)
    np.testing.assert_allclose(lu.usd_spot_intensity(e, True, False, 0.5), e / 4)
    np.testing.assert_allclose(lu.usd_spot_intensity(e, False, False, 0.5), e * math.pi * 0.25)
    np.testing.assert_allclose(lu.usd_spot_intensity(e, False, True, 0.5), e)
    np.testing.assert_allclose(lu.usd_radiance(e, True, 2.0), e / 2)
    assert lu.usd_radiance(e, True, 0.0) is None and lu.usd_radiance(e, False, 0.0) is e


@pytest.mark.parametrize("cone,soft", [(30.0, 0.25), (60.0, 0.5), (89.0, 0.9)])
def test_usd_spot_blend_starts_the_fade_at_the_same_angle(cone, soft):
    blend = lu.usd_spot_blend(cone, soft)
    c = math.cos(math.radians(cone))
    start = math.degrees(math.acos(c + blend * (1 - c)))  # the engine's fade starts at cos θ + blend·(1 − cos θ)
    assert start == pytest.approx(cone * (1 - soft))
    assert lu.usd_spot_blend(cone, 0.0) == 0.0 and lu.usd_spot_blend(cone, 1.0) == 1.0
