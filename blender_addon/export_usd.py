"""The ``USD`` scene transfer: ``bpy.ops.wm.usd_export`` to a temporary file (tessellated,
MaterialX network), then ``penumbra.load_usd`` — the CLI's loader. The camera is then set
from the Blender camera (``export_bpy.camera_dict``) so both routes frame the same image
(Blender's sensor fit is not in USD).

GUI safety: ``bpy.ops`` must not run on the render thread. A render started from the GUI (F12)
calls ``RenderEngine.render`` on a job thread, so there the export is handed to the main
thread through ``bpy.app.timers`` and the render thread waits for it, watching Esc
(``cancelled``); headless (``bpy`` as a module, ``blender -b``) the render runs on the main
thread and exports directly."""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
import time

import bpy

from .deps import ensure_pxr, penumbra
from .export_bpy import Cancelled  # noqa: F401 - Esc while the main thread was exporting
from .visibility import author_usd, film_dict


def export_usd(path: str) -> None:
    props = {p.identifier for p in bpy.ops.wm.usd_export.get_rna_type().properties}
    kw = dict(filepath=path, export_subdivision="TESSELLATE", generate_materialx_network=True,
              selected_objects_only=False, evaluation_mode="RENDER", export_animation=False,
              check_existing=False)
    kw = {k: v for k, v in kw.items() if k in props}
    res = bpy.ops.wm.usd_export(**kw)
    if "FINISHED" not in res:
        raise RuntimeError(f"USD export failed ({res})")




def on_main_thread(fn, cancelled=lambda: False, poll: float = 0.05):
    """Run ``fn()`` on Blender's main thread and return its result (re-raising its exception);
    directly when already there. From another thread: a one-shot ``bpy.app.timers`` callback,
    waited for while ``cancelled()`` is false (then :class:`Cancelled`; the callback still
    finishes on its own and its result is dropped)."""
    if threading.current_thread() is threading.main_thread():
        return fn()
    done = threading.Event()
    box: dict = {}

    def job():
        try:
            box["value"] = fn()
        except BaseException as e:  # noqa: BLE001 - handed to the waiting thread
            box["error"] = e
        finally:
            done.set()
        return None  # one shot

    bpy.app.timers.register(job, first_interval=0.0)
    while not done.wait(poll):
        if cancelled():
            raise Cancelled("cancelled during the USD export")
    if "error" in box:
        raise box["error"]
    return box.get("value")


def build_scene(depsgraph, width, height, warn, stats: dict, cancelled=lambda: False):
    from .export_bpy import camera_dict

    ensure_pxr()
    t0 = time.perf_counter()
    bscene = depsgraph.scene_eval if hasattr(depsgraph, "scene_eval") else depsgraph.scene
    tmp = tempfile.mkdtemp(prefix="penumbra-")
    path = os.path.join(tmp, "scene.usdc")
    notes: list = []

    def export():
        export_usd(path)
        author_usd(path, notes.append)

    try:
        on_main_thread(export, cancelled)
        t1 = time.perf_counter()
        scene, warnings = penumbra.load_usd(path)
    except Cancelled:
        raise  # the main thread may still be writing into tmp: leave it (a few kB) alone
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    shutil.rmtree(tmp, ignore_errors=True)
    for w in notes:
        warn(w)
    for w in warnings:
        warn(f"USD: {w}")
    if bscene.camera is None:
        raise RuntimeError("the scene has no camera")
    unit = float(bscene.unit_settings.scale_length) or 1.0
    scene.set_camera(camera_dict(bscene, bscene.camera, width, height, unit, warn))
    scene.set_film(film_dict(bscene))
    stats.update({"usd_export_seconds": t1 - t0, "usd_load_seconds": time.perf_counter() - t1,
                  "export_seconds": time.perf_counter() - t0})
    return scene
