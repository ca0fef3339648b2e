# Warnings, determinism and sanitizers for every ribbonlap target, through one interface target.
add_library(rbl_flags INTERFACE)
# -fno-math-errno: sqrt becomes the one instruction without the branch to libm that sets errno (nothing reads a
# math function's errno); the values are the same bits, and the envelope's hot paths keep their registers.
target_compile_options(rbl_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wvla -ffp-contract=off -fno-math-errno
  $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes -Wmissing-prototypes>)
if(RBL_WERROR)
  target_compile_options(rbl_flags INTERFACE -Werror)
endif()
if(RBL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RBL_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  target_compile_options(rbl_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer -g)
  target_link_options(rbl_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all)
elseif(RBL_SANITIZE)
  target_compile_options(rbl_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
  target_link_options(rbl_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# rbl_module(<name> SOURCES ... HEADERS ... DEPS ...): one static library per module; DEPS are the
# modules below it and the third-party targets it may use. The headers are the module's interface to the
# other modules, internal to the library (the installed API is <ribbonlap/ribbonlap.h>, sim/ribbonlap.h.in).
function(rbl_module name)
  cmake_parse_arguments(M "" "" "SOURCES;HEADERS;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES} ${M_HEADERS})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE rbl_flags)
endfunction()

# rbl_plugin(<name> <sources...> <libraries...>): libribbonlap-<name>.so, a module opened with dlopen by
# base/rbl_plugin.c, built beside libribbonlap.so (RBL_PLUGIN_OUTPUT_DIR) and installed with it. It links
# the heavy libraries and nothing of ribbonlap's.
set(RBL_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR})
function(rbl_plugin name source)
  add_library(ribbonlap_${name} MODULE ${source})
  set_target_properties(ribbonlap_${name} PROPERTIES OUTPUT_NAME ribbonlap-${name} PREFIX lib
                        LIBRARY_OUTPUT_DIRECTORY ${RBL_PLUGIN_OUTPUT_DIR})
  target_include_directories(ribbonlap_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/base)
  target_link_libraries(ribbonlap_${name} PRIVATE ${ARGN} rbl_flags)
  install(TARGETS ribbonlap_${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_property(GLOBAL APPEND PROPERTY RBL_PLUGINS ribbonlap_${name})
endfunction()
