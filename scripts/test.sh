#!/usr/bin/env bash
# Install what is needed, then run the whole test suite (real nodes over Fast DDS on loopback).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 1 ))}  # 1..100: loopback ports clear of the ephemeral range
.venv/bin/ruff check src tests scripts
.venv/bin/mypy --config-file setup.cfg  # the files listed in setup.cfg [mypy]
.venv/bin/python -m pytest -q "$@"
