"""The ``PENUMBRA`` RenderEngine: F12 / animation render with streamed tiles.

Rules for bpy 5.0.1 (measured): ``begin_result`` ... ``end_result`` always in
try/finally (returning with no pixels committed, or raising with a result
open, crashes under ``write_still``); pixels go in with
``passes.foreach_set("rect", ...)`` (rows bottom-up); bpy is not thread-safe,
so ``update_result`` / ``update_progress`` / ``test_break`` are only called
from ``penumbra.render``'s callbacks, which run on the calling thread.
"""

from __future__ import annotations

import json
import time

import bpy
import numpy as np

from .deps import penumbra
from . import memory, props

PREVIEW_SPP = 16  # samples per pixel of material / world / light previews
UPDATE_INTERVAL = 0.25  # seconds between update_result calls while tiles arrive
NO_HIT_DEPTH = 1e10  # Depth where camera rays escaped (Blender's background depth)

#: (Blender pass name, channels, channel ids, type, engine AOV): the compositor passes we fill.
PASSES = [("Depth", 1, "Z", "VALUE", "depth"), ("Normal", 3, "XYZ", "VECTOR", "normal"),
          ("Albedo", 3, "RGB", "COLOR", "albedo"), ("Noise", 3, "RGB", "COLOR", "variance")]


#: Blender's light passes (render pass name, the view layer's toggle), as Cycles defines them
#: (Direct / Indirect divided by Color); rendered by pt, lt, bdpt, mlt, ppm and sppm (``light_passes``).
LIGHT_PASSES = [("DiffDir", "use_pass_diffuse_direct"), ("DiffInd", "use_pass_diffuse_indirect"),
                ("DiffCol", "use_pass_diffuse_color"), ("GlossDir", "use_pass_glossy_direct"),
                ("GlossInd", "use_pass_glossy_indirect"), ("GlossCol", "use_pass_glossy_color"),
                ("TransDir", "use_pass_transmission_direct"), ("TransInd", "use_pass_transmission_indirect"),
                ("TransCol", "use_pass_transmission_color"), ("Emit", "use_pass_emit"),
                ("Env", "use_pass_environment")]
#: The methods that write them (the engine refuses light passes for the others).
LIGHT_PASS_METHODS = ("pt", "lt", "bdpt", "mlt", "pm", "ppm", "sppm", "ic", "vpl", "pbgi")


#: Irradiance / AO cache debug passes (Passes ▸ Cache Debug): records per pixel (where
#: records sit), records used per lookup, share of lookups that computed a record.
CACHE_PASSES = [("Cache Records", "records"), ("Cache Used", "used"), ("Cache Computed", "computed")]

#: Instant radiosity debug passes (Passes ▸ VPL Debug): the radiance the clamp removed, VPLs (or
#: lightcut nodes) evaluated per sample, VPL positions splatted per pass.
VPL_PASSES = [("VPL Clamped", 3, "RGB", "COLOR", "vpl_clamped"), ("VPL Cut", 1, "X", "VALUE", "vpl_cut"),
              ("VPL Positions", 1, "X", "VALUE", "vpl_positions")]

#: Point-based GI debug passes (Passes ▸ Cache Debug with ``pbgi``): the surfels splatted
#: (their radiance, nearest wins) and the mean octree level each pixel's gather drew.
PBGI_PASSES = [("PBGI Points", 3, "RGB", "COLOR", "pbgi_points"), ("PBGI Level", 1, "X", "VALUE", "pbgi_level")]


