#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds PSOS and runs the main job on the shipped default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
exec build/psos simulate configs/standard_case.json "$@"
