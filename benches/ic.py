"""Irradiance caching at equal time (part of `make bench`).

For cornell-box (against the committed Mitsuba 3 reference) and sunlit-room
(against the committed 8192-spp pt reference) at 64x64: `pt` at budgets
T/8 … T fixes pt's error-time curve (rel_mse ~ c / t); `ic` with each
secondary estimator (direct, path, cache), with and without gradients,
renders at 32 spp; the table gives its time and rel_mse, the time pt needs
for that rel_mse and the speed-up at matched error; then ic's rel_mse at
equal time T/8 and its ratio to pt's (below 1: better); records, rays per
record, the fill time and the mean lookup time. Radiance's own irradiance cache is the
anchor: the scene is converted from the USD (polygons, plastic with zero
specularity = Lambert, `light` emitters, the sun as a 0.5 deg `source`, the
sky as a `glow` source) and rendered by `rpict` from the `pyradiance`
package with -ab / -aa / -ad / -ar matched to ic's path depth, kappa and
rays per record; its time and error are reported (rpict has no time budget).
`pm` (plain final gathering and defaults) and `sppm` (defaults) are rows too; the
Principled variants of both scenes (ic's defaults) have no Radiance row.
Plots: out/bench-ic-<scene>.png; table: out/bench-ic.md.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time

import numpy as np

import penumbra
from penumbra.textures import read_hdr

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = (64, 64)
SCENES = {
    "cornell-box": ("cornell-box-64-mitsuba.npz", {"rays": 256, "r_max": 10.0}),
    "sunlit-room": ("sunlit-room-64-pt.npz", {"rays": 256, "r_max": 10.0, "kappa": 1.5}),
    # Principled everywhere (Blender's defaults; the room's warm box rough metal), ic's defaults
    "cornell-box-principled": ("cornell-box-principled-64-pt.npz", {}),
    "sunlit-room-principled": ("sunlit-room-principled-64-pt.npz", {}),
}
VARIANTS = [
    ("path", True), ("path", False),
    ("direct", True), ("direct", False),
    ("cache", True), ("cache", False),
    ("photon", True), ("photon", False),
]


def rel_mse(img, ref):
    return penumbra.error_metrics(img[..., :3], ref)["rel_mse"]


# ---------------------------------------------------------------- Radiance anchor

def usd_to_radiance(path: str):
    """(scene text, view args) for rpict from a USD of UsdPreviewSurface Lambert
    materials, mesh emitters, a DistantLight and a constant DomeLight."""
    from pxr import Gf, Usd, UsdGeom, UsdLux, UsdShade

    stage = Usd.Stage.Open(path)
    xc = UsdGeom.XformCache()
    out, mats = [], {}

    def material(prim):
        m = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()[0]
        key = str(m.GetPath()) if m else "default"
        if key in mats:
            return mats[key]
        diffuse, emission = (0.8, 0.8, 0.8), (0.0, 0.0, 0.0)
        if m:
            for sh in m.GetPrim().GetChildren():
                s = UsdShade.Shader(sh)
                if s and s.GetIdAttr().Get() == "UsdPreviewSurface":
                    d = s.GetInput("diffuseColor")
                    e = s.GetInput("emissiveColor")
                    if d and d.Get() is not None:
                        diffuse = tuple(d.Get())
                    if e and e.Get() is not None:
                        emission = tuple(e.Get())
        name = f"m{len(mats)}"
        if max(emission) > 0:
            out.append(f"void light {name}\n0\n0\n3 {emission[0]} {emission[1]} {emission[2]}\n")
        else:
            out.append(f"void plastic {name}\n0\n0\n5 {diffuse[0]} {diffuse[1]} {diffuse[2]} 0 0\n")
        mats[key] = name
        return name

    n_poly = 0
    for prim in stage.Traverse():
        if prim.IsA(UsdGeom.Mesh):
            mesh = UsdGeom.Mesh(prim)
            m = xc.GetLocalToWorldTransform(prim)
            pts = [m.Transform(Gf.Vec3d(p)) for p in mesh.GetPointsAttr().Get()]
            counts = mesh.GetFaceVertexCountsAttr().Get()
            idx = mesh.GetFaceVertexIndicesAttr().Get()
            mat = material(prim)
            k = 0
            for c in counts:
                vs = [pts[i] for i in idx[k:k + c]]
                k += c
                coords = " ".join(f"{v[0]:.6g} {v[1]:.6g} {v[2]:.6g}" for v in vs)
                out.append(f"{mat} polygon p{n_poly}\n0\n0\n{3 * c} {coords}\n")
                n_poly += 1
        elif prim.IsA(UsdLux.DistantLight):
            light = UsdLux.DistantLight(prim)
            e = light.GetIntensityAttr().Get() or 1.0
            angle = light.GetAngleAttr().Get() or 0.53
            m = xc.GetLocalToWorldTransform(prim)
            to_sun = m.TransformDir(Gf.Vec3d(0, 0, 1)).GetNormalized()
            omega = 2 * math.pi * (1 - math.cos(math.radians(angle / 2)))
            L = e / omega
            out.append(f"void light sun_m\n0\n0\n3 {L} {L} {L}\n")
            out.append(f"sun_m source sun\n0\n0\n4 {to_sun[0]} {to_sun[1]} {to_sun[2]} {angle}\n")
        elif prim.IsA(UsdLux.DomeLight):
            L = UsdLux.DomeLight(prim).GetIntensityAttr().Get() or 1.0
            out.append(f"void glow sky_m\n0\n0\n4 {L} {L} {L} 0\n")
            out.append("sky_m source sky\n0\n0\n4 0 0 1 360\n")
        elif prim.IsA(UsdGeom.Camera):
            cam = UsdGeom.Camera(prim).GetCamera(Usd.TimeCode.Default())
            m = xc.GetLocalToWorldTransform(prim)
            eye = m.Transform(Gf.Vec3d(0, 0, 0))
            fwd = m.TransformDir(Gf.Vec3d(0, 0, -1)).GetNormalized()
            up = m.TransformDir(Gf.Vec3d(0, 1, 0)).GetNormalized()
            vh = 2 * math.degrees(math.atan(cam.horizontalAperture / 2 / cam.focalLength))
            vv = 2 * math.degrees(math.atan(math.tan(math.radians(vh / 2)) * SIZE[1] / SIZE[0]))
            view = ["-vtv", "-vp", *map(str, eye), "-vd", *map(str, fwd), "-vu", *map(str, up),
                    "-vh", str(vh), "-vv", str(vv)]
    return "".join(out), view


def rpict(path: str, ab: int, aa: float, ad: int, ps: int = 1):
    """Render with Radiance; returns (image f32[H,W,3], seconds) or (None, reason)."""
    try:
        import pyradiance as pr
    except Exception as e:  # noqa: BLE001
        return None, f"pyradiance unavailable: {e}"
    try:
        text, view = usd_to_radiance(path)
        with tempfile.TemporaryDirectory() as d:
            rad = os.path.join(d, "scene.rad")
            with open(rad, "w") as f:
                f.write(text)
            oct_path = os.path.join(d, "scene.oct")
            with open(oct_path, "wb") as f:
                f.write(pr.oconv(rad))
            t0 = time.perf_counter()
            hdr = pr.rpict(view, oct_path, xres=SIZE[0], yres=SIZE[1],
                           params=["-ab", str(ab), "-aa", str(aa), "-ad", str(ad), "-as", str(ad // 4),
                                   "-ar", "64", "-ps", str(ps), "-pa", "1", "-lr", "-10", "-lw", "1e-4"])
            secs = time.perf_counter() - t0
        img = read_hdr(hdr)[..., :3].astype(np.float32)
        if img.shape[:2] != (SIZE[1], SIZE[0]):
            return None, f"rpict returned {img.shape[:2]}"
        return img, secs
    except Exception as e:  # noqa: BLE001
        return None, f"rpict failed: {str(e).splitlines()[0] if str(e) else type(e).__name__}"


# ---------------------------------------------------------------- main

def pt_time_for(curve, err):
    """Seconds pt needs for rel_mse `err`, from err ~ c / t fitted to its curve."""
    c = float(np.exp(np.mean([np.log(e * t) for t, e, _ in curve])))
    return c / err


def main(argv=None):
    args = argv if argv is not None else sys.argv[1:]
    quick = "--quick" in args
    total = 1.0 if quick else 8.0
    budgets = [total / 8, total / 4, total / 2, total]
    eq_t = total / 8  # the equal-time column
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    lines = [f"| scene | method | secondary | gradients | spp | seconds | rel_mse | pt needs (s) | speed-up | "
             f"rel_mse at {eq_t:g} s | ÷ pt at {eq_t:g} s | records | rays/record | fill s | lookup ns |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    results = {}
    for name, (ref_file, extra) in SCENES.items():
        usd = os.path.join(ROOT, "scenes", f"{name}.usda")
        scene, _ = penumbra.load_usd(usd)
        ref = np.load(os.path.join(ROOT, "tests", "refs", ref_file))["mean"].astype(np.float32)
        curves = {}
        pts = []
        for t in budgets:
            r = penumbra.render(scene, "pt", time=t, size=SIZE, seed=1)
            pts.append((r.report["seconds"]["render"], rel_mse(r.image, ref), r.report["spp"]))
        curves["pt"] = pts
        pt_eq = pts[0][1]
        lines.append(f"| {name} | pt | | | {pts[-1][2]} | {pts[-1][0]:.2f} | {pts[-1][1]:.3e} | | 1 | {pt_eq:.3e} | 1.000 | | | | |")
        for sec, grad in VARIANTS:
            label = f"ic {sec}{'' if grad else ' no-grad'}"
            s = {"secondary": sec, "gradients": grad, **extra}
            # fixed quality (32 spp): time and error -> pt's time for that error
            r = penumbra.render(scene, "ic", spp=32, size=SIZE, seed=1, settings=s)
            ms = r.report["method_stats"]
            secs, err = r.report["seconds"]["render"], rel_mse(r.image, ref)
            need = pt_time_for(curves["pt"], err)
            # equal time
            q = penumbra.render(scene, "ic", time=eq_t, size=SIZE, seed=1, settings=s)
            e_eq = rel_mse(q.image, ref)
            curves[label] = [(secs, err, 32)]
            recs = "+".join(str(x) for x in ms["records"])
            lines.append(f"| {name} | ic | {sec} | {grad} | 32 | {secs:.2f} | {err:.3e} | {need:.2f} | {need / secs:.1f} | "
                         f"{e_eq:.3e} | {e_eq / pt_eq:.3f} | {recs} | {ms['rays_per_record']} | {ms['fill_seconds']:.3f} | "
                         f"{ms['lookup_ns_mean']:.0f} |")
        # pm with plain final gathering (no irradiance precomputation), pm's defaults and
        # sppm's defaults: fixed spp, then equal time
        for label, m, spp, s in [("pm (64 gather rays, plain)", "pm", 32,
                                  {"gather_rays": 64, "precompute_irradiance": False}),
                                 ("pm (defaults)", "pm", 8, {}), ("sppm (defaults)", "sppm", 32, {})]:
            r = penumbra.render(scene, m, spp=spp, size=SIZE, seed=1, settings=s)
            secs, err = r.report["seconds"]["render"], rel_mse(r.image, ref)
            mean = np.mean(penumbra.error_metrics(r.image[..., :3], ref)["mean_ratio"])
            need = pt_time_for(curves["pt"], err)
            q = penumbra.render(scene, m, time=eq_t, size=SIZE, seed=1, settings=s)
            e_eq = rel_mse(q.image, ref)
            curves[label] = [(secs, err, spp)]
            lines.append(f"| {name} | {label} (mean ×{mean:.3f}) | | | {spp} | {secs:.2f} | {err:.3e} | {need:.2f} | "
                         f"{need / secs:.1f} | {e_eq:.3e} | {e_eq / pt_eq:.3f} | | | | |")
        # Radiance: -ab 3 ambient bounces (ic's cache levels 1 + 2), -aa 0.2/kappa
        # (ambient accuracy ~ the weight's error bound), -ad 256 rays per record as ic
        kappa = extra.get("kappa", 1.0)
        aa = round(0.2 / kappa, 3)
        img, secs = (rpict(usd, ab=3, aa=aa, ad=256) if not name.endswith("-principled")
                     else (None, "the converter knows Lambert only"))
        if img is None:
            lines.append(f"| {name} | rpict | | | | | unavailable: {secs} | | | | | | | | |")
        else:
            e = rel_mse(img, ref)
            ratio = penumbra.error_metrics(img, ref)["mean_ratio"]
            need = pt_time_for(curves["pt"], e)
            curves["rpict"] = [(secs, e, 1)]
            lines.append(f"| {name} | rpict -ab 3 -aa {aa:g} -ad 256 (mean ×{ratio[1]:.3f}) | Radiance | | | {secs:.2f} | "
                         f"{e:.3e} | {need:.2f} | {need / secs:.2f} | | | | 256 | | |")
        results[name] = curves
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            fig, ax = plt.subplots(figsize=(6.5, 4.2))
            for label, pts in curves.items():
                xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                ax.plot(xs, ys, "o-" if len(pts) > 1 else "s", label=label)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("render seconds")
            ax.set_ylabel("rel_mse")
            ax.set_title(f"{name} {SIZE[0]}x{SIZE[1]}: pt over time, ic at 32 spp, Radiance rpict")
            ax.legend(fontsize=7)
            fig.tight_layout()
            fig.savefig(os.path.join(out_dir, f"bench-ic-{name}.png"), dpi=110)
            plt.close(fig)
        except ImportError:
            pass
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(out_dir, "bench-ic.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(out_dir, "bench-ic.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
