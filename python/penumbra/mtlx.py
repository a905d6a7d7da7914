"""MaterialX ``.mtlx`` files referenced from USD, read with the ``materialx`` package.

usd-core from PyPI has no MaterialX file-format plugin: a reference or payload to a
``.mtlx`` file fails to compose ("Cannot determine file format") and the stage opens
without its materials. :func:`attach_mtlx_references` finds such arcs on the opened
stage (in every prim's spec stack, so references made inside referenced layers count
too), reads each ``.mtlx`` with MaterialX, writes its materials as UsdShade prims into
an anonymous layer, and adds a reference to that layer on the stage's session layer
at the same prim (a ``.mtlx`` sublayer: the translated layer becomes a session sublayer).
The materials then go through :mod:`penumbra.materials_usd` like
MaterialX networks written inside USD: one converter for both.

The anonymous layer has the layout of USD's own MaterialX plugin:
``/MaterialX/Materials/<material>`` (the default prim is ``/MaterialX``), each material
holding everything it reads: its surface shader and every upstream node as a
``Shader`` whose ``info:id`` is the node's MaterialX nodedef (``ND_image_color3``, …);
node graph outputs and interface inputs are resolved, so connections stay inside the
material (a reference to a single material keeps its network). ``filename`` inputs
become asset paths made absolute against the ``.mtlx`` file (``fileprefix`` honoured),
and the active colour space becomes the attribute's ``colorSpace``.
"""

from __future__ import annotations

import os
from typing import Callable

MTLX_SUFFIX = ".mtlx"

# MaterialX type -> Sdf value type name
_TYPES = {
    "float": "Float", "integer": "Int", "boolean": "Bool", "string": "String",
    "filename": "Asset", "color3": "Color3f", "color4": "Color4f", "vector2": "Float2",
    "vector3": "Float3", "vector4": "Float4", "matrix33": "Matrix3d", "matrix44": "Matrix4d",
    "surfaceshader": "Token", "displacementshader": "Token", "volumeshader": "Token",
    "material": "Token",
}

_LIBRARY = None


def _library():
    """The MaterialX standard data library (nodedefs), loaded once."""
    global _LIBRARY
    if _LIBRARY is None:
        import MaterialX as mx

        lib = mx.createDocument()
        mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), lib)
        _LIBRARY = lib
    return _LIBRARY


def is_mtlx(asset_path: str) -> bool:
    return str(asset_path).lower().endswith(MTLX_SUFFIX)


def attach_mtlx_references(stage, warn: Callable[[str], None]) -> list:
    """Replace the failed ``.mtlx`` references / payloads of ``stage`` by references to
    translated layers (on the session layer). Returns the translated layers: the caller
    keeps them while it reads the stage (an anonymous layer dies with its last Python
    handle). Every file that cannot be read is one warning naming it and the prim."""
    from pxr import Sdf

    session = stage.GetSessionLayer()
    found, in_prototypes = _scan(stage)
    for _ in range(4):  # instances inside instances: a few rounds
        roots = {}
        for proto, shown in in_prototypes:
            for inst in proto.GetInstances():
                roots.setdefault(str(inst.GetPath()), shown)
        if not roots:
            break
        for path, shown in sorted(roots.items()):
            # a reference cannot be added inside a prototype: the instance becomes a plain prim
            warn(f"{path}: instanceable prim made a plain prim to read the MaterialX file {shown} its "
                 "prototype references (its meshes are no longer shared)")
            spec = Sdf.CreatePrimInLayer(session, path)
            spec.specifier = Sdf.SpecifierOver
            spec.instanceable = False
        found, in_prototypes = _scan(stage)
    sublayers = []  # (layer, mtlx file, as written): a .mtlx used as a sublayer
    for layer in stage.GetLayerStack(includeSessionLayers=False):
        for sub in layer.subLayerPaths:
            if is_mtlx(sub):
                sublayers.append((layer, _resolve(layer, sub), sub))
    for proto, shown in in_prototypes:
        warn(f"{proto.GetPath()}: MaterialX file {shown} is referenced inside an instance prototype nested "
             "too deep; its materials are dropped")
    if not found and not sublayers:
        return []
    layers = {}
    for layer, path, shown in sublayers:
        where = f"{layer.identifier}: MaterialX sublayer {shown}"
        translated = _translate(path, layers, where, warn)
        if translated is not None:
            session.subLayerPaths.append(translated.identifier)
    for prim, path, shown, target in found:
        where = f"{prim.GetPath()}: MaterialX file {shown}"
        layer = _translate(path, layers, where, warn)
        if layer is None:
            continue
        target = target if not target.isEmpty else Sdf.Path("/MaterialX")
        if not layer.GetPrimAtPath(target):
            warn(f"{where} has no prim {target} (its materials are under /MaterialX/Materials); dropped")
            continue
        spec = Sdf.CreatePrimInLayer(session, prim.GetPath())
        spec.specifier = Sdf.SpecifierOver
        spec.referenceList.Prepend(Sdf.Reference(layer.identifier, target))
    return [v for v in layers.values() if v is not None]