def wanted_passes(scene, view_layer) -> list:
    """The extra passes enabled for ``view_layer``: Depth (Z) and Normal from the view layer's own
    toggles, Albedo, Noise (the estimated variance), the cache debug passes (``ic``, ``ao`` with
    ``cache``; ``pbgi``'s points and octree level), the VPL debug passes (``vpl``) and Blender's
    light passes (pt) from Penumbra's Passes panel and the view layer."""
    out = []
    s = scene.penumbra
    for name, n, chans, kind, aov in PASSES:
        on = {"Depth": getattr(view_layer, "use_pass_z", False),
              "Normal": getattr(view_layer, "use_pass_normal", False),
              "Albedo": getattr(s, "pass_albedo", False),
              "Noise": getattr(s, "pass_noise", False)}[name]
        if on:
            out.append((name, n, chans, kind, aov))
    for name, toggle in LIGHT_PASSES:
        if getattr(view_layer, toggle, False):
            out.append((name, 3, "RGB", "COLOR", name))
    if getattr(getattr(view_layer, "cycles", None), "use_pass_shadow_catcher", False):
        out.append(("Shadow Catcher", 3, "RGB", "COLOR", "shadow_catcher"))
    if getattr(s, "pass_cache_debug", False) and s.method in ("ic", "ao"):
        for name, what in CACHE_PASSES:
            out.append((name, 1, "X", "VALUE", f"{s.method}_{what}"))
    if getattr(s, "pass_vpl_debug", False) and s.method == "vpl":
        out.extend(VPL_PASSES)
    if getattr(s, "pass_cache_debug", False) and s.method == "pbgi":
        out.extend(PBGI_PASSES)
    return out


def _changes_content(update) -> bool:
    """Does a depsgraph update change what the engine scene holds? Any datablock other than the
    Scene and its collections does (meshes, materials, node trees, lights, worlds, images), and
    objects whose transform or geometry changed. An object's shading tag alone does not count:
    Blender raises it on every object when any image is loaded or freed (measured, 5.0.1)."""
    idb = update.id
    if isinstance(idb, (bpy.types.Scene, bpy.types.Collection)):
        return False
    if isinstance(idb, bpy.types.Object):
        return bool(update.is_updated_transform or update.is_updated_geometry)
    return True


def planar_depth(scene, crop, full_w, full_h, depth):
    """Blender's Depth pass is the distance along the camera's view axis (Cycles: camera z depth);
    the engine's depth AOV is the distance along the ray. Scale by each pixel centre's cos."""
    cam = scene.camera
    h, w = depth.shape[:2]
    out = depth[..., 0].astype(np.float32).copy()
    if cam is not None and cam.data.type == "PERSP":
        # view frame corners in camera space: top-right, bottom-right, bottom-left, top-left
        tr, br, bl, tl = [np.array(v, dtype=np.float64) for v in cam.data.view_frame(scene=scene)]
        cx, cy = (crop[0], crop[1]) if crop else (0, 0)
        u = (np.arange(w) + cx + 0.5) / full_w
        v = (np.arange(h) + cy + 0.5) / full_h  # from the top
        U, V = np.meshgrid(u, v)
        top = tl[None, None, :] + (tr - tl)[None, None, :] * U[..., None]
        bottom = bl[None, None, :] + (br - bl)[None, None, :] * U[..., None]
        d = top + (bottom - top) * V[..., None]
        cos = np.abs(d[..., 2]) / np.linalg.norm(d, axis=2)
        out *= cos.astype(np.float32)
    out[depth[..., 0] <= 0] = NO_HIT_DEPTH
    unit = float(scene.unit_settings.scale_length) or 1.0
    out[depth[..., 0] > 0] /= unit  # engine metres -> Blender units
    return out[..., None]


def test_break(engine) -> bool:
    """``engine.test_break()``; a module function so tests can stand in for a user's Esc
    (headless bpy never sets it, and RNA methods cannot be patched on the class)."""
    return engine.test_break()


def stats_line(report: dict, label: str) -> str:
    """The render window's statistics after a render: method and frame, samples, time, and the
    estimated error (relative MSE from the half buffers; "variance only" for biased methods)."""
    secs = (report.get("seconds") or {}).get("total", 0.0)
    parts = [label, f"{report.get('spp', 0)} spp", f"{secs:.2f} s"]
    est = report.get("error_estimate") or {}
    if isinstance(est, dict) and est.get("rel_mse") is not None:
        kind = est.get("kind")
        parts.append(f"est. rel. MSE {est['rel_mse']:.3g}" + (f" ({kind})" if kind else ""))
    if report.get("cancelled"):
        parts.append("cancelled")
    return " | ".join(parts)


