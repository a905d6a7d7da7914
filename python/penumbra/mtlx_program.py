"""MaterialX networks (UsdShade shaders with ``ND_*`` ids) → the engine's node program.

Used by :mod:`penumbra.materials_usd` for MaterialX surfaces whose inputs are fed by
more than a plain texture, whether the network is written inside USD or comes from a
``.mtlx`` file (:mod:`penumbra.mtlx` translates those to the same UsdShade prims). The
program is the one the Blender converter (:mod:`penumbra.node_program`) produces:
``nodes`` / ``inputs`` with the slots ``base_color``, ``roughness``, ``metallic``,
``alpha`` and ``normal``.

Standard-library nodes with Blender equivalents (MaterialX semantics kept):

* ``image`` / ``tiledimage`` → ``tex_image`` (``uvtiling`` / ``uvoffset`` as texcoord·tiling −
  offset); ``texcoord`` / ``geompropvalue`` (vector2) → ``tex_coord`` uv; ``position`` →
  object coordinates, ``normal`` → the normal; ``geompropvalue`` (color3) → ``color_attribute``;
* ``constant``, ``dot``, ``convert`` pass their value on; ``extract`` / ``separate3`` →
  ``separate_xyz``; ``combine2`` / ``combine3`` → ``combine_xyz``;
* ``mix`` (bg + (fg − bg)·mix, factor not clamped), ``multiply`` / ``add`` / ``subtract`` /
  ``divide`` / ``min`` / ``max`` / ``power`` / ``modulo`` / ``absval`` / ``floor`` / ``ceil`` /
  ``sin`` / ``cos`` → ``math`` (float) or ``vector_math``; ``invert`` (amount − in);
  ``clamp`` → ``clamp`` (float) or min / max;
* ``ramplr`` / ``ramptb`` → a mix by the clamped u / v coordinate; ``ifgreater`` /
  ``ifgreatereq`` / ``ifequal`` → a mix by the comparison (what Blender's exporter makes of
  a Checker texture);
* ``noise2d`` / ``noise3d`` / ``fractal3d`` of type color3 / vector3 → the engine's
  ``mx_noise`` (MaterialX's per-channel Perlin: the float noise's hash, one byte per channel);
* ``noise2d`` / ``noise3d`` (float) → Blender's Perlin noise (``tex_noise``, one octave, not
  normalised: MaterialX's and Blender's Perlin noise are both OSL's — lookup3 hash,
  the same gradients and scale 0.6616 / 0.9820), × amplitude + pivot; ``fractal3d``
  (float) → Blender's fBM (detail = octaves − 1, roughness = diminish, lacunarity) ×
  amplitude;
* ``remap`` (float) → ``map_range`` (unclamped); ``rotate3d`` about a principal axis → a
  ``mapping`` rotation (amount 0: the vector itself, as Blender writes a Mapping);
  ``hsvadjust`` (constant amount) → ``hue_saturation`` (hue + ½, saturation clamped as Blender's);
* ``normalmap`` → a tangent-space ``normal_map`` (``scale`` as its strength: equal at 1;
  Blender's strength mixes z toward 1 where MaterialX scales x, y — noted when ≠ 1).

Any other node is one note naming it; the input it feeds keeps its own value.
"""

from __future__ import annotations

from typing import Optional

# surface id -> slot -> shader input
SLOTS = {
    "ND_open_pbr_surface_surfaceshader": {"base_color": "base_color", "roughness": "specular_roughness",
                                          "metallic": "base_metalness", "alpha": "geometry_opacity",
                                          "normal": "geometry_normal", "emission": "emission_color"},
    "ND_standard_surface_surfaceshader": {"base_color": "base_color", "roughness": "specular_roughness",
                                          "metallic": "metalness", "alpha": "opacity", "normal": "normal",
                                          "emission": "emission_color"},
    "ND_UsdPreviewSurface_surfaceshader": {"base_color": "diffuseColor", "roughness": "roughness",
                                           "metallic": "metallic", "alpha": "opacity", "normal": "normal",
                                           "emission": "emissiveColor"},
}
# the scalar an emission colour is multiplied by (its strength), per surface
_EMISSION_SCALE = {"ND_open_pbr_surface_surfaceshader": ("emission_luminance", 0.0),
                   "ND_standard_surface_surfaceshader": ("emission", 0.0)}
