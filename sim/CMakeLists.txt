rbl_module(rbl_sim
  SOURCES rbl_plot.c rbl_plplot.c rbl_plot_chart.c rbl_plot_map.c rbl_plot_internal.h rbl_corners.c rbl_lap_figures.c rbl_lap_report.c
          rbl_report.c rbl_sim.c rbl_optimize.c rbl_line.c rbl_mincurv.c rbl_descent.c rbl_boundary.c rbl_fcl_load.c
          rbl_telemetry.c rbl_telemetry_gps.c rbl_telemetry_check.c rbl_telemetry_compare.c
          rbl_sweep.c rbl_sweep_spec.c rbl_sweep_run.c rbl_api.c rbl_api_result.c rbl_api_internal.h
  HEADERS rbl_plot.h rbl_plplot.h rbl_corners.h rbl_lap_figures.h rbl_report.h rbl_sim.h rbl_optimize.h rbl_fcl.h rbl_telemetry.h
          rbl_telemetry_gps.h rbl_telemetry_check.h rbl_telemetry_compare.h rbl_sweep.h
  DEPS rbl_profile rbl_plplot_headers Threads::Threads)

# libribbonlap-plot.so: PLplot, opened by rbl_plplot.c on the first page of a plot or report
rbl_plugin(plot rbl_plplot_plugin.c PkgConfig::PLPLOT)
# libribbonlap-fcl.so: FCL (with octomap and libccd), opened by rbl_fcl_load.c on the first boundary check
rbl_plugin(fcl rbl_fcl.cpp fcl)
target_include_directories(ribbonlap_fcl PRIVATE ${PROJECT_SOURCE_DIR}/road ${PROJECT_SOURCE_DIR}/vehicle
                           ${PROJECT_SOURCE_DIR}/profile)
# the facade (rbl_api.c) implements <ribbonlap/ribbonlap.h>, configured into the build tree
target_include_directories(rbl_sim PRIVATE ${RBL_PUBLIC_INCLUDE_DIR}/ribbonlap)

if(RBL_BUILD_CLI)
  # the preview server of `ribbonlap serve` (not part of the installed library): libmicrohttpd, Jansson, and
  # the page of sim/web/ embedded as byte arrays
  find_package(Threads REQUIRED)
  pkg_check_modules(MHD REQUIRED IMPORTED_TARGET GLOBAL libmicrohttpd)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET GLOBAL jansson)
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
  add_library(rbl_serve STATIC rbl_serve.c rbl_serve_lib.c rbl_serve_json.c rbl_serve_api.c rbl_serve_worker.c rbl_serve_buf.c
              rbl_serve_http.c ${CMAKE_CURRENT_BINARY_DIR}/rbl_serve_assets.c
              rbl_serve.h rbl_serve_session.h rbl_serve_worker.h rbl_serve_buf.h rbl_serve_http.h rbl_serve_assets.h rbl_serve_lib.h)
  target_include_directories(rbl_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # libmicrohttpd's and Jansson's headers only: the server reaches them through libribbonlap-serve.so
  target_include_directories(rbl_serve SYSTEM PRIVATE $<TARGET_PROPERTY:PkgConfig::MHD,INTERFACE_INCLUDE_DIRECTORIES>
                             $<TARGET_PROPERTY:PkgConfig::JANSSON,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(rbl_serve PUBLIC rbl_sim Threads::Threads PRIVATE rbl_flags)
  rbl_plugin(serve rbl_serve_plugin.c PkgConfig::MHD PkgConfig::JANSSON)

  add_executable(ribbonlap_cli main.c rbl_cli.c cmd_road.c cmd_road_compare.c cmd_envelope.c cmd_lap.c cmd_crosscheck.c cmd_optimize.c cmd_check.c cmd_bench.c cmd_study.c cmd_telemetry.c
                 cmd_sweep.c cmd_sensitivity.c cmd_serve.c)
  set_target_properties(ribbonlap_cli PROPERTIES OUTPUT_NAME ribbonlap)
  target_compile_definitions(ribbonlap_cli PRIVATE RBL_VERSION="${PROJECT_VERSION}" RBL_HAVE_PROFILE RBL_HAVE_OPTIMIZE RBL_HAVE_BENCH RBL_HAVE_SERVE
                             RBL_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(ribbonlap_cli PRIVATE rbl_sim rbl_serve rbl_flags)
  # MPI (optional): 'mpirun -n N ribbonlap sweep ...' distributes the cases over the ranks
  if(RBL_HAVE_MPI)
    target_sources(ribbonlap_cli PRIVATE cmd_sweep_mpi.c)
    target_compile_definitions(ribbonlap_cli PRIVATE RBL_HAVE_MPI)
    # OpenMPI itself only in libribbonlap-mpi.so, opened when mpirun started the sweep
    rbl_plugin(mpi rbl_mpi_plugin.c MPI::MPI_C)
  endif()
  install(TARGETS ribbonlap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
