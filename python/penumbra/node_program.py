"""Shader node graphs -> the engine's node program (a material dict's ``nodes`` / ``inputs``).

One converter for every source: it walks duck-typed nodes (Blender's ``bpy`` nodes, or any
object with ``bl_idname``, ``inputs`` / ``outputs`` sockets carrying ``name``, ``enabled``,
``is_linked``, ``links``, ``default_value``), so the Blender add-on and other front ends
produce the same program. No bpy import here.

A node the engine does not evaluate is reported once (``warn``) and the input it feeds
keeps its own default value, as if unlinked.
"""

from __future__ import annotations

#: Blender node -> engine node type
NODE_TYPES = {
    "ShaderNodeValue": "value",
    "ShaderNodeRGB": "rgb",
    "ShaderNodeTexCoord": "tex_coord",
    "ShaderNodeMapping": "mapping",
    "ShaderNodeTexImage": "tex_image",
    "ShaderNodeMath": "math",
    "ShaderNodeVectorMath": "vector_math",
    "ShaderNodeMix": "mix",
    "ShaderNodeMixRGB": "mix",
    "ShaderNodeMapRange": "map_range",
    "ShaderNodeClamp": "clamp",
    "ShaderNodeValToRGB": "color_ramp",
    "ShaderNodeInvert": "invert",
    "ShaderNodeGamma": "gamma",
    "ShaderNodeBrightContrast": "bright_contrast",
    "ShaderNodeHueSaturation": "hue_saturation",
    "ShaderNodeSeparateXYZ": "separate_xyz",
    "ShaderNodeCombineXYZ": "combine_xyz",
    "ShaderNodeSeparateColor": "separate_color",
    "ShaderNodeCombineColor": "combine_color",
    "ShaderNodeTexChecker": "tex_checker",
    "ShaderNodeTexGradient": "tex_gradient",
    "ShaderNodeTexNoise": "tex_noise",
    "ShaderNodeTexVoronoi": "tex_voronoi",
    "ShaderNodeTexWhiteNoise": "tex_white_noise",
    "ShaderNodeTexWave": "tex_wave",
    "ShaderNodeTexMagic": "tex_magic",
    "ShaderNodeNormalMap": "normal_map",
    "ShaderNodeVertexColor": "color_attribute",
    "ShaderNodeAttribute": "color_attribute",
    "ShaderNodeBump": "bump",
    # textures8
    "ShaderNodeTexBrick": "tex_brick",
    "ShaderNodeBlackbody": "blackbody",
    "ShaderNodeWavelength": "wavelength",
    "ShaderNodeRGBCurve": "rgb_curves",
    "ShaderNodeNewGeometry": "geometry",
    "ShaderNodeObjectInfo": "object_info",
}

#: engine parameter -> node attribute (enum identifiers are lower-cased)
PARAMS = {
    "mapping": {"vector_type": "vector_type"},
    "math": {"operation": "operation", "use_clamp": "use_clamp"},
    "vector_math": {"operation": "operation"},
    "mix": {"data_type": "data_type", "blend_type": "blend_type", "clamp_factor": "clamp_factor",
            "clamp_result": "clamp_result", "factor_mode": "factor_mode"},
    "map_range": {"interpolation_type": "interpolation_type", "clamp": "clamp"},
    "clamp": {"clamp_type": "clamp_type"},
    "separate_color": {"mode": "mode"},
    "combine_color": {"mode": "mode"},
    "tex_gradient": {"gradient_type": "gradient_type"},
    "tex_noise": {"dimensions": "noise_dimensions", "normalize": "normalize", "noise_type": "noise_type"},
    "tex_voronoi": {"dimensions": "voronoi_dimensions", "feature": "feature", "distance": "distance",
                    "normalize": "normalize"},
    "tex_white_noise": {"dimensions": "noise_dimensions"},
    "tex_magic": {"turbulence_depth": "turbulence_depth"},
    "tex_wave": {"wave_type": "wave_type", "bands_direction": "bands_direction",
                 "rings_direction": "rings_direction", "wave_profile": "wave_profile"},
    "normal_map": {"space": "space"},
    "bump": {"invert": "invert"},
    "tex_brick": {"offset": "offset", "offset_frequency": "offset_frequency", "squash": "squash",
                  "squash_frequency": "squash_frequency"},
}

