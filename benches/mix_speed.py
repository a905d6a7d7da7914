"""pt time per spp with and without shader mixes (issue #18 closures; notes/closures8.md).

usage: .venv/bin/python benches/mix_speed.py [label]
Cornell box 64², 32 spp, one thread, best of 3 (CPU time): `plain` as loaded; `mix` every
material replaced by mix(0.5, itself, a rough conductor) (a static mix, borrowed);
`mix-driven` the same with a checker factor per hit (a per-hit mix is built).
"""
import copy, json, sys, time
import penumbra
from penumbra.usd import read_usd

label = sys.argv[1] if len(sys.argv) > 1 else ""
has_mix = True
def variants():
    yield "plain", None
    if has_mix:
        yield "mix", {"type": "conductor", "base_color": [0.9, 0.9, 0.9], "roughness": 0.3}
        yield "mix-driven", "driven"

out = {}
for name, other in variants():
    d = read_usd("scenes/cornell-box.usda")
    if other is not None:
        mats = []
        for n, m in d.materials:
            if m.get("emission") and max(m["emission"]) > 0:
                mats.append((n, m)); continue
            g = {"type": "conductor", "base_color": [0.9, 0.9, 0.9], "roughness": 0.3}
            mm = {"type": "mix", "fac": 0.5, "shaders": [m, g]}
            if other == "driven":
                mm["nodes"] = [{"type": "tex_coord"}, {"type": "tex_checker", "inputs": {"vector": [0, "generated"], "scale": 4.0}}]
                mm["inputs"] = {"fac": [1, "fac"]}
            mats.append((n, mm))
        d.materials = mats
    try:
        scene = d.build()
    except Exception as e:
        print(name, "not supported:", e); has_mix = False; continue
    best = 1e9
    for rep in range(3):
        c0 = time.process_time()
        penumbra.render(scene, "pt", spp=32, size=(64, 64), seed=1, threads=1)
        best = min(best, time.process_time() - c0)
    out[name] = best / 32
    print(f"{label} {name}: {best/32*1e3:.2f} ms/spp", flush=True)
print(json.dumps(out))
