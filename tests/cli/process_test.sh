#!/usr/bin/env bash
# Real-process reliability tests of the innik CLI (registered in
# tests/CMakeLists.txt; docs/reliability.md):
#
#   process_test.sh INNIK sigint|sigterm   a signal during `innik train` leaves a
#       checkpoint; --resume reaches the same weights and loss as an
#       uninterrupted run (one thread)
#   process_test.sh INNIK sigkill-save     SIGKILL at random moments of
#       `innik data --out` and `innik train --out` never leaves a damaged file
#   process_test.sh INNIK determinism      same seed and threads: same dataset
#       bytes, model weights and solutions
set -euo pipefail

innik="$1"
mode="$2"
work="$(mktemp -d "${TMPDIR:-/tmp}/innik-process-test-XXXXXX")"
trap 'rm -rf "$work"' EXIT

fail() {
  echo "FAIL ($mode): $*" >&2
  exit 1
}

# The tensor bytes of a model file (everything after the safetensors header):
# weights, permutations, prior and density. The header holds timings.
tensors() {
  local n
  n=$(od -An -t u8 -j0 -N8 "$1" | tr -d ' ')
  tail -c +$((n + 9)) "$1"
}

same_tensors() {
  cmp -s <(tensors "$1") <(tensors "$2")
}

# The last epoch's losses from `train --json` output.
final_losses() {
  grep -E '"(train_loss|val_loss)"' "$1" | tail -2
}

# A tiny run: 4000 training samples, 40 steps per epoch, about 0.1 s per epoch.
train_args=(train --dof 4 --hidden 16 --blocks 2 --samples 5000 --batch 100 --epochs 30
            --seed 5 --threads 1)

interrupt_and_resume() {
  local signal="$1"
  "$innik" "${train_args[@]}" --quiet --json --out "$work/straight.innik" > "$work/straight.json"

  "$innik" "${train_args[@]}" --out "$work/cut.innik" 2> "$work/cut.log" > /dev/null &
  local pid=$!
  # Signal it once training runs (the handlers are installed by then).
  for _ in $(seq 200); do
    grep -q 'epoch   3/' "$work/cut.log" 2>/dev/null && break
    sleep 0.05
  done
  kill -s "$signal" "$pid" 2>/dev/null || fail "the run ended before it could be interrupted"
  local status=0
  wait "$pid" || status=$?
  [[ $status -eq 130 ]] || fail "exit status $status after $signal, expected 130: $(cat "$work/cut.log")"
  grep -q 'continue with --resume' "$work/cut.log" || fail "no resume hint: $(cat "$work/cut.log")"
  [[ -s "$work/cut.innik.ckpt" ]] || fail "no checkpoint after $signal"
  [[ ! -e "$work/cut.innik" ]] || fail "a model was written although training stopped"
  local epochs_done
  epochs_done=$(grep -c '^epoch' "$work/cut.log" || true)
  (( epochs_done < 30 )) || fail "all epochs ran before $signal arrived"

  "$innik" "${train_args[@]}" --quiet --json --resume "$work/cut.innik.ckpt" \
    --out "$work/cut.innik" > "$work/resumed.json"
  same_tensors "$work/straight.innik" "$work/cut.innik" ||
    fail "resumed weights differ from the uninterrupted run's"
  [[ "$(final_losses "$work/straight.json")" == "$(final_losses "$work/resumed.json")" ]] ||
    fail "final losses differ: $(final_losses "$work/straight.json") vs $(final_losses "$work/resumed.json")"
  echo "$signal after $epochs_done of 30 epochs: checkpoint kept, resumed run identical"
}

# Runs `"$@"` and SIGKILLs it at a random moment between $1 and $2 ms,
# until 6 runs died that way (at most 16 runs); after every run `check` ($3) must pass. Sets
# `killed` and `in_write` (kills that left a temporary file behind, i.e.
# landed while the new file was being written).
kill_loop() {
  local from="$1" to="$2" check="$3" target="$4"
  shift 4
  killed=0
  in_write=0
  local runs=0
  while (( killed < 6 && runs < 16 )); do
    runs=$((runs + 1))
    "$@" > /dev/null 2>&1 &
    local pid=$!
    local ms=$(( from + RANDOM % (to - from + 1) ))
    sleep "$((ms / 1000)).$(printf '%03d' $((ms % 1000)))"
    if kill -9 "$pid" 2>/dev/null; then
      killed=$((killed + 1))
    else
      # It ended first (the machine is faster than measured): aim earlier.
      from=$(( from * 3 / 4 ))
      to=$(( ms > from ? ms : from ))
    fi
    wait "$pid" 2>/dev/null || true
    if compgen -G "$target.tmp.*" > /dev/null; then
      in_write=$((in_write + 1))
      rm -f "$target".tmp.*
    fi
    # A killed training may leave its checkpoint; a fresh run refuses to
    # delete it (issue 17), and this loop wants fresh runs.
    rm -f "$target.ckpt"
    "$check" || fail "after SIGKILL number $killed: $check failed"
  done
}