# which engine material types have a slot
_SLOT_TYPES = {"base_color": ("diffuse", "conductor", "principled"),
               "roughness": ("conductor", "dielectric", "principled"),
               "metallic": ("principled",), "alpha": ("diffuse", "conductor", "dielectric", "principled"),
               "normal": ("diffuse", "conductor", "dielectric", "principled"),
               "emission": ("diffuse", "conductor", "dielectric", "principled")}

_MATH = {"multiply": "multiply", "add": "add", "subtract": "subtract", "divide": "divide",
         "min": "minimum", "max": "maximum", "power": "power", "modulo": "floored_modulo",
         "absval": "absolute", "floor": "floor", "ceil": "ceil", "sin": "sine", "cos": "cosine"}
_VECTOR_MATH = {"multiply": "multiply", "add": "add", "subtract": "subtract", "divide": "divide",
                "min": "minimum", "max": "maximum", "power": "power", "absval": "absolute",
                "floor": "floor", "ceil": "ceil", "sin": "sine", "cos": "cosine"}
_UNARY = ("absval", "floor", "ceil", "sin", "cos")
_IMAGE = ("image", "tiledimage")


def needs_program(shader, sid: str) -> bool:
    """True when a slot input of MaterialX surface ``shader`` is fed by a network that is
    more than one texture (constants / dots / conversions in between are fine) or a normal."""
    slots = SLOTS.get(sid)
    if slots is None:
        return False
    for slot, name in slots.items():
        up = _upstream(shader.GetInput(name))
        if up is None:
            continue
        if slot in ("normal", "emission"):
            return True  # the static reading has no normal map nor emission texture
        depth = 0
        while up is not None and depth < 16:
            cat = _quick_category(up[0])
            if cat == "tiledimage":
                return True  # tiling / offset are done in the program
            if cat == "image":
                break
            if cat in ("constant", "dot", "convert"):
                up = _upstream(up[0].GetInput("value" if cat == "constant" else "in"))
                depth += 1
                continue
            return True
    return False