def _scan(stage) -> tuple[list, list]:
    """``([(prim, mtlx file, as written, target prim path)], [(prototype, as written)])``: every
    ``.mtlx`` reference or payload in the spec stacks of the stage's prims, and the instance
    prototypes that hold one (each prototype is scanned once, not every instance)."""
    from pxr import Usd

    def arcs_of(prim):
        if not (prim.HasAuthoredReferences() or prim.HasAuthoredPayloads()):
            return
        for spec in prim.GetPrimStack():
            for arcs in (spec.referenceList, spec.payloadList):
                items = list(arcs.explicitItems) + list(arcs.prependedItems) + list(arcs.appendedItems)
                for ref in items:
                    if ref.assetPath and is_mtlx(ref.assetPath):
                        yield spec, ref

    found = []
    for prim in Usd.PrimRange.Stage(stage, Usd.PrimAllPrimsPredicate):
        for spec, ref in arcs_of(prim):
            found.append((prim, _resolve(spec.layer, ref.assetPath), ref.assetPath, ref.primPath))
    in_prototypes = []
    for proto in stage.GetPrototypes():
        hit = next((ref.assetPath for p in Usd.PrimRange(proto, Usd.PrimAllPrimsPredicate)
                    for _, ref in arcs_of(p)), None)
        if hit is not None:
            in_prototypes.append((proto, hit))
    return found, in_prototypes


def _translate(path: str, layers: dict, where: str, warn):
    """The translated layer of ``path`` (once per file, cached in ``layers``), or None (warned)."""
    if path not in layers:
        try:
            layers[path] = mtlx_layer(path)
            errors = layers[path].customLayerData.get("penumbra:mtlx_errors")
            if errors:
                warn(f"{where}: {errors}")
        except FileNotFoundError:
            warn(f"{where} not found; its materials are dropped")
            layers[path] = None
        except Exception as e:  # MaterialX raises its own ExceptionParseError etc.
            warn(f"{where} cannot be read: {str(e).strip() or type(e).__name__}; its materials are dropped")
            layers[path] = None
    return layers[path]


def _resolve(layer, asset_path: str) -> str:
    from pxr import Ar, Sdf

    p = Sdf.ComputeAssetPathRelativeToLayer(layer, asset_path)
    r = Ar.GetResolver().Resolve(p)
    return str(r) if str(r) else p


def mtlx_layer(path: str):
    """The materials of the ``.mtlx`` file ``path`` as an anonymous Sdf layer (see module doc)."""
    import MaterialX as mx
    from pxr import Sdf

    if not os.path.exists(path):
        raise FileNotFoundError(path)
    doc = mx.createDocument()
    mx.readFromXmlFile(doc, path)
    doc.importLibrary(_library())
    layer = Sdf.Layer.CreateAnonymous(os.path.basename(path) + ".usda")
    root = Sdf.CreatePrimInLayer(layer, "/MaterialX")
    root.specifier = Sdf.SpecifierDef
    root.typeName = "Scope"
    layer.defaultPrim = "MaterialX"
    mats = Sdf.CreatePrimInLayer(layer, "/MaterialX/Materials")
    mats.specifier, mats.typeName = Sdf.SpecifierDef, "Scope"
    base = os.path.dirname(os.path.abspath(path))
    layer.customLayerData = {"penumbra:mtlx_errors": ""}
    errors = []
    for mat in doc.getMaterialNodes():
        m = _Material(layer, doc, mat, base)
        try:
            m.write()
        except Exception as e:  # anything unexpected: this material only
            m.problems.append(f"{str(e).strip() or type(e).__name__} (material incomplete)")
        errors.extend(f"material {mat.getName()}: {p}" for p in m.problems)
    layer.customLayerData = {"penumbra:mtlx_errors": "; ".join(errors)}
    return layer


