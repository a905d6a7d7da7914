"""Light units, in one place for both transfers: Blender's light settings (the add-on's ``bpy``
route) and UsdLux's (:mod:`penumbra.usd_lights`) → the engine's light dicts (README, "Scene
dictionaries"). Engine units: radiance W/(m²·sr) on shapes, intensity W/sr on points and spots,
irradiance W/m² on distant lights.

Blender (Cycles' units), power P = ``energy`` · 2^``exposure`` W, colour c:

* point: intensity c·P/(4π) W/sr, a ``sphere`` of that intensity when the soft size is > 0;
* spot: the point's intensity, ``cone_angle`` = ``spot_size``/2, ``blend`` = ``spot_blend``,
  ``radius`` the soft size (the engine's spot is a point: the radius only sets its Soft
  Falloff; Cycles' soft shadows are not reproduced);
* area: radiance c·P/(π·A) over the world-space area A, one-sided; an ellipse is a disk of its area;
* sun: irradiance c·P W/m² (its ``energy`` is the strength), ``angle`` its angular diameter.

UsdLux (1 nit read as 1 W/(m²·sr), no 683 lm/W factor): L = intensity · 2^exposure · color ·
blackbody(colorTemperature), ÷ the world-space area when ``normalize``; a point (sphere of radius 0
or ``treatAsPoint``) has intensity L/4 W/sr normalized — the r → 0 limit of the normalized sphere,
L·π r² = I/(4π r²)·π r² — and L W/sr not; a spot's blend reproduces UsdLux's angle-space softness
(:func:`usd_spot_blend`).

Colour temperature: :func:`blackbody_rgb`, ``UsdLux.BlackbodyTemperatureAsRgb`` (Cycles' blackbody
table, = Blender's ``temperature_color``), of Rec.709 luminance 1; UsdLux asks for 6500 K to be
white, so its colours are divided by the 6500 K colour channel-wise (``white_point="usd"``).
"""

from __future__ import annotations

import math
from typing import Callable, Optional

import numpy as np

_REC709_Y = np.array([0.2126, 0.7152, 0.0722])
T_MIN, T_MAX = 1000.0, 10000.0


def blackbody_rgb(kelvin: float, white_point: str = "usd") -> np.ndarray:
    """The linear Rec.709 colour of a black body at ``kelvin`` (clamped to 1000–10000 K), of
    Rec.709 luminance 1.

    ``white_point="usd"``: divided channel-wise by the 6500 K colour, so 6500 K is exactly white
    (the UsdLux rule). ``"cycles"``: not divided — 6500 K is (1.04, 0.98, 1.03), as Cycles,
    Blender's ``temperature_color`` and ``UsdLux.BlackbodyTemperatureAsRgb`` give it.
    """
    from pxr import UsdLux

    def table(t: float) -> np.ndarray:
        return np.array(UsdLux.BlackbodyTemperatureAsRgb(t), dtype=np.float64)

    rgb = table(float(min(max(kelvin, T_MIN), T_MAX)))
    if white_point == "usd":
        rgb = rgb / table(6500.0)
    elif white_point != "cycles":
        raise ValueError(f"white_point must be 'usd' or 'cycles', got {white_point!r}")
    return rgb / float(_REC709_Y @ rgb)


# -- Blender ------------------------------------------------------------------------------


def _exposure(light) -> float:
    return 2.0 ** float(getattr(light, "exposure", 0.0))


