#!/usr/bin/env bash
# Compares two railvti binaries (OLD and NEW) on what users get, alternating
# them in one session so machine load hits both alike:
#   1. the same numbers: `simulate --json` peaks on the baseline and a 2 mm dip,
#      the channels of samples/paper-baseline.mcap exported by each, and the
#      analyze tables (runs, peaks, fits) of a small sweep's logs;
#   2. speed, medians of ROUNDS alternating runs: the time loop alone (no log),
#      a logged run, and the analysis of the sweep's logs from their channels.
# Usage: [NEW_KEYS=key,...] crates/bench/benches/compare-binaries.sh OLD NEW [ROUNDS]   (prints a report; exit 1 on a difference)
set -euo pipefail
old=$1 new=$2 rounds=${3:-7}
here=$(cd "$(dirname "$0")/../../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
# timing fields, and the summary keys added since OLD (NEW_KEYS)
drop_timing() { python3 -c '
import json,sys
d=json.load(sys.stdin)
for k in ["wall_s","loop_wall_s","dof_steps_per_s","peak_memory_mb","log_bytes","log_mb"] + sys.argv[1].split(","): d.pop(k,None)
print(json.dumps(d,sort_keys=True))' "${NEW_KEYS:-}"; }
dip='irregularity=[{kind="v_dip", x_m=30.0, depth_mm=2.0}]'
for b in old new; do
  bin=${!b}
  "$bin" simulate --json | drop_timing > "$work/$b-baseline.json"
  "$bin" simulate --json --set "$dip" | drop_timing > "$work/$b-dip.json"
  "$bin" analyze export "$here/samples/paper-baseline.mcap" --out "$work/$b-export" > /dev/null
  "$bin" sweep "$here/samples/studies/small.toml" --out "$work/$b-runs" -q > /dev/null
  "$bin" analyze "$work/$b-runs" --format csv --out "$work/$b-tables" \
    --fit max_rail_deflection_mm:track.support.modulus_mpa > /dev/null
  "$bin" analyze "$work/$b-runs" --from-channels --format csv --out "$work/$b-tables-ch" \
    --fit max_rail_deflection_mm:track.support.modulus_mpa > /dev/null
done
same() { if cmp -s "$1" "$2"; then echo "same      $3"; else echo "DIFFERENT $3"; diff <(head -c 2000 "$1") <(head -c 2000 "$2") | head -20 || true; fail=1; fi; }
# The runs tables are compared without their timing columns, without a
# scenario key added since OLD (NEW_KEYS, comma-separated, e.g.
# track.rail.beam: a column of NEW's table only), and without the logs' sizes:
# a log holds its timings as text (`railvti.summary`'s wall_s), so two runs of
# the same binary can differ in size by a byte or two.
strip_run_specific_columns() { python3 - "$1" "${NEW_KEYS:-}" <<'PY'
import csv, sys
path, new_keys = sys.argv[1], [k for k in sys.argv[2].split(',') if k]
# timings and start times differ between any two runs; new keys also grow the logs
timing = ['summary.wall_s', 'summary.loop_wall_s', 'summary.dof_steps_per_s', 'summary.peak_memory_mb', 'run.start_time_utc']
keys = timing + new_keys + ['bytes']
rows = list(csv.reader(open(path, newline='')))
keep = [i for i, h in enumerate(rows[0]) if h not in keys] if rows else []
w = csv.writer(open(path, 'w', newline=''), lineterminator='\n')
for r in rows:
    w.writerow([r[i] for i in keep])
PY
}
same "$work/old-baseline.json" "$work/new-baseline.json" "simulate --json, baseline (timing fields dropped)"
same "$work/old-dip.json" "$work/new-dip.json" "simulate --json, 2 mm dip at 30 m"
python3 - "$work/old-export" "$work/new-export" <<'PY' || fail=1
import sys, os, subprocess
a, b = sys.argv[1:]
try:
    import polars as pl
except ImportError:
    pl = None
bad = 0
for f in sorted(os.listdir(a)):
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if f.endswith('.parquet') and pl is not None:
        da, db = pl.read_parquet(pa), pl.read_parquet(pb)
        ok = da.equals(db)
    elif f == 'metadata.json':
        ok = True  # holds the program version and time stamps of the export
    else:
        ok = open(pa, 'rb').read() == open(pb, 'rb').read()
    print(('same      ' if ok else 'DIFFERENT ') + 'export of the sample log: ' + f)
    bad += not ok
sys.exit(1 if bad else 0)
PY
for t in runs peaks fits; do
  for suffix in "" "-ch"; do
    f=$(ls "$work/old-tables$suffix" | grep "^$t" | head -1)
    # the runs table names each log's path: compare with the folder names made equal
    sed "s#$work/old-runs#RUNS#g" "$work/old-tables$suffix/$f" > "$work/o.csv"
    sed "s#$work/new-runs#RUNS#g" "$work/new-tables$suffix/$f" > "$work/n.csv"
    if [ "$t" = runs ]; then strip_run_specific_columns "$work/o.csv"; strip_run_specific_columns "$work/n.csv"; fi
    same "$work/o.csv" "$work/n.csv" "analyze${suffix:+ --from-channels} table $f"
  done
done

median() { sort -g | awk '{a[NR]=$1} END{print (NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2}'; }
secs() { python3 -c 'import json,sys; print(json.load(sys.stdin)["'"$1"'"])'; }
# long: a 200 m track, 100 m of travel (45 000 steps of 4 000 DOFs), a far field of tiny numbers
long=(--set track.length_m=200 --set vehicle.start_m=50 --set vehicle.end_m=150)
for r in $(seq "$rounds"); do
  for b in old new; do
    bin=${!b}
    "$bin" simulate --json | secs dof_steps_per_s >> "$work/$b-loop"
    "$bin" simulate --json "${long[@]}" | secs dof_steps_per_s >> "$work/$b-long"
    rm -f "$work/log.mcap"
    s=$(date +%s.%N); "$bin" simulate -o "$work/log.mcap" > /dev/null; e=$(date +%s.%N)
    echo "$e - $s" | bc >> "$work/$b-logged"
    s=$(date +%s.%N); "$bin" analyze "$work/old-runs" --from-channels -j 1 > /dev/null; e=$(date +%s.%N)
    echo "$e - $s" | bc >> "$work/$b-analyze"
  done
done
printf '\n%-42s %12s %12s %8s\n' "median of $rounds, alternating" old new new/old
for m in loop long logged analyze; do
  o=$(median < "$work/old-$m"); n=$(median < "$work/new-$m")
  case $m in
    loop) label="baseline time loop, DOF-steps/s";;
    long) label="200 m track time loop, DOF-steps/s";;
    logged) label="baseline logged to MCAP, wall s";;
    analyze) label="analyze --from-channels -j 1, wall s";;
  esac
  printf '%-42s %12.4g %12.4g %8.3f\n' "$label" "$o" "$n" "$(echo "$n / $o" | bc -l)"
done
exit $fail
