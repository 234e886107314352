#!/usr/bin/env bash
# Remakes the README's figures (docs/*.png) from fresh runs of the shipped
# experiments on the simulated clock and the iLQG benchmark.
#   tools/make_figures.sh [BIN_DIR]     (default build/bin; after deploy/amc build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/bin}"
out="$root/build/experiments"
plot=(/usr/bin/python3 "$root/tools/plot_experiment.py")
mkdir -p "$out" "$root/docs"
run() { "$bin/amc-experiment" "$root/config/scenarios/$1.toml" --out "$out/${2:-$1}" --config-dir "$root/config" \
          --robot "$root/config/robots/rezero.toml" "${@:3}"; }
run experiment1
run experiment2
run far_setpoint
run model_mismatch
run model_mismatch model_mismatch_without --no-estimation
# The same scenarios on the MuJoCo plant (README "Running on MuJoCo").
run push_recovery
for s in experiment1 experiment2 push_recovery; do run "$s" "${s}_mujoco" --plant mujoco; done
"$bin/amc-bench" --json --repeats 3 >"$out/bench.json"
# Fig. 3-5 of the paper: the return from 3 m (the last place push, at 38 s).
"${plot[@]}" "$out/experiment1" --out "$root/docs" --small --prefix experiment1 --window 37.5 46
"${plot[@]}" "$out/experiment1" --out "$out/experiment1/whole" --small --prefix experiment1
cp "$out/experiment1/whole/experiment1_timeline.png" "$root/docs/experiment1_timeline.png"
"${plot[@]}" "$out/experiment2" --out "$root/docs" --small --prefix experiment2
"${plot[@]}" "$out/far_setpoint" --out "$root/docs" --small --prefix far_setpoint --bench "$out/bench.json"
mv "$root/docs/far_setpoint_runtime_shares.png" "$root/docs/runtime_shares.png"
/usr/bin/python3 "$root/tools/plot_estimation.py" "$out/model_mismatch" "$out/model_mismatch_without" --out "$root/docs"
/usr/bin/python3 "$root/tools/plot_plants.py" --out "$root/docs/mujoco_vs_model.png" \
  experiment1 "$out/experiment1" "$out/experiment1_mujoco" experiment2 "$out/experiment2" "$out/experiment2_mujoco" \
  push_recovery "$out/push_recovery" "$out/push_recovery_mujoco"
rm -f "$root/docs/experiment2_horizon.png" "$root/docs/experiment2_gains.png" "$root/docs/"*_task_timeline.png
ls -l "$root/docs"
