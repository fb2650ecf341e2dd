#!/usr/bin/env bash
# Opens a luxfield report in headless Chromium and checks that it loads without errors and that
# every image is present (the page's own script records the outcome in
# <body data-report-check="...">), and that every picture it names exists beside it.
# Usage: scripts/check_report.sh out/report.html
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: check_report.sh REPORT.html" >&2; exit 2; }
[ -f "$1" ] || { echo "check_report: $1: no such file" >&2; exit 1; }
report=$(realpath "$1")
dir=$(dirname "$report")
chromium=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chromium" ] || { echo "check_report: chromium is not installed (run scripts/install-deps.sh)" >&2; exit 1; }

# Every src="..." must be a file beside the report.
missing=0
while read -r src; do
  [ -f "$dir/$src" ] || { echo "check_report: $report: image $src does not exist" >&2; missing=1; }
done < <(grep -o 'src="[^"]*"' "$report" | sed 's/^src="//; s/"$//' | sort -u)
[ $missing -eq 0 ] || exit 1

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
dom=$(timeout 180 "$chromium" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage \
  --user-data-dir="$profile" --allow-file-access-from-files --virtual-time-budget=15000 \
  --dump-dom "file://$report" 2>/dev/null) || { echo "check_report: chromium failed on $report" >&2; exit 1; }
status=$(grep -o 'data-report-check="[^"]*"' <<<"$dom" | head -1 | sed 's/^data-report-check="//; s/"$//')
images=$(grep -o 'data-report-images="[0-9]*"' <<<"$dom" | head -1 | grep -o '[0-9][0-9]*' || echo 0)
if [ "$status" != "ok" ]; then
  echo "check_report: $report: ${status:-the page check never ran (script error or load never finished)}" >&2
  exit 1
fi
[ "$images" -gt 0 ] || { echo "check_report: $report: no images" >&2; exit 1; }
echo "check_report: $report loads in Chromium, all $images images present"
