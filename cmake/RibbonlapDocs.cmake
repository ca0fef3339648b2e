# The API reference: Doxygen (Debian's doxygen package) over the public headers, as HTML in
# <build>/docs/api/html/index.html. `cmake --build <build> --target docs` makes it; it is not part of `all`.
# The test api_docs (tests/CMakeLists.txt) runs the same configuration, where every Doxygen warning is an
# error: an undocumented public declaration, struct member or file fails the test suite.
# Included from the root CMakeLists.txt after RibbonlapPackaging (it reads the staged headers).
find_program(RBL_DOXYGEN doxygen)
set(RBL_DOCS_DIR ${PROJECT_BINARY_DIR}/docs)
# the staged <ribbonlap/...> headers (so the reference shows "#include <ribbonlap/rbl_road.h>"), and the
# documents it links to; INPUT wants one space-separated, quoted list
set(RBL_DOXYGEN_INPUT "")
foreach(f ${RBL_ALL_PUBLIC_HEADERS})
  get_filename_component(name ${f} NAME)
  string(APPEND RBL_DOXYGEN_INPUT " \"${RBL_STAGED_INCLUDE_DIR}/${name}\"")
endforeach()
foreach(f docs/api.md docs/model.md docs/model-notes.md docs/channels.md docs/vehicle-file.md docs/sweep-spec.md docs/road-data.md
        docs/input-ranges.md)
  string(APPEND RBL_DOXYGEN_INPUT " \"${PROJECT_SOURCE_DIR}/${f}\"")
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/Doxyfile.in ${RBL_DOCS_DIR}/Doxyfile @ONLY)
if(RBL_DOXYGEN)
  add_custom_target(docs COMMAND ${RBL_DOXYGEN} ${RBL_DOCS_DIR}/Doxyfile WORKING_DIRECTORY ${RBL_DOCS_DIR}
                    COMMENT "API reference (Doxygen): ${RBL_DOCS_DIR}/api/html/index.html" VERBATIM)
else()
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E echo "docs: doxygen not found (apt-get install doxygen)"
                    COMMAND ${CMAKE_COMMAND} -E false VERBATIM)
endif()
