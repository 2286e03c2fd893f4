#!/usr/bin/env bash
# The C API's per-cycle cost for the 7-joint teleoperation set, then the Rust
# figure it is measured against (`vfc bench --only controller-teleop7`), one
# after the other in the same run. Not a test: timings vary with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --release -p vfc-c -p vfc-cli
mkdir -p target/c
cc -O2 -std=c11 -Wall -Wextra -Werror -I bindings/c/include bindings/c/tests/bench_vfc.c \
  -L target/release -lvfc_c -Wl,-rpath,"$PWD/target/release" -lm -o target/c/bench_vfc
./target/c/bench_vfc
./target/release/vfc bench --only controller-teleop7 | head -2
