#!/usr/bin/env bash
# record_walks.sh — records a policy's walks under a set of commands and turns them into reference
# clips for the gait discriminator (docs/motions.md, "Clips from our own rollouts").
#
#   bash scripts/record_walks.sh POLICY.pt OUT_DIR [BASE_SEED]
#
# For each command of the list below: one Protocol B standing trial of 10 s under the evaluator's
# defaults (Bullet, DR on, no pushes, no assist; `unirelo rollout`), then scripts/rollout_to_clip.py
# from 1 s to the end. A trial that fell (--no-fall), or whose base moved slower than a third of the
# commanded planar speed (at least 0.05 m/s), is refused by rollout_to_clip.py and left out: it is
# printed, not written. The manifest lines of the clips written go to OUT_DIR/walks.txt; the rollouts stay in
# OUT_DIR/rollouts/ so the walks can be looked at (`unirelo view`) and measured
# (scripts/rollout_gait.py). Run from the repository root after building `unirelo`; PYTHON names
# the interpreter (default python3, which needs numpy), UNIRELO_CLI the binary.
set -euo pipefail

if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: bash scripts/record_walks.sh POLICY.pt OUT_DIR [BASE_SEED]" >&2
  exit 2
fi
policy=$1
out=$2
seed=${3:-101}
cli=${UNIRELO_CLI:-build/bin/unirelo}
py=${PYTHON:-python3}
[[ -f "$policy" ]] || { echo "record_walks.sh: policy '$policy' not found" >&2; exit 2; }
[[ -x "$cli" ]] || { echo "record_walks.sh: '$cli' is not built (set UNIRELO_CLI or build unirelo_cli)" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "record_walks.sh: BASE_SEED '$seed' is not a non-negative integer" >&2; exit 2; }
"$py" -c "import numpy" 2>/dev/null || { echo "record_walks.sh: '$py' has no numpy (Debian: python3-numpy; or set PYTHON)" >&2; exit 2; }
mkdir -p "$out/rollouts"
: > "$out/walks.txt"

# tag  forward [m/s]  lateral [m/s]  yaw rate [rad/s]: unitree_rl_gym's G1 ranges, inside ours
commands=(
  "fwd25 0.25 0 0"
  "fwd50 0.5 0 0"
  "fwd80 0.8 0 0"
  "back30 -0.3 0 0"
  "left30 0 0.3 0"
  "right30 0 -0.3 0"
  "turnl 0.2 0 0.5"
  "turnr 0.2 0 -0.5"
)
written=0
for c in "${commands[@]}"; do
  read -r tag vx vy wz <<<"$c"
  r="$out/rollouts/walk_$tag.rollout"
  "$cli" rollout --policy "p=$policy" --posture standing --command --forward-cmd "$vx" --lateral-cmd "$vy" \
    --yaw-cmd "$wz" --seed "$seed" --trial 0 --out "$r" >/dev/null
  min=$("$py" -c "import math; print(f\"{max(0.05, math.hypot($vx, $vy) / 3):.3f}\")")
  if line=$("$py" scripts/rollout_to_clip.py "$r" "$out/walk_$tag.csv" --from 1 --min-speed "$min" --no-fall 2>&1); then
    echo "$line" | tail -n 1 >>"$out/walks.txt"
    written=$((written + 1))
    echo "walk_$tag: written ($vx, $vy, $wz)"
  else
    echo "walk_$tag: left out: $line"
  fi
done
echo "$written of ${#commands[@]} walks written; manifest lines in $out/walks.txt"
