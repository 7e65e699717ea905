#!/usr/bin/env bash
# Fingerprints of every bundled scenario's outputs: one line per scenario
# with the SHA-256 of run.mcap, of timeseries.csv + wheels.csv and of summary.json with
# its wall-clock fields (wall_s, realtime_factor) and the MCAP size removed
# (the MCAP has its own fingerprint). A change that
# must not move the physics (a refactor) leaves this list byte-identical:
#
#   scripts/golden-outputs.sh > before.txt   # on the old commit
#   scripts/golden-outputs.sh > after.txt    # on the new one
#   diff before.txt after.txt
#
# Needs a release build (it builds one) and python3 for the JSON filter.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/terrasim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for s in scenarios/*.toml; do
  name=$(basename "$s" .toml)
  out="$work/$name"
  if ! "$bin" run "$s" --out "$out" --csv --no-plots >"$work/log" 2>&1; then
    echo "$name FAILED: $(tail -1 "$work/log")"
    continue
  fi
  mcap=$(sha256sum "$out/run.mcap" | cut -c1-16)
  csv=$(cat "$out/timeseries.csv" "$out/wheels.csv" | sha256sum | cut -c1-16)
  summary=$(python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("wall_s", "realtime_factor", "mcap_bytes"):
    d.pop(k, None)
print(json.dumps(d, sort_keys=True))' "$out/summary.json" | sha256sum | cut -c1-16)
  echo "$name mcap=$mcap csv=$csv summary=$summary"
done