#: the inputs the engine's nodes read (src/shader/nodes/mod.rs); others are reported
INPUTS = {
    "tex_coord": (),
    "mapping": ("vector", "location", "rotation", "scale"),
    "tex_image": ("vector",),
    "math": ("value", "value_001", "value_002"),
    "vector_math": ("vector", "vector_001", "vector_002", "scale"),
    "mix": ("factor", "a", "b"),
    "map_range": ("value", "from_min", "from_max", "to_min", "to_max", "steps"),
    "clamp": ("value", "min", "max"),
    "color_ramp": ("fac",),
    "invert": ("fac", "color"),
    "gamma": ("color", "gamma"),
    "bright_contrast": ("color", "bright", "contrast"),
    "hue_saturation": ("hue", "saturation", "value", "fac", "color"),
    "separate_xyz": ("vector",),
    "combine_xyz": ("x", "y", "z"),
    "separate_color": ("color",),
    "combine_color": ("red", "green", "blue"),
    "tex_checker": ("vector", "color1", "color2", "scale"),
    "tex_gradient": ("vector",),
    "tex_noise": ("vector", "w", "scale", "detail", "roughness", "lacunarity", "distortion"),
    "tex_voronoi": ("vector", "scale", "detail", "roughness", "lacunarity", "randomness"),
    "tex_white_noise": ("vector", "w"),
    "tex_magic": ("vector", "scale", "distortion"),
    "tex_wave": ("vector", "scale", "distortion", "detail", "detail_scale", "detail_roughness", "phase_offset"),
    "normal_map": ("strength", "color"),
    "color_attribute": (),
    "bump": ("strength", "distance", "height", "normal", "filter_width"),
    "tex_brick": ("vector", "color1", "color2", "mortar", "scale", "mortar_size", "mortar_smooth", "bias",
                  "brick_width", "row_height"),
    "blackbody": ("temperature",), "wavelength": ("wavelength",), "rgb_curves": ("fac", "color"),
    "geometry": (), "object_info": (),
}

#: outputs per engine node (aliases: Separate Color in HSV/HSL mode)
OUTPUTS = {
    "tex_coord": ("generated", "normal", "uv", "object"),
    "mapping": ("vector",), "tex_image": ("color", "alpha"), "math": ("value",),
    "vector_math": ("vector", "value"), "mix": ("result",), "map_range": ("result",),
    "clamp": ("result",), "color_ramp": ("color", "alpha"), "invert": ("color",),
    "gamma": ("color",), "bright_contrast": ("color",), "hue_saturation": ("color",),
    "separate_xyz": ("x", "y", "z"), "combine_xyz": ("vector",),
    "separate_color": ("red", "green", "blue", "hue", "saturation", "value", "lightness"),
    "combine_color": ("color",), "tex_checker": ("color", "fac"), "tex_gradient": ("color", "fac"),
    "tex_noise": ("fac", "color"), "tex_voronoi": ("distance", "color", "position"),
    "tex_white_noise": ("value", "color"),
    "tex_wave": ("color", "fac"), "tex_magic": ("color", "fac"),
    "normal_map": ("normal",), "bump": ("normal",),
    "color_attribute": ("color", "vector", "fac", "alpha"),
    "tex_brick": ("color", "fac"), "blackbody": ("color",), "wavelength": ("color",),
    "rgb_curves": ("color",), "geometry": ("position", "normal", "tangent", "true_normal"),
    "object_info": ("location", "color", "alpha", "object_index", "material_index", "random"),
}

#: entries of an RGB Curves table (Cycles' RAMP_TABLE_SIZE + 1)
CURVE_TABLE = 257


def curve_table(mapping):
    """An RGB Curves mapping baked as Cycles does: min / max x over the four curves, then
    (R(C(x)), G(C(x)), B(C(x))) at 257 even steps; ``mapping`` is duck-typed (bpy's
    CurveMapping: ``curves`` with ``points``, ``evaluate(curve, x)``)."""
    curves = list(mapping.curves)
    lo = min(c.points[0].location[0] for c in curves[:4])
    hi = max(c.points[len(c.points) - 1].location[0] for c in curves[:4])
    for f in ("update", "initialize"):
        if hasattr(mapping, f):
            getattr(mapping, f)()
    r, g, b, c = curves[:4]
    table = []
    for i in range(CURVE_TABLE):
        x = lo + i / (CURVE_TABLE - 1) * (hi - lo)
        cx = mapping.evaluate(c, x)
        table.append([float(mapping.evaluate(r, cx)), float(mapping.evaluate(g, cx)),
                      float(mapping.evaluate(b, cx))])
    extend = getattr(mapping, "extend", "EXTRAPOLATED")
    return {"table": table, "min_x": float(lo), "max_x": float(hi), "extrapolate": extend == "EXTRAPOLATED"}


# view-dependent nodes (src/shader/nodes/view.rs): they read the incoming ray direction
NODE_TYPES.update({"ShaderNodeFresnel": "fresnel", "ShaderNodeLayerWeight": "layer_weight",
                   "ShaderNodeLightPath": "light_path"})
