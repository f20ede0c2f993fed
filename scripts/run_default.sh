#!/usr/bin/env bash
# Install what is needed, then run the main job on the default scenario: the multi-node
# ROS 2 graph (plant, GPS, winch drives, field PID controller) in lockstep, recorded to a bag.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# a new run folder and bag each time (the job can be run again; nothing recorded is replaced)
stamp=$(date +%Y%m%d-%H%M%S)
.venv/bin/lar run symmetric --clock lockstep --duration 60 --run-dir "runs/default-$stamp" \
  --record "runs/default-$stamp/bag" "$@"
