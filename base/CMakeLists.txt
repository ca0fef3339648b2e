rbl_module(rbl_base
  SOURCES rbl_status.c rbl_csv.c rbl_range.c rbl_spline.c rbl_arena.c rbl_yaml.c rbl_json.c rbl_time.c rbl_version.c
          rbl_output.c
  HEADERS rbl_math.h rbl_status.h rbl_csv.h rbl_range.h rbl_spline.h rbl_arena.h rbl_yaml.h rbl_json.h rbl_time.h
          rbl_output.h
  DEPS PkgConfig::CYAML PkgConfig::YAML ${RBL_MATH_LIB})
# rbl_version.h is generated from the project version (root CMakeLists.txt, cmake/rbl_version.h.in)
target_include_directories(rbl_base PUBLIC ${RBL_GENERATED_DIR})
