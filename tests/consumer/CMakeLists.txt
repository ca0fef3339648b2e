# Downstream programs of the installed library: find_package(ribbonlap) and ribbonlap::ribbonlap, in C11 and
# in C++17 (tests/install_check.sh builds this project against a temporary install prefix; the same
# sources are also built with pkg-config there).
cmake_minimum_required(VERSION 3.20)
project(ribbonlap_consumer C CXX)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
find_package(ribbonlap REQUIRED)
message(STATUS "ribbonlap ${ribbonlap_VERSION} from ${ribbonlap_DIR}")
add_executable(lap_c lap.c)
add_executable(lap_cpp lap.cpp)
foreach(t lap_c lap_cpp)
  target_link_libraries(${t} PRIVATE ribbonlap::ribbonlap)
  target_compile_options(${t} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endforeach()
