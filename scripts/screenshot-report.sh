#!/usr/bin/env bash
# Runs `tau demo` and takes headless-browser screenshots of its report's first screen:
# docs/report-first-screen.png (1400 x 900, committed) and, in the demo folder,
# report-phone.png (390 x 844). Needs chromium (apt-get install chromium).
# Usage: scripts/screenshot-report.sh [DEMO_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/target/screenshot-demo}"
browser="$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)"
if [ -z "$browser" ]; then
    echo "error: no chromium found; apt-get install chromium" >&2
    exit 1
fi
cargo build --quiet -p tau-cli --manifest-path "$root/Cargo.toml"
"$root/target/debug/tau" demo --out "$dir" --force --quiet > /dev/null
page="file://$(cd "$dir/report" && pwd)/report.html"
shoot() {
    "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
        --screenshot="$1" --window-size="$2" "$page" 2> /dev/null
}
shoot "$root/docs/report-first-screen.png" 1400,900
shoot "$dir/report-phone.png" 390,844
echo "docs/report-first-screen.png"
echo "$dir/report-phone.png"