def render_region(scene):
    """(full width, full height, crop (x, y from the top, w, h) or None) as Blender sizes the result."""
    r = scene.render
    w = int(r.resolution_x * r.resolution_percentage / 100)
    h = int(r.resolution_y * r.resolution_percentage / 100)
    if not r.use_border:
        return w, h, None
    # Blender: disprect = border * win, truncated (render pipeline), y from the bottom.
    x0, x1 = int(r.border_min_x * w), int(r.border_max_x * w)
    y0, y1 = int(r.border_min_y * h), int(r.border_max_y * h)
    x0, x1 = max(0, min(x0, w)), max(0, min(x1, w))
    y0, y1 = max(0, min(y0, h)), max(0, min(y1, h))
    if x1 - x0 <= 0 or y1 - y0 <= 0:
        return w, h, None
    if (x0, y0, x1, y1) == (0, 0, w, h):
        return w, h, None
    return w, h, (x0, h - y1, x1 - x0, y1 - y0)


class PenumbraRenderEngine(bpy.types.RenderEngine):
    bl_idname = "PENUMBRA"
    bl_label = "Penumbra"
    bl_use_preview = True  # material / world / light thumbnails (Properties ▸ Preview)
    bl_use_postprocess = True
    bl_use_eevee_viewport = True  # Material Preview shading stays EEVEE; Rendered is ours

    # -- viewport (Viewport Shading ▸ Rendered) -----------------------------------------------
    def view_update(self, context, depsgraph):
        """Bring the engine scene up to date with the depsgraph's updates (main thread), and
        restart the viewport render when anything changed."""
        from .viewport import SceneSync, ViewportSession

        if not hasattr(self, "_sync"):
            self._sync, self._session = SceneSync(), ViewportSession()
        self._session.stop()  # the scene must not change under a running render

        def warn(msg):
            self._view_warning = msg

        try:
            what = self._sync.sync(depsgraph, warn)
        except Exception as e:
            self._view_error = f"Penumbra: {e}"
            return
        self._view_error = None
        if what != "none":
            self._session.key = None  # the next view_draw restarts

    def view_draw(self, context, depsgraph):
        """Draw the newest viewport frame; restart the render when the view changed."""
        from .viewport import INTERACTIVE, draw_image, pixel_size, start_resolution, view_camera

        session = getattr(self, "_session", None)
        sync = getattr(self, "_sync", None)
        if session is None or sync is None or sync.scene is None:
            return
        region, r3d = context.region, context.region_data
        scene = depsgraph.scene
        s = scene.penumbra
        unit = float(scene.unit_settings.scale_length) or 1.0
        w, h = region.width, region.height
        cam = view_camera(r3d, w, h, unit)
        ps, start = pixel_size(scene), start_resolution(scene)
        key = (json.dumps(cam), w, h, s.method, int(s.preview_samples), int(s.seed), ps, start)
        if key != session.key:
            session.stop()
            try:
                sync.scene.set_camera(cam)
            except Exception as e:
                self._view_error = f"Penumbra: {e}"
                return
            method = s.method
            session.restart(sync.session or sync.scene, (w, h), key, method=method,
                            spp=int(s.preview_samples),
                            settings=memory.with_budget(props.settings_for(scene))
                            if method in INTERACTIVE else {},
                            seed=int(s.seed), threads=int(s.threads), pixel_size=ps, start=start)
        img = session.image()
        if img is not None:
            draw_image(self, scene, img, w, h)
        if session.running:
            self.tag_redraw()  # keep drawing while frames arrive
        err = session.error or getattr(self, "_view_error", None)
        if err:
            self.update_stats("Penumbra", err)

    def __del__(self):
        session = getattr(self, "_session", None)
        if session is not None:
            session.stop(1.0)

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        for name, n, chans, kind, _ in wanted_passes(scene, renderlayer):
            self.register_pass(scene, renderlayer, name, n, chans, kind)

    def render(self, depsgraph):
        scene = depsgraph.scene
        s = scene.penumbra
        full_w, full_h, crop = render_region(scene)
        rw, rh = (crop[2], crop[3]) if crop else (full_w, full_h)
        buf = np.zeros((rh, rw, 4), dtype=np.float32)
        self._extra = {}
        self._committed = False
        result = self.begin_result(0, 0, rw, rh)
        try:
            self._render(depsgraph, scene, s, full_w, full_h, crop, buf, result)
        except Exception as e:  # never raise with a result open
            self.report({"ERROR"}, f"Penumbra: {e}")
        finally:
            if not self._committed:  # an early return (Esc) or an error: pixels must go in
                self._commit(result, buf)
            self.end_result(result)

    # -------------------------------------------------------------------------------------------
    def _commit(self, result, buf):
        """All passes of the result in one ``foreach_set`` (it spans the whole collection, in its
        order): Combined from ``buf``, the extra passes once computed, zeros before that."""
        try:
            passes = result.layers[0].passes
            h, w = buf.shape[:2]
            parts = []
            for rp in passes:
                if rp.name == "Combined":
                    parts.append(buf[::-1].reshape(-1))
                elif rp.name in getattr(self, "_extra", {}):
                    parts.append(self._extra[rp.name][::-1].reshape(-1))
                else:
                    parts.append(np.zeros(w * h * rp.channels, dtype=np.float32))
            rect = np.ascontiguousarray(np.concatenate(parts) if len(parts) > 1 else parts[0])
            passes.foreach_set("rect", rect)
            self._committed = True
        except Exception as e:
            self.report({"ERROR"}, f"Penumbra: could not write pixels ({e})")

    def _reusable_scene(self, depsgraph, scene, s, full_w, full_h, warn):
        """With Render ▸ Performance ▸ Persistent Data, the scene built for the previous render of
        this engine instance, when no content changed since (a frame change of a static scene, a
        new output path); the camera is set afresh every time."""
        cache = getattr(self, "_cache", None)
        if not scene.render.use_persistent_data or cache is None or cache[0] != (s.transfer, full_w, full_h):
            return None
        if any(_changes_content(u) for u in depsgraph.updates):
            return None
        from .export_bpy import camera_dict

        cam = scene.camera
        if cam is None:
            raise RuntimeError("the scene has no camera")
        unit = float(scene.unit_settings.scale_length) or 1.0
        cache[1].set_camera(camera_dict(scene, cam, full_w, full_h, unit, warn))
        return cache[1]

    def _write_passes(self, scene, view_layer, aovs, crop, full_w, full_h):
        """Depth / Normal / Albedo for their render passes (compositor inputs); ``_commit`` writes them."""
        for name, n, _, _, aov in wanted_passes(scene, view_layer):
            if aov == "shadow_catcher" and aov not in aovs:  # no catcher: 1, as Cycles
                h, w = next(iter(aovs.values())).shape[:2]
                aovs = dict(aovs, shadow_catcher=np.ones((h, w, 3), np.float32))
            if aov not in aovs:  # e.g. ao without cache=true has no cache passes
                continue
            a = aovs[aov]
            if aov == "depth":
                a = planar_depth(scene, crop, full_w, full_h, a)
            self._extra[name] = np.ascontiguousarray(a[..., :n], dtype=np.float32)

    def _render(self, depsgraph, scene, s, full_w, full_h, crop, buf, result):
        seen: list = []

        def warn(msg):
            if msg not in seen:
                seen.append(msg)
                if not self.is_preview:  # Blender's preview scene (checker floor...) is not the user's
                    self.report({"WARNING"}, msg)

        stats: dict = {}
        t0 = time.perf_counter()
        pscene = self._reusable_scene(depsgraph, scene, s, full_w, full_h, warn)
        if pscene is not None:
            stats["reused"] = True
        else:
            self.update_stats("Penumbra", "Exporting scene")
            if s.transfer == "USD":
                from .export_usd import Cancelled, build_scene as usd_scene
                try:
                    pscene = usd_scene(depsgraph, full_w, full_h, warn, stats,
                                       cancelled=lambda: test_break(self))
                except Cancelled:
                    return
            else:
                from .export_bpy import Cancelled, build_scene
                try:
                    pscene = build_scene(depsgraph, full_w, full_h, warn, stats,
                                         cancelled=lambda: test_break(self))
                except Cancelled:
                    return
            # Persistent Data: keep the engine scene for the next render of this engine instance
            self._cache = ((s.transfer, full_w, full_h), pscene) if scene.render.use_persistent_data else None
        export_s = time.perf_counter() - t0
        if test_break(self):
            return

        method = s.method
        settings = memory.with_budget(props.settings_for(scene))
        cx, cy = (crop[0], crop[1]) if crop else (0, 0)
        last = [time.perf_counter()]
        tiles = [0]
        label = f"{method} | frame {scene.frame_current}"
        exposure = float(s.film_exposure)
        target = f"{int(s.samples)} spp" if s.time_limit <= 0 else f"{s.time_limit:g} s"
        t_render = time.perf_counter()

        def on_tile(x, y, w, h, rgba):
            try:
                x0, y0 = x - cx, y - cy
                buf[y0:y0 + h, x0:x0 + w] = rgba
                if exposure != 1.0:
                    buf[y0:y0 + h, x0:x0 + w, :3] *= exposure
                tiles[0] += 1
                now = time.perf_counter()
                if now - last[0] >= UPDATE_INTERVAL:
                    last[0] = now
                    self._commit(result, buf)
                    self.update_result(result)
            except Exception as e:
                warn(f"Penumbra: tile update failed ({e})")

        def on_progress(fraction, info):
            try:
                self.update_progress(min(max(float(fraction), 0.0), 1.0))
                spp = (info or {}).get("spp") if isinstance(info, dict) else None
                done = f" | {spp} of {target}" if spp is not None else ""
                self.update_stats("Penumbra", f"{label}{done} | {time.perf_counter() - t_render:.1f} s"
                                  f" | {100 * fraction:.0f}%")
                return not test_break(self)
            except Exception:
                return True

        seed = int(s.seed) + (int(scene.frame_current) if s.use_animated_seed else 0)
        kw = dict(size=(full_w, full_h), crop=crop, seed=max(seed, 0), threads=int(s.threads),
                  settings=settings, on_tile=on_tile, on_progress=on_progress)
        if self.is_preview:
            # thumbnails: Blender's preview scene, path tracing, a fixed small budget
            method, kw["settings"], kw["spp"] = "pt", {}, PREVIEW_SPP
        elif s.time_limit > 0:
            kw["time"] = float(s.time_limit)
        else:
            kw["spp"] = int(s.samples)
        if not self.is_preview and s.target_error > 0:
            kw["target_error"] = float(s.target_error)
        light = {n for n, _ in LIGHT_PASSES} & {p[0] for p in wanted_passes(scene, depsgraph.view_layer)}
        if light and not self.is_preview:
            if method in LIGHT_PASS_METHODS:
                kw["light_passes"] = True
            else:
                warn(f"Penumbra: light passes ({', '.join(sorted(light))}) are rendered by "
                     f"{', '.join(LIGHT_PASS_METHODS)} only, not by {method}: they stay black")
        res = penumbra.render(pscene, method, **kw)
        for w in res.report.get("warnings") or []:  # why an image is black or odd (issue #20)
            warn(f"Penumbra: {w}")
        img = res.image
        if img.shape[:2] != buf.shape[:2]:
            raise RuntimeError(f"engine returned {img.shape[1]}x{img.shape[0]}, expected "
                               f"{buf.shape[1]}x{buf.shape[0]}")
        if not (res.report.get("cancelled") and not res.report.get("spp")):
            buf[...] = img  # else: cancelled inside the first pass, keep the tiles that arrived
            if exposure != 1.0:
                buf[..., :3] *= exposure
            self._write_passes(scene, depsgraph.view_layer, res.aovs, crop, full_w, full_h)
        self._commit(result, buf)
        if self.is_preview:
            return  # the user's last report stays the F12 render's
        report = dict(res.report)
        report["blender"] = {"transfer": s.transfer, "frame": scene.frame_current, "export_seconds": export_s,
                             "tiles": tiles[0], "warnings": seen, **stats}
        try:
            s.last_report = json.dumps(report, default=str)
        except Exception:
            pass
        peak = report.get("memory_peak_bytes") or 0
        try:
            self.update_memory_stats(float(peak) / 2**20, float(peak) / 2**20)
        except Exception:
            pass
        self.update_stats("Penumbra", stats_line(report, label))
        self.update_progress(1.0)


def register():
    bpy.utils.register_class(PenumbraRenderEngine)


def unregister():
    bpy.utils.unregister_class(PenumbraRenderEngine)
