"""Scene settings (``scene.penumbra``), generated from ``penumbra.methods()``.

``penumbra.methods()`` is the one source of truth for every method's own
parameters (name, type, default, min, max, doc, and a choice's names): each
built method gets a PropertyGroup ``scene.penumbra.<method id>`` whose
properties are those parameters (docs become tooltips; a ``choice`` becomes
an EnumProperty menu whose item numbers are the choice indices, so an old
file's integer ``kernel`` reads as the same kernel). ``settings_for(scene)``
turns them back into the ``settings`` dict ``penumbra.render`` validates (a
choice by its name).
"""

from __future__ import annotations

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from .deps import penumbra

_classes: list = []
#: [(method id, [param dict])] for the built methods, in penumbra.methods() order.
BUILT: list = []
#: all methods (built or not), for the UI.
ALL: list = []

INT_LIMIT = 2**31 - 1


def _prop_for(p: dict):
    kind, doc, default = p.get("type"), p.get("doc", "") or "", p.get("default")
    lo, hi = p.get("min"), p.get("max")
    name = p["name"].replace("_", " ").title()
    if kind == "bool":
        return BoolProperty(name=name, description=doc, default=bool(default))
    if kind == "choice":
        names = list(p.get("choices") or [])
        docs = list(p.get("choice_docs") or [])
        items = [(n, n.replace("_", " ").title(), (docs[i] if i < len(docs) else "") or n, i)
                 for i, n in enumerate(names)]
        return EnumProperty(name=name, description=doc, items=items,
                            default=default if default in names else names[0])
    if kind == "int" and (hi is None or hi > INT_LIMIT):
        # past Blender's 32-bit IntProperty (max_memory in bytes): a whole-number float
        # (single precision: 24 bits, 1 KiB at 8 GB), rounded back in settings_for
        kw = {"min": float(lo)} if lo is not None else {}
        if hi is not None:
            kw["max"] = float(hi)
        return FloatProperty(name=name, description=doc, default=float(default), precision=0,
                             step=100, **kw)
    if kind == "int":
        kw = {}
        if lo is not None:
            kw["min"] = int(max(lo, -INT_LIMIT))
        if hi is not None:
            kw["max"] = int(min(hi, INT_LIMIT))
        return IntProperty(name=name, description=doc, default=int(default), **kw)
    if kind == "float":
        kw = {}
        if lo is not None:
            kw["min"] = float(lo)
        if hi is not None:
            kw["max"] = float(hi)
        return FloatProperty(name=name, description=doc, default=float(default), **kw)
    return StringProperty(name=name, description=doc, default="" if default is None else str(default))


def _method_items(self, context):
    return _METHOD_ITEMS


_METHOD_ITEMS: list = []


def _value(p: dict, v):
    """A panel value as the engine takes it (whole-number floats back to int)."""
    return int(round(v)) if p.get("type") == "int" and isinstance(v, float) else v


def settings_for(scene) -> dict:
    """The ``settings`` dict for the scene's chosen method (every parameter, as set in the panel)."""
    s = scene.penumbra
    for mid, params in BUILT:
        if mid == s.method:
            group = getattr(s, mid)
            return {p["name"]: _value(p, getattr(group, p["name"])) for p in params}
    return {}