INPUTS.update({"fresnel": ("ior", "normal"), "layer_weight": ("blend", "normal"), "light_path": ()})
OUTPUTS.update({"fresnel": ("fac",), "layer_weight": ("fresnel", "facing"),
                "light_path": ("is_camera_ray", "is_shadow_ray", "is_diffuse_ray", "is_glossy_ray",
                               "is_transmission_ray", "is_reflection_ray")})

# nodes18: Texture Coordinate Camera / Window / Reflection, Geometry Incoming / Backfacing /
# Parametric / Pointiness / Random Per Island (src/shader/nodes/geometry.rs)
OUTPUTS.update({"tex_coord": OUTPUTS["tex_coord"] + ("camera", "window", "reflection"),
                "geometry": OUTPUTS["geometry"] + ("incoming", "backfacing", "parametric", "pointiness",
                                                   "random_per_island")})
# Light Path's length and depths (every method's camera paths; light paths count from the light),
# then Is Singular Ray, Is Volume Scatter Ray (always 0: no volumes) and Transparent Depth
OUTPUTS["light_path"] = OUTPUTS["light_path"] + ("ray_length", "ray_depth", "diffuse_depth", "glossy_depth",
                                                 "transmission_depth", "is_singular_ray",
                                                 "is_volume_scatter_ray", "transparent_depth")


def socket_keys(sockets) -> list:
    """(socket, key) for the enabled sockets: the name lower-cased, spaces as '_', repeats
    numbered as Blender's identifiers (value, value_001, …)."""
    out, seen = [], {}
    for s in sockets:
        if not getattr(s, "enabled", True):
            continue
        k = s.name.lower().replace(" ", "_")
        n = seen.get(k, 0)
        seen[k] = n + 1
        out.append((s, k if n == 0 else f"{k}_{n:03d}"))
    return out


def _node_key(node):
    """A stable identity (bpy wraps the same node in new Python objects on each access)."""
    p = getattr(node, "as_pointer", None)
    return p() if p is not None else (getattr(node, "name", None) or id(node))


def _rename(key, known):
    """Blender 5 calls some Fac sockets Factor, and Bright/Contrast's Bright "Brightness"
    (its identifier is still "Bright")."""
    if key == "factor" and "factor" not in known and "fac" in known:
        return "fac"
    if key == "brightness" and "brightness" not in known and "bright" in known:
        return "bright"
    return key


def _value(v):
    try:
        vals = [float(x) for x in v]
    except TypeError:
        return float(v)
    return vals[:4] if len(vals) >= 3 else vals[0]


def _enum(v):
    return v.lower() if isinstance(v, str) else v


