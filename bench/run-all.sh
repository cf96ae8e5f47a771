#!/usr/bin/env bash
# Runs every Google Benchmark program once and writes one JSON file with all
# their results (plus the machine's context) for docs/performance.md:
#   bench/run-all.sh [OUT.json]        (default bench/results/latest.json)
# Environment: MIN_TIME (default 0.5 s per benchmark). The solve benchmarks run
# twice: on the default model (32 wide) and on models/planar4-expost.innik (128).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/bench/results/latest.json}"
min_time="${MIN_TIME:-0.5}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
run() {  # name program [env...]
  echo "running $2" >&2
  env "${@:3}" "$here/build/bench/$2" --benchmark_min_time="$min_time" \
    --benchmark_out="$tmp/$1.json" --benchmark_out_format=json > /dev/null
}
run inn innik_inn_bench
run train innik_train_bench
run refine innik_refine_bench
run solve innik_solve_bench                       # the default model, 32 wide
run solve_w128 innik_solve_bench INNIK_BENCH_MODEL="$here/models/planar4-expost.innik"
run kinematics innik_kinematics_bench
mkdir -p "$(dirname "$out")"
python3 - "$tmp" "$out" <<'PY'
import json, os, platform, subprocess, sys
tmp, out = sys.argv[1], sys.argv[2]
runs = {}
for name in ["inn", "train", "refine", "solve", "solve_w128", "kinematics"]:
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
