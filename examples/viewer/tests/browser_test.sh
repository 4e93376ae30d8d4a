#!/usr/bin/env bash
# browser_test.sh UNIRELO SITE_DIR NPM_DIR WORK_DIR — ctest driver of browser_test.cjs: records a
# small evaluation (and one loose rollout, and a 4-row training log), then runs the page in headless
# Chromium. Exit 77 (ctest: skipped) only when node or chromium is not installed.
set -euo pipefail
UNIRELO=$1 SITE=$2 NPM=$3 WORK=$4
NODE=$(command -v node || true)
CHROMIUM=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
if [ -z "$NODE" ]; then echo "SKIPPED: node is not installed (scripts/install_deps.sh installs nodejs)"; exit 77; fi
if [ -z "$CHROMIUM" ]; then echo "SKIPPED: chromium is not installed (scripts/install_deps.sh installs it)"; exit 77; fi
if [ ! -f "$SITE/app.js" ] || [ ! -d "$NPM/node_modules/puppeteer-core" ]; then
  echo "FAIL: the viewer page is not built ($SITE/app.js); build the target unirelo_viewer_site (needs npm)"; exit 1
fi
rm -rf "$WORK"
mkdir -p "$WORK/rec/run" "$WORK/rec/single"
"$UNIRELO" eval -p zero --protocol zero --terrains gravel,slope10 --postures prone --seeds 1 --trials 1 \
  --horizon 2 --threads 1 --no-figures --record "$WORK/rec" --out "$WORK/eval" > "$WORK/eval.log" 2>&1 \
  || { cat "$WORK/eval.log"; exit 1; }
"$UNIRELO" rollout --policy zero --terrain flat --posture standing --seconds 1 --out "$WORK/rec/single/standing.rollout"
printf 'iteration,env_steps,mean_return,mean_alpha,gate_frame,gate_seq,gate_gait,r_total,loss_policy\n1,100,0.1,0.2,0.5,0.3,0.2,0.1,0.01\n2,200,0.2,0.3,0.4,0.4,0.2,0.2,0.02\n3,300,0.4,0.35,0.3,0.5,0.2,0.3,0.01\n4,400,0.5,0.5,0.2,0.5,0.3,0.35,0.02\n' \
  > "$WORK/rec/run/train_log.csv"
cd "$NPM"
CHROMIUM="$CHROMIUM" "$NODE" browser_test.cjs "$UNIRELO" "$WORK/rec" "$WORK"
