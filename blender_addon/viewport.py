"""Viewport rendering: the engine scene kept in step with the depsgraph (:class:`SceneSync`),
a progressive render on a worker thread that restarts when the view or the scene changes
(:class:`ViewportSession`), the view's camera (:func:`view_camera`), and drawing through
Blender's ``gpu`` module (:func:`draw_image`).

The engine side is a ``penumbra.Session`` over the synced scene: the meshes' BVHs are built
at the first render and kept, so a view change or an edit restarts with only the instance-level
BVH, the lights and the materials rebuilt; ``ic`` keeps its records while only the view moves.

Threads: ``Session.render`` releases the GIL while it works and calls back (tiles,
progress) on the worker thread; the callbacks only copy pixels and never touch ``bpy``. The
scene is changed only on the main thread, after the worker has stopped (a restart cancels
the render through ``Session.cancel``, which it sees at its next check — one tile, one batch
of cache records).
"""

from __future__ import annotations

import threading
import time

import numpy as np

from .deps import penumbra

#: Interactive methods (the rest need a whole-frame pre-pass or are too slow to restart);
#: ``ic`` keeps its cache between renders while only the view moves, ``vpl`` renders a fresh
#: set of virtual point lights per pass.
INTERACTIVE = ("pt", "ao", "ic", "vpl")
#: Cycles' default Start Pixels (``cycles.preview_start_resolution``).
START_RESOLUTION = 64


