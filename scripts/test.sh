#!/usr/bin/env bash
# Every test: the Rust workspace's (`cargo test`), the C API's from a C
# program, then the Python package's,
# built and installed into a fresh virtual environment with MuJoCo (its
# physics tests run the arm of examples/mujoco).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test

# The C API from C: the library, a test program built with the machine's C
# compiler, run, and run again under valgrind's memcheck when it is there.
cargo build --quiet -p vfc-c
mkdir -p target/c
cc -std=c11 -Wall -Wextra -Werror -I bindings/c/include bindings/c/tests/test_vfc.c \
  -L target/debug -lvfc_c -Wl,-rpath,"$PWD/target/debug" -lm -o target/c/test_vfc
./target/c/test_vfc
if command -v valgrind >/dev/null 2>&1; then
  valgrind --quiet --leak-check=full --errors-for-leak-kinds=all --error-exitcode=9 ./target/c/test_vfc
fi

venv=target/python-venv
python3 -m venv --clear "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet ./bindings/python pytest mujoco
VFC_REQUIRE_MUJOCO=1 "$venv/bin/python" -m pytest -q bindings/python/tests
