"""Instant radiosity (``vpl``) at equal time (part of ``make bench``).

(a) For cornell-box (committed Mitsuba 3 reference), sunlit-room and the two Principled
    interiors (committed pt references) at 64x64: ``pt`` at budgets T/8 … T fixes its
    error-time curve (rel_mse ~ c / t); ``vpl`` (defaults: clamp 0.1 + compensation; with
    lightcuts; clamp without compensation), ``ic`` and ``pm`` (defaults) render for T/4; the
    table gives rel_mse, the ratio to pt's at T/4, the image mean against the reference, the
    time pt needs for the same rel_mse and the speed-up (the issue's goal: ≥ 3 on interiors).
(b) Lightcuts against the brute-force sum over the same VPLs (one pass, VPL light only, 32x32
    Cornell box) at about 10k and 100k VPLs: seconds, speed-up, mean cut, pixels within the
    error ratio.
(c) Time to the first 512x512 preview: one pass of a few hundred VPLs.
Table: out/bench-vpl.md; numbers: out/bench-vpl.json. ``--quick``: T = 1 s, smaller VPL counts.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = (64, 64)
SCENES = {
    "cornell-box": "cornell-box-64-mitsuba.npz",
    "sunlit-room": "sunlit-room-64-pt.npz",
    "cornell-box-principled": "cornell-box-principled-64-pt.npz",
    "sunlit-room-principled": "sunlit-room-principled-64-pt.npz",
}
ROWS = [
    ("vpl (defaults: clamp 0.1 + compensation)", "vpl", {}),
    ("vpl lightcuts", "vpl", {"lightcuts": True, "light_paths": 512}),
    ("vpl clamp 0.1, no compensation", "vpl", {"compensate": False}),
    ("ic (defaults)", "ic", {}),
    ("pm (defaults)", "pm", {}),
]


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    return scene


def rel_mse(img, ref):
    return penumbra.error_metrics(img[..., :3], ref)["rel_mse"]


def pt_time_for(curve, err):
    """Seconds pt needs for rel_mse `err`, from err ~ c / t fitted to its curve."""
    c = float(np.exp(np.mean([np.log(e * t) for t, e in curve])))
    return c / err


def equal_time(total, out):
    budgets = [total / 8, total / 4, total / 2, total]
    eq = total / 4
    lines = [f"| scene | method | passes | rel_mse at {eq:g} s | ÷ pt | mean ÷ ref | pt needs (s) | speed-up |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for name, ref_file in SCENES.items():
        scene = load(name)
        ref = np.load(os.path.join(ROOT, "tests", "refs", ref_file))["mean"].astype(np.float32)
        curve = []
        for t in budgets:
            r = penumbra.render(scene, "pt", time=t, size=SIZE, seed=1)
            curve.append((r.report["seconds"]["render"], rel_mse(r.image, ref)))
        pt_eq = curve[1][1]
        lines.append(f"| {name} | pt | | {pt_eq:.3e} | 1 | | | 1 |")
        out[name] = {"pt": curve}
        for label, m, s in ROWS:
            r = penumbra.render(scene, m, time=eq, size=SIZE, seed=1, settings=s)
            secs, e = r.report["seconds"]["render"], rel_mse(r.image, ref)
            mean = float(r.image[..., :3].mean() / ref.mean())
            need = pt_time_for(curve, e)
            out[name][label] = {"seconds": secs, "rel_mse": e, "mean_ratio": mean, "passes": r.report["passes"],
                                "pt_needs": need, "method_stats": r.report["method_stats"]}
            lines.append(f"| {name} | {label} | {r.report['passes']} | {e:.3e} | {e / pt_eq:.3f} | {mean:.4f} | "
                         f"{need:.2f} | {need / secs:.2f} |")
        print("\n".join(lines[-len(ROWS) - 1:]), flush=True)
    return lines


def lightcut_speedup(counts, out):
    scene = load("cornell-box")
    lines = ["| VPLs | brute s | lightcuts s | speed-up | mean cut | pixels within 2 % | mean rel. error |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for paths in counts:
        base = {"light_paths": paths, "clamp": 0.05, "compensate": False, "show_vpls": True}
        b = penumbra.render(scene, "vpl", spp=1, size=(32, 32), seed=3, settings=base)
        c = penumbra.render(scene, "vpl", spp=1, size=(32, 32), seed=3, settings={**base, "lightcuts": True})
        lb, lc = b.image[..., :3].sum(-1), c.image[..., :3].sum(-1)
        hit = lb > 0
        rel = np.abs(lc[hit] / lb[hit] - 1)
        tb, tc = b.report["seconds"]["render"], c.report["seconds"]["render"]
        n = b.report["method_stats"]["vpls_per_pass"]
        cut = c.report["method_stats"]["mean_cut_size"]
        out[f"lightcuts_{int(n)}"] = {"brute": tb, "lightcuts": tc, "mean_cut": cut, "within": float(np.mean(rel <= 0.02)),
                                      "tree_build_seconds": c.report["method_stats"]["tree_build_seconds"]}
        lines.append(f"| {n:.0f} | {tb:.2f} | {tc:.2f} | {tb / tc:.1f} | {cut:.0f} | {np.mean(rel <= 0.02) * 100:.1f} % | "
                     f"{rel.mean() * 100:.2f} % |")
        print(lines[-1], flush=True)
    return lines


def preview(out):
    scene = load("cornell-box")
    lines = ["| preview | VPLs | seconds (render) | seconds (total) |", "|---|---:|---:|---:|"]
    for label, s in [("512x512, 1 pass, 100 light paths", {"light_paths": 100, "compensate": False}),
                     ("512x512, 1 pass, 100 light paths, lightcuts max_cut 8", {
                         "light_paths": 100, "compensate": False, "lightcuts": True, "error_ratio": 0.1, "max_cut": 8})]:
        r = penumbra.render(scene, "vpl", spp=1, size=(512, 512), seed=1, settings=s)
        sec = r.report["seconds"]
        n = r.report["method_stats"]["vpls_per_pass"]
        out[f"preview {label}"] = {"render": sec["render"], "total": sec["total"], "vpls": n}
        lines.append(f"| {label} | {n:.0f} | {sec['render']:.2f} | {sec['total']:.2f} |")
        print(lines[-1], flush=True)
    return lines


def main(argv=None):
    args = argv if argv is not None else sys.argv[1:]
    quick = "--quick" in args
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    res = {}
    lines = equal_time(1.0 if quick else 8.0, res)
    lines += [""] + lightcut_speedup([300, 3000] if quick else [3300, 33000], res)
    lines += [""] + preview(res)
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(out_dir, "bench-vpl.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(out_dir, "bench-vpl.json"), "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
