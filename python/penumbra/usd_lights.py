"""UsdLux lights → engine light and environment dicts (used by :mod:`penumbra.usd`).

Units: :mod:`penumbra.light_units` (UsdLux intensity · 2^exposure · color · blackbody, normalize,
the point and spot limits, the spot's blend). Shapes:

* ``RectLight`` / ``DiskLight`` → ``rect`` / ``disk`` (one-sided, toward −Z);
* ``SphereLight`` → ``sphere`` (radius scaled by the world transform); with radius 0 or
  ``treatAsPoint`` a ``point`` light;
* ``SphereLight`` + ``ShapingAPI`` (cone angle < 180°) → ``spot`` at the sphere's centre shining
  along −Z, ``cone_angle`` = ``shaping:cone:angle`` (UsdLux's angle is already off the axis, a
  half-angle), ``blend`` from ``shaping:cone:softness``. The engine's spot is a point: a radius is
  dropped (warned);
* ``DistantLight`` → ``distant``: irradiance = I·2^E·color W/m² at normal incidence (Cycles' sun
  strength), whether or not ``normalize`` is set; ``angle`` is UsdLux's angular *diameter*
  (degrees), as the engine's;
* ``DomeLight`` / ``DomeLight_1`` → the environment: color × I·2^E, ``texture:file`` a lat-long map
  (decoded by :mod:`penumbra.textures`). Orientation per UsdLux: a ``DomeLight``'s texture has its
  top pole on the dome's +Y and follows OpenEXR's lat-long layout (image centre toward +Z,
  longitude π/2 toward +X); ``DomeLight_1``'s ``poleAxis`` = "Z", or "scene" on a Z-up stage,
  first turns the dome by +90° about X (UsdImaging's ``domeOffset``). The engine's map follows
  Cycles (Z up, centre toward +X, u toward −Y), so env → world = (stage→world · dome local→world,
  unit axes) · pole offset · C, where C takes the Cycles frame to the EXR frame, (x, y, z) ↦ (y, z, x).
  A constant texture becomes a colour.

Blender's exporter (detected from the root layer's ``doc`` = "Blender v…"; measured with
5.0.1, ``tests/python/data/make_blender_lights_fixture.py``) — each quirk is undone and named in
one warning per stage:

* sun: ``intensity`` = Strength / 4 (→ ×4) and ``angle`` = half the sun's angular diameter (→ ×2);
* every light has ``enableColorTemperature = 1`` whatever Blender's own "Temperature" switch (off
  by default) says, and ``colorTemperature`` only when it differs from 6500 K: the flag is
  ignored at 6500 K; a written temperature is applied with Cycles' normalisation;
* spots: ``shaping:cone:softness`` is Blender's Spot Blend, which is already the engine's
  ``blend`` (cos-space smoothstep), not UsdLux's angle-space softness; the spot's radius (Blender's
  soft size) is dropped as the engine's spot is a point;
* the world: a colour Background is written as a DomeLight whose texture is a 1×1 EXR of the
  colour (read as that colour); an Environment Texture is written without the Background's
  Strength (intensity 1 is used: the Strength is lost, warned) and, without a Mapping node,
  without the +90° X / +90° Z turn that Blender writes when there is one (the turn is restored,
  so the map lands where Cycles puts it).
"""

from __future__ import annotations

import math
import os
import re
from typing import Optional

import numpy as np

from . import textures as _textures
from .usd_visibility import light_options
from .light_units import usd_emission, usd_point_intensity, usd_radiance, usd_spot_blend, usd_spot_intensity

# Cycles (engine) lat-long frame -> UsdLux / OpenEXR lat-long frame (pole +Y, centre +Z).
CYCLES_TO_EXR = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
# +90° about X (column vectors): what UsdImaging applies to a Z-pole DomeLight_1.
ROT_X_90 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
# What Blender writes on a world with a Mapping node of zero rotation: rotateXYZ (90, 0, 90).
BLENDER_DOME = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]) @ ROT_X_90

LIGHT_TYPES = ("RectLight", "DiskLight", "SphereLight", "DistantLight", "DomeLight", "DomeLight_1")

# -- Blender -----------------------------------------------------------------------


def blender_version(stage) -> Optional[str]:
    """"5.0.1" when the root layer's doc says the file was written by Blender, else None."""
    doc = stage.GetRootLayer().documentation or ""
    m = re.match(r"\s*Blender v(\d+(?:\.\d+)*)", doc)
    return m.group(1) if m else None


# -- conversion ----------------------------------------------------------------------