def mtlx_program(d: dict, shader, sid: str, inputs, texture, key: str):
    """Turn engine dict ``d`` (read from MaterialX surface ``shader``) into a node program
    carrying every connected slot. ``inputs`` is the material's ``_Inputs`` (notes,
    texture references), ``texture(ref, key)`` loads a texture."""
    b = _Builder(inputs, texture, key)
    slots = {}
    for slot, name in SLOTS[sid].items():
        inp = shader.GetInput(name)
        if _upstream(inp) is None:
            continue
        if d["type"] not in _SLOT_TYPES[slot]:
            inputs.notes.append(f"{name} network (a {d['type']} material has no {slot} input)")
            continue
        v = b.value(inp, slot)
        if isinstance(v, list) and len(v) == 2 and isinstance(v[1], str):
            slots[slot] = v
        elif v is not None and slot in ("roughness", "metallic", "alpha") and not isinstance(v, list):
            d[slot] = min(max(float(v), 0.0), 1.0)  # a network of constants
        # the static reading of this input (its texture or "connected to" note) is replaced
        inputs.notes[:] = [n for n in inputs.notes if not n.startswith(f"{name} is connected to")
                           and n != f"{name} (normal map)"]
        inputs.textured = [n for n in inputs.textured if n != name]
    if "base_color" in slots:
        k = inputs.float("base_weight" if sid.startswith("ND_open_pbr") else "base", 1.0) \
            if sid != "ND_UsdPreviewSurface_surfaceshader" else 1.0
        if abs(k - 1.0) > 1e-6:
            slots["base_color"] = [b.add("vector_math", {"vector": slots["base_color"], "scale": k},
                                         operation="scale"), "vector"]
    if "emission" in slots and sid in _EMISSION_SCALE:
        name, default = _EMISSION_SCALE[sid]
        if _upstream(shader.GetInput(name)) is not None:
            inputs.notes.append(f"{name} network (its constant value is used)")
        k = inputs.float(name, default)
        if k > 0.0:
            slots["emission"] = [b.add("vector_math", {"vector": slots["emission"], "scale": k},
                                       operation="scale"), "vector"]
        else:
            del slots["emission"]  # no strength: no emission
    if b.images:  # tiling and texture coordinates are done in the program
        inputs.notes[:] = [n for n in inputs.notes if not n.endswith((": uvtiling", ": uvoffset")) and not any(
            n.startswith((f"{node}: texcoord from", f"{node}: UV set")) for node in b.images)]
    b.notes_to(inputs.notes)
    if not slots:
        return
    for tkey, slot in (("base_color_texture", "base_color"), ("roughness_texture", "roughness"),
                       ("alpha_texture", "alpha")):
        if slot in slots:
            d.pop(tkey, None)
        elif d.get(tkey) is not None:  # a plain texture on another slot joins the program
            slots[slot] = [b.add("tex_image", {}, texture=d.pop(tkey)), "color"]
    d["nodes"], d["inputs"] = b.nodes, slots


def edf_program(d: dict, shader, inputs, texture, key: str):
    """ND_surface whose edf (ND_uniform_edf, Blender's Emission shader) has a colour network
    (an image, a procedural): the program's ``emission`` input, per point; a plain texture
    on the diffuse colour joins the program."""
    from .materials_usd_surface import TEXTURED_EMISSION, _closure

    edf, _ = _closure(shader, "edf")
    if edf is None or _upstream(edf.GetInput("color")) is None:
        return
    b = _Builder(inputs, texture, key)
    v = b.value(edf.GetInput("color"), "emission")
    b.notes_to(inputs.notes)
    if not (isinstance(v, list) and len(v) == 2 and isinstance(v[1], str)):
        return
    inputs.notes[:] = [n for n in inputs.notes if n != TEXTURED_EMISSION]
    slots = {"emission": v}
    for tkey, slot in (("base_color_texture", "base_color"), ("alpha_texture", "alpha")):
        if d.get(tkey) is not None:
            slots[slot] = [b.add("tex_image", {}, texture=d.pop(tkey)), "color"]
    d["nodes"], d["inputs"] = b.nodes, slots


