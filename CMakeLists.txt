cmake_minimum_required(VERSION 3.20)
project(ribbonlap VERSION 0.1.0 DESCRIPTION "Minimum lap time of a racing motorcycle on a 3D ribbon road"
        LANGUAGES C CXX)

# ---- options ----
option(RBL_WERROR "Treat compiler warnings as errors" OFF)
option(RBL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RBL_FUZZ "Build the libFuzzer harnesses (clang) and the fuzz target, everything under ASan+UBSan" OFF)
option(RBL_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(RBL_BUILD_CLI "Build the ribbonlap command-line program" ON)
option(RBL_LTO "Link-time optimisation in Release builds" ON)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Link-time optimisation (Release): the inner stage's passes call the envelope (vehicle/) at every station, and
# across modules those calls cannot be inlined otherwise. The answers are the same bits (-ffp-contract=off, no
# reassociation); a station-grid lap on Mugello takes 6 / 8 / 17 % fewer instructions at Levels 0 / 1 / 2.
# Off with RBL_LTO=OFF, and in other build types and the sanitizer build.
if(RBL_LTO AND NOT RBL_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT RBL_LTO_SUPPORTED OUTPUT RBL_LTO_MESSAGE LANGUAGES C CXX)
  if(RBL_LTO_SUPPORTED)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "ribbonlap: no link-time optimisation (${RBL_LTO_MESSAGE})")
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RibbonlapDependencies)
include(RibbonlapWarnings)
include(GNUInstallDirs)

# ---- the version header (RBL_VERSION_*), generated from the project version; base/ compiles rbl_version() ----
set(RBL_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
configure_file(cmake/rbl_version.h.in ${RBL_GENERATED_DIR}/rbl_version.h @ONLY)

# ---- the one public header, <ribbonlap/ribbonlap.h>: the facade of sim/rbl_api.c, with the version macros ----
set(RBL_PUBLIC_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
configure_file(sim/ribbonlap.h.in ${RBL_PUBLIC_INCLUDE_DIR}/ribbonlap/ribbonlap.h @ONLY)

# ---- the modules, as layers: base <- road, vehicle <- profile <- sim ----
add_subdirectory(base)
add_subdirectory(road)
add_subdirectory(vehicle)
add_subdirectory(profile)
add_subdirectory(sim)

# ---- one installable library from all module objects ----
add_library(ribbonlap_lib SHARED
  $<TARGET_OBJECTS:rbl_base> $<TARGET_OBJECTS:rbl_road> $<TARGET_OBJECTS:rbl_vehicle>
  $<TARGET_OBJECTS:rbl_profile> $<TARGET_OBJECTS:rbl_sim>)
add_library(ribbonlap::ribbonlap ALIAS ribbonlap_lib)
set_target_properties(ribbonlap_lib PROPERTIES OUTPUT_NAME ribbonlap VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME ribbonlap LINKER_LANGUAGE CXX)
target_link_libraries(ribbonlap_lib PRIVATE rbl_deps_all)
# only the facade is exported (cmake/ribbonlap.map): the modules' functions, and the C++ of Eigen and FCL
# inside, stay internal, so the ABI is what <ribbonlap/ribbonlap.h> declares and nothing else
target_link_options(ribbonlap_lib PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/ribbonlap.map")
set_property(TARGET ribbonlap_lib APPEND PROPERTY LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/ribbonlap.map)
# consumers include <ribbonlap/ribbonlap.h>: from the build tree, or from the installed tree
target_include_directories(ribbonlap_lib INTERFACE $<BUILD_INTERFACE:${RBL_PUBLIC_INCLUDE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# the plugins (libribbonlap-<name>.so) come with the library and the CLI: built whenever they are
get_property(RBL_PLUGIN_TARGETS GLOBAL PROPERTY RBL_PLUGINS)
add_dependencies(ribbonlap_lib ${RBL_PLUGIN_TARGETS})
if(TARGET ribbonlap_cli)
  add_dependencies(ribbonlap_cli ${RBL_PLUGIN_TARGETS})
endif()

# ---- the installed tree, the CMake and pkg-config packages ----
include(RibbonlapPackaging)
include(RibbonlapDocs)

if(RBL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
