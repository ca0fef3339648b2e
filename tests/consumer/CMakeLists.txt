# A downstream project: find_package(ribbonlap) after cmake --install (tests/install_check.sh builds it).
cmake_minimum_required(VERSION 3.20)
project(consumer C)
find_package(ribbonlap REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE ribbonlap::ribbonlap m)
