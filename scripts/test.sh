#!/usr/bin/env bash
# Every test: the Rust workspace's (`cargo test`), then the Python package's,
# built and installed into a fresh virtual environment with MuJoCo (its
# physics tests run the arm of examples/mujoco).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test

venv=target/python-venv
python3 -m venv --clear "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet ./bindings/python pytest mujoco
VFC_REQUIRE_MUJOCO=1 "$venv/bin/python" -m pytest -q bindings/python/tests
