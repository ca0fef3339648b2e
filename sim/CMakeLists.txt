rbl_module(rbl_sim
  SOURCES rbl_plot.c rbl_sim.c rbl_optimize.c rbl_boundary.c rbl_fcl.cpp rbl_telemetry.c
  HEADERS rbl_plot.h rbl_sim.h rbl_optimize.h rbl_fcl.h rbl_telemetry.h
  DEPS rbl_profile PkgConfig::PLPLOT fcl)

if(RBL_BUILD_CLI)
  # the preview server of `ribbonlap serve` (not part of the installed library): libmicrohttpd, Jansson, and
  # the page of sim/web/ embedded as byte arrays
  find_package(Threads REQUIRED)
  pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
  set(RBL_WEB_FILES index.html app.js style.css)
  set(RBL_WEB_SOURCES ${RBL_WEB_FILES})
  list(TRANSFORM RBL_WEB_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/)
  string(REPLACE ";" "," RBL_WEB_LIST "${RBL_WEB_FILES}")
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/rbl_serve_assets.c
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/rbl_serve_assets.c "-DFILES=${RBL_WEB_LIST}"
            -P ${PROJECT_SOURCE_DIR}/cmake/RibbonlapEmbed.cmake
    DEPENDS ${RBL_WEB_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/RibbonlapEmbed.cmake
    COMMENT "Embedding the preview page (sim/web)" VERBATIM)
  add_library(rbl_serve STATIC rbl_serve.c rbl_serve_json.c rbl_serve_api.c rbl_serve_worker.c rbl_serve_buf.c
              rbl_serve_http.c ${CMAKE_CURRENT_BINARY_DIR}/rbl_serve_assets.c
              rbl_serve.h rbl_serve_session.h rbl_serve_worker.h rbl_serve_buf.h rbl_serve_http.h rbl_serve_assets.h)
  target_include_directories(rbl_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(rbl_serve PUBLIC rbl_sim PkgConfig::MHD PkgConfig::JANSSON Threads::Threads PRIVATE rbl_flags)

  add_executable(ribbonlap_cli main.c rbl_cli.c cmd_road.c cmd_envelope.c cmd_lap.c cmd_optimize.c cmd_check.c cmd_bench.c cmd_study.c cmd_telemetry.c cmd_serve.c)
  set_target_properties(ribbonlap_cli PROPERTIES OUTPUT_NAME ribbonlap)
  target_compile_definitions(ribbonlap_cli PRIVATE RBL_VERSION="${PROJECT_VERSION}" RBL_HAVE_PROFILE RBL_HAVE_OPTIMIZE RBL_HAVE_BENCH RBL_HAVE_SERVE
                             RBL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(ribbonlap_cli PRIVATE rbl_sim rbl_serve rbl_flags)
  install(TARGETS ribbonlap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