def _unit_axes(m: np.ndarray) -> np.ndarray:
    """``m`` (4x4) with unit-length axis columns (no scale), translation kept."""
    out = np.array(m, dtype=np.float64)
    n = np.linalg.norm(out[:3, :3], axis=0)
    n[n == 0] = 1.0
    out[:3, :3] /= n
    return out


def _get(attr, t, default):
    if not attr:
        return default
    v = attr.Get(t)
    return default if v is None else v


class LightConverter:
    """Converts the light prims of one stage; owned by ``penumbra.usd._Reader``."""

    def __init__(self, reader):
        self.r = reader
        self.stage = reader.stage
        self.t = reader.time
        self.warn = reader.warn
        self.blender = blender_version(self.stage)
        self._quirks: set[str] = set()
        self.dome = None  # path of the dome used as the environment

    # -- helpers --------------------------------------------------------------------

    def quirk(self, key: str, text: str):
        """One warning per Blender quirk per stage."""
        if key not in self._quirks:
            self._quirks.add(key)
            self.warn(f"Blender v{self.blender} export: {text}")

    def emission(self, prim, path, notes) -> tuple[np.ndarray, bool]:
        """``(I·2^E·color·blackbody, normalize)`` of a light prim."""
        from pxr import UsdLux

        api = UsdLux.LightAPI(prim)
        t = self.t
        kelvin, white_point = None, "usd"
        if bool(_get(api.GetEnableColorTemperatureAttr(), t, False)):
            temp_attr = api.GetColorTemperatureAttr()
            kelvin = float(_get(temp_attr, t, 6500.0))
            if self.blender is not None:
                self.quirk(
                    "temperature",
                    "every light has enableColorTemperature = 1 whatever Blender's own Temperature switch "
                    "(off by default); ignored at the default 6500 K, a written colorTemperature is applied "
                    "with Cycles' blackbody")
                white_point = "cycles"
                if not (temp_attr.HasAuthoredValue() and abs(kelvin - 6500.0) > 1e-3):
                    kelvin = None
        emission = usd_emission(_get(api.GetColorAttr(), t, (1.0, 1.0, 1.0)), float(_get(api.GetIntensityAttr(), t, 1.0)),
                                float(_get(api.GetExposureAttr(), t, 0.0)), kelvin, white_point, notes)
        for name, getter in (("diffuse", api.GetDiffuseAttr), ("specular", api.GetSpecularAttr)):
            v = float(_get(getter(), t, 1.0))
            if abs(v - 1.0) > 1e-6:
                notes.append(f"inputs:{name} {v:g} (non-physical multiplier)")
        if api.GetFiltersRel().GetTargets():
            notes.append("light:filters")
        return emission, bool(_get(api.GetNormalizeAttr(), t, False))

    # -- entry point -----------------------------------------------------------------

    def convert(self, prim):
        """Append the engine dict(s) of light ``prim`` to the reader's SceneData (or warn)."""
        path, kind = str(prim.GetPath()), prim.GetTypeName()
        notes: list[str] = []
        first = len(self.r.data.lights)
        if kind in ("DomeLight", "DomeLight_1"):
            self.dome_light(prim, path, kind, notes)
        elif kind == "DistantLight":
            self.distant(prim, path, notes)
        else:
            self.local_light(prim, path, kind, notes)
        options = light_options(prim, self.t)
        for _, light in self.r.data.lights[first:]:
            light.update(options)
        if notes:
            self.warn(f"{path}: not supported, ignored: {'; '.join(notes)}")

    # -- local lights ------------------------------------------------------------------

    def shaping(self, prim, kind, notes) -> Optional[tuple[float, float]]:
        """``(cone half-angle °, softness)`` when ShapingAPI restricts the cone, else None."""
        from pxr import UsdLux

        if not prim.HasAPI(UsdLux.ShapingAPI):
            return None
        sh = UsdLux.ShapingAPI(prim)
        t = self.t
        cone = float(_get(sh.GetShapingConeAngleAttr(), t, 90.0))
        soft = float(_get(sh.GetShapingConeSoftnessAttr(), t, 0.0))
        focus = float(_get(sh.GetShapingFocusAttr(), t, 0.0))
        if focus > 0:
            notes.append(f"shaping:focus {focus:g}")
        if _get(sh.GetShapingIesFileAttr(), t, None):
            notes.append("shaping:ies:file (IES profile)")
        if kind != "SphereLight":
            if cone < 90.0 - 1e-6:
                notes.append(f"ShapingAPI cone on a {kind} (only SphereLight spots)")
            return None
        if not math.isfinite(cone) or cone >= 180.0:
            return None
        return cone, min(max(soft if math.isfinite(soft) else 0.0, 0.0), 1.0)

    def local_light(self, prim, path, kind, notes):
        from pxr import UsdLux

        t = self.t
        scaled, normalize = self.emission(prim, path, notes)
        m = self.r.world_of(prim)
        axes = m[:3, :3]
        shape = self.shaping(prim, kind, notes)
        if kind == "RectLight":
            lt = UsdLux.RectLight(prim)
            if _get(lt.GetTextureFileAttr(), t, None):
                notes.append("RectLight texture")
            w, h = float(_get(lt.GetWidthAttr(), t, 1.0)), float(_get(lt.GetHeightAttr(), t, 1.0))
            area = w * h * np.linalg.norm(np.cross(axes[:, 0], axes[:, 1]))
            light = {"type": "rect", "transform": m, "width": w, "height": h}
        elif kind == "DiskLight":
            r = float(_get(UsdLux.DiskLight(prim).GetRadiusAttr(), t, 0.5))
            area = math.pi * r * r * np.linalg.norm(np.cross(axes[:, 0], axes[:, 1]))
            light = {"type": "disk", "transform": m, "radius": r}
        else:
            lt = UsdLux.SphereLight(prim)
            r = float(_get(lt.GetRadiusAttr(), t, 0.5))
            position = [float(x) for x in m[:3, 3]]
            scales = np.linalg.norm(axes, axis=0)
            if np.ptp(scales) > 1e-6 * max(scales.max(), 1e-300):
                notes.append("non-uniform scale on a SphereLight (the mean scale is used)")
            rw = r * float(scales.mean())
            point = rw <= 0.0 or bool(_get(lt.GetTreatAsPointAttr(), t, False))
            if shape is not None:
                self.spot(path, m, scaled, normalize, point, rw, shape, notes)
                return
            if point:
                self.r.data.lights.append((path, {"type": "point", "position": position,
                                                  "intensity": usd_point_intensity(scaled, normalize).tolist()}))
                return
            area = 4.0 * math.pi * rw * rw
            light = {"type": "sphere", "position": position, "radius": rw}
        radiance = usd_radiance(scaled, normalize, area)
        if radiance is None:
            self.warn(f"{path}: zero-area {kind}; skipped")
            return
        light["radiance"] = radiance.tolist()
        if light["type"] in ("rect", "disk"):
            light["two_sided"] = False
        self.r.data.lights.append((path, light))

    def spot(self, path, m, scaled, normalize, point, rw, shape, notes):
        cone, soft = shape
        if not cone > 0.0:
            self.warn(f"{path}: ShapingAPI cone angle {cone:g}° emits nothing; skipped")
            return
        if self.blender is not None:
            self.quirk(
                "spot",
                "spots are SphereLight + ShapingAPI whose shaping:cone:softness is Blender's Spot Blend "
                "(used as the engine's blend, not converted from UsdLux's angle-space softness); the spot's "
                "radius (Blender's soft size) is dropped, the engine's spot is a point")
            blend = soft
        else:
            blend = usd_spot_blend(cone, soft)
            if not point and rw > 0.0:
                notes.append(f"spot radius {rw:g} m (the engine's spot is a point of the same on-axis intensity)")
        self.r.data.lights.append((path, {
            "type": "spot",
            "transform": _unit_axes(m),
            "intensity": usd_spot_intensity(scaled, normalize, point, rw).tolist(),
            "cone_angle": float(cone),
            "blend": float(blend),
        }))

    # -- distant ----------------------------------------------------------------------

    def distant(self, prim, path, notes):
        from pxr import UsdLux

        irradiance, _normalize = self.emission(prim, path, notes)
        angle = float(_get(UsdLux.DistantLight(prim).GetAngleAttr(), self.t, 0.53))
        if self.blender is not None:
            self.quirk("sun", "sun lights are written with intensity = Strength / 4 and angle = half the "
                              "sun's angular diameter (×4 and ×2 restored)")
            irradiance = irradiance * 4.0
            angle = angle * 2.0
        if not math.isfinite(angle) or angle < 0.0:
            notes.append(f"angle {angle:g} (read as 0)")
            angle = 0.0
        if angle >= 180.0:
            notes.append(f"angle {angle:g}° (clamped to 179.9°: a dome light is meant)")
            angle = 179.9
        m = self.r.world_of(prim)
        d = m[:3, :3] @ np.array([0.0, 0.0, -1.0])
        n = np.linalg.norm(d)
        if not n > 0:
            self.warn(f"{path}: DistantLight with a degenerate transform; skipped")
            return
        self.r.data.lights.append((path, {
            "type": "distant",
            "direction": (d / n).tolist(),
            "irradiance": irradiance.tolist(),
            "angle": angle,
        }))

    # -- dome ---------------------------------------------------------------------------

    def dome_light(self, prim, path, kind, notes):
        from pxr import UsdGeom, UsdLux

        if self.dome is not None:
            self.warn(f"{path}: a second DomeLight ({self.dome} is the environment); skipped")
            return
        self.dome = path
        t = self.t
        color, _normalize = self.emission(prim, path, notes)
        dome = UsdLux.DomeLight_1(prim) if kind == "DomeLight_1" else UsdLux.DomeLight(prim)
        env: dict = {"color": color.tolist()}
        tex_attr = dome.GetTextureFileAttr()
        asset = _get(tex_attr, t, None)
        pixels = None
        file = None
        if asset is not None and str(asset.path):
            fmt = str(_get(dome.GetTextureFormatAttr(), t, "automatic"))
            if fmt not in ("automatic", "latlong"):
                notes.append(f"texture:format {fmt!r} (only latlong; texture dropped)")
            else:
                file, shown = resolve_asset(tex_attr, asset)
                try:
                    pixels = _textures.load_texture(file, "auto", warn=lambda s: self.warn(f"{path}: {s}"))
                except (OSError, ValueError) as e:
                    self.warn(f"{path}: texture {shown}: {e}; using the colour alone")
        if pixels is not None:
            flat = pixels.reshape(-1, pixels.shape[2])
            if (flat == flat[0]).all():
                # A constant map is a colour (what Blender writes for a world colour).
                rgb = flat[0, :3] if flat.shape[1] >= 3 else np.repeat(flat[0, :1], 3)
                env["color"] = (color * rgb).tolist()
                if self.blender is not None:
                    name = os.path.basename(str(asset.path))
                    self.quirk("world_color", "a world colour is written as a DomeLight whose texture is a "
                                              f"constant EXR ({name}); read as that colour")
                pixels = None
        if pixels is not None:
            if self.blender is not None and not UsdLux.LightAPI(prim).GetIntensityAttr().HasAuthoredValue():
                self.quirk("world_strength", "a world with an Environment Texture is written without its "
                                             "Background Strength (intensity 1 used; the Strength is lost)")
            local = np.array(UsdGeom.Xformable(prim).GetLocalTransformation(t), dtype=np.float64).T
            m = self.r.world_of(prim)
            if self.blender is not None and kind == "DomeLight" and np.allclose(local[:3, :3], np.eye(3), atol=1e-6):
                self.quirk("world_rotation", "a world without a Mapping node is written without the dome "
                                             "rotation (90°, 0, 90°) it gets with one; restored")
                m = m.copy()
                m[:3, :3] = m[:3, :3] @ BLENDER_DOME
            pole = np.eye(3)
            if kind == "DomeLight_1":
                axis = str(_get(dome.GetPoleAxisAttr(), t, "scene"))
                up = UsdGeom.GetStageUpAxis(self.stage)
                if axis == "Z" or (axis == "scene" and up == UsdGeom.Tokens.z):
                    pole = ROT_X_90
            rot = _unit_axes(m)[:3, :3] @ pole @ CYCLES_TO_EXR
            transform = np.eye(4)
            transform[:3, :3] = rot
            env["texture"] = self.r.add_texture(os.path.basename(file), pixels, "clamp",
                                                key=(os.path.abspath(file), "auto", "clamp", "dome"))
            env["transform"] = transform
        self.r.data.environment = env


def resolve_asset(attr, asset) -> tuple[str, str]:
    """``(file to open, name to show)`` of an asset-valued attribute: the resolved path, or the
    written path anchored to the layer that authored it."""
    shown = str(asset.path)
    if asset.resolvedPath:
        return asset.resolvedPath, shown
    from pxr import Sdf

    layer = None
    for spec in attr.GetPropertyStack():
        layer = spec.layer
        break
    if layer is not None and not os.path.isabs(shown):
        anchored = Sdf.ComputeAssetPathRelativeToLayer(layer, shown)
        if (not anchored or not os.path.isabs(anchored)) and layer.realPath:
            anchored = os.path.normpath(os.path.join(os.path.dirname(layer.realPath), shown))
        if anchored and anchored != shown:
            return anchored, f"{shown} ({anchored})"
    return shown, shown
