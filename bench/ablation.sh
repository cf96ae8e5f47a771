#!/usr/bin/env bash
# The latent density ablation of docs/densities.md: `innik ablate` once per
# DOF (each run stays under the project's 10-minute limit per command) over
# the committed models, one markdown table on stdout, fit details on stderr.
#   bench/ablation.sh [POSES]      (POSES defaults to 1000; about 12 minutes
#                                   on a shared 2-vCPU machine, mostly EM)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
innik="${INNIK:-$here/build/apps/innik}"
poses="${1:-1000}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for dof in 4 5 6; do
  "$innik" ablate --dof "$dof" --poses "$poses" --models-dir "$here/models" > "$tmp/$dof.md"
done
head -n 4 "$tmp/4.md"
for dof in 4 5 6; do tail -n +5 "$tmp/$dof.md"; done
