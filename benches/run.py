"""Penumbra benchmarks (``make bench``): prints markdown tables, writes out/bench.json.

(a) ray casting, Penumbra's BVH against Embree 4 (embreex) on the same rays;
(b) BVH build time and size at 1M triangles;
(c) ``pt`` on the Cornell box and on the closed ``light-box`` interior (a room lit only by
    an up-facing lamp: every visible path has bounced), 256x256, against Mitsuba 3
    (scalar_rgb, and llvm_ad_rgb if it works) and Cycles: time to a given spp and rel_mse at
    equal time.

See benches/README.md for what each number means. Options: ``--quick`` (small
sizes, for checking the script), ``--skip-rays``, ``--skip-pt``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

MISS_PRIM = 2**32 - 1


# --------------------------------------------------------------------------
# test geometry and rays


def make_mesh(n_tris: int, seed: int = 1):
    """About n_tris triangles in [-1, 1]^3: half a displaced lat-long sphere
    (radius ~0.7), half a soup of small random triangles filling the box, sized
    so that a ray crosses ~5 of them per unit length (real depth complexity)."""
    rng = np.random.default_rng(seed)
    n_sphere = n_tris // 2
    nlat = max(int(round(np.sqrt(n_sphere / 4))), 4)
    nlon = 2 * nlat
    th = np.linspace(0, np.pi, nlat + 1)
    ph = np.linspace(0, 2 * np.pi, nlon, endpoint=False)
    T, P = np.meshgrid(th, ph, indexing="ij")
    r = 0.7 * (1 + 0.08 * np.sin(7 * T) * np.cos(5 * P) + 0.01 * rng.standard_normal(T.shape))
    sph = np.stack([r * np.sin(T) * np.cos(P), r * np.sin(T) * np.sin(P), r * np.cos(T)], -1).reshape(-1, 3)
    i = np.arange(nlat)[:, None]
    j = np.arange(nlon)[None, :]
    a = i * nlon + j
    b = i * nlon + (j + 1) % nlon
    c = (i + 1) * nlon + j
    d = (i + 1) * nlon + (j + 1) % nlon
    sph_idx = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)])
    n_soup = max(n_tris - len(sph_idx), 0)
    # mean crossings per unit length ~ n * area / (2 V); V = 8; aim for ~5
    area = 80.0 / max(n_soup, 1)
    edge = np.sqrt(area / 0.3)
    ctr = rng.uniform(-1, 1, size=(n_soup, 1, 3))
    soup = (ctr + edge * rng.standard_normal((n_soup, 3, 3)) / np.sqrt(3)).reshape(-1, 3)
    soup_idx = len(sph) + np.arange(3 * n_soup).reshape(-1, 3)
    pos = np.concatenate([sph, soup]).astype(np.float32)
    idx = np.concatenate([sph_idx, soup_idx]).astype(np.uint32)
    return pos, idx


def coherent_rays(n: int):
    """Camera rays: a square grid of directions from one point outside the box."""
    side = int(np.sqrt(n))
    fov = np.radians(45.0)
    u = (np.arange(side) + 0.5) / side * 2 - 1
    X, Y = np.meshgrid(u * np.tan(fov / 2), -u * np.tan(fov / 2))
    d = np.stack([X.ravel(), np.ones(side * side), Y.ravel()], -1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.tile(np.array([[0.0, -3.0, 0.0]]), (side * side, 1))
    return o.astype(np.float32), d.astype(np.float32)


def incoherent_rays(n: int, seed: int = 2):
    """Random origins inside the box, uniformly random directions."""
    rng = np.random.default_rng(seed)
    o = rng.uniform(-1, 1, size=(n, 3))
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o.astype(np.float32), d.astype(np.float32)


# --------------------------------------------------------------------------
# Embree (embreex): single rays through rtcIntersect1 / rtcOccluded1


def embree_scene(pos, idx):
    from embreex import rtcore_scene  # noqa: PLC0415
    from embreex.mesh_construction import TriangleMesh  # noqa: PLC0415

    scene = rtcore_scene.EmbreeScene(robust=True)
    TriangleMesh(scene, pos, idx.astype(np.int32))
    t0 = time.perf_counter()
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))  # commits (builds)
    return scene, time.perf_counter() - t0


def embree_trace(scene, o, d, occlusion):
    t0 = time.perf_counter()
    if occlusion:
        r = scene.run(o, d, query="OCCLUDED")
        secs = time.perf_counter() - t0
        return np.where(r == 0, 0.0, np.inf).astype(np.float32), None, secs
    r = scene.run(o, d, query="INTERSECT", output=1)
    secs = time.perf_counter() - t0
    prim = r["primID"].astype(np.int64)
    t = np.where(prim >= 0, r["tfar"], np.inf).astype(np.float32)
    return t, np.where(prim >= 0, prim, MISS_PRIM).astype(np.uint32), secs


def _embree_worker(pos, idx, barrier, task_q, res_q):
    scene, _ = embree_scene(pos, idx)
    res_q.put("ready")
    while True:
        task = task_q.get()
        if task is None:
            break
        o, d, occlusion = task
        barrier.wait()
        t0 = time.perf_counter()
        embree_trace(scene, o, d, occlusion)
        t1 = time.perf_counter()
        res_q.put((t0, t1))


class EmbreePool:
    """n processes, each with its own copy of the scene (embreex holds the GIL
    while tracing, so threads cannot run Embree in parallel)."""

    def __init__(self, pos, idx, n):
        ctx = mp.get_context("spawn")
        self.n = n
        self.barrier = ctx.Barrier(n)
        self.res_q = ctx.Queue()
        self.task_qs = [ctx.Queue() for _ in range(n)]
        self.procs = [
            ctx.Process(target=_embree_worker, args=(pos, idx, self.barrier, q, self.res_q), daemon=True)
            for q in self.task_qs
        ]
        for p in self.procs:
            p.start()
        for _ in range(n):
            if self._get() != "ready":
                raise RuntimeError("Embree worker did not start")

    def _get(self):
        import queue  # noqa: PLC0415

        deadline = time.time() + 600
        while True:
            try:
                return self.res_q.get(timeout=1.0)
            except queue.Empty:
                if not all(p.is_alive() for p in self.procs) or time.time() > deadline:
                    self.close()
                    raise RuntimeError("an Embree worker process died or hung") from None

    def trace_seconds(self, o, d, occlusion):
        chunks = np.array_split(np.arange(len(o)), self.n)
        for q, c in zip(self.task_qs, chunks):
            q.put((o[c], d[c], occlusion))
        spans = [self._get() for _ in range(self.n)]
        return max(s[1] for s in spans) - min(s[0] for s in spans)

    def close(self):
        for q in self.task_qs:
            q.put(None)
        for p in self.procs:
            p.join(timeout=30)
            if p.is_alive():
                p.terminate()


# --------------------------------------------------------------------------
# (a) + (b)


def bench_rays(sizes, n_rays, reps, threads_all):
    from penumbra import _core  # noqa: PLC0415

    rows, builds = [], []
    ray_sets = {"coherent": coherent_rays(n_rays), "incoherent": incoherent_rays(n_rays)}
    for n_tris in sizes:
        pos, idx = make_mesh(n_tris)
        t0 = time.perf_counter()
        rb = _core.RayBench(pos, idx)
        build_wall = time.perf_counter() - t0
        escene, ebuild = embree_scene(pos, idx)
        builds.append(
            {
                "triangles": int(rb.triangle_count),
                "penumbra_build_s": float(rb.build_seconds),
                "penumbra_build_wall_s": build_wall,
                "penumbra_bvh_bytes": int(rb.bvh_bytes),
                "penumbra_bytes_per_tri": rb.bvh_bytes / rb.triangle_count,
                "embree_build_s": ebuild,
            }
        )
        pool = EmbreePool(pos, idx, threads_all) if threads_all > 1 else None
        for kind, (o, d) in ray_sets.items():
            for occl in (False, True):
                query = "occlusion" if occl else "closest"
                # Penumbra
                pen = {}
                for th in (1, 0):
                    best = np.inf
                    for _ in range(reps):
                        t, prim, secs = rb.trace(o, d, occlusion=occl, threads=th)
                        best = min(best, secs)
                    pen[th] = (best, np.asarray(t), np.asarray(prim))
                # Embree, one thread (in-process)
                eb1 = np.inf
                for _ in range(reps):
                    et, eprim, secs = embree_trace(escene, o, d, occl)
                    eb1 = min(eb1, secs)
                ebn = np.inf
                if pool is not None:
                    for _ in range(reps):
                        ebn = min(ebn, pool.trace_seconds(o, d, occl))
                # agreement
                pt_, pp_ = pen[1][1], pen[1][2]
                p_hit = np.isfinite(pt_)
                e_hit = np.isfinite(et)
                hit_diff = float(np.mean(p_hit != e_hit))
                prim_diff = None
                t_rel = None
                if not occl:
                    both = p_hit & e_hit
                    if both.any():
                        prim_diff = float(np.mean(pp_[both] != eprim[both]))
                        t_rel = float(np.median(np.abs(pt_[both] - et[both]) / np.maximum(et[both], 1e-30)))
                mr = n_rays / 1e6
                rows.append(
                    {
                        "triangles": int(rb.triangle_count),
                        "rays": kind,
                        "query": query,
                        "n_rays": n_rays,
                        "hit_fraction": float(np.mean(e_hit)),
                        "penumbra_1t_mrays": mr / pen[1][0],
                        "embree_1t_mrays": mr / eb1,
                        "penumbra_all_mrays": mr / pen[0][0],
                        "embree_all_mrays": (mr / ebn) if np.isfinite(ebn) else None,
                        "hit_miss_differs": hit_diff,
                        "prim_differs_of_both_hit": prim_diff,
                        "median_rel_t_diff": t_rel,
                    }
                )
                r = rows[-1]
                print(
                    f"  {r['triangles']:>8} tris {kind:>10} {query:>9}: Penumbra {r['penumbra_1t_mrays']:.2f}/"
                    f"{r['penumbra_all_mrays']:.2f}, Embree {r['embree_1t_mrays']:.2f}/"
                    f"{r['embree_all_mrays'] or float('nan'):.2f} Mrays/s (1 thread / all)",
                    file=sys.stderr,
                    flush=True,
                )
        if pool is not None:
            pool.close()
        del escene, rb
    return rows, builds


# --------------------------------------------------------------------------
# (c) path tracing against Mitsuba


def _instance_grid(k: int, rng):
    """k^3 local-to-world matrices: a copy of the mesh (in [-1, 1]^3) scaled by
    0.45 and randomly rotated in each unit cell of a k x k x k grid."""
    mats = []
    for i in range(k):
        for j in range(k):
            for l in range(k):
                q = rng.standard_normal(4)
                w, x, y, z = q / np.linalg.norm(q)
                r = np.array(
                    [
                        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                    ]
                )
                m = np.eye(4)
                m[:3, :3] = 0.45 * r
                m[:3, 3] = [i - (k - 1) / 2, j - (k - 1) / 2, l - (k - 1) / 2]
                mats.append(m)
    return np.array(mats, np.float32)


def bench_instancing(cases, n_rays, reps):
    """Two-level (N instances sharing one BVH under the TLAS) against the same
    geometry flattened into one BVH, same incoherent rays, one thread, CPU time."""
    from penumbra import _core  # noqa: PLC0415

    rng = np.random.default_rng(3)
    rows = []
    for tris, k in cases:
        pos, idx = make_mesh(tris)
        mats = _instance_grid(k, rng)
        o = rng.uniform(-k / 2, k / 2, (n_rays, 3)).astype(np.float32)
        d = rng.standard_normal((n_rays, 3))
        d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
        secs, ts = {}, {}
        for flat in (False, True):
            rb = _core.RayBench(pos, idx, transforms=mats, flatten=flat)
            for occl in (False, True):
                best = np.inf
                for _ in range(reps):
                    c0 = time.process_time()
                    t, _p, _s = rb.trace(o, d, occlusion=occl, threads=1)
                    best = min(best, time.process_time() - c0)
                secs[flat, occl], ts[flat, occl] = best, np.asarray(t)
        for occl in (False, True):
            a, b = ts[False, occl], ts[True, occl]
            fa, fb = np.isfinite(a), np.isfinite(b)
            diff = np.zeros_like(a)
            both = fa & fb
            diff[both] = a[both] - b[both]
            close = np.abs(diff) <= 1e-5 * k
            rows.append(
                {
                    "instances": len(mats),
                    "triangles_per_instance": len(idx),
                    "query": "occlusion" if occl else "closest",
                    "instanced_s": secs[False, occl],
                    "flattened_s": secs[True, occl],
                    "agree": float(np.mean((fa == fb) & close)),
                }
            )
    return rows


def _pen_render(scene, spp, size, seed):
    import penumbra  # noqa: PLC0415

    t0 = time.perf_counter()
    res = penumbra.render(scene, "pt", spp=int(spp), size=size, seed=int(seed))
    wall = time.perf_counter() - t0
    return np.asarray(res.image, dtype=np.float32)[:, :, :3], wall, res.report


def bench_pt(size, spp, equal_time_s, ref_budget_s, variants, name="cornell-box"):
    import penumbra  # noqa: PLC0415
    from penumbra.anchors.mitsuba import mitsuba_available, mitsuba_versions, render_mitsuba_subprocess  # noqa: PLC0415
    from penumbra.usd import read_usd  # noqa: PLC0415

    path = os.path.join(ROOT, "scenes", f"{name}.usda")
    sd = read_usd(path)
    scene = sd.build()
    out = {"scene": f"scenes/{name}.usda", "size": list(size), "spp": spp, "renderers": []}

    # Penumbra at spp (best of 2, after a warm-up)
    _pen_render(scene, 4, size, 99)
    runs = [_pen_render(scene, spp, size, s) for s in (1, 2)]
    pen_t = min(r[1] for r in runs)
    pen_per_spp = pen_t / spp

    # the reference: Penumbra itself, about ref_budget_s, as two halves with
    # different seeds, so that its own noise can be estimated and taken out
    half = int(2 ** np.floor(np.log2(max(ref_budget_s / pen_per_spp / 2, spp))))
    print(f"  reference: Penumbra pt 2 x {half} spp (~{2 * half * pen_per_spp:.0f} s)", file=sys.stderr, flush=True)
    ref_a, ta, _ = _pen_render(scene, half, size, 1000)
    ref_b, tb, _ = _pen_render(scene, half, size, 1001)
    ref = 0.5 * (ref_a + ref_b)
    ref64 = ref.astype(np.float64)
    # per-pixel variance of the reference mean: E[(a - b)^2] / 4
    ref_noise = float(np.mean(((ref_a.astype(np.float64) - ref_b) ** 2 / 4) / (ref64**2 + 0.01)))
    out["reference"] = {
        "renderer": "penumbra pt",
        "spp": 2 * half,
        "seconds": ta + tb,
        "seeds": [1000, 1001],
        "rel_mse_of_reference_noise": ref_noise,
    }

    def rel_mse(img):
        """rel_mse against the reference, less the reference's own expected noise
        term (E[(x-y)^2] = var x + var y + bias^2; var y estimated above)."""
        return float(penumbra.error_metrics(img, ref)["rel_mse"]) - ref_noise

    # equal time, Penumbra
    eq_spp = max(int(round(equal_time_s / pen_per_spp)), 1)
    img, t_eq, _ = _pen_render(scene, eq_spp, size, 7)
    out["renderers"].append(
        {
            "renderer": "penumbra pt",
            "time_at_spp_s": pen_t,
            "msamples_per_s": size[0] * size[1] * spp / pen_t / 1e6,
            "equal_time_spp": eq_spp,
            "equal_time_s": t_eq,
            "rel_mse": rel_mse(img),
            "rel_mse_at_spp": rel_mse(runs[0][0]),
        }
    )
    vers = mitsuba_versions()
    out["mitsuba"] = vers
    for variant in variants:
        if not mitsuba_available(variant):
            out["renderers"].append({"renderer": f"mitsuba {variant}", "unavailable": True})
            continue
        kw = dict(size=size, variant=variant, max_depth=-1, rr_depth=5)
        render_mitsuba_subprocess(sd, spp=4, seed=99, **kw)  # warm the kernel cache (llvm)
        img_m, tm = render_mitsuba_subprocess(sd, spp=spp, seed=1, **kw)
        m_t = tm["render"]
        m_eq_spp = max(int(round(equal_time_s / (m_t / spp))), 1)
        img_eq, tm_eq = render_mitsuba_subprocess(sd, spp=m_eq_spp, seed=7, **kw)
        out["renderers"].append(
            {
                "renderer": f"mitsuba {variant}",
                "time_at_spp_s": m_t,
                "msamples_per_s": size[0] * size[1] * spp / m_t / 1e6,
                "equal_time_spp": m_eq_spp,
                "equal_time_s": tm_eq["render"],
                "rel_mse": rel_mse(img_eq),
                "rel_mse_at_spp": rel_mse(img_m),
            }
        )
        print(f"  mitsuba {variant}: {m_t:.2f} s at {spp} spp", file=sys.stderr, flush=True)
    out["renderers"].append(_cycles_row(path, size, spp, equal_time_s, rel_mse))
    return out


def _cycles_row(path, size, spp, equal_time_s, rel_mse):
    """Cycles through the bpy module (the .venv-bpy of `make test-blender`), same arrays, same
    settings as far as Cycles has them (benches/cycles_anchor.py)."""
    import json as _json  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    import penumbra  # noqa: PLC0415

    py = os.path.join(ROOT, ".venv-bpy", "bin", "python")
    if not os.path.exists(py):
        return {"renderer": "cycles (bpy)", "unavailable": True}
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
        proc = subprocess.run([py, os.path.join(ROOT, "benches", "cycles_anchor.py"), path,
                               f"{size[0]}x{size[1]}", str(spp), str(equal_time_s), tmp],
                              capture_output=True, text=True, env=env, timeout=3600)
        line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("CYCLES_RESULT ")), None)
        if proc.returncode != 0 or line is None:
            print(f"  cycles: failed ({proc.stderr.strip().splitlines()[-1:]})", file=sys.stderr)
            return {"renderer": "cycles (bpy)", "unavailable": True}
        r = _json.loads(line.split(" ", 1)[1])
        img_spp = penumbra.read_exr(r["exr_at_spp"])[:, :, :3]
        img_eq = penumbra.read_exr(r["exr_equal_time"])[:, :, :3]
    print(f"  cycles {r['version']}: {r['time_at_spp_s']:.2f} s at {spp} spp", file=sys.stderr, flush=True)
    return {
        "renderer": f"cycles {r['version']} (bpy)",
        "time_at_spp_s": r["time_at_spp_s"],
        "msamples_per_s": size[0] * size[1] * spp / r["time_at_spp_s"] / 1e6,
        "equal_time_spp": r["equal_time_spp"],
        "equal_time_s": r["equal_time_s"],
        "rel_mse": rel_mse(img_eq),
        "rel_mse_at_spp": rel_mse(img_spp),
    }


# --------------------------------------------------------------------------
# tables


def _f(x, fmt="{:.2f}"):
    return "n/a" if x is None else fmt.format(x)


def tables(res):
    lines = []
    env = res["environment"]
    lines.append(f"# Penumbra benchmarks ({env['date']}, {env['machine']})\n")
    if "other_cpu_cores_during_run" in env:
        o = env["other_cpu_cores_during_run"]
        note = " -- the machine was shared, numbers (above all 'all threads') are low" if o > 0.2 else ""
        lines.append(f"Other processes used {o:.2f} cores on average during the run{note}.\n")
    if "rays" in res:
        n_all = res["threads_all"]
        lines.append(f"## (a) Ray casting, Mrays/s ({res['n_rays']} rays per row; all threads = {n_all})\n")
        lines.append(
            "Embree 4 through embreex: one `rtcIntersect1`/`rtcOccluded1` per ray from a Cython loop, "
            "robust mode; embreex cannot set Embree's thread count and holds the GIL while tracing, so "
            f"'all threads' for Embree is {n_all} processes, each with its own copy of the scene.\n"
        )
        lines.append(
            "| triangles | rays | query | hit % | Penumbra 1T | Embree 1T | ratio 1T | Penumbra all | "
            "Embree all | ratio all | hit/miss differs | prim differs |"
        )
        lines.append("|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in res["rays"]:
            ratio_all = (
                r["penumbra_all_mrays"] / r["embree_all_mrays"] if r["embree_all_mrays"] else None
            )
            lines.append(
                f"| {r['triangles']:,} | {r['rays']} | {r['query']} | {100 * r['hit_fraction']:.1f} | "
                f"{r['penumbra_1t_mrays']:.2f} | {r['embree_1t_mrays']:.2f} | "
                f"{r['penumbra_1t_mrays'] / r['embree_1t_mrays']:.2f} | {r['penumbra_all_mrays']:.2f} | "
                f"{_f(r['embree_all_mrays'])} | {_f(ratio_all)} | {100 * r['hit_miss_differs']:.4f}% | "
                f"{_f(r['prim_differs_of_both_hit'] and 100 * r['prim_differs_of_both_hit'], '{:.4f}%')} |"
            )
        lines.append("")
        lines.append("## (b) BVH build\n")
        lines.append("| triangles | Penumbra build s | Penumbra BVH bytes | bytes/triangle | Embree build s (all threads) |")
        lines.append("|---:|---:|---:|---:|---:|")
        for b in res["builds"]:
            lines.append(
                f"| {b['triangles']:,} | {b['penumbra_build_s']:.3f} | {b['penumbra_bvh_bytes']:,} | "
                f"{b['penumbra_bytes_per_tri']:.1f} | {b['embree_build_s']:.3f} |"
            )
        lines.append("")
    if "instancing" in res:
        lines.append("## (a2) Instancing: two-level against flattened, CPU s per ray set (1 thread)\n")
        lines.append(
            "k^3 instances of one mesh in a grid (scaled, randomly rotated), incoherent rays in the grid; "
            "'flattened' bakes every copy into one BVH. agree = same hit/miss and |t difference| <= 1e-5 of "
            "the grid size (the two round the geometry differently).\n"
        )
        lines.append("| instances | triangles each | query | instanced s | flattened s | instanced / flattened | agree |")
        lines.append("|---:|---:|---|---:|---:|---:|---:|")
        for r in res["instancing"]:
            lines.append(
                f"| {r['instances']:,} | {r['triangles_per_instance']:,} | {r['query']} | {r['instanced_s']:.3f} | "
                f"{r['flattened_s']:.3f} | {r['instanced_s'] / r['flattened_s']:.2f} | {100 * r['agree']:.3f}% |"
            )
        lines.append("")
    for pt in res.get("pt", []):
        ref = pt["reference"]
        w, h = pt["size"]
        lines.append(f"## (c) Path tracing, {pt['scene']} {w}x{h}\n")
        lines.append(
            f"Reference for rel_mse: Penumbra `pt` itself at {ref['spp']} spp ({ref['seconds']:.0f} s, two "
            f"halves with seeds {ref['seeds']}); the reference's own noise, estimated from the halves "
            f"({ref['rel_mse_of_reference_noise']:.2e}), is subtracted from every rel_mse. The Mitsuba rows "
            "also carry any systematic difference between the two renderers. "
            "Times: Penumbra = wall time of `penumbra.render` (includes its BVH build); Mitsuba = "
            "`mi.render` only (scene loading excluded, kernel cache warmed for llvm); Cycles = wall time of "
            "`bpy.ops.render.render` (scene sync and BVH build included, like Penumbra's), scene rebuilt "
            "in Blender from the same arrays (benches/cycles_anchor.py). All threads.\n"
        )
        base = next(r for r in pt["renderers"] if r["renderer"] == "penumbra pt")
        lines.append(
            f"| renderer | time at {pt['spp']} spp s | Msamples/s | speed vs Penumbra | equal-time spp | "
            "equal-time s | rel_mse at equal time | rel_mse ratio (renderer/Penumbra) | "
            "efficiency 1/(rel_mse*s) vs Penumbra |"
        )
        lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in pt["renderers"]:
            if r.get("unavailable"):
                lines.append(f"| {r['renderer']} | unavailable | | | | | | | |")
                continue
            lines.append(
                f"| {r['renderer']} | {r['time_at_spp_s']:.2f} | {r['msamples_per_s']:.2f} | "
                f"{base['time_at_spp_s'] / r['time_at_spp_s']:.2f} | {r['equal_time_spp']} | "
                f"{r['equal_time_s']:.2f} | {r['rel_mse']:.3e} | {r['rel_mse'] / base['rel_mse']:.2f} | "
                f"{(base['rel_mse'] * base['equal_time_s']) / (r['rel_mse'] * r['equal_time_s']):.2f} |"
            )
        lines.append("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Penumbra benchmarks")
    ap.add_argument("--quick", action="store_true", help="small sizes, to check the script")
    ap.add_argument("--skip-rays", action="store_true")
    ap.add_argument("--skip-pt", action="store_true")
    ap.add_argument("--pt-scenes", default="cornell-box,light-box,blender-interior",
                    help="scenes of (c), comma-separated")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench.json"))
    args = ap.parse_args(argv)

    import datetime  # noqa: PLC0415

    threads_all = os.cpu_count() or 1
    res = {
        "environment": {
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{platform.machine()}, {threads_all} cores, {platform.python_version()}",
        },
        "threads_all": threads_all,
    }
    try:
        from penumbra.anchors.mitsuba import mitsuba_versions  # noqa: PLC0415
        from importlib import metadata  # noqa: PLC0415

        res["environment"]["versions"] = dict(mitsuba_versions(), embreex=metadata.version("embreex"))
    except Exception:
        pass
    def foreign_cpu():
        """(busy jiffies of the whole machine, of this process tree) so far."""
        try:
            with open("/proc/stat") as f:
                v = [int(x) for x in f.readline().split()[1:]]
            busy = sum(v) - v[3] - v[4]
            t = os.times()
            return busy, (t.user + t.system + t.children_user + t.children_system) * os.sysconf("SC_CLK_TCK")
        except (OSError, ValueError):
            return None

    c0 = foreign_cpu()
    t0 = time.time()
    if not args.skip_rays:
        sizes = [10_000, 100_000] if args.quick else [100_000, 1_000_000]
        n_rays = 1 << (16 if args.quick else 20)
        print("(a)/(b) ray casting ...", file=sys.stderr, flush=True)
        res["n_rays"] = n_rays
        res["rays"], res["builds"] = bench_rays(sizes, n_rays, 2 if args.quick else 5, threads_all)
        print("(a2) instancing ...", file=sys.stderr, flush=True)
        cases = [(1000, 4), (30, 6)] if args.quick else [(1000, 10), (125_000, 2), (30, 30), (1000, 4)]
        res["instancing"] = bench_instancing(cases, 1 << (14 if args.quick else 18), 2 if args.quick else 3)
    if not args.skip_pt:
        print("(c) path tracing ...", file=sys.stderr, flush=True)
        variants = ["scalar_rgb", "llvm_ad_rgb"]
        res["pt"] = [
            bench_pt((64, 64), 16, 1.0, 5.0, variants, name)
            if args.quick
            else bench_pt((256, 256), 64, 10.0, 60.0, variants, name)
            for name in args.pt_scenes.split(",")
        ]
    res["bench_seconds"] = time.time() - t0
    c1 = foreign_cpu()
    if c0 and c1:
        # other processes' CPU use during the run, in cores (our Embree
        # workers and Mitsuba subprocesses are waited for, so os.times()
        # counts them as ours)
        other = max((c1[0] - c0[0]) - (c1[1] - c0[1]), 0) / os.sysconf("SC_CLK_TCK")
        res["environment"]["other_cpu_cores_during_run"] = other / max(res["bench_seconds"], 1e-9)
    text = tables(res)
    print(text)
    print(f"(bench took {res['bench_seconds']:.0f} s)")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
