# Warnings, determinism and sanitizers for every ribbonlap target, through one interface target.
add_library(rbl_flags INTERFACE)
target_compile_options(rbl_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wvla -ffp-contract=off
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
# modules below it and the third-party targets it may use. Headers are public and installed.
set_property(GLOBAL PROPERTY RBL_PUBLIC_HEADERS_LIST "")
function(rbl_module name)
  cmake_parse_arguments(M "" "" "SOURCES;HEADERS;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES} ${M_HEADERS})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE rbl_flags)
  foreach(h ${M_HEADERS})
    set_property(GLOBAL APPEND PROPERTY RBL_PUBLIC_HEADERS_LIST ${CMAKE_CURRENT_SOURCE_DIR}/${h})
  endforeach()
endfunction()
