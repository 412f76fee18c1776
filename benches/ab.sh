#!/bin/bash
# Interleaved A/B runs of two criterion bench binaries, for a noisy machine:
# ROUNDS rounds of A then B, each a short criterion run of FILTER; prints
# the median (and every run) of each bench per binary.
#
#   cargo bench --bench core --no-run      # prints the binary's path
#   cp target/release/deps/core-<hash> /tmp/core_b   # (and the other version's as /tmp/core_a)
#   benches/ab.sh 5 'control_step/cobot' /tmp/core_a /tmp/core_b
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 ROUNDS FILTER BIN_A BIN_B" >&2
  exit 2
fi
rounds=$1 filter=$2 a=$3 b=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for r in $(seq "$rounds"); do
  "$a" --bench "$filter" --noplot --warm-up-time 1 --measurement-time 3 > "$dir/A_$r.txt" 2>/dev/null
  "$b" --bench "$filter" --noplot --warm-up-time 1 --measurement-time 3 > "$dir/B_$r.txt" 2>/dev/null
done
python3 - "$dir" <<'PY'
import collections, glob, re, statistics, sys
runs = collections.defaultdict(list)
unit = {'ns': 1e-3, 'µs': 1.0, 'ms': 1e3, 's': 1e6}
for tag in 'AB':
    for f in sorted(glob.glob(f'{sys.argv[1]}/{tag}_*.txt')):
        for m in re.finditer(r'(\S+/\S+)\s+time:\s+\[\S+ \S+ (\S+) (\S+)', open(f).read()):
            runs[(m.group(1), tag)].append(float(m.group(2)) * unit[m.group(3)])
for name in sorted({n for n, _ in runs}):
    a, b = runs[(name, 'A')], runs[(name, 'B')]
    if not a or not b:
        continue
    ma, mb = statistics.median(a), statistics.median(b)
    print(f"{name}: A {ma:.3f} µs, B {mb:.3f} µs, B/A {mb / ma:.3f}")
    print(f"  A runs {' '.join(f'{x:.2f}' for x in a)}")
    print(f"  B runs {' '.join(f'{x:.2f}' for x in b)}")
PY
