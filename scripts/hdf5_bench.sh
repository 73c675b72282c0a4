#!/usr/bin/env bash
# `beamsense reconstruct` on one long log as HDF5 and as CSV: wall time and peak memory.
#   bash scripts/hdf5_bench.sh [BIN_DIR (default build/bin)] [FRAMES (default 1000000)] [RUNS (default 3)]
# Writes the default case's strains (small load case 2 with 1 % noise, 25 channels) with h5py
# as /time + /strains (chunks of 4096 frames) and the same numbers as a strain CSV, then times
# HDF5 -> HDF5, CSV -> CSV and HDF5 -> CSV with /usr/bin/time, RUNS times each, alternately,
# and checks that the HDF5 and CSV outputs hold the same numbers.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${1:-build/bin}
frames=${2:-1000000}
runs=${3:-3}
config=examples/circular-beam.yaml
work=$(mktemp -d "${TMPDIR:-/tmp}/beamsense-hdf5-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$bin/beamsense" simulate --config "$config" --load Fy=-10000,Fz=-10000,Mt=1000 --frames 1 \
  --strains "$work/one.csv" 2>/dev/null
/usr/bin/python3 - "$work" "$frames" <<'EOF'
import csv, sys
import h5py, numpy as np
work, n = sys.argv[1], int(sys.argv[2])
rows = list(csv.reader(open(f"{work}/one.csv")))
names, one = rows[0][1:], np.array(rows[1][1:], dtype=float)
rng = np.random.default_rng(1)
t = np.arange(n) * 1e-4
with h5py.File(f"{work}/in.h5", "w") as f, open(f"{work}/in.csv", "w") as c:
    f["time"] = t
    s = f.create_dataset("strains", shape=(n, len(names)), dtype="f8", chunks=(4096, len(names)))
    s.attrs["channels"] = names
    c.write("time," + ",".join(names) + "\n")
    for a in range(0, n, 100000):
        block = one * (1 + 0.01 * rng.standard_normal((min(100000, n - a), len(names))))
        s[a:a + len(block)] = block
        c.write("".join(repr(float(t[a + i])) + "," + ",".join(map(repr, map(float, r))) + "\n"
                for i, r in enumerate(block)))
EOF
printf 'frames %s; files: %s (HDF5), %s (CSV)\n' "$frames" \
  "$(du -h "$work/in.h5" | cut -f1)" "$(du -h "$work/in.csv" | cut -f1)"
printf '%-22s %s\n' "path" "wall s, peak memory kB (run 1 .. $runs)"
declare -A line
for ((r = 1; r <= runs; r++)); do
  for io in "in.h5 out.h5" "in.csv out.csv" "in.h5 out2.csv"; do
    set -- $io
    /usr/bin/time -o "$work/time.txt" -f "%e s %M kB" "$bin/beamsense" reconstruct --config "$config" \
      --strains "$work/$1" --out "$work/$2" 2>/dev/null
    m=$(tail -n 1 "$work/time.txt")
    line["$1 -> $2"]+="  $m"
  done
done
for k in "in.h5 -> out.h5" "in.csv -> out.csv" "in.h5 -> out2.csv"; do printf '%-22s%s\n' "$k" "${line[$k]}"; done
/usr/bin/python3 - "$work" <<'EOF'
import sys
import h5py, numpy as np
work = sys.argv[1]
ref = np.loadtxt(f"{work}/out.csv", delimiter=",", skiprows=1)
with h5py.File(f"{work}/out.h5") as f:
    same = all(np.array_equal(f[q][...].ravel(), ref[:, i]) for q, i in (("v", 2), ("w", 3), ("phi", 4)))
print("HDF5 and CSV outputs hold the same numbers:", "yes" if same else "NO")
sys.exit(0 if same else 1)
EOF
