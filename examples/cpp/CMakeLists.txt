# The C++ teleoperation loop, built against an installed vfc:
#   cmake -S examples/cpp -B build/cpp -DCMAKE_PREFIX_PATH=/opt/vfc && cmake --build build/cpp
cmake_minimum_required(VERSION 3.16)
project(vfc_teleop LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(vfc 0.1 REQUIRED)
add_executable(teleop teleop.cpp)
target_compile_options(teleop PRIVATE -Wall -Wextra -Werror)
target_link_libraries(teleop PRIVATE vfc::vfc)
