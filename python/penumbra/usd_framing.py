"""A camera that frames the whole stage, for stages without a camera (as usdview frames one).

The box is the world-space bounding box of the renderable geometry (every instance's
mesh bounds through its matrix, in the engine's Z-up metres). The camera is a pinhole
of ``FOV`` degrees along the image's smaller side that looks at the box's centre from
the front (the stage's −Y in the engine's Z-up world, the +Z front of a Y-up stage, which
is usdview's default view), turned ``AZIMUTH`` degrees around the up axis and raised
``ELEVATION`` degrees so that three faces of a box show, at the distance where the box's
bounding sphere fits the field of view with a margin ``FIT`` (usdview's frame-fit 1.1).
The field of view is along the smaller side of the stage's render resolution when it
has one; otherwise along x, and the sphere fits any image up to ``ASPECT`` (4:3) times
wider than tall (the render size is not known when the stage is read; a square image
then shows the asset a little smaller).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

FOV = 40.0
AZIMUTH = 30.0
ELEVATION = 20.0
FIT = 1.1
ASPECT = 4.0 / 3.0


def scene_bounds(data) -> Optional[tuple[np.ndarray, np.ndarray]]:
    """(lo, hi) of the instanced meshes in world space, or None when there is no geometry."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    local = {}
    for inst in data.instances:
        k = inst.mesh
        if k not in local:
            p = np.asarray(data.meshes[k].positions, dtype=np.float64).reshape(-1, 3)
            used = np.unique(np.asarray(data.meshes[k].indices).reshape(-1))
            p = p[used[used < len(p)]] if len(used) else p
            local[k] = (p.min(axis=0), p.max(axis=0)) if len(p) else None
        if local[k] is None:
            continue
        a, b = local[k]
        corners = np.array([[x, y, z, 1.0] for x in (a[0], b[0]) for y in (a[1], b[1]) for z in (a[2], b[2])])
        w = corners @ np.asarray(inst.transform, dtype=np.float64).T
        w = w[:, :3] / w[:, 3:4]
        if not np.isfinite(w).all():
            continue
        lo, hi = np.minimum(lo, w.min(axis=0)), np.maximum(hi, w.max(axis=0))
    if not np.isfinite(lo).all():
        return None
    return lo, hi


def framing_camera(data, resolution=None) -> Optional[dict]:
    """The engine camera dict framing ``data``'s geometry (see module doc), or None without geometry."""
    bounds = scene_bounds(data)
    if bounds is None:
        return None
    lo, hi = bounds
    center = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    if not radius > 0.0:
        radius = max(1e-3, 1e-3 * float(np.abs(center).max()))
    az, el = math.radians(AZIMUTH), math.radians(ELEVATION)
    back = np.array([math.sin(az) * math.cos(el), -math.cos(az) * math.cos(el), math.sin(el)])
    axis, aspect = "x", ASPECT
    if resolution is not None and resolution[0] > 0 and resolution[1] > 0:
        axis, aspect = ("y" if resolution[1] < resolution[0] else "x"), 1.0
    # the half angle of the narrower side when the image is up to `aspect` times wider than tall
    half = math.atan(math.tan(math.radians(FOV) / 2.0) / aspect)
    dist = FIT * radius / math.sin(half)
    eye = center + dist * back
    right = np.cross(np.array([0.0, 0.0, 1.0]), back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, up, back, eye
    return {"type": "pinhole", "transform": m, "fov": FOV, "fov_axis": axis}


def describe(cam: dict) -> str:
    eye = cam["transform"][:3, 3]
    return f"at ({eye[0]:.4g}, {eye[1]:.4g}, {eye[2]:.4g}), fov {cam['fov']:g}°"
