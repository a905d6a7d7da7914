"""Penumbra: global-illumination methods side by side (Rust engine, Python front).

    scene, warnings = penumbra.load_usd("scenes/cornell-box.usda")
    res = penumbra.render(scene, "pt", spp=64, size=(256, 256))
    res.image, res.aovs, res.report

See README.md for the scene dictionaries and the report.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from . import _core
from ._core import Scene, RayBench, error_metrics, eval_nodes, methods, read_exr, write_exr, write_png

__all__ = [
    "Scene",
    "RayBench",
    "Result",
    "render",
    "Session",
    "methods",
    "error_metrics",
    "write_exr",
    "write_png",
    "read_exr",
    "eval_nodes",
    "load_usd",
    "METHOD_IDS",
]

#: Method ids, fixed for the whole project.
METHOD_IDS = ("pt", "lt", "bdpt", "pm", "ppm", "sppm", "ic", "ao", "pbgi", "vpl", "mlt")


@dataclass
class Result:
    """A finished (or cancelled) render: ``image`` f32[H,W,4] top row first,
    ``aovs`` {name: f32[H,W,C]}, ``report`` dict (README, "Report")."""

    image: np.ndarray
    aovs: dict
    report: dict


def render(
    scene: Scene,
    method: str = "pt",
    *,
    spp: Optional[int] = None,
    time: Optional[float] = None,
    target_error: Optional[float] = None,
    size: tuple[int, int] = (256, 256),
    crop: Optional[tuple[int, int, int, int]] = None,
    seed: int = 0,
    threads: int = 0,
    settings: Optional[dict] = None,
    light_passes: bool = False,
    lpes: Optional[dict] = None,
    on_tile: Optional[Callable] = None,
    on_progress: Optional[Callable] = None,
) -> Result:
    """Render ``scene`` with ``method`` (see ``methods()``).

    ``spp`` samples per pixel, or ``time`` seconds (whole passes while the
    budget lasts); neither: 64 spp. ``target_error`` stops once the report's
    estimated rel_mse (``report["error_estimate"]``) is at most it, checked
    after every pass (with ``spp`` or ``time``, whichever comes first; alone,
    no sample limit). ``crop`` = (x, y from the top, w, h) of the
    full ``size`` frame; the image has the crop's size. ``threads`` 0 = all
    cores; the image does not depend on it. ``on_tile(x, y, w, h, rgba)``
    (full-frame position, y from the top, rgba f32[h,w,4]) and
    ``on_progress(fraction, info) -> bool`` (False cancels) run on the calling
    thread. A cancelled render returns what it has.

    ``light_passes`` adds Blender's light passes to ``aovs`` (DiffDir, DiffInd,
    DiffCol, GlossDir, GlossInd, GlossCol, TransDir, TransInd, TransCol, Emit,
    Env; Direct/Indirect divided by their Color, as Cycles) and the lecture's
    path classes (lpe_direct, lpe_indirect_diffuse, lpe_caustics, lpe_sds);
    ``lpes`` = {name: expression} adds the user's own light-path expressions
    (README, "Light passes"). Rendered by ``pt``.
    """
    image, aovs, report = _core.render(
        scene,
        method,
        spp=spp,
        time=time,
        target_error=target_error,
        size=tuple(size),
        crop=None if crop is None else tuple(crop),
        seed=seed,
        threads=threads,
        settings=settings or {},
        light_passes=light_passes,
        lpes=list((lpes or {}).items()),
        on_tile=on_tile,
        on_progress=on_progress,
    )
    return Result(image=image, aovs=aovs, report=report)


class Session:
    """A render session over ``scene`` (the viewport's): the meshes' BVHs are built at the
    first render and kept; each render builds only the instance-level BVH, the lights and
    the materials, so camera moves and edits through the scene's own methods
    (``set_camera``, ``set_instance_transform``, ``set_light``, ``set_material``, …) start
    fast. Method caches (``ic``'s records) are kept while only the camera changes.
    Meshes may be added, never replaced: a new scene needs a new session."""

    def __init__(self, scene: Scene):
        self._core = _core.Session(scene)

    @property
    def scene(self) -> Scene:
        return self._core.scene

    @property
    def stats(self) -> dict:
        """``renders``, ``blas_builds`` (mesh BVHs built), ``cache_resets``."""
        r, b, c = self._core.stats()
        return {"renders": r, "blas_builds": b, "cache_resets": c}

    def cancel(self):
        """Cancel the running render from any thread (it returns what it has at its next
        check, ``report["cancelled"]``, without waiting for a callback)."""
        self._core.cancel()

    def render(self, method: str = "pt", **kw) -> Result:
        """As :func:`render` (same keywords, without the scene); the report gains ``session``."""
        kw = dict(kw)
        if "size" in kw:
            kw["size"] = tuple(kw["size"])
        if kw.get("crop") is not None:
            kw["crop"] = tuple(kw["crop"])
        kw["settings"] = kw.get("settings") or {}
        kw["lpes"] = list((kw.get("lpes") or {}).items())
        image, aovs, report = self._core.render(method, **kw)
        return Result(image=image, aovs=aovs, report=report)


def load_usd(path, frame=None):
    """Load a USD file: returns (Scene, warnings); ``frame`` = the time code to read (default: start)."""
    from .usd import load_usd as _load

    return _load(path, frame)
