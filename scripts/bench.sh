#!/usr/bin/env bash
# Runs every benchmark and writes its tables into docs/PERFORMANCE.md, between the markers
# "bench:begin" and "bench:end" (the rest of the page is kept as it is).
# Usage: scripts/bench.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

machine="$(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GiB, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
{
  echo "<!-- bench:begin (written by scripts/bench.sh) -->"
  echo
  echo "Measured $(date -u +%Y-%m-%d) on: ${machine}. Command: \`make bench\`."
  echo
  for exe in "$build"/bench/bench_*; do
    name=$(basename "$exe")
    echo "running $name" >&2
    "$exe" --benchmark_format=csv --benchmark_min_time=0.2 > "$tmp/$name.csv" 2>/dev/null
    echo "### $name"
    echo
    echo "| benchmark | time per iteration | throughput | counters | paper (1 GHz Pentium III, 2003) |"
    echo "|---|---|---|---|---|"
    # CSV: name,iterations,real_time,cpu_time,time_unit,bytes_per_second,items_per_second,label,
    # error_occurred,error_message, then one column per user counter.
    awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { h[i] = $i; gsub(/"/, "", h[i]) } next }
      $1 != "" {
      gsub(/"/, "", $1);
      thr = ($7 == "") ? "" : ($7 >= 1e5 ? sprintf("%.1f M items/s", $7 / 1e6) : sprintf("%.3g items/s", $7));
      extra = "";
      for (i = 11; i <= NF; ++i) if ($i != "") extra = extra sprintf("%s%s = %.4g", extra == "" ? "" : ", ", h[i], $i);
      paper = "";
      if ($1 ~ /^BM_TableBuildPaper/) paper = "2 min (32 x 32 x 128 x 128 table)";
      else if ($1 ~ /^BM_PhotonMapCloister/) paper = "cloister: table 37 s, emission 12 s, render 30 min";
      else if ($1 ~ /^BM_Photon/) paper = "4 s per 40,000 photons (100 us each)";
      else if ($1 ~ /^BM_ProcessSetupB/) paper = "1-2 min per view, by hand";
      else if ($1 ~ /^BM_SimulateProjectorPaper41x41/) paper = "(simulated data: no time given); target here: 2 min";
      else if ($1 ~ /^BM_Simulate/) paper = "(simulated data: no time given)";
      printf "| %s | %.3g %s | %s | %s | %s |\n", $1, $3, $5, thr, extra, paper }' "$tmp/$name.csv"
    echo
  done
  echo "<!-- bench:end -->"
} > "$tmp/tables.md"

doc=docs/PERFORMANCE.md
if [ -f "$doc" ] && grep -q "bench:begin" "$doc"; then
  awk -v tables="$tmp/tables.md" '
    /<!-- bench:begin/ { while ((getline line < tables) > 0) print line; skip = 1; next }
    /<!-- bench:end -->/ { skip = 0; next }
    !skip { print }' "$doc" > "$tmp/doc.md"
  cp "$tmp/doc.md" "$doc"
else
  cat "$tmp/tables.md" >> "$doc"
fi
cat "$tmp/tables.md"
