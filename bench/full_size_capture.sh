#!/usr/bin/env bash
# The time and memory of processing a capture of the paper's full size: 41 x 41 views
# x 2 slides x 3 exposures = 10,086 photographs of 2000 x 2000 pixels, plus dark frames.
#
# Simulating 10,086 such photographs takes 80 minutes on 2 cores, so the camera simulator writes
# a 5 x 5-view part of the grid (the same setup B geometry, the same camera), and the 41 x 41
# capture folder is assembled from it: view (m, n) is a hard link to part view (m mod 5, n mod 5),
# every image a path of its own. Processing does the same work whatever the pixels show (decode,
# HDR merge, rectification, resampling); the light field it writes is not a measurement of
# anything. Results: docs/PERFORMANCE.md, "Processing a full-size capture".
#
# usage: bench/full_size_capture.sh [WORK_DIR] [VIEWS]     (defaults: /tmp/luxfield_full, 41)
set -euo pipefail
work=${1:-/tmp/luxfield_full}
views=${2:-41}
here=$(cd "$(dirname "$0")/.." && pwd)
lux=$here/build/bin/luxfield
[ -x "$lux" ] || { echo "full_size_capture: build first (make build)" >&2; exit 1; }
if [ -e "$work" ]; then echo "full_size_capture: $work exists; remove it or name another folder" >&2; exit 1; fi
mkdir -p "$work"

echo "1. the camera simulator: a 5 x 5-view part at 2000 x 2000 pixels"
/usr/bin/time -f "   %e s, %M kB peak" "$lux" --quiet simulate --luminaire maglite --setup B --views 5x5 \
  --dual-width 8mm --screen 120mmx120mm --screen-res 120x120 --screen-distance 100mm --camera-res 2000x2000 \
  --capture-oversample 1 --capture-grey --max-samples 16 --write-capture "$work/part"

echo "2. the ${views} x ${views} capture folder, by hard links"
/usr/bin/python3 - "$work" "$views" <<'EOF'
import json, os, sys
work, n = sys.argv[1], int(sys.argv[2])
part = json.load(open(os.path.join(work, "part", "capture.json")))
shots = {(tuple(s["view"]), s["slide"]): s for s in part["images"]}
full = dict(part)
full["geometry"] = dict(part["geometry"], views=[n, n])
full["description"] = f"{n} x {n} views assembled from a 5 x 5 part by bench/full_size_capture.sh (timing only)"
os.makedirs(os.path.join(work, "full", "views"))
os.makedirs(os.path.join(work, "full", "dark"))
for d in part["darkFrames"]:
    os.link(os.path.join(work, "part", d["file"]), os.path.join(work, "full", d["file"]))
images = []
for v in range(n):
    for m in range(n):
        for slide in ("positive", "negative"):
            src = shots[((m % 5, v % 5), slide)]
            exposures = []
            for k, e in enumerate(src["exposures"]):
                name = f"views/v{m:02}_{v:02}_{slide}_{k}.png"
                os.link(os.path.join(work, "part", e["file"]), os.path.join(work, "full", name))
                exposures.append(dict(e, file=name))
            images.append({"view": [m, v], "slide": slide, "exposures": exposures})
full["images"] = images
json.dump(full, open(os.path.join(work, "full", "capture.json"), "w"), indent=1)
print(f"   {len(images) * 3} images, {len(part['darkFrames'])} dark frames")
EOF

echo "3. luxfield check"
/usr/bin/time -f "   %e s, %M kB peak" "$lux" check "$work/full" | tail -3
echo "4. luxfield process"
/usr/bin/time -f "   %e s wall, %U s user, %S s system, %M kB peak" "$lux" process "$work/full" --out "$work/full.lf.exr" | tail -4
ls -l "$work/full.lf.exr"
