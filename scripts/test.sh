#!/usr/bin/env bash
# Every test: the Rust workspace's (`cargo test`), the C API's from a C
# program, the C++ example through CMake, then the Python package's,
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
  -L target/debug -lvfc_c -Wl,-rpath,"$PWD/target/debug" -lm -lpthread -o target/c/test_vfc
./target/c/test_vfc
if command -v valgrind >/dev/null 2>&1; then
  valgrind --quiet --leak-check=full --errors-for-leak-kinds=all --error-exitcode=9 ./target/c/test_vfc
fi

# C++: the library installed with its CMake package, examples/cpp built
# against it with find_package(vfc); its output is compared with `vfc run`'s
# by the Python tests. CMake comes from the distribution when it is missing.
if ! command -v cmake >/dev/null 2>&1; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    apt-get update -qq && apt-get install -y -qq cmake >/dev/null
  else
    echo "error: the C++ tests need cmake (apt-get install cmake)" >&2
    exit 1
  fi
fi
cmake -S bindings/c -B target/cmake/vfc -DVFC_LIBRARY="$PWD/target/debug/libvfc_c.so" >/dev/null
cmake --install target/cmake/vfc --prefix "$PWD/target/vfc-prefix" >/dev/null
cmake -S examples/cpp -B target/cmake/cpp -DCMAKE_PREFIX_PATH="$PWD/target/vfc-prefix" >/dev/null
cmake --build target/cmake/cpp >/dev/null
./target/cmake/cpp/teleop . > target/cpp-teleop.txt

venv=target/python-venv
python3 -m venv --clear "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet ./bindings/python pytest mujoco
VFC_REQUIRE_MUJOCO=1 VFC_CPP_TELEOP=target/cpp-teleop.txt \
  "$venv/bin/python" -m pytest -q bindings/python/tests
