#!/usr/bin/env bash
# Validation loss against wall time for Adam, NLopt L-BFGS alone and
# Adam -> L-BFGS at the same time budget, 4-DOF INN 2 (expost), on few enough
# samples that an Adam epoch (one history entry) takes seconds.
# The three runs go side by side (one thread each), so that whatever else
# loads the machine loads them alike.
#   bench/optimizer_compare.sh [SECONDS] [HIDDEN] [SAMPLES] [HYBRID_ADAM_EPOCHS]
#   (defaults 240 128 131072 8: the hybrid runs Adam for that many epochs,
#   about half the budget, then L-BFGS rounds)
# Writes build/experiments/optimizers/*.{json,innik}, prints a markdown table
# and draws docs/pictures/optimizers.svg with `innik plot training`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
innik="${INNIK:-$here/build/apps/innik}"
budget="${1:-240}" hidden="${2:-128}" samples="${3:-131072}" hybrid_epochs="${4:-8}"
out="$here/build/experiments/optimizers"
mkdir -p "$out"
common=(--dof 4 --method expost --hidden "$hidden" --samples "$samples" --threads 1 --quiet --json
        --max-seconds "$budget")
"$innik" train "${common[@]}" --optimizer adam --epochs 100 --out "$out/adam.innik" \
  > "$out/adam.json" &
"$innik" train "${common[@]}" --optimizer nlopt:lbfgs --nlopt-rounds 100 --out "$out/lbfgs.innik" \
  > "$out/lbfgs.json" &
"$innik" train "${common[@]}" --optimizer adam+nlopt:lbfgs --epochs "$hybrid_epochs" --nlopt-rounds 100 \
  --out "$out/adam-lbfgs.innik" > "$out/adam-lbfgs.json" &
wait
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
print("| optimizer | entries (epochs or rounds) | val loss after each, with wall time (s) | final val loss | termination |")
print("|---|---|---|---|---|")
for name in ["adam", "lbfgs", "adam-lbfgs"]:
    j = json.load(open(f"{out}/{name}.json"))
    h = j["history"]
    pts = ", ".join(f"{e['val_loss']:.4f}@{e['seconds']:.0f}{'*' if e.get('partial') else ''}" for e in h)
    final = h[-1]["val_loss"] if h else float("nan")
    print(f"| {name} | {len(h)} | {pts} | {final:.4f} | {j['termination']} |")
print("\n(* = the partial epoch the time budget cut short)")
PY
if "$innik" plot training --help > /dev/null 2>&1; then
  mkdir -p "$here/docs/pictures"
  "$innik" plot training --model "$out/adam.innik" --model "$out/lbfgs.innik" \
    --model "$out/adam-lbfgs.innik" --label Adam --label "NLopt L-BFGS" \
    --label "Adam -> L-BFGS" --x seconds --log-y \
    --title "4-DOF INN 2, ${hidden} wide, ${samples} samples: validation loss against wall time" \
    --out "$here/docs/pictures/optimizers.svg"
  echo "wrote docs/pictures/optimizers.svg"
fi