class _Material:
    """One MaterialX material → a UsdShade Material with its whole upstream network inside."""

    def __init__(self, layer, doc, mat, base):
        from pxr import Sdf

        self.layer, self.doc, self.mat, self.base = layer, doc, mat, base
        self.path = Sdf.Path("/MaterialX/Materials").AppendChild(_ident(mat.getName()))
        self.written: dict = {}  # MaterialX node path -> Sdf path of its shader
        self.problems: list = []  # bad values / connections, named (warned by the caller)

    def write(self):
        from pxr import Sdf

        spec = Sdf.CreatePrimInLayer(self.layer, self.path)
        spec.specifier, spec.typeName = Sdf.SpecifierDef, "Material"
        surf = self.mat.getInput("surfaceshader")
        node = surf.getConnectedNode() if surf is not None else None
        if node is None:
            return
        shader = self.node(node)
        out = Sdf.AttributeSpec(spec, "outputs:mtlx:surface", Sdf.ValueTypeNames.Token)
        out.connectionPathList.Prepend(shader.AppendProperty("outputs:out"))

    def node(self, node):
        """The Sdf path of ``node``'s shader (written on first use, with its upstream)."""
        from pxr import Sdf

        key = node.getNamePath()
        if key in self.written:
            return self.written[key]
        name = _ident(key.replace("/", "_"))
        path = self.path.AppendChild(name)
        self.written[key] = path
        spec = Sdf.CreatePrimInLayer(self.layer, path)
        spec.specifier, spec.typeName = Sdf.SpecifierDef, "Shader"
        nd = node.getNodeDef()
        nd_name = nd.getName() if nd is not None else f"ND_{node.getCategory()}_{node.getType()}"
        Sdf.AttributeSpec(spec, "info:id", Sdf.ValueTypeNames.Token, Sdf.VariabilityUniform).default = nd_name
        outs = [o.getName() for o in nd.getActiveOutputs()] if nd is not None else ["out"]
        for o in outs or ["out"]:
            ty = nd.getActiveOutput(o).getType() if nd is not None else node.getType()
            Sdf.AttributeSpec(spec, f"outputs:{o}", _vtype(ty))
        for inp in node.getInputs():
            self.input(spec, node, inp)
        return path

    def input(self, spec, node, inp):
        from pxr import Sdf

        ty = inp.getType()
        attr = Sdf.AttributeSpec(spec, f"inputs:{inp.getName()}", _vtype(ty))
        src = self.source(node, inp)
        if src is None:
            return
        kind, v = src
        if kind == "link":
            attr.connectionPathList.Prepend(v)
            return
        value, owner = v
        if value is None:
            self.problems.append(f"{node.getNamePath()}.{inp.getName()}: value {inp.getValueString()!r} is not a "
                                 f"{ty} (its default is used)")
            return
        if ty == "filename":
            s = owner.getResolvedValueString() if owner is not None else str(value)
            if s and not os.path.isabs(s):
                s = os.path.normpath(os.path.join(self.base, s))
            attr.default = Sdf.AssetPath(s)
            cs = owner.getActiveColorSpace() if owner is not None else ""
            if cs:
                attr.colorSpace = cs
            return
        try:
            attr.default = _usd_value(ty, value)
        except (TypeError, ValueError):
            self.problems.append(f"{node.getNamePath()}.{inp.getName()}: value {inp.getValueString()!r} is not a "
                                 f"{ty} (its default is used)")

    def source(self, node, inp, depth=0):
        """("link", Sdf path of an output) or ("value", (value, the element holding it)) or None:
        node graph outputs and interface inputs resolved."""
        if depth > 32:
            return None
        up = inp.getConnectedNode() if (inp.getNodeName() or inp.getNodeGraphString()) else None
        if inp.getNodeGraphString():
            ng = self.doc.getNodeGraph(inp.getNodeGraphString())
            out = ng.getOutput(inp.getOutputString() or "out") if ng is not None else None
            if out is None and ng is not None and len(ng.getOutputs()) == 1:
                out = ng.getOutputs()[0]
            if out is not None:
                return self.source(ng, out, depth + 1)
            self.problems.append(f"{node.getNamePath()}.{inp.getName()}: node graph "
                                 f"{inp.getNodeGraphString()!r} has no output {inp.getOutputString() or 'out'!r}")
            return None
        if up is not None:
            port = inp.getOutputString() or "out"
            return "link", self.node(up).AppendProperty(f"outputs:{port}")
        if inp.getNodeName():
            self.problems.append(f"{node.getNamePath()}.{inp.getName()}: connects to a missing node "
                                 f"{inp.getNodeName()!r} (its default is used)")
            return None
        iname = inp.getInterfaceName()
        if iname:
            ng = node.getParent() if node is not None else None
            ginp = ng.getInput(iname) if ng is not None and hasattr(ng, "getInput") else None
            if ginp is not None:
                return self.source(ng, ginp, depth + 1)
            return None
        if inp.hasValueString():
            return "value", (inp.getValue(), inp)
        return None


def _ident(name: str) -> str:
    out = "".join(c if (c.isalnum() or c == "_") else "_" for c in name)
    return out if out and not out[0].isdigit() else "_" + out


def _vtype(ty: str):
    from pxr import Sdf

    return getattr(Sdf.ValueTypeNames, _TYPES.get(ty, "Token"))


def _usd_value(ty: str, v):
    from pxr import Gf

    if ty == "float":
        return float(v)
    if ty == "integer":
        return int(v)
    if ty == "boolean":
        return bool(v)
    if ty in ("string",) or ty not in _TYPES:
        return str(v)
    vals = [float(x) for x in v]
    return {"color3": Gf.Vec3f, "vector3": Gf.Vec3f, "color4": Gf.Vec4f, "vector4": Gf.Vec4f,
            "vector2": Gf.Vec2f}.get(ty, lambda *a: None)(*vals)
