"""Metropolis against uniform photon tracing for ``sppm`` at equal time (part of ``make bench``).

Scenes where light reaches what the camera sees rarely: the bathroom (a bulb in a glass shell
seen in a mirror) and lamp-fixture (a lamp in a closed box with a 2 cm slit). For each, at
32² (and an 8² crop of 64² that few paths reach): a reference from a long uniform ``sppm`` render (seed 12345, cached in out/refs/), then
``sppm photon_sampler=uniform`` and ``photon_sampler=metropolis`` (defaults otherwise) at
budgets T/4, T/2, T (seed 1). The table gives rel_mse at each budget, the ratio metropolis /
uniform at T (the issue's goal: ≤ 1/2 on the bathroom), and the Metropolis report (visible
fraction, acceptance, mutation size, photon counts). Table: out/bench-sppm-metropolis.md;
numbers: out/bench-sppm-metropolis.json. ``--quick``: T = 4 s, 40 s references;
``--time T``, ``--ref-time R``, ``--scenes a,b`` set them.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (scene, frame size, crop (x, y, w, h) or None): the crops are small regions of the frame that
# few photon paths reach (visible fraction ~1e-2 and ~1e-4)
CASES = [("bathroom", 32, None), ("lamp-fixture", 32, None),
         ("bathroom", 64, (56, 56, 8, 8)), ("lamp-fixture", 64, (0, 0, 8, 8))]
ROWS = [("uniform", {"photon_sampler": "uniform"}), ("metropolis", {"photon_sampler": "metropolis"})]


def load(name):
    scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
    return scene


def label_of(name, size, crop):
    return f"{name} {size}²" + (f" crop {crop}" if crop else "")


def reference(name, scene, secs, size, crop):
    d = os.path.join(ROOT, "out", "refs")
    os.makedirs(d, exist_ok=True)
    tag = "-crop" + "-".join(map(str, crop)) if crop else ""
    f = os.path.join(d, f"{name}-{size}{tag}-sppm-{int(secs)}s.npz")
    if os.path.exists(f):
        return np.load(f)["mean"].astype(np.float32)
    r = penumbra.render(scene, "sppm", time=secs, size=(size, size), crop=crop, seed=12345)
    img = r.image[..., :3].astype(np.float32)
    np.savez_compressed(f, mean=img, spp=r.report["spp"])
    return img


def run(total, ref_secs, scenes):
    results = {}
    for name, size, crop in CASES:
        if name not in scenes:
            continue
        scene = load(name)
        ref = reference(name, scene, ref_secs, size, crop)
        res = {}
        for label, settings in ROWS:
            curve = []
            for t in (total / 4, total / 2, total):
                r = penumbra.render(scene, "sppm", time=t, size=(size, size), crop=crop, seed=1, settings=settings)
                e = penumbra.error_metrics(r.image[..., :3], ref)["rel_mse"]
                st = r.report["method_stats"]
                curve.append({"time": t, "rel_mse": e, "passes": r.report["spp"],
                              "photons": st["photons_emitted"], "mean_ratio": float(r.image[..., :3].mean() / ref.mean()),
                              "metropolis": st.get("metropolis")})
                print(f"{label_of(name, size, crop)} {label} {t:.1f}s: rel_mse {e:.4g} passes {r.report['spp']}", flush=True)
            res[label] = curve
        results[label_of(name, size, crop)] = res
    return results


def table(results, total):
    lines = [f"| scene | sampler | rel_mse T/4 | T/2 | T = {total:g} s | ÷ uniform at T | passes at T | mean ÷ ref |"
             " visible fraction | acceptance | mutation size | uniform / metropolis photons |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, res in results.items():
        base = res["uniform"][-1]["rel_mse"]
        for label, curve in res.items():
            last = curve[-1]
            m = last["metropolis"] or {}
            vis = f"{m['visible_fraction']:.4g}" if m else ""
            acc = f"{m['acceptance_last_pass']:.3f}" if m else ""
            sig = f"{m['mutation_size']:.3g}" if m else ""
            cnt = f"{m['uniform_photons']} / {m['metropolis_photons']}" if m else f"{last['photons']} / 0"
            errs = " | ".join(f"{c['rel_mse']:.4g}" for c in curve)
            lines.append(f"| {name} | {label} | {errs} | {last['rel_mse'] / base:.3f} | {last['passes']} | "
                         f"{last['mean_ratio']:.4f} | {vis} | {acc} | {sig} | {cnt} |")
    return "\n".join(lines)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv

    def opt(name, default):
        return type(default)(argv[argv.index(name) + 1]) if name in argv else default

    quick = "--quick" in argv
    total = opt("--time", 4.0 if quick else 20.0)
    ref_secs = opt("--ref-time", 40.0 if quick else 300.0)
    scenes = opt("--scenes", "bathroom,lamp-fixture").split(",")
    results = run(total, ref_secs, scenes)
    md = table(results, total)
    print(md)
    os.makedirs(os.path.join(ROOT, "out"), exist_ok=True)
    with open(os.path.join(ROOT, "out", "bench-sppm-metropolis.md"), "w") as f:
        f.write(md + "\n")
    with open(os.path.join(ROOT, "out", "bench-sppm-metropolis.json"), "w") as f:
        json.dump({"time": total, "ref_time": ref_secs, "results": results}, f, indent=1)


if __name__ == "__main__":
    main()
