#!/usr/bin/env bash
# Load time and peak memory of a modes file just under the whole-file size limit
# (limits::max_whole_file_bytes, docs/file-formats.md "Limits"), and the refusal of one just over.
#   bash scripts/modes_load_time.sh [BIN_DIR (default build-test/bin)]
# Writes a modes file of 3 x 200 modes (the per-direction limit) with `value` lists at as many
# span points as fit under the limit, and a config that uses one mode per direction, then times
# `beamsense reconstruct` of one frame with /usr/bin/time (wall time, maximum resident set).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${1:-build-test/bin}
work=$(mktemp -d "${TMPDIR:-/tmp}/beamsense-modes-load.XXXXXX")
trap 'rm -rf "$work"' EXIT
limit=$(sed -n 's/.*max_whole_file_bytes = std::size_t{\([0-9]*\)} << 20.*/\1/p' include/beamsense/io/limits.hpp)
limit=$((limit * 1024 * 1024))

python3 - "$work" "$limit" <<'EOF'
import math, sys
work, limit = sys.argv[1], int(sys.argv[2])
L = 0.91
def text(points, pad=0):
    xi = [L * i / (points - 1) for i in range(points)]
    out = [f"beamsense_modes: 1\nlength: {L}\nxi: [{', '.join(repr(x) for x in xi)}]\nmodes:\n"]
    for d in ("flapwise", "chordwise", "torsion"):
        for m in range(200):
            k = (m + 1.0) * math.pi / L
            out.append(f"  - direction: {d}\n    value: [{', '.join(repr(math.sin(k * x) + 1e-3 * x) for x in xi)}]\n")
    return "".join(out)
lo, hi = 4, 4000
while lo < hi:  # the most span points that fit under the limit
    mid = (lo + hi + 1) // 2
    if len(text(mid)) <= limit: lo = mid
    else: hi = mid - 1
under = text(lo)
under += "#" * (limit - len(under) - 1) + "\n"  # exactly the limit
open(f"{work}/under.yaml", "w").write(under)
open(f"{work}/over.yaml", "w").write(under + "#\n")
print(f"span points: {lo}; under.yaml: {len(under)} bytes, over.yaml: {len(under) + 2} bytes")
EOF

for name in under over; do
  sed -e "s|chordwise: {source: analytic, count: 5}|chordwise: {source: file, path: $name.yaml, count: 1}|" \
      -e "s|flapwise: {source: analytic, count: 5}|flapwise: {source: file, path: $name.yaml, count: 1}|" \
      -e "s|torsion: {source: analytic, count: 5}|torsion: {source: file, path: $name.yaml, count: 1}|" \
      examples/circular-beam.yaml >"$work/$name-config.yaml"
done
"$bin/beamsense" simulate --config examples/circular-beam.yaml --load Fz=-15000 --strains "$work/S.csv" >/dev/null
for name in under over; do
  echo "+ beamsense reconstruct --config $name-config.yaml (modes file $name.yaml)"
  /usr/bin/time -f "wall %e s (user %U s, sys %S s), max RSS %M KiB, exit %x" \
    "$bin/beamsense" reconstruct --config "$work/$name-config.yaml" --strains "$work/S.csv" --out "$work/O.csv" \
    2>&1 | grep -v '^beamsense: note' || true
done