def blender_light(light, m: np.ndarray, scale, unit: float, warn: Callable[[str], None],
                  name: str) -> Optional[dict]:
    """A Blender light (its ``bpy`` data, or anything with the same attributes) → engine dict, or
    None (warned) when it cannot be used. ``m``: its orthonormal local→world matrix (scene unit
    applied), ``scale``: the per-axis scale taken out of it, ``unit``: the scene's unit scale."""
    power = float(light.energy) * _exposure(light)
    color = np.array(light.color, dtype=np.float64)
    t = light.type
    if t in ("POINT", "SPOT"):
        intensity = (color * power / (4 * math.pi)).tolist()
        pos = m[:3, 3].tolist()
        radius = float(light.shadow_soft_size) * unit
        if t == "SPOT":
            d = {"type": "spot", "transform": m.tolist(), "intensity": intensity,
                 "cone_angle": math.degrees(float(light.spot_size) / 2.0),
                 "blend": min(max(float(light.spot_blend), 0.0), 1.0)}
            if radius > 0:
                d["radius"] = radius  # only its Soft Falloff: the engine's spot is a point
            return d
        if radius > 0:
            return {"type": "sphere", "position": pos, "radius": radius, "intensity": intensity}
        return {"type": "point", "position": pos, "intensity": intensity}
    if t == "AREA":
        sx = float(light.size) * scale[0]
        sy = (float(light.size_y) if light.shape in ("RECTANGLE", "ELLIPSE") else float(light.size)) * scale[1]
        if light.shape in ("SQUARE", "RECTANGLE"):
            area = sx * sy
            d = {"type": "rect", "transform": m.tolist(), "width": sx, "height": sy}
        else:
            if abs(sx - sy) > 1e-6 * max(sx, sy):
                warn(f"light '{name}': an ellipse is rendered as a disk of the same area")
            r = 0.5 * math.sqrt(sx * sy)
            area = math.pi * r * r
            d = {"type": "disk", "transform": m.tolist(), "radius": r}
        if area <= 0:
            warn(f"light '{name}': zero area (skipped)")
            return None
        d["radiance"] = (color * power / (math.pi * area)).tolist()
        d["two_sided"] = False
        return d
    if t == "SUN":
        direction = -m[:3, 2]
        return {"type": "distant", "direction": (direction / np.linalg.norm(direction)).tolist(),
                "irradiance": (color * float(light.energy) * _exposure(light)).tolist(),
                "angle": math.degrees(float(light.angle))}
    warn(f"light '{name}': type {t} not supported (skipped)")
    return None


# -- UsdLux -------------------------------------------------------------------------------


def usd_emission(color, intensity: float, exposure: float, kelvin: Optional[float], white_point: str,
                 notes: list) -> np.ndarray:
    """L = intensity · 2^exposure · color (· :func:`blackbody_rgb` of ``kelvin`` unless None), before
    any ``normalize``. What cannot be used is clamped and said in ``notes``."""
    color = np.array(color, dtype=np.float64)
    if not np.isfinite(color).all() or (color < 0).any():
        notes.append(f"color {tuple(color)} (negative / not finite; clamped)")
        color = np.nan_to_num(np.maximum(color, 0.0))
    scale = intensity * 2.0 ** exposure
    if not math.isfinite(scale) or scale < 0:
        notes.append(f"intensity {intensity:g} · 2^{exposure:g} (negative / not finite; light off)")
        scale = 0.0
    if kelvin is not None:
        if white_point == "usd" and not T_MIN <= kelvin <= T_MAX:
            notes.append(f"colorTemperature {kelvin:g} K outside 1000-10000 K (clamped)")
        color = color * blackbody_rgb(kelvin, white_point)
    return scale * color


def usd_point_intensity(emission: np.ndarray, normalize: bool) -> np.ndarray:
    """Intensity (W/sr) of a point SphereLight: L/4 normalized (radiance I/(4π r²) on a sphere of
    projected area π r², whatever r), L not."""
    return emission / 4.0 if normalize else emission


def usd_spot_intensity(emission: np.ndarray, normalize: bool, point: bool, radius: float) -> np.ndarray:
    """On-axis intensity (W/sr) of a shaped SphereLight: L/4 normalized (any radius), L·π r² for a
    sphere and L for a point not."""
    if normalize:
        return emission / 4.0
    return emission if point else emission * math.pi * radius * radius


def usd_spot_blend(cone: float, softness: float) -> float:
    """The engine's ``blend`` (smoothstep in cos θ over blend·(1 − cos θ), as Cycles) whose fade starts
    where UsdLux's (smoothstep in angle from θ(1 − softness) to θ) does; ``cone`` = θ in degrees."""
    th = math.radians(cone)
    c0 = math.cos(th)
    blend = 1.0 if softness >= 1.0 else (math.cos(th * (1.0 - softness)) - c0) / max(1.0 - c0, 1e-12)
    return float(min(max(blend, 0.0), 1.0))


def usd_radiance(emission: np.ndarray, normalize: bool, area: float) -> Optional[np.ndarray]:
    """Radiance of a RectLight / DiskLight / SphereLight of world-space ``area``: L, or L/area when
    normalized (None for a normalized light of zero area)."""
    if not normalize:
        return emission
    return emission / area if area > 0.0 else None
