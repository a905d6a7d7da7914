"""MaterialX's generic ``ND_surface`` (a surface shader built from BSDF and EDF closures) →
the intermediate :class:`~penumbra.materials_usd.Surface` (used by :mod:`penumbra.materials_usd`).

Blender 5.0.1's USD export (MaterialX network on) writes this for a Diffuse BSDF
(``bsdf`` ← ``ND_oren_nayar_diffuse_bsdf``: color, roughness) and for an Emission shader
(``edf`` ← ``ND_uniform_edf``: color = Color × Strength, no ``bsdf``), next to a
UsdPreviewSurface that misreads both: the Diffuse BSDF's Oren–Nayar roughness lands on the
preview surface's *specular* roughness (roughness 0: a mirror coat), and an Emission shader
gets no preview surface at all. So the closures are read here first:

* ``bsdf`` from ``ND_oren_nayar_diffuse_bsdf`` or ``ND_burley_diffuse_bsdf``: weight · color →
  Lambert ``base_color`` (a roughness > 0 is noted: the engine's diffuse lobe is Lambertian);
  no ``bsdf``: black (an emitter only, as Blender's Emission shader);
* ``bsdf`` from ``ND_conductor_bsdf`` (Blender's Glossy / Anisotropic BSDF): its ``ior`` and
  ``extinction`` fed by ``ND_artistic_ior`` → ``conductor`` of ``base_color`` = reflectivity (the
  F0 tint, as Blender's Glossy Color), or constant → F0 = ((n−1)² + k²) / ((n+1)² + k²);
  ``roughness`` (float2, mean of both) is read as Blender's roughness in files Blender wrote
  (its exporter writes the Roughness socket there; a ``userProperties:blender:data_name`` marks
  them) and as GGX α (roughness = √α) otherwise, as MaterialX defines it;
* ``edf`` from ``ND_uniform_edf``: color → ``emission`` (radiance, as the OpenPBR route reads
  emission; two-sided on a ``doubleSided`` mesh, as Cycles renders Blender's emission);
* ``opacity`` → ``alpha``.

Other closures (dielectric, conductor, generalized Schlick, sheen, layers, mixes) are not read
here: :func:`readable` says no, and the material falls back to its UsdPreviewSurface or the
default (warned, naming the closure).
"""

from __future__ import annotations

from typing import Optional

ND_SURFACE = "ND_surface"
DIFFUSE_BSDFS = ("ND_oren_nayar_diffuse_bsdf", "ND_burley_diffuse_bsdf")
CONDUCTOR = "ND_conductor_bsdf"
EDFS = ("ND_uniform_edf",)
#: the note of a textured edf colour that no program reads (mtlx_program.edf_program replaces it)
TEXTURED_EMISSION = "a textured emission colour (its constant value is used)"


def _closure(shader, name: str):
    """The shader feeding closure input ``name`` of ``shader`` (through NodeGraphs): (shader, its
    id), (None, "") when unconnected, or (None, what) when it cannot be followed."""
    from pxr import UsdShade

    inp = shader.GetInput(name)
    if not inp or not inp.HasConnectedSource():
        return None, ""
    for attr in inp.GetValueProducingAttributes():
        _, kind = UsdShade.Utils.GetBaseNameAndType(attr.GetName())
        if kind == UsdShade.AttributeType.Output:
            src = UsdShade.Shader(attr.GetPrim())
            if src:
                return src, str(src.GetIdAttr().Get() or src.GetPath())
        return None, f"{name} from {attr.GetPath()}"
    return None, f"{name} (unresolved connection)"


def unreadable(shader) -> Optional[str]:
    """None if ``shader`` (an ND_surface) is built from closures this module reads, else what is not."""
    bsdf, bid = _closure(shader, "bsdf")
    if bid and bid not in DIFFUSE_BSDFS + (CONDUCTOR,):
        return f"bsdf {bid}"
    edf, eid = _closure(shader, "edf")
    if eid and eid not in EDFS:
        return f"edf {eid}"
    if bsdf is None and edf is None:
        return "no bsdf or edf"
    return None


def read(shader, time, inputs_cls, surface_cls, blender_written: bool = False):
    """(surface, inputs of the diffuse closure or None, its colour input's name) of a readable
    ND_surface (see :func:`unreadable`). ``inputs_cls`` / ``surface_cls``: materials_usd's
    ``_Inputs`` and ``Surface``; textures on the closure's colour are recorded in the returned
    inputs exactly as on a preview surface's ``diffuseColor``."""
    s = surface_cls()
    s.specular = False
    own = inputs_cls(shader, time)
    s.alpha = own.float("opacity", 1.0)
    bsdf, _ = _closure(shader, "bsdf")
    inputs = None
    if bsdf is None:
        s.base_color = [0.0, 0.0, 0.0]
    elif str(bsdf.GetIdAttr().Get()) == CONDUCTOR:
        inputs = inputs_cls(bsdf, time)
        _conductor(s, bsdf, inputs, time, blender_written)
    else:
        inputs = inputs_cls(bsdf, time)
        w = inputs.float("weight", 1.0)
        s.base_texture_scale = w
        s.base_color = [c * w for c in inputs.color("color", (0.18, 0.18, 0.18), textured=(0.8, 0.8, 0.8))]
        r = inputs.float("roughness", 0.0)
        if r > 0.0:
            inputs.notes.append(f"diffuse roughness {r:g} (Oren-Nayar; the engine's diffuse lobe is Lambertian)")
    edf, _ = _closure(shader, "edf")
    if edf is not None:
        e = inputs_cls(edf, time)
        s.emission = e.color("color", (1.0, 1.0, 1.0))
        if e.textured:
            (inputs or own).notes.append(TEXTURED_EMISSION)
        (inputs or own).notes.extend(e.notes)
    if inputs is None:
        inputs = own
    else:
        inputs.notes.extend(own.notes)
    return s, inputs, "color"


def _conductor(s, bsdf, inputs, time, blender_written: bool):
    """ND_conductor_bsdf → a fully metallic Surface (see the module's notes)."""
    s.specular, s.metallic = True, 1.0
    art = None
    for port in ("ior", "extinction"):
        src, sid = _closure(bsdf, port)
        if src is not None and sid == "ND_artistic_ior":
            art = src
    w = inputs.float("weight", 1.0)
    if art is not None:
        a = inputs_of(inputs, art, time)
        s.base_color = [c * w for c in a.color("reflectivity", (0.944, 0.776, 0.373))]
        edge = a.color("edge_color", (0.998, 0.981, 0.751))
        if any(abs(e - b) > 1e-3 for e, b in zip(edge, s.base_color)):
            inputs.notes.append("conductor edge_color differs from reflectivity (F0 tint only)")
        inputs.notes.extend(a.notes)
    else:
        n = inputs.color("ior", (0.271, 0.677, 1.316))
        k = inputs.color("extinction", (3.609, 2.625, 2.292))
        s.base_color = [w * ((ni - 1) ** 2 + ki**2) / ((ni + 1) ** 2 + ki**2) for ni, ki in zip(n, k)]
    raw = inputs.raw("roughness")
    try:
        r = sum(float(x) for x in raw) / len(raw) if raw is not None else 0.2
    except TypeError:
        r = float(raw)
    r = min(max(r, 0.0), 1.0)
    s.roughness = r if blender_written else r**0.5
    if raw is not None and len(set(float(x) for x in raw)) > 1:
        inputs.notes.append("anisotropic conductor roughness (the mean is used)")


def inputs_of(like, shader, time):
    """An inputs reader of ``shader`` of the same class as ``like``."""
    return type(like)(shader, time)
