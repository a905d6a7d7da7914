"""Instruction counts of benches/nodes.py's renders (valgrind callgrind; this VM has no
hardware counters and wall time on a loaded machine is noise): each program's render
(pt, 64x64, 8 spp, one thread) counted as the instructions of a process rendering it twice
minus those of a process rendering it once, so import and warm-up cancel.

    .venv/bin/python benches/nodes_instructions.py        # all programs, prints ratios
    .venv/bin/python benches/nodes_instructions.py --one NAME COUNT   # (internal)
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

SPP = 8


def one(name: str, count: int):
    import nodes
    import penumbra

    prog = None if name == "constant" else dict((k.split(" ")[0], v) for k, v in nodes.PROGRAMS.items())[name]
    s = nodes.scene(prog)
    for _ in range(count):
        penumbra.render(s, "pt", spp=SPP, size=(64, 64), threads=1)


def count(name: str, n: int) -> int:
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "cg.out")
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        sys.executable, __file__, "--one", name, str(n)],
                       check=True, capture_output=True)
        text = open(out).read()
        m = re.search(r"^(?:summary|totals):\s+(\d+)", text, re.M)
        return int(m.group(1))


def main():
    names = ["constant", "cheap", "session", "procedural"]
    per = {}
    for name in names:
        per[name] = count(name, 2) - count(name, 1)
        print(f"{name}: {per[name] / 1e6:.1f} M instructions per render", flush=True)
    for name in names[1:]:
        print(f"{name}: {per[name] / per['constant']:.3f} x constant")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--one":
        one(sys.argv[2], int(sys.argv[3]))
    else:
        main()
