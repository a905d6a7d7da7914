"""Panels in Render Properties (shown when Penumbra is the render engine)."""

from __future__ import annotations

import json

import bpy

from . import props


class _Base:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    COMPAT_ENGINES = {"PENUMBRA"}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class PENUMBRA_PT_method(_Base, bpy.types.Panel):
    bl_label = "Method"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.penumbra
        layout.prop(s, "method")
        unbuilt = [m["id"] for m in props.ALL if not m.get("built")]
        if unbuilt:
            layout.label(text="Not built yet: " + " ".join(unbuilt), icon="INFO")
        group = getattr(s, s.method, None)
        if group is not None:
            for p in _params(s.method):
                if p["name"] not in LIGHT_PATH_PARAMS:
                    layout.prop(group, p["name"])


#: Parameters shown under Light Paths (as Cycles groups them), whichever method has them.
LIGHT_PATH_PARAMS = ("max_depth", "rr_depth")


def _params(method: str) -> list:
    for mid, params in props.BUILT:
        if mid == method:
            return params
    return []


class PENUMBRA_PT_light_paths(_Base, bpy.types.Panel):
    bl_label = "Light Paths"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.penumbra
        group = getattr(s, s.method, None)
        shown = [p for p in _params(s.method) if p["name"] in LIGHT_PATH_PARAMS]
        if group is None or not shown:
            layout.label(text=f"{s.method} has no path-length settings")
        for p in shown:
            layout.prop(group, p["name"])


class PENUMBRA_PT_passes(_Base, bpy.types.Panel):
    """View Layer ▸ Passes: the AOVs the engine writes into compositor passes."""
    bl_label = "Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        vl = context.view_layer
        col = layout.column(heading="Data")
        col.prop(vl, "use_pass_z", text="Depth")
        col.prop(vl, "use_pass_normal", text="Normal")
        col.prop(context.scene.penumbra, "pass_albedo")
        col.prop(context.scene.penumbra, "pass_noise")
        col.prop(context.scene.penumbra, "pass_cache_debug")
        col.prop(context.scene.penumbra, "pass_vpl_debug")
        # Blender's light passes (pt): the view layer's own toggles, as Cycles' Light panel
        for label, kind in (("Diffuse", "diffuse"), ("Glossy", "glossy"), ("Transmission", "transmission")):
            row = layout.row(heading=label, align=True)
            row.prop(vl, f"use_pass_{kind}_direct", text="Direct", toggle=True)
            row.prop(vl, f"use_pass_{kind}_indirect", text="Indirect", toggle=True)
            row.prop(vl, f"use_pass_{kind}_color", text="Color", toggle=True)
        col = layout.column(heading="Other")
        col.prop(vl, "use_pass_emit", text="Emission")
        col.prop(vl, "use_pass_environment", text="Environment")


class PENUMBRA_PT_sampling(_Base, bpy.types.Panel):
    bl_label = "Sampling"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.penumbra
        col = layout.column()
        col.active = s.time_limit == 0
        col.prop(s, "samples")
        layout.prop(s, "preview_samples")
        layout.prop(s, "time_limit")
        layout.prop(s, "target_error")
        row = layout.row(align=True)
        row.prop(s, "seed")
        row.prop(s, "use_animated_seed", text="", icon="TIME")


class PENUMBRA_PT_film(_Base, bpy.types.Panel):
    """Exposure; Transparent and Filter Size come from Blender's own Film panel."""
    bl_label = "Penumbra Film"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(context.scene.penumbra, "film_exposure")
        layout.prop(context.scene.render, "film_transparent")
        layout.prop(context.scene.penumbra, "pixel_filter")
        layout.prop(context.scene.render, "filter_size")


class PENUMBRA_PT_object_visibility(bpy.types.Panel):
    """Object ▸ Visibility as Cycles: ray visibility, holdout (lights: their rays)."""
    bl_label = "Penumbra Ray Visibility"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        o = context.object
        return context.engine == "PENUMBRA" and o is not None and o.type in (
            "MESH", "CURVE", "SURFACE", "FONT", "META", "LIGHT")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        o = context.object
        col = layout.column(heading="Ray Visibility", align=True)
        for k in ("camera", "diffuse", "glossy", "transmission") + (("shadow",) if o.type != "LIGHT" else ()):
            col.prop(o, f"visible_{k}", text=k.title())
        if o.type != "LIGHT":
            layout.prop(o, "is_holdout")
            layout.prop(o, "is_shadow_catcher")
        else:
            light = o.data
            layout.prop(light, "use_shadow", text="Cast Shadow")
            if light.type in ("POINT", "SPOT"):
                layout.prop(light, "use_soft_falloff")
            cyc = getattr(light, "cycles", None)
            if cyc is not None:
                layout.prop(cyc, "use_multiple_importance_sampling", text="Multiple Importance")
                layout.prop(cyc, "max_bounces")


class PENUMBRA_PT_performance(_Base, bpy.types.Panel):
    bl_label = "Performance"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.penumbra
        layout.prop(s, "threads")
        layout.prop(s, "transfer")


class PENUMBRA_PT_report(_Base, bpy.types.Panel):
    bl_label = "Last Report"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        text = context.scene.penumbra.last_report
        if not text:
            layout.label(text="No render yet")
            return
        try:
            r = json.loads(text)
        except ValueError:
            layout.label(text="(unreadable)")
            return
        col = layout.column(align=True)
        col.label(text=f"Method {r.get('method')}  ·  {r.get('spp')} spp"
                  + ("  ·  cancelled" if r.get("cancelled") else ""))
        for k, v in (r.get("seconds") or {}).items():
            if isinstance(v, (int, float)):
                col.label(text=f"{k}: {v:.3f} s")
        rays = r.get("rays") or {}
        if "per_second" in rays:
            col.label(text=f"rays/s: {rays['per_second'] / 1e6:.2f} M")
        b = r.get("blender") or {}
        if "export_seconds" in b:
            col.label(text=f"export ({b.get('transfer')}): {b['export_seconds']:.3f} s")
        for k, v in (r.get("method_stats") or {}).items():
            col.label(text=f"{k}: {v}")
        if r.get("auto"):
            col.label(text=f"auto chose {r['auto'].get('chosen')}: {r['auto'].get('why')}")


_classes = (PENUMBRA_PT_method, PENUMBRA_PT_sampling, PENUMBRA_PT_film, PENUMBRA_PT_object_visibility, PENUMBRA_PT_light_paths, PENUMBRA_PT_performance,
            PENUMBRA_PT_report, PENUMBRA_PT_passes)


def _compat_panels():
    """Blender's own panels that make sense for any engine (output/format, colour management...)."""
    names = ("RENDER_PT_color_management", "RENDER_PT_color_management_curves", "RENDER_PT_format",
             "RENDER_PT_frame_range", "RENDER_PT_output", "RENDER_PT_film", "DATA_PT_lens", "DATA_PT_camera",
             "DATA_PT_camera_dof", "DATA_PT_camera_dof_aperture", "DATA_PT_light", "DATA_PT_EEVEE_light",
             "DATA_PT_area", "DATA_PT_spot", "WORLD_PT_context_world", "MATERIAL_PT_preview")
    for n in names:
        p = getattr(bpy.types, n, None)
        if p is not None and hasattr(p, "COMPAT_ENGINES"):
            yield p


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    for p in _compat_panels():
        p.COMPAT_ENGINES.add("PENUMBRA")


def unregister():
    for p in _compat_panels():
        p.COMPAT_ENGINES.discard("PENUMBRA")
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
