"""Photon mapping benchmarks (part of `make bench`; `--quick` for a smoke run).

(a) Speed: photons traced and stored per second, kd-tree build, bytes per
    stored photon, k-nearest lookups per thread-second (pm's final gathering)
    and fixed-radius lookups per second (sppm's photon pass), from the
    methods' own `method_stats` timers.
(b) Equal time: rel_mse of pm, ppm, sppm against pt and bdpt at budgets
    T/4, T/2, T on cornell-box (Mitsuba 3 reference), glass-sphere (long bdpt
    reference rendered here), pool-sphere (the committed pt reference) and
    bathroom (the committed sppm reference, 32x32); plots to
    out/bench-photon-<scene>.png, numbers to out/bench-photon.json.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

import penumbra
from penumbra import compare as cmp

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFS = os.path.join(ROOT, "tests", "refs")
METHODS = ["pt", "bdpt", "pm", "ppm", "sppm"]
SETTINGS = {"pm": {"gather_rays": 4}, "ppm": {"photons_per_pass": 50000}, "sppm": {"photons_per_pass": 50000}}


def load(name):
    return penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))[0]


def speed_rows(quick: bool) -> list[str]:
    rows = ["| scene | photons emitted | traced /s | stored /s | kd build photons/s | bytes/photon | kNN lookups /thread·s | radius lookups /s |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    n = 50_000 if quick else 1_000_000
    for name in ["cornell-box", "bathroom", "pool"]:
        scene = load(name)
        r = penumbra.render(scene, "pm", spp=1, size=(32, 32), seed=1,
                            settings={"photons": n, "caustic_photons": 0, "gather_rays": 4})
        st = r.report["method_stats"]
        g = st["global_map"]
        s = penumbra.render(scene, "sppm", spp=4, size=(64, 64), seed=1,
                            settings={"photons_per_pass": n // 4}).report["method_stats"]
        rows.append(
            f"| {name} | {g['emitted']} | {g['emitted'] / st['trace_seconds'] / 1e6:.2f} M | "
            f"{g['stored'] / st['trace_seconds'] / 1e6:.2f} M | {g['stored'] / st['build_seconds'] / 1e6:.1f} M | "
            f"{g['bytes'] / max(g['stored'], 1):.0f} | {st['knn_lookups'] / st['knn_thread_seconds'] / 1e3:.0f} k | "
            f"{s['radius_lookups'] / s['gather_seconds'] / 1e3:.0f} k |"
        )
    return rows


def reference(name, size, quick):
    if name == "cornell-box" and size == (64, 64):
        return np.load(os.path.join(REFS, "cornell-box-64-mitsuba.npz"))["mean"], "Mitsuba 3 (committed)"
    if name == "pool-sphere" and size == (64, 64) and os.path.exists(os.path.join(REFS, "pool-sphere-64-pt.npz")):
        return np.load(os.path.join(REFS, "pool-sphere-64-pt.npz"))["mean"], "pt (committed)"
    if name == "bathroom" and os.path.exists(os.path.join(REFS, "bathroom-32-sppm.npz")) and size == (32, 32):
        return np.load(os.path.join(REFS, "bathroom-32-sppm.npz"))["mean"], "sppm (committed)"
    spp = 64 if quick else 2048
    ref, _ = cmp.render_reference(load(name), "bdpt", spp=spp, size=size, seed=99)
    return ref, f"bdpt {spp} spp"


def main(argv=None):
    args = argv if argv is not None else sys.argv[1:]
    quick = "--quick" in args
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    print("\n### Photon speed (2 threads unless noted)\n")
    speed = speed_rows(quick)
    print("\n".join(speed), flush=True)
    total = 1.0 if quick else 8.0
    lines = ["| scene | reference | method | spp/passes at T | rel_mse at T | ÷ pt | ÷ bdpt | slope |",
             "|---|---|---|---:|---:|---:|---:|---:|"]
    results = {}
    for name, size in [("cornell-box", (64, 64)), ("glass-sphere", (64, 64)), ("pool-sphere", (64, 64)),
                       ("bathroom", (32, 32))]:
        if quick:
            size = (32, 32)
        scene = load(name)
        t0 = time.perf_counter()
        ref, how = reference(name, size, quick)
        res = cmp.compare(scene, METHODS, ref, cmp.budgets(total, 3), size=size, seed=1, settings=SETTINGS,
                          scene_name=name)
        res["reference"] = {"how": how, "seconds": time.perf_counter() - t0}
        results[name] = res
        last = {m["id"]: m["points"][-1]["rel_mse"] for m in res["methods"]}
        for m in res["methods"]:
            p = m["points"][-1]
            slope = cmp.convergence_slope(m["points"])
            lines.append(f"| {name} | {how} | {m['id']} | {p['spp']} | {p['rel_mse']:.3e} | "
                         f"{p['rel_mse'] / last['pt']:.3f} | {p['rel_mse'] / last['bdpt']:.3f} | "
                         f"{'' if slope is None else f'{slope:.2f}'} |")
        try:
            cmp.plot(res, os.path.join(out_dir, f"bench-photon-{name}.png"), title=f"{name} ({how})")
        except Exception as e:  # matplotlib missing: the table still prints
            print(f"(no plot for {name}: {e})", file=sys.stderr)
    print(f"\n### Equal-time error, T = {total:g} s (budgets T/4, T/2, T; settings {SETTINGS})\n")
    print("\n".join(lines))
    with open(os.path.join(out_dir, "bench-photon.json"), "w") as f:
        json.dump({"speed": speed, "equal_time": results}, f, indent=1, default=str)


if __name__ == "__main__":
    main()
