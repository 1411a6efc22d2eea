#!/usr/bin/env bash
# Runs `tau demo --tolerance-um 25` and takes headless-browser screenshots of its report's
# first screen, committed in docs/: report-first-screen.png (1400 x 900, DejaVu Sans),
# report-first-screen-liberation.png (1400 x 900, Liberation Sans) and report-phone.png
# (390 x 844, DejaVu Sans). The font is set on a copy of the page (its text and its SVGs),
# so that the layout is seen with each of the common fonts whatever the system's default.
# Needs chromium and the fonts (apt-get install chromium fonts-dejavu fonts-liberation).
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
"$root/target/debug/tau" demo --out "$dir" --tolerance-um 25 --force --quiet > /dev/null
report="$(cd "$dir/report" && pwd)"
with_font() {
    sed -e "s/font-family: system-ui, -apple-system, 'Segoe UI', sans-serif;/font-family: '$1';/" \
        -e "s/font-family=\"sans-serif\"/font-family=\"$1\"/g" \
        "$report/report.html" > "$report/report-$2.html"
    echo "file://$report/report-$2.html"
}
shoot() {
    "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
        --screenshot="$1" --window-size="$2" "$3" 2> /dev/null
}
dejavu="$(with_font 'DejaVu Sans' dejavu)"
liberation="$(with_font 'Liberation Sans' liberation)"
shoot "$root/docs/report-first-screen.png" 1400,900 "$dejavu"
shoot "$root/docs/report-first-screen-liberation.png" 1400,900 "$liberation"
shoot "$root/docs/report-phone.png" 390,844 "$dejavu"
echo "docs/report-first-screen.png"
echo "docs/report-first-screen-liberation.png"
echo "docs/report-phone.png"