class ProgramBuilder:
    """Builds one material's program; ``image_texture(node) -> id | None`` adds images."""

    def __init__(self, what: str, warn, image_texture=None, material_index: int = 0):
        self.what = what
        self.material_index = material_index
        self.warn = warn
        self.image_texture = image_texture
        self.nodes: list = []
        self.index: dict = {}  # node key -> index
        self.reported: set = set()

    def _report(self, node, why):
        key = (node.name, why)
        if key not in self.reported:
            self.reported.add(key)
            self.warn(f"{self.what}: node '{node.name}' ({node.bl_idname}) {why}; "
                      "the input it feeds keeps its default value")

    def input_value(self, sock):
        """A link [node, "output"] for a linked socket fed by a supported node, else the
        socket's own default value (None when it has none, e.g. a texture's hidden vector)."""
        link = self._follow(sock)
        if link is not None:
            node, out_sock = link
            k = self.add(node)
            if k is not None:
                ty = self.nodes[k]["type"]
                out = _rename(dict((s.identifier, key) for s, key in socket_keys(node.outputs))
                              .get(out_sock.identifier), OUTPUTS.get(ty, ()))
                if ty in ("value", "rgb"):
                    return [k, "color"]
                if out in OUTPUTS.get(ty, ()):
                    return [k, out]
                self._report(node, f"output '{out_sock.name}' is not supported")
        if getattr(sock, "hide_value", False) or not hasattr(sock, "default_value"):
            return None
        return _value(sock.default_value)

    @staticmethod
    def _follow(sock):
        while sock.is_linked:
            link = sock.links[0]
            node = link.from_node
            if node.bl_idname == "NodeReroute":
                sock = node.inputs[0]
                continue
            if getattr(node, "mute", False):
                return None
            return node, link.from_socket
        return None

    def add(self, node):
        """The index of `node` in the program (adding it and what it reads), or None."""
        key = _node_key(node)
        if key in self.index:
            return self.index[key]
        ty = NODE_TYPES.get(node.bl_idname)
        if ty is None:
            self._report(node, "is not supported")
            return None
        d = {"type": ty, "name": node.name}
        if ty == "value":
            d["value"] = float(node.outputs[0].default_value)
        elif ty == "rgb":
            d["value"] = _value(node.outputs[0].default_value)[:3]
        else:
            for key, attr in PARAMS.get(ty, {}).items():
                if hasattr(node, attr):
                    d[key] = _enum(getattr(node, attr))
            if node.bl_idname == "ShaderNodeMixRGB":
                d.update(data_type="rgba", blend_type=_enum(node.blend_type), clamp_factor=True,
                         clamp_result=bool(node.use_clamp))
            if ty == "color_ramp":
                r = node.color_ramp
                interp = r.interpolation.lower()
                if interp not in ("linear", "constant", "ease"):
                    self.warn(f"{self.what}: Color Ramp '{node.name}' interpolation {r.interpolation} "
                              "approximated by linear")
                    interp = "linear"
                d["interpolation"] = interp
                d["elements"] = [[float(e.position), [float(x) for x in e.color]] for e in r.elements]
            if ty == "rgb_curves":
                d.update(curve_table(node.mapping))
            if ty == "object_info":
                d["material_index"] = float(self.material_index)
            if ty == "tex_image":
                tid = self.image_texture(node) if (self.image_texture and node.image is not None) else None
                if tid is None:
                    self._report(node, "has no usable image")
                    return None
                d["texture"] = tid
            if node.bl_idname == "ShaderNodeAttribute" and getattr(node, "attribute_type", "GEOMETRY") != "GEOMETRY":
                self._report(node, f"attribute type {node.attribute_type} is not supported")
                return None
            if ty == "color_attribute":
                # the engine carries one colour attribute per mesh: the render one
                d["attribute_name"] = getattr(node, "layer_name", None) or getattr(node, "attribute_name", "")
            if ty == "normal_map" and d.get("space") not in ("tangent", "world"):
                self._report(node, f"space {node.space} is not supported (tangent, world)")
                return None
            if ty == "tex_noise" and d.get("noise_type", "fbm") != "fbm":
                self._report(node, f"type {node.noise_type} is not supported")
                return None
            if ty == "tex_voronoi" and (d.get("feature") not in ("f1", "f2")
                                        or d.get("distance") not in ("euclidean", "manhattan", "chebychev")
                                        or d.get("dimensions") not in ("2d", "3d")):
                self._report(node, "feature / distance / dimensions not supported")
                return None
        inputs = {}
        if ty not in ("value", "rgb"):
            keys = socket_keys(node.inputs)
            if node.bl_idname == "ShaderNodeMixRGB":
                keys = [(s, {"fac": "factor", "color1": "a", "color2": "b"}.get(k, k)) for s, k in keys]
            for sock, key in keys:
                key = _rename(key, INPUTS[ty])
                if key not in INPUTS[ty]:
                    if sock.is_linked:
                        self._report(node, f"input '{sock.name}' is not supported")
                    continue
                v = self.input_value(sock)
                if v is not None:
                    inputs[key] = v
        if inputs:
            d["inputs"] = inputs
        k = len(self.nodes)
        self.nodes.append(d)
        self.index[key] = k
        return k


def program_input(builder: ProgramBuilder, sock):
    """The program value for a BSDF input socket: a link, or None when the socket is not
    linked to anything the engine evaluates."""
    if not sock.is_linked:
        return None
    v = builder.input_value(sock)
    return v if isinstance(v, list) and len(v) == 2 and isinstance(v[1], str) else None


def emission_input(builder: ProgramBuilder, color_sock, strength_sock):
    """The program value for an emission: a link to Color × Strength (one ``vector_math``
    multiply node; the unlinked one a constant), or None when neither socket is linked to
    anything the engine evaluates (the constant emission then stands), or the unlinked one is
    zero (a textured Emission Color at Strength 0 emits nothing: no light is made)."""
    c = program_input(builder, color_sock) if color_sock is not None else None
    s = program_input(builder, strength_sock) if strength_sock is not None else None
    if c is None and s is None:
        return None
    if c is None:
        c = _value(color_sock.default_value)[:3] if color_sock is not None else [1.0, 1.0, 1.0]
        if max(c) <= 0.0:
            return None  # black: no emission wherever the strength goes
    if s is None:
        s = float(strength_sock.default_value) if strength_sock is not None else 1.0
        if s <= 0.0:
            return None  # strength 0 (Principled's default): no emission, no light
    builder.nodes.append({"type": "vector_math", "operation": "multiply", "name": "emission",
                          "inputs": {"vector": c, "vector_001": s}})
    return [len(builder.nodes) - 1, "vector"]
