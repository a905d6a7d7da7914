"""Metropolis light transport (``mlt``) at equal time against ``pt`` and ``bdpt`` (part of
``make bench``).

For door-ajar (the only light in the far room, light enters through the gap of a door ajar)
and the glass sphere, at 64x64: a reference from a long ``bdpt`` render (made here, cached in
out/refs/; its own estimated rel_mse is printed: the floor of every number below); then
``pt``, ``bdpt``, ``mlt mutation=mmlt``, ``mlt mutation=pssmlt`` and ``mlt mutation=veach`` (Veach's
path-space mutations; its acceptance per mutation type goes to the json) (defaults otherwise,
max_depth 8 for all) at budgets T/4, T/2, T. The table gives rel_mse at T, raw and less the reference's own
estimated error, and the time each method needs to reach the better of pt's and bdpt's
(corrected) rel_mse at T, from the power law through its last two budgets (the issue's goal:
mlt in ≤ T/2 on door-ajar). The reference is a long bdpt render (on door-ajar bdpt has 5× less
error than pt at equal time; pt cannot sample the glass sphere's point-light caustic).
Table: out/bench-mlt.md; numbers: out/bench-mlt.json. ``--quick``: T = 4 s, a 60 s reference;
``--time T``, ``--ref-time R``, ``--scenes a,b`` set them.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = (64, 64)
# the reference: bdpt (on door-ajar 5x less error than pt at equal time; on the glass sphere
# pt cannot sample the point-light caustic through glass, L S S D E)
SCENES = {"door-ajar": "bdpt", "glass-sphere": "bdpt"}
DEPTH = 8
ROWS = [
    ("pt", "pt", {"max_depth": DEPTH}),
    ("bdpt", "bdpt", {"max_depth": DEPTH}),
    ("mlt mmlt", "mlt", {"max_depth": DEPTH}),
    ("mlt pssmlt", "mlt", {"max_depth": DEPTH, "mutation": "pssmlt"}),
    ("mlt veach", "mlt", {"max_depth": DEPTH, "mutation": "veach"}),
]


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    return scene


def rel_mse(img, ref):
    return penumbra.error_metrics(img[..., :3], ref)["rel_mse"]


def reference(name, scene, secs):
    """A long render (seed 12345, independent of the benchmark's seeds), cached."""
    d = os.path.join(ROOT, "out", "refs")
    os.makedirs(d, exist_ok=True)
    m = SCENES[name]
    f = os.path.join(d, f"{name}-{SIZE[0]}-{m}-{int(secs)}s.npz")
    if os.path.exists(f):
        z = np.load(f)
        return z["mean"].astype(np.float32), float(z["rel_mse"])
    r = penumbra.render(scene, m, time=secs, size=SIZE, seed=12345, settings={"max_depth": DEPTH})
    img = r.image[..., :3].astype(np.float32)
    est = float(r.report["error_estimate"]["rel_mse"])
    np.savez_compressed(f, mean=img, rel_mse=est, spp=r.report["spp"])
    return img, est


def corrected(e, floor):
    """rel_mse with the reference's own error taken off (E[rel_mse against ref] ≈ rel_mse + floor)."""
    return max(e - floor, 1e-3 * e)


def time_to(curve, floor, target):
    """Seconds for the method's (floor-corrected) rel_mse to reach `target`: the power law
    e = a·t^-p through its last two budgets (MLT's curve is steeper than 1/t early on: its
    bootstrap and chain starts), extrapolated or interpolated in log-log."""
    (t1, e1), (t2, e2) = [(t, corrected(e, floor)) for t, e in curve[-2:]]
    p = np.log(e1 / e2) / np.log(t2 / t1)
    if not np.isfinite(p) or p <= 0:
        p = 1.0
    return float(t2 * (e2 / target) ** (1.0 / p))


def run(total, ref_secs, out, scenes):
    budgets = [total / 4, total / 2, total]
    lines = [f"| scene | method | rel_mse at {total:g} s | less the reference's | spp / mutations per pixel | "
             f"mean ÷ ref | time to the better of pt, bdpt at {total:g} s (s) | ÷ {total:g} s |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for name in scenes:
        scene = load(name)
        t0 = time.time()
        ref, ref_err = reference(name, scene, ref_secs)
        print(f"{name}: reference rel_mse (its own estimate) {ref_err:.2e}, {time.time() - t0:.0f} s", flush=True)
        res = out.setdefault(name, {"reference_rel_mse": ref_err})
        for label, m, s in ROWS:
            curve, last = [], None
            for t in budgets:
                r = penumbra.render(scene, m, time=t, size=SIZE, seed=1, settings=s)
                secs = r.report["seconds"]["render"]
                curve.append((secs, rel_mse(r.image, ref)))
                last = r
            res[label] = {"curve": curve, "spp": last.report["spp"],
                          "mean_ratio": float(last.image[..., :3].mean() / ref.mean()),
                          "method_stats": last.report["method_stats"]}
            print(f"  {label}: {curve}", flush=True)
        best = min(corrected(res[m]["curve"][-1][1], ref_err) for m in ("pt", "bdpt"))
        for label, _, _ in ROWS:
            e = res[label]
            need = time_to(e["curve"], ref_err, best)
            e["time_to_best"] = need
            last = e["curve"][-1][1]
            lines.append(f"| {name} | {label} | {last:.3e} | {corrected(last, ref_err):.3e} | {e['spp']} | "
                         f"{e['mean_ratio']:.3f} | {need:.2f} | {need / total:.2f} |")
        lines.append(f"| {name} | (reference, its own estimate) | {ref_err:.1e} | | | | | |")
    return lines


def main(argv=None):
    args = argv if argv is not None else sys.argv[1:]
    quick = "--quick" in args

    def opt(name, default):
        return args[args.index(name) + 1] if name in args else default
    total = float(opt("--time", 4.0 if quick else 20.0))
    ref_secs = float(opt("--ref-time", 60.0 if quick else 300.0))
    scenes = opt("--scenes", ",".join(SCENES)).split(",")
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    res = {}
    lines = run(total, ref_secs, res, scenes)
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(out_dir, "bench-mlt.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(out_dir, "bench-mlt.json"), "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