class _Builder:
    def __init__(self, inputs, texture, key):
        self.inputs, self.texture, self.key = inputs, texture, key
        self.time = inputs.time
        self.nodes: list = []
        self.done: dict = {}
        self.notes: list = []
        self.images: list = []  # texture nodes read by the program (their texcoord is the program's)

    def notes_to(self, notes: list):
        for n in self.notes:
            if n not in notes:
                notes.append(n)

    def add(self, ty: str, ins: dict, **params) -> int:
        d = {"type": ty, **params}
        ins = {k: v for k, v in ins.items() if v is not None}
        if ins:
            d["inputs"] = ins
        self.nodes.append(d)
        return len(self.nodes) - 1

    def value(self, inp, slot: str, default=None, depth: int = 0):
        """A link ``[node, output]``, a constant (float or [x, y, z]) or ``default``."""
        if not inp:
            return default
        up = _upstream(inp)
        if up is None:
            v = _const(_interface_value(inp, self.time))
            return default if v is None else v
        if depth > 64:
            self.notes.append(f"{inp.GetPrim().GetPath()}: network deeper than 64 nodes")
            return default
        shader, port = up
        k = (str(shader.GetPath()), port)
        if k not in self.done:
            self.done[k] = self.node(shader, port, slot, depth + 1)
        v = self.done[k]
        return default if v is None else v

    def node(self, sh, port: str, slot: str, depth: int):
        sid = str(sh.GetIdAttr().Get() or "")
        cat, ty = _category(sh), _out_type(sh)
        vec = ty not in ("float", "integer", "boolean")

        def inp(name, default=None):
            return self.value(sh.GetInput(name), slot, default, depth)

        if cat in _IMAGE:
            return self.image(sh, sid, cat, slot, depth)
        if cat in ("texcoord",) or (cat == "geompropvalue" and ty == "vector2"):
            return [self.add("tex_coord", {}), "uv"]
        if cat == "geompropvalue" and ty in ("color3", "vector3"):
            name = _interface_value(sh.GetInput("geomprop"), self.time) or "displayColor"
            return [self.add("color_attribute", {}, attribute_name=str(name)), "color"]
        if cat == "position":
            return [self.add("tex_coord", {}), "object"]
        if cat == "normal":
            return [self.add("tex_coord", {}), "normal"]
        if cat == "constant":
            return inp("value")
        if cat in ("dot", "convert"):
            return inp("in")
        if cat in ("extract", "separate2", "separate3", "separate4"):
            if cat == "extract":
                axis = int(_const(_interface_value(sh.GetInput("index"), self.time)) or 0)
            else:
                axis = {"r": 0, "x": 0, "g": 1, "y": 1, "b": 2, "z": 2}.get(port[-1:], 3)
            if axis > 2:
                return self.unsupported(sh, sid, f"channel {port or axis}")
            return [self.add("separate_xyz", {"vector": inp("in")}), "xyz"[axis]]
        if cat in ("combine2", "combine3"):
            return [self.add("combine_xyz", {"x": inp("in1", 0.0), "y": inp("in2", 0.0),
                                             "z": inp("in3", 0.0) if cat == "combine3" else 0.0}), "vector"]
        if cat == "mix":
            bg, fg, f = inp("bg", 0.0), inp("fg", 0.0), inp("mix", 0.0)
            if not vec:
                return [self.add("mix", {"factor": f, "a": bg, "b": fg}, data_type="float", clamp_factor=False),
                        "result"]
            if isinstance(f, list) and len(f) == 3 and not isinstance(f[1], str) or sid.endswith(
                    ("_color3_color3", "_vector3_vector3")):
                return [self.add("mix", {"factor": f, "a": bg, "b": fg}, data_type="vector", clamp_factor=False,
                                 factor_mode="non_uniform"), "result"]
            return [self.add("mix", {"factor": f, "a": bg, "b": fg}, data_type="rgba", blend_type="mix",
                             clamp_factor=False), "result"]
        if cat == "modulo" and vec:  # floored, per component: wrap(x, max = y, min = 0)
            return [self.add("vector_math", {"vector": inp("in1", 0.0), "vector_001": inp("in2", 1.0),
                                             "vector_002": 0.0}, operation="wrap"), "vector"]
        if cat in _MATH:
            a = inp("in" if cat in _UNARY else "in1", 0.0)
            bb = None if cat in _UNARY else inp("in2", 1.0 if cat in ("multiply", "divide", "power") else 0.0)
            if not vec:
                return [self.add("math", {"value": a, "value_001": bb}, operation=_MATH[cat]), "value"]
            if cat not in _VECTOR_MATH:
                return self.unsupported(sh, sid, "on vectors")
            return [self.add("vector_math", {"vector": a, "vector_001": bb}, operation=_VECTOR_MATH[cat]),
                    "vector"]
        if cat in ("ifgreater", "ifgreatereq", "ifequal"):
            # value1 (op) value2 ? in1 : in2, as a mix by the comparison's 0 / 1
            v1, v2 = inp("value1", 1.0 if cat == "ifequal" else 1.0), inp("value2", 0.0)
            a, bb = inp("in2", 0.0), inp("in1", 0.0)
            if cat == "ifequal":
                c = [self.add("math", {"value": v1, "value_001": v2, "value_002": 0.0}, operation="compare"),
                     "value"]
            elif cat == "ifgreater":
                c = [self.add("math", {"value": v1, "value_001": v2}, operation="greater_than"), "value"]
            else:  # 1 − (value1 < value2)
                lt = self.add("math", {"value": v1, "value_001": v2}, operation="less_than")
                c = [self.add("math", {"value": 1.0, "value_001": [lt, "value"]}, operation="subtract"), "value"]
            if not vec:
                return [self.add("mix", {"factor": c, "a": a, "b": bb}, data_type="float"), "result"]
            return [self.add("mix", {"factor": c, "a": a, "b": bb}, data_type="vector"), "result"]
        if cat == "remap":
            if vec:
                return self.unsupported(sh, sid, f"of type {ty}")
            return [self.add("map_range", {"value": inp("in", 0.0), "from_min": inp("inlow", 0.0),
                                           "from_max": inp("inhigh", 1.0), "to_min": inp("outlow", 0.0),
                                           "to_max": inp("outhigh", 1.0)}, clamp=False), "result"]
        if cat == "rotate3d":
            v, amount = inp("in", 0.0), inp("amount", 0.0)
            axis = inp("axis", [0.0, 1.0, 0.0])
            if not isinstance(amount, list) and float(amount) == 0.0:
                return v  # what Blender writes for a Mapping without rotation
            if isinstance(amount, list) or not isinstance(axis, list) or isinstance(axis[1], str) \
                    or sorted(abs(float(x)) for x in axis) != [0.0, 0.0, 1.0]:
                return self.unsupported(sh, sid, "about a linked amount or a non-principal axis")
            import math

            rot = [math.radians(float(amount)) * float(x) for x in axis]
            return [self.add("mapping", {"vector": v, "rotation": rot}, vector_type="vector"), "vector"]
        if cat == "hsvadjust":
            amount = inp("amount", [0.0, 1.0, 1.0])
            if isinstance(amount, list) and not isinstance(amount[1], str):
                hue, sat, val = 0.5 + float(amount[0]), float(amount[1]), float(amount[2])
            else:  # a link (Blender writes a combine3 of its three inputs)
                sep = self.add("separate_xyz", {"vector": amount if isinstance(amount, list) else [amount] * 3})
                hue = [self.add("math", {"value": [sep, "x"], "value_001": 0.5}, operation="add"), "value"]
                sat, val = [sep, "y"], [sep, "z"]
            if not isinstance(sat, list) and sat > 1.0:
                self.notes.append(f"{sh.GetPath()}: hsvadjust saturation × {sat:g} "
                                  "(the result's saturation clamped to 1 as Blender's Hue/Saturation)")
            return [self.add("hue_saturation", {"color": inp("in", [0.0, 0.0, 0.0]), "fac": 1.0,
                                                "hue": hue, "saturation": sat, "value": val}), "color"]
        if cat == "invert":
            a, amount = inp("in", 0.0), inp("amount", 1.0)
            if not vec:
                return [self.add("math", {"value": amount, "value_001": a}, operation="subtract"), "value"]
            return [self.add("vector_math", {"vector": amount, "vector_001": a}, operation="subtract"), "vector"]
        if cat == "clamp":
            a, lo, hi = inp("in", 0.0), inp("low", 0.0), inp("high", 1.0)
            if not vec:
                return [self.add("clamp", {"value": a, "min": lo, "max": hi}), "result"]
            k = self.add("vector_math", {"vector": a, "vector_001": hi}, operation="minimum")
            return [self.add("vector_math", {"vector": [k, "vector"], "vector_001": lo}, operation="maximum"),
                    "vector"]
        if cat in ("ramplr", "ramptb"):
            tc = inp("texcoord", None) or [self.add("tex_coord", {}), "uv"]
            s = self.add("separate_xyz", {"vector": tc})
            lo, hi = (inp("valuel", 0.0), inp("valuer", 0.0)) if cat == "ramplr" else (
                inp("valueb", 0.0), inp("valuet", 0.0))
            f = [s, "x" if cat == "ramplr" else "y"]
            dt = "float" if not vec else "rgba"
            extra = {"blend_type": "mix"} if vec else {}
            return [self.add("mix", {"factor": f, "a": lo, "b": hi}, data_type=dt, clamp_factor=True, **extra),
                    "result"]
        if cat in ("noise2d", "noise3d", "fractal3d"):
            if cat == "noise2d":
                p = inp("texcoord", None) or [self.add("tex_coord", {}), "uv"]
            else:
                p = inp("position", None) or [self.add("tex_coord", {}), "object"]
            octaves = 1.0
            rough, lac = 0.5, 2.0
            if cat == "fractal3d":
                octaves = float(_const(_interface_value(sh.GetInput("octaves"), self.time)) or 3)
                rough, lac = inp("diminish", 0.5), inp("lacunarity", 2.0)
            if vec:
                # colour / vector noise: MaterialX's own per-channel Perlin (engine mx_noise)
                ins = {"vector": p, "amplitude": inp("amplitude", 1.0)}
                if cat == "fractal3d":
                    ins.update(lacunarity=lac, diminish=rough)
                else:
                    ins["pivot"] = inp("pivot", 0.0)
                n = self.add("mx_noise", ins, dimensions="2D" if cat == "noise2d" else "3D",
                             octaves=max(1, int(octaves)))
                return [n, "color" if ty.startswith("color") else "vector"]
            n = self.add("tex_noise", {"vector": p, "scale": 1.0, "detail": max(octaves - 1.0, 0.0),
                                       "roughness": rough, "lacunarity": lac, "distortion": 0.0},
                         dimensions="2D" if cat == "noise2d" else "3D", normalize=False)
            amp = inp("amplitude", 1.0)
            pivot = inp("pivot", 0.0) if cat != "fractal3d" else 0.0
            return [self.add("math", {"value": [n, "fac"], "value_001": amp, "value_002": pivot},
                             operation="multiply_add"), "value"]
        if cat == "normalmap":
            scale = inp("scale", 1.0)
            if not isinstance(scale, list) and abs(float(scale) - 1.0) > 1e-6:
                self.notes.append(f"{sh.GetPath()}: normalmap scale {float(scale):g} (as Blender's strength: "
                                  "equal at 1)")
            if sh.GetInput("normal") and _upstream(sh.GetInput("normal")) is not None:
                self.notes.append(f"{sh.GetPath()}: normalmap's own normal input")
            space = _interface_value(sh.GetInput("space"), self.time)
            if space not in (None, "tangent"):
                return self.unsupported(sh, sid, f"space {space}")
            return [self.add("normal_map", {"color": inp("in", [0.5, 0.5, 1.0]), "strength": scale}), "normal"]
        return self.unsupported(sh, sid, "")

    def unsupported(self, sh, sid, why):
        self.notes.append(f"{sh.GetPath()}: node {sid or '?'} {why + ' ' if why else ''}is not supported "
                          "(the input it feeds keeps its value)")
        return None

    def image(self, sh, sid, cat, slot, depth):
        out = sh.GetOutput("out") or next(iter(sh.GetOutputs()), None)
        ref = self.inputs.ref_for(slot, sh, out.GetAttr() if out else None)
        data = slot in ("roughness", "metallic", "alpha", "normal") or not _out_type(sh).startswith("color")
        if data and ref.colorspace == "auto":
            ref.colorspace = "raw"
        # tiling is done in the program; the reference's uvtiling notes do not apply
        ref.notes = [n for n in ref.notes if not n.endswith((": uvtiling", ": uvoffset"))
                     and not n.startswith((f"{ref.node}: texcoord from", f"{ref.node}: UV set"))]
        self.images.append(ref.node)
        self.notes.extend(ref.notes)
        tid = self.texture(ref, self.key)
        if tid is None:
            fb = ref.fallback
            return None if fb is None else (list(fb[:3]) if _out_type(sh).startswith("color") else float(fb[0]))
        tc = self.value(sh.GetInput("texcoord"), slot, None, depth)
        if cat == "tiledimage":
            tiling = self.value(sh.GetInput("uvtiling"), slot, [1.0, 1.0, 1.0], depth)
            offset = self.value(sh.GetInput("uvoffset"), slot, [0.0, 0.0, 0.0], depth)
            if tiling != [1.0, 1.0, 0.0] and tiling != [1.0, 1.0, 1.0] or offset not in ([0.0, 0.0, 0.0],):
                uv = tc or [self.add("tex_coord", {}), "uv"]
                k = self.add("vector_math", {"vector": uv, "vector_001": tiling}, operation="multiply")
                tc = [self.add("vector_math", {"vector": [k, "vector"], "vector_001": offset},
                               operation="subtract"), "vector"]
        return [self.add("tex_image", {"vector": tc}, texture=tid), "color"]


