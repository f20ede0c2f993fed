#!/usr/bin/env bash
# Install what is needed, then run the main job on the default scenario: the multi-node
# ROS 2 graph (plant, GPS, winch drives, field PID controller) in lockstep, recorded to a bag.
# Extra arguments go to `lar run` (e.g. --duration 10).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# a new run folder (and its bag, RUN_DIR/bag) each time, also for two runs started in the
# same second: the job can be run again and again; nothing recorded is replaced
mkdir -p runs
run_dir=$(mktemp -d "runs/default-$(date +%Y%m%d-%H%M%S)-XXXX")
.venv/bin/lar run symmetric --clock lockstep --duration 60 --run-dir "$run_dir" --record "$@"
