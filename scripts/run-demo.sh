#!/usr/bin/env bash
# The main job. Installs and builds what is missing, then empties a simulated bin through the
# real processes (pelletctl demo: pelletcell-sim + pelletcelld) and prints the report; the run
# directory (default run/demo) keeps report.json, truth.json, a PLY cloud and a PNG picture per
# scan, events.jsonl and both processes' logs. See docs/demo.md.
# Arguments (those of pelletctl demo): [--config cell.yaml] [--pellets N] [--seed S] [--out DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$here/build}"
"$here/scripts/setup.sh"
pelletctl="$build_dir/tools/pelletctl/pelletctl"

if [[ -x "$build_dir/daemon/pelletcelld" && -x "$build_dir/sim_hal/cell_server/pelletcell-sim" ]]; then
  # Without --out the run goes to run/demo of the checkout, wherever the script is called from.
  [[ " $* " == *" --out "* || " $* " == *" --out="* ]] || set -- "$@" --out "$here/run/demo"
  exec "$pelletctl" demo "$@"
fi

# Fallback while the daemon or the simulator process is not built: one scan-and-detect cycle of
# the pipeline (pile -> simulated scan -> assembly -> detection and pick plan).
echo "run-demo: pelletcelld or pelletcell-sim is not built; running one scan-and-detect cycle instead" >&2
pellets=30 seed=1 out="$here/run/demo"
while (($#)); do
  case "$1" in
    --pellets) pellets="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --config) shift 2 ;;
    *) echo "run-demo: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
echo "== pile: $pellets pellets, seed $seed"
"$pelletctl" sim-scene --seed "$seed" --pellets "$pellets" -o "$out/scene.json" 2>&1
echo "== scan"
"$pelletctl" sim-scan "$out/scene.json" -o "$out/cloud.ply" 2>&1
echo "== detect"
"$pelletctl" detect --cloud "$out/cloud.ply" --json > "$out/detections.json"
echo "== report: $out (scene.json = truth, cloud.ply, detections.json)"