def _upstream(inp):
    """(shader, output name) feeding ``inp`` (through node graphs), or None."""
    from pxr import UsdShade

    if not inp or not inp.HasConnectedSource():
        return None
    for attr in inp.GetValueProducingAttributes():
        base, kind = UsdShade.Utils.GetBaseNameAndType(attr.GetName())
        if kind == UsdShade.AttributeType.Output:
            sh = UsdShade.Shader(attr.GetPrim())
            return (sh, str(base)) if sh else None
    return None


def _interface_value(inp, time):
    """The value of an unconnected input, or of the interface input it is connected to."""
    from pxr import UsdShade

    if not inp:
        return None
    if not inp.HasConnectedSource():
        return inp.Get(time)
    for attr in inp.GetValueProducingAttributes():
        _, kind = UsdShade.Utils.GetBaseNameAndType(attr.GetName())
        if kind != UsdShade.AttributeType.Output:
            return attr.Get(time)
    return None


_QUICK = ("image", "tiledimage", "constant", "dot", "convert")


def _quick_category(sh) -> str:
    """The category when it is one that keeps a plain texture plain (no library needed), else
    the full lookup."""
    sid = str(sh.GetIdAttr().Get() or "")
    for cat in _QUICK:
        if sid.startswith(f"ND_{cat}_"):
            return cat
    return _category(sh)


def _category(sh) -> str:
    """The MaterialX node category of a shader id (``ND_multiply_color3FA`` → ``multiply``)."""
    from .mtlx import _library

    sid = str(sh.GetIdAttr().Get() or "")
    if not sid.startswith("ND_"):
        return ""
    nd = _library().getNodeDef(sid)
    if nd is not None:
        return nd.getNodeString()
    return sid[3:].split("_")[0]


def _out_type(sh) -> str:
    from .mtlx import _library

    sid = str(sh.GetIdAttr().Get() or "")
    nd = _library().getNodeDef(sid) if sid.startswith("ND_") else None
    if nd is not None and nd.getOutputs():
        return nd.getOutputs()[0].getType()
    return sid.rsplit("_", 1)[-1] if "_" in sid else "float"


def _const(v) -> Optional[object]:
    if v is None:
        return None
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    try:
        vals = [float(x) for x in v]
    except TypeError:
        return None if not isinstance(v, str) else v
    if len(vals) == 2:
        vals.append(0.0)
    return vals[:3] if len(vals) >= 3 else (vals[0] if vals else None)
