#!/usr/bin/env bash
# ship_policy.sh — turns a training checkpoint into a shipped policy directory: the actor
# (TorchScript, ONNX, JSON sidecar), the run's config, the evaluation report of both protocols on
# the four terrains (three fallen postures + standing), a sim2sim table (Bullet against MuJoCo) and
# the Protocol B rollout of a prone start on the 15° slope for the viewer's filmstrip.
#
#   scripts/ship_policy.sh CHECKPOINT DEST [SEEDS TRIALS SIM2SIM_TRIALS]
#
# Defaults: 3 seeds × 32 trials per cell (issue 20's acceptance), 8 trials per cell for sim2sim.
# Everything runs with the evaluator's defaults (DR on, no pushes, no training aid). DEST must not
# exist: a shipped policy is never overwritten in place (write a new one, compare, then move it).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
UNIRELO="${UNIRELO:-$ROOT/build/bin/unirelo}"
THREADS="${THREADS:-1}"
if [[ $# -lt 2 || $# -gt 5 ]]; then
  echo "usage: $0 CHECKPOINT DEST [SEEDS TRIALS SIM2SIM_TRIALS]" >&2
  exit 2
fi
CKPT="$1"; DEST="$2"; SEEDS="${3:-3}"; TRIALS="${4:-32}"; S2S="${5:-8}"
for n in "$SEEDS" "$TRIALS" "$S2S"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "$0: seeds and trials must be positive integers (got '$n')" >&2; exit 2; }
done
[[ -s "$CKPT" ]] || { echo "$0: checkpoint '$CKPT' does not exist or is empty" >&2; exit 2; }
[[ -x "$UNIRELO" ]] || { echo "$0: '$UNIRELO' is not built (cmake --build build --target unirelo_cli)" >&2; exit 2; }
[[ ! -e "$DEST" ]] || { echo "$0: '$DEST' exists; ship into a new directory" >&2; exit 2; }

mkdir -p "$DEST"
echo "== exporting $CKPT -> $DEST"
"$UNIRELO" export --checkpoint "$CKPT" --out "$DEST"
RUN_DIR="$(dirname "$CKPT")"
[[ -s "$RUN_DIR/config.yaml" ]] && cp "$RUN_DIR/config.yaml" "$DEST/config.yaml"

TERRAINS=flat,gravel,slope10,slope15
POSTURES=prone,supine,side,standing
echo "== evaluating: both protocols, $TERRAINS, $POSTURES, $SEEDS seeds x $TRIALS trials"
"$UNIRELO" eval --policy "shipped=$DEST/policy.pt" --protocol both --terrains "$TERRAINS" \
    --postures "$POSTURES" --seeds "$SEEDS" --trials "$TRIALS" --horizon 10 --threads "$THREADS" \
    --no-figures --out "$DEST/eval"

echo "== sim2sim: Bullet and MuJoCo, 1 seed x $S2S trials"
"$UNIRELO" eval --policy "shipped=$DEST/policy.pt" --protocol both --terrains "$TERRAINS" \
    --postures "$POSTURES" --seeds 1 --trials "$S2S" --horizon 10 --threads "$THREADS" \
    --no-figures --sim both --out "$DEST/sim2sim"

echo "== Protocol B rollout: prone on the 15° slope (for examples/viewer/tools/filmstrip.cjs)"
"$UNIRELO" rollout --policy "$DEST/policy.pt" --terrain slope15 --posture prone --command \
    --seconds 10 --trial 0 --out "$DEST/eval/prone_slope15_command.rollout"
echo "== shipped: $DEST (report: $DEST/eval/report.md, sim2sim: $DEST/sim2sim/sim2sim.md)"
