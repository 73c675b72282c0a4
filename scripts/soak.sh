#!/usr/bin/env bash
# scripts/soak.sh [--seconds N] [--bin DIR] [--work DIR] [--help for the other options]
# Soak test of `beamsense serve` (docs/realtime.md, "Soak"): 4 blades at 10 kHz each for N
# seconds (default 3600; scripts/test.sh runs 60) while the inputs reconnect, garbage arrives and
# the logs rotate, then kill -9. Prints a table of frames sent / reconstructed / logged, VmRSS
# and open file descriptors, and exits 1 if any check fails (scripts/soak.py says which).
# Uses the beamsense of build-test/bin unless --bin says otherwise.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exec /usr/bin/python3 scripts/soak.py "$@"
