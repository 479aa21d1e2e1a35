# Building an external program against the installed trinocular with CMake:
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-example
# (tests/consumer/run.cmake builds it this way and runs both binaries.)
cmake_minimum_required(VERSION 3.25)
project(trinocular_example LANGUAGES C)
find_package(trinocular 0.2 REQUIRED CONFIG)
add_executable(consumer_shared main.c)
target_link_libraries(consumer_shared PRIVATE trinocular::trinocular m)
add_executable(consumer_static main.c)
target_link_libraries(consumer_static PRIVATE trinocular::trinocular_static m)
