"""Removes what a reproduction run measures rather than computes (for scripts/snapshot-outputs.sh).

    python3 strip_times.py tables.json OUT.json   # drops every "timing"/"seconds" key
    python3 strip_times.py reproduction.md OUT.md # drops time columns and the Timing section
"""
import json
import sys

src, dst = sys.argv[1], sys.argv[2]
if src.endswith(".json"):
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k not in ("timing", "seconds")}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v
    with open(src) as f:
        data = strip(json.load(f))
    with open(dst, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
else:
    out, drop, in_timing = [], None, False
    for line in open(src):
        if line.startswith("#"):
            in_timing = "Timing" in line
        if in_timing or line.startswith("- **Time.**"):
            continue
        if not line.startswith("|"):
            drop = None
            out.append(line)
            continue
        cells = line.rstrip("\n").split("|")
        if drop is None:
            drop = {i for i, c in enumerate(cells) if "time" in c}
        out.append("|".join(c for i, c in enumerate(cells) if i not in drop) + "\n")
    with open(dst, "w") as f:
        f.writelines(out)