def register():
    BUILT.clear()
    ALL.clear()
    _METHOD_ITEMS.clear()
    groups = {}
    for m in penumbra.methods():
        ALL.append(m)
        if not m.get("built"):
            continue
        mid = m["id"]
        BUILT.append((mid, list(m["params"])))
        _METHOD_ITEMS.append((mid, mid, m.get("name", mid), len(_METHOD_ITEMS)))
        ann = {p["name"]: _prop_for(p) for p in m["params"]}
        cls = type(f"PENUMBRA_PG_{mid}", (bpy.types.PropertyGroup,), {"__annotations__": ann})
        bpy.utils.register_class(cls)
        _classes.append(cls)
        groups[mid] = cls

    _METHOD_ITEMS.append(("auto", "auto", "Chosen from the scene analysis (the report says which and why)",
                          len(_METHOD_ITEMS)))
    ann = {
        "method": EnumProperty(name="Method", description="Light-transport method (built ones)",
                               items=list(_METHOD_ITEMS), default=_METHOD_ITEMS[0][0] if _METHOD_ITEMS else None),
        "samples": IntProperty(name="Samples", description="Samples per pixel (used when Time Limit is 0)",
                               default=64, min=1, max=1 << 24),
        "time_limit": FloatProperty(name="Time Limit", description="Seconds of rendering (0 = use Samples)",
                                    default=0.0, min=0.0, subtype="TIME_ABSOLUTE", unit="TIME_ABSOLUTE"),
        "target_error": FloatProperty(
            name="Target Error", description="Stop once the render's estimated relative MSE (from its two "
            "half buffers; variance only, not bias) is at most this, or at Samples / Time Limit, whichever "
            "comes first (0 = off)", default=0.0, min=0.0, soft_max=0.1, precision=5, step=0.01),
        "seed": IntProperty(name="Seed", description="Sampling seed", default=0, min=0),
        "use_animated_seed": BoolProperty(
            name="Animate Seed", description="Add the frame number to the seed (a different noise pattern "
            "every frame)", default=False),
        "preview_samples": IntProperty(
            name="Viewport Samples", description="Samples per pixel of the viewport render (pt or ao; "
            "other methods show pt there)", default=32, min=1, max=1 << 16),
        "pixel_filter": EnumProperty(
            name="Pixel Filter", description="The filter camera samples are drawn from; its width is "
            "Film ▸ Filter Size",
            items=[("BLACKMAN_HARRIS", "Blackman-Harris", "Smooth, spanning twice the Filter Size (as Cycles)"),
                   ("BOX", "Box", "A box of Filter Size pixels (1 = the pixel itself)")],
            default="BLACKMAN_HARRIS"),
        "film_exposure": FloatProperty(
            name="Exposure", description="Multiplier of the rendered image (as Cycles' Film ▸ Exposure; "
            "colour management's exposure is applied on top by Blender)", default=1.0, min=0.0, soft_max=10.0),
        "threads": IntProperty(name="Threads", description="Render threads (0 = all cores)", default=0, min=0,
                               max=1024),
        "transfer": EnumProperty(
            name="Scene Transfer", description="How the scene reaches the engine",
            items=[("BPY", "bpy", "Walk the evaluated depsgraph and copy meshes with foreach_get (default)"),
                   ("USD", "USD", "Export to a temporary USD file and load it as the CLI does")],
            default="BPY"),
        "pass_albedo": BoolProperty(
            name="Albedo", description="Albedo pass: the mean colour of the first surface each pixel sees "
            "(Depth and Normal follow the view layer's Z and Normal passes)", default=False),
        "pass_noise": BoolProperty(
            name="Noise", description="Noise pass: each pixel's estimated variance (RGB) from the two half "
            "buffers; bright where the image is still noisy", default=False),
        "pass_cache_debug": BoolProperty(
            name="Cache Debug", description="Irradiance / AO cache debug passes (ic, and ao with Cache): "
            "Cache Records (records per pixel), Cache Used (records per lookup), Cache Computed (share of "
            "lookups that computed a record); with pbgi: PBGI Points (the surfels splatted) and PBGI Level "
            "(octree level drawn per pixel)", default=False),
        "pass_vpl_debug": BoolProperty(
            name="VPL Debug", description="Instant radiosity (vpl) debug passes: VPL Clamped (radiance the "
            "clamp removed), VPL Cut (VPLs or lightcut nodes evaluated per sample), VPL Positions (VPLs per "
            "pixel per pass)", default=False),
        "last_report": StringProperty(name="Last Report", description="JSON report of the last render",
                                      default=""),
    }
    for mid, cls in groups.items():
        ann[mid] = PointerProperty(type=cls)
    settings = type("PenumbraSettings", (bpy.types.PropertyGroup,), {"__annotations__": ann})
    bpy.utils.register_class(settings)
    _classes.append(settings)
    bpy.types.Scene.penumbra = PointerProperty(type=settings)


def unregister():
    if hasattr(bpy.types.Scene, "penumbra"):
        del bpy.types.Scene.penumbra
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
    _classes.clear()
