#!/usr/bin/env bash
# Run every study and publish its report (report.md, result.json, figures; not the case
# cache) into docs/studies/<id>/, then regenerate docs/studies.md from them.
# Usage: bash scripts/publish_studies.sh [extra `lar study run` options, e.g. --seeds 5]
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 101 ))}
.venv/bin/lar study run --all --out runs/studies "$@"
for d in runs/studies/*/; do
  id=$(basename "$d")
  [ -f "$d/result.json" ] || continue
  rm -rf "docs/studies/$id" && mkdir -p "docs/studies/$id"
  cp "$d"/report.md "$d"/result.json "docs/studies/$id/"
  find "$d" -maxdepth 1 -name '*.png' -exec cp {} "docs/studies/$id/" \;
done
.venv/bin/lar study index --runs docs/studies --to docs/studies.md
