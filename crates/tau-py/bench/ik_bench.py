"""Times tau.Machine.ik on a 10 000-pose numpy array against the Rust library doing the same.

The poses are the 25 x 20 x 20 grid over x 0.9..1.9, y -0.1..0.4, z 0.9..1.4 m that
`cargo run -p tau-kin --example ik_batch` solves with `Machine::ik_tool_joints` one after the
other; both print the best of 20 repeats. Not a test: run it by hand and record the figures in
docs/performance.md.

    python crates/tau-py/bench/ik_bench.py [--rust]   # --rust also runs the Rust example
"""

import subprocess
import sys
import time

import numpy as np

import tau


def grid() -> np.ndarray:
    x = np.linspace(0.9, 1.9, 25)
    y = np.linspace(-0.1, 0.4, 20)
    z = np.linspace(0.9, 1.4, 20)
    return np.array(np.meshgrid(x, y, z, indexing="ij")).reshape(3, -1).T.copy()


def main() -> None:
    m = tau.Machine.nominal()
    t = grid()
    best = float("inf")
    for _ in range(20):
        start = time.perf_counter()
        q, status = m.ik(t)
        best = min(best, time.perf_counter() - start)
    solved = int((status == "ok").sum())
    print(
        f"python Machine.ik: {len(t)} poses ({solved} solved), best of 20: {best * 1e3:.3f} ms "
        f"({best * 1e9 / len(t):.0f} ns per pose)"
    )
    if "--rust" in sys.argv:
        subprocess.run(["cargo", "run", "-q", "-p", "tau-kin", "--example", "ik_batch"], check=True)


if __name__ == "__main__":
    main()
