#!/usr/bin/env bash
# sweep_overhead.sh FIELDSLAM PLAN WORK: what `fieldslam sweep` adds to the bare runs, end to
# end, in one go on this machine. The plan's simulated datasets are made once first; then, one
# run at a time (--jobs 1), the sweep (plan checks, sweep.json with every input's SHA-256, the
# child processes, the tables) against the same `fieldslam run` command lines run one after
# the other by a shell loop. Prints both wall times and the overhead in percent.
set -euo pipefail
bin="$(realpath "$1")"; plan="$(realpath "$2")"; work="$3"
rm -rf "$work"; mkdir -p "$work"; work="$(realpath "$work")"
"$bin" sweep --plan "$plan" --out "$work/first" --jobs 1 > /dev/null  # datasets, warm caches
mkdir -p "$work/sweep"
cp -r "$work/first/datasets" "$work/sweep/datasets"  # complete datasets are kept
t0=$(date +%s.%N)
"$bin" sweep --plan "$plan" --out "$work/sweep" --jobs 1 > /dev/null
t1=$(date +%s.%N)
python3 -c "
import json, sys
for r in json.load(open(sys.argv[1]))['runs']:
    print(r['command'].replace(sys.argv[2], sys.argv[3]))
" "$work/first/sweep.json" "$work/first/runs" "$work/bare" > "$work/bare.txt"
mkdir -p "$work/bare"
t2=$(date +%s.%N)
while IFS= read -r line; do eval "$line" > /dev/null 2>&1; done < "$work/bare.txt"
t3=$(date +%s.%N)
python3 -c "
s, b = $t1 - $t0, $t3 - $t2
print(f'runs: {sum(1 for _ in open(\"$work/bare.txt\"))}; sweep {s:.2f} s, bare runs {b:.2f} s, '
      f'overhead {100 * (s - b) / b:+.1f} %')
"