millis() { echo $(( $(date +%s%N) / 1000000 )); }

sigkill_save() {
  # A 2.9 MB dataset cache; the kills aim at the write at the end of the run.
  local data_args=(data --dof 4 --samples 60003 --seed 2 --threads 1)
  local t0 t1 t2
  t0=$(millis)
  "$innik" "${data_args[@]}" > /dev/null
  t1=$(millis)
  "$innik" "${data_args[@]}" --out "$work/reference.cache" > /dev/null
  t2=$(millis)
  cp "$work/reference.cache" "$work/data.cache"
  check_cache() { cmp -s "$work/reference.cache" "$work/data.cache"; }
  local from=$(( (t1 - t0) * 8 / 10 )) to=$(( (t2 - t1) * 95 / 100 ))
  kill_loop "$from" "$to" check_cache "$work/data.cache" \
    "$innik" "${data_args[@]}" --out "$work/data.cache"
  echo "data --out: $killed SIGKILLs at ${from}..${to} ms, $in_write during the write; cache intact every time"

  # A model rewritten by training runs killed at random; it must always load.
  local model_args=(train --dof 4 --hidden 16 --blocks 2 --samples 2000 --batch 100
                    --epochs 2 --threads 1 --quiet --out "$work/m.innik")
  t0=$(millis)
  "$innik" "${model_args[@]}"
  t1=$(millis)
  check_model() { "$innik" solve --model "$work/m.innik" --pose 1,0.5 -k 1 > /dev/null; }
  # Aimed at the end of the run, where the model is written.
  kill_loop $(( (t1 - t0) * 7 / 10 )) $(( (t1 - t0) * 105 / 100 )) check_model "$work/m.innik" "$innik" "${model_args[@]}"
  echo "train --out: $killed SIGKILLs, $in_write during the write; model loads every time"
}

determinism() {
  "$innik" data --dof 5 --samples 30000 --seed 9 --threads 1 --out "$work/a.cache" > /dev/null
  "$innik" data --dof 5 --samples 30000 --seed 9 --threads 1 --out "$work/b.cache" > /dev/null
  "$innik" data --dof 5 --samples 30000 --seed 9 --threads 2 --out "$work/c.cache" > /dev/null
  cmp "$work/a.cache" "$work/b.cache" || fail "same seed, different dataset bytes"
  cmp "$work/a.cache" "$work/c.cache" || fail "dataset bytes depend on the thread count"
  "$innik" data --dof 5 --samples 30000 --seed 10 --threads 1 --out "$work/d.cache" > /dev/null
  ! cmp -s "$work/a.cache" "$work/d.cache" || fail "another seed gave the same dataset"

  local args=(train --dof 4 --hidden 16 --blocks 2 --samples 3000 --batch 100 --epochs 3
              --threads 1 --quiet)
  "$innik" "${args[@]}" --seed 4 --out "$work/a.innik"
  "$innik" "${args[@]}" --seed 4 --out "$work/b.innik"
  "$innik" "${args[@]}" --seed 6 --out "$work/c.innik"
  same_tensors "$work/a.innik" "$work/b.innik" || fail "same seed, different model weights"
  ! same_tensors "$work/a.innik" "$work/c.innik" || fail "another seed gave the same weights"

  solve() {
    "$innik" solve --model "$work/a.innik" --pose 1.2,0.4 -k 8 --seed "$1" --json |
      grep -v '"seconds"'
  }
  [[ "$(solve 3)" == "$(solve 3)" ]] || fail "same seed, different solutions"
  [[ "$(solve 3)" != "$(solve 4)" ]] || fail "another seed gave the same solutions"
  echo "dataset, model weights and solutions identical for the same seed"
}

case "$mode" in
  sigint) interrupt_and_resume INT ;;
  sigterm) interrupt_and_resume TERM ;;
  sigkill-save) sigkill_save ;;
  determinism) determinism ;;
  *) fail "unknown mode" ;;
esac
