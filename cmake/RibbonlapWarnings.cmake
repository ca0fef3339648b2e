# Warnings, determinism and sanitizers for every ribbonlap target, through one interface target.
add_library(rbl_flags INTERFACE)
target_compile_options(rbl_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wvla -ffp-contract=off
  $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes -Wmissing-prototypes>)
if(RBL_WERROR)
  target_compile_options(rbl_flags INTERFACE -Werror)
endif()
if(RBL_SANITIZE)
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
