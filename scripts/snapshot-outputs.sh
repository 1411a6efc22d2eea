#!/usr/bin/env bash
# Writes every output the refactors of this tree promise to keep byte-identical into OUT:
# the demo's result.json, the results of the CLI's calibration paths (every error model and
# solver), validate / plan / observability / path / ik / fk outputs, and the reproduction's
# tables.json (with its timing block removed) and docs/reproduction.md.
#
#   scripts/snapshot-outputs.sh OUT            # snapshot of this tree
#   scripts/compare-outputs.sh BASE_REV        # snapshot of BASE_REV and of this tree, diffed
set -euo pipefail
out=$(realpath -m "$1")
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
rm -rf "$out"
mkdir -p "$out"
cargo build --quiet -p tau-cli -p xtask
tau="${CARGO_TARGET_DIR:-$top/target}/debug/tau"
xtask="${CARGO_TARGET_DIR:-$top/target}/debug/xtask"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
run() { # name, args...: stdout to OUT/name.out, stderr to OUT/name.err, exit code to OUT/name.code
    local name=$1
    shift
    set +e
    "$tau" "$@" >"$out/$name.out" 2>"$out/$name.err"
    echo $? >"$out/$name.code"
    set -e
}
cp "$top/data/gantry-tau-links.json" links.json
cp "$top/data/thesis-geometry.json" thesis.json

# Demo (JSON summary and result file; the report's SVGs and HTML too).
run demo demo --out demo --seed 2026 --format json --quiet
for f in demo/*.json demo/*.csv; do cp "$f" "$out/demo-$(basename "$f")"; done
for f in demo/report/*; do cp "$f" "$out/demo-report-$(basename "$f")"; done

# Paths and kinematics.
run path-random path random --count 60 --seed 1 --output poses.csv
run path-random-v path random --count 30 --seed 2 --output vposes.csv
cp poses.csv vposes.csv "$out/"
run path-line path line --from 1.0,0.0,1.0 --to 1.8,0.3,1.3 --count 10
run path-circle path circle --center 1.4,0.15,1.15 --radius 0.2 --normal 0,0,1 --count 12
run path-grid path grid --min 0.9,-0.1,0.9 --max 1.9,0.4,1.4 --counts 4,3,3
run path-thesis-line path thesis-line --count 10 --angles thesis-degrees
run path-thesis-line-rad path thesis-line --count 10 --angles radians
run path-thesis-circle path thesis-circle
run ik-file ik --input poses.csv --format csv
run ik-one ik 1.2 0.1 1.1 --format json
run ik-thesis ik --model thesis 1.2 0.1 0.9 --format json
run fk-one fk 1.0 1.2 1.1 --format json --all
"$tau" ik --input poses.csv --format csv --output q.csv
run fk-file fk --input q.csv --format csv

# A perturbed machine measured with noise; calibrations with every model and solver.
"$tau" demo --out machine --seed 7 --quiet >/dev/null
cp machine/true-geometry.json true.json
run simulate simulate --geometry true.json --poses poses.csv --seed 3 --output m.csv
run simulate-v simulate --geometry true.json --poses vposes.csv --seed 4 --output v.csv
cp m.csv v.csv "$out/"
for em in link6 link6-enc full; do
    run "calibrate-$em" calibrate --measurements m.csv --validation v.csv --error-model "$em" \
        --output "r-$em.json" --output-geometry "g-$em.json" --quiet
    cp "r-$em.json" "g-$em.json" "$out/"
    run "validate-$em" validate --geometry "g-$em.json" --measurements v.csv --format json
done
run calibrate-full-sigma calibrate --measurements m.csv --error-model full \
    --tracker-sigma-um 10 --encoder-sigma-um 1 --output r-full-sigma.json --quiet
cp r-full-sigma.json "$out/"
run calibrate-link6-cart calibrate --measurements m.csv --error-model link6 --residual cartesian \
    --output r-link6-cart.json --quiet
cp r-link6-cart.json "$out/"
run calibrate-link6-restarts calibrate --measurements m.csv --error-model link6 --restarts 4 \
    --seed 5 --output r-link6-restarts.json --quiet
cp r-link6-restarts.json "$out/"
for solver in complex hybrid; do
    run "calibrate-link6-$solver" calibrate --measurements m.csv --error-model link6 \
        --solver "$solver" --restarts 2 --seed 5 --output "r-link6-$solver.json" --quiet
    cp "r-link6-$solver.json" "$out/"
done

# The thesis machine: its paths measured, calibrated with the thesis's error models.
"$tau" path thesis-line --count 10 --angles radians --output tposes.csv
run simulate-thesis simulate --geometry thesis.json --poses tposes.csv --seed 1 \
    --tracker-sigma-um 0 --encoder-sigma-um 0 --output tm.csv
cp tm.csv "$out/"
run calibrate-thesis calibrate --measurements tm.csv --geometry thesis.json --output r-thesis.json --quiet
cp r-thesis.json "$out/"

# Planning.
run plan-full plan --error-model full --candidates 200 --count 30 --seed 1 --output planned.csv
cp planned.csv "$out/"
run plan-link6 plan --error-model link6 --candidates 100 --count 12 --seed 3
run observability observability --poses planned.csv --error-model full --format json
run observability-text observability --poses poses.csv --error-model link6

# The reproduction: tables.json without its timing block and the markdown it writes, with the
# lines that report seconds removed (they are measurements, not results).
cd "$top"
"$xtask" reproduce-tables >"$out/reproduce.out" 2>"$out/reproduce.err"
python3 "$top/scripts/strip_times.py" "$top/target/reproduction/tables.json" "$out/tables.json"
python3 "$top/scripts/strip_times.py" docs/reproduction.md "$out/reproduction.md"
git checkout --quiet -- docs/reproduction.md docs/reproduction 2>/dev/null || true
sed -i -E 's/[0-9.]+ s\b//g; s/in [0-9.]+ ?s//g' "$out/reproduce.out" "$out/reproduce.err"
sed -i "s|$top|<tree>|g" "$out/reproduce.out" "$out/reproduce.err"
echo "snapshot in $out: $(ls "$out" | wc -l) files"
