# A tiny external project: finds the installed trinocular and links it.
cmake_minimum_required(VERSION 3.25)
project(trinocular_consumer LANGUAGES C)
find_package(trinocular 0.2 REQUIRED CONFIG)
add_executable(consumer_shared main.c)
target_link_libraries(consumer_shared PRIVATE trinocular::trinocular)
add_executable(consumer_static main.c)
target_link_libraries(consumer_static PRIVATE trinocular::trinocular_static)