def coarse_divider(width: int, height: int, pixel_size: int = 1, start: int = START_RESOLUTION) -> int:
    """The coarse frame's divider as Cycles picks its start resolution: halve the region until
    it has at most ``start``² pixels, times the viewport's Pixel Size."""
    d = 1
    while (width // d) * (height // d) > start * start and d < 64:
        d *= 2
    return d * max(1, int(pixel_size))


def pixel_size(scene) -> int:
    """Viewport ▸ Pixel Size (``render.preview_pixel_size``): 'AUTO' follows the interface's
    pixel size (2 on high-DPI displays), as in Cycles."""
    v = getattr(scene.render, "preview_pixel_size", "AUTO")
    if v == "AUTO":
        try:
            import bpy

            return max(1, int(round(bpy.context.preferences.system.pixel_size)))
        except Exception:
            return 1
    return max(1, int(v))


def start_resolution(scene) -> int:
    """Cycles' Start Pixels when the Cycles settings exist, else its default."""
    c = getattr(scene, "cycles", None)
    return int(getattr(c, "preview_start_resolution", START_RESOLUTION) or START_RESOLUTION)


def _upscale(img, d: int, w: int, h: int):
    return img if d == 1 else np.repeat(np.repeat(img, d, 0), d, 1)[:h, :w]


class SceneSync:
    """The viewport's engine scene. ``sync`` applies depsgraph updates: a transform edit moves
    the object's instances, a light edit replaces that light, a material edit reconverts that
    material only; anything else (geometry, objects added or removed, the world, images)
    exports the scene again. ``exports`` counts full exports."""

    def __init__(self):
        self.scene = None
        self.session = None
        self.index: dict = {}
        self.exports = 0
        self.incremental = 0

    def full(self, depsgraph, warn):
        from .export_bpy import build_scene

        self.index = {}
        self.scene = build_scene(depsgraph, 64, 64, warn, {}, index=self.index, camera=False)
        self.session = penumbra.Session(self.scene)  # a new scene: its BVHs are built anew
        self.exports += 1

    def sync(self, depsgraph, warn) -> str:
        """'full', 'incremental' or 'none': what the updates of ``depsgraph`` needed."""
        if self.scene is None:
            self.full(depsgraph, warn)
            return "full"
        plan = self.plan(depsgraph.updates)
        if plan is None:
            self.full(depsgraph, warn)
            return "full"
        if not any(plan.values()):
            return "none"
        try:
            self.apply(depsgraph, plan, warn)
        except Exception as e:  # an edit the incremental path cannot take: export again
            warn(f"viewport: incremental update failed ({e}); exporting again")
            self.full(depsgraph, warn)
            return "full"
        self.incremental += 1
        return "incremental"

    def plan(self, updates):
        """{'move': [object], 'lights': [object], 'materials': [material]} or None (export)."""
        import bpy

        plan: dict = {"move": [], "lights": [], "materials": []}
        for u in updates:
            idb = u.id
            if isinstance(idb, (bpy.types.Scene, bpy.types.ShaderNodeTree)):
                continue  # settings are read when a render starts; node trees come with their material
            if isinstance(idb, bpy.types.Material):
                if idb.name not in self.index.get("materials", {}):
                    return None
                plan["materials"].append(idb)
            elif isinstance(idb, bpy.types.Light):
                continue  # its object's update follows
            elif isinstance(idb, bpy.types.Object):
                if idb.type == "LIGHT":
                    if idb.name not in self.index["lights"]:
                        return None
                    plan["lights"].append(idb)
                elif u.is_updated_geometry:
                    return None
                elif u.is_updated_transform:
                    entries = self.index["instances"].get(idb.name)
                    if not entries or len(entries) != 1 or entries[0][1]:
                        return None  # not exported, or instanced by others: export again
                    plan["move"].append(idb)
                # shading-only tags on objects come with material edits
            elif isinstance(idb, bpy.types.Mesh):
                if u.is_updated_geometry:
                    return None
            else:
                return None
        return plan

    def apply(self, depsgraph, plan, warn):
        from .export_bpy import _m4, _scaled, light_dict
        from .visibility import light_options

        bscene = depsgraph.scene_eval if hasattr(depsgraph, "scene_eval") else depsgraph.scene
        unit = float(bscene.unit_settings.scale_length) or 1.0
        for obj in plan["move"]:
            ev = obj.evaluated_get(depsgraph)
            (iid, _), = self.index["instances"][obj.name]
            self.scene.set_instance_transform(iid, _scaled(_m4(ev.matrix_world), unit))
        for obj in plan["lights"]:
            ev = obj.evaluated_get(depsgraph)
            d = light_dict(ev, _m4(ev.matrix_world), unit, warn)
            if d is None:
                raise RuntimeError(f"light '{obj.name}' cannot be used")
            d.update(light_options(ev))
            self.scene.set_light(self.index["lights"][obj.name], d)
        conv = self.index["converter"]
        for mat in plan["materials"]:
            self.scene.set_material(self.index["materials"][mat.name], conv.convert(mat))


class ViewportSession:
    """One progressive render of the viewport at a time, on a worker thread: a coarse frame
    (Cycles' start resolution: :func:`coarse_divider`, 1 spp) and then the resolution of the
    Pixel Size, refined pass by pass up to ``spp``. ``restart`` cancels the running render and
    starts anew; ``image()`` is the newest frame (float32 [h, w, 4], top row first).
    ``reports`` holds the reports of the renders (coarse and full) of the latest restart."""

    def __init__(self):
        self._thread = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._image = None
        self._engine = None
        self.key = None
        self.frames = 0
        self.error = None
        self.finished = False
        self.reports: list = []
        #: perf_counter() at the latest restart and when its first (coarse) frame arrived
        self.started_at = None
        self.first_frame_at = None

    def engine_session(self, target):
        """The ``penumbra.Session`` for ``target`` (a Session, or a Scene: its session is kept
        while the same Scene comes back)."""
        if isinstance(target, penumbra.Session):
            self._engine = target
        elif self._engine is None or self._engine.scene is not target:
            self._engine = penumbra.Session(target)
        return self._engine

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stop(self, timeout: float = 5.0) -> float:
        """Cancel the running render and wait for it; returns the seconds waited."""
        t0 = time.perf_counter()
        self._stop.set()
        if self._engine is not None and self.running:
            self._engine.cancel()  # seen at its next check, without waiting for a tile
        if self._thread is not None:
            self._thread.join(timeout)
        self._thread = None
        return time.perf_counter() - t0

    def restart(self, scene, size, key, method="pt", spp=64, settings=None, seed=0, threads=0,
                pixel_size=1, start=START_RESOLUTION):
        """Render ``scene`` (a ``penumbra.Session`` or a Scene) anew at ``size`` (the region)."""
        self.stop()
        self._stop = threading.Event()
        engine = self.engine_session(scene)
        self.key = key
        self.finished = False
        self.error = None
        self.reports = []
        self.started_at, self.first_frame_at = time.perf_counter(), None
        stop = self._stop
        w, h = size
        method = method if method in INTERACTIVE else "pt"
        settings = dict(settings or {}) if method != "pt" or settings else {}
        ps = max(1, int(pixel_size))
        cd = coarse_divider(w, h, ps, start)

        def run():
            try:
                if cd > ps:
                    cw, ch = max(1, w // cd), max(1, h // cd)
                    coarse = self._render(engine, method, (cw, ch), 1, settings, seed, threads, stop)
                    if coarse is not None and not stop.is_set():
                        self._publish(_upscale(coarse, cd, w, h), stop)
                if stop.is_set():
                    return
                fw, fh = max(1, w // ps), max(1, h // ps)
                buf = np.zeros((fh, fw, 4), dtype=np.float32)

                def on_tile(x, y, tw, th, rgba):
                    buf[y:y + th, x:x + tw] = rgba
                    if x + tw >= fw and y + th >= fh:  # the pass's last tile: a whole new frame
                        self._publish(_upscale(buf.copy(), ps, w, h), stop)

                img = self._render(engine, method, (fw, fh), spp, settings, seed, threads, stop, on_tile)
                if img is not None and not stop.is_set():
                    self._publish(_upscale(img, ps, w, h), stop)
                    self.finished = True
            except Exception as e:  # shown by view_draw, never raised on the worker
                self.error = str(e)

        self._thread = threading.Thread(target=run, name="penumbra-viewport", daemon=True)
        self._thread.start()

    def _render(self, engine, method, size, spp, settings, seed, threads, stop, on_tile=None):
        if stop.is_set():
            return None
        res = engine.render(method, spp=spp, size=size, seed=seed, threads=threads,
                            settings=settings, on_tile=on_tile,
                            on_progress=lambda f, info: not stop.is_set())
        self.reports.append(res.report)
        if res.report.get("cancelled"):
            return None
        return res.image

    def _publish(self, img, stop):
        if stop.is_set():
            return
        with self._lock:
            self._image = img
            self.frames += 1
            if self.first_frame_at is None:
                self.first_frame_at = time.perf_counter()

    def image(self):
        with self._lock:
            return self._image


def view_camera(region_data, width: int, height: int, unit: float = 1.0) -> dict:
    """The engine camera of a 3D view (its view and projection matrices)."""
    view = np.array(region_data.view_matrix, dtype=np.float64)
    proj = np.array(region_data.window_matrix, dtype=np.float64)
    m = np.linalg.inv(view)
    m[:3, 3] *= unit
    if not region_data.is_perspective:
        return {"type": "orthographic", "transform": m.tolist(), "fov_axis": "x",
                "ortho_size": float(2.0 / proj[0, 0]) * unit}
    fov_y = 2.0 * np.degrees(np.arctan(1.0 / proj[1, 1]))
    d = {"type": "pinhole", "transform": m.tolist(), "fov": float(fov_y), "fov_axis": "y"}
    sx, sy = float(proj[0, 2]), float(proj[1, 2])
    if sx or sy:  # an off-centre frustum (camera view with shift, region panning)
        d["shift"] = [sx * 0.5 * (width / max(width, height)), sy * 0.5 * (height / max(width, height))]
    return d


def draw_image(engine, scene, img, width: int, height: int):
    """Draw ``img`` (float32 [h, w, 4], top row first) over the region, through Blender's
    display transform (``bind_display_space_shader``)."""
    import gpu
    from gpu_extras.presets import draw_texture_2d

    h, w = img.shape[:2]
    flat = np.ascontiguousarray(img[::-1], dtype=np.float32).reshape(-1)
    buf = gpu.types.Buffer("FLOAT", flat.size, flat)
    tex = gpu.types.GPUTexture((w, h), format="RGBA16F", data=buf)
    gpu.state.blend_set("ALPHA_PREMULT")
    engine.bind_display_space_shader(scene)
    draw_texture_2d(tex, (0, 0), width, height)
    engine.unbind_display_space_shader()
    gpu.state.blend_set("NONE")
