#!/usr/bin/env bash
# Runs every Google Benchmark program once and writes one JSON file with all
# their results (plus the machine's context) for docs/performance.md:
#   bench/run-all.sh [OUT.json]        (default bench/results/latest.json)
# Environment: MIN_TIME (default 0.5 s per benchmark), INNIK_BENCH_MODEL.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/bench/results/latest.json}"
min_time="${MIN_TIME:-0.5}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for b in inn train refine solve kinematics; do
  echo "running innik_${b}_bench" >&2
  "$here/build/bench/innik_${b}_bench" --benchmark_min_time="$min_time" \
    --benchmark_format=json --benchmark_out="$tmp/$b.json" --benchmark_out_format=json > /dev/null
done
mkdir -p "$(dirname "$out")"
python3 - "$tmp" "$out" <<'PY'
import json, os, platform, subprocess, sys
tmp, out = sys.argv[1], sys.argv[2]
runs = {}
for name in ["inn", "train", "refine", "solve", "kinematics"]:
    with open(os.path.join(tmp, name + ".json")) as f:
        runs[name] = json.load(f)
def cmd(*a):
    try:
        return subprocess.run(a, capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""
machine = {
    "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?"),
    "cores": os.cpu_count(),
    "kernel": platform.release(),
    "compiler": cmd("c++", "--version").splitlines()[0] if cmd("c++", "--version") else "?",
    "load_average_at_end": os.getloadavg(),
}
tmp_out = out + ".tmp"
with open(tmp_out, "w") as f:
    json.dump({"machine": machine, "benchmarks": runs}, f, indent=1)
os.replace(tmp_out, out)
print("wrote", out)
PY
