# All third-party dependencies, from Debian packages, found by CMake and exposed as targets.
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(GDAL REQUIRED)
find_package(PROJ REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CYAML REQUIRED IMPORTED_TARGET libcyaml)
# libyaml (libcyaml's parser) directly: the vehicle loader reads scalars as text first, for units and line numbers
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_library(RBL_MATH_LIB m)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
# OpenMPI (optional): the CLI's MPI mode of 'sweep'; RBL_WITH_MPI=OFF builds without it
option(RBL_WITH_MPI "Build the MPI mode of 'ribbonlap sweep' when MPI is found" ON)
set(RBL_HAVE_MPI OFF)
if(RBL_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(RBL_HAVE_MPI ON)
  endif()
endif()
message(STATUS "ribbonlap: MPI mode of 'sweep' ${RBL_HAVE_MPI}")

# SUNDIALS 6.4 exports SUNDIALS::cvode_shared; later versions add SUNDIALS::cvode.
if(TARGET SUNDIALS::cvode)
  set(RBL_CVODE SUNDIALS::cvode)
else()
  set(RBL_CVODE SUNDIALS::cvode_shared)
endif()
if(TARGET SUNDIALS::nvecserial)
  set(RBL_NVECSERIAL SUNDIALS::nvecserial)
else()
  set(RBL_NVECSERIAL SUNDIALS::nvecserial_shared)
endif()

add_library(rbl_deps_all INTERFACE)
target_link_libraries(rbl_deps_all INTERFACE ${RBL_CVODE} ${RBL_NVECSERIAL} Eigen3::Eigen
                      PkgConfig::CYAML PkgConfig::YAML Threads::Threads ${RBL_MATH_LIB} ${CMAKE_DL_LIBS})

# GDAL's and PROJ's headers without their libraries: the core is compiled against them (road/rbl_geo.h) and
# reaches them only through the plugin libribbonlap-geo.so
add_library(rbl_geo_headers INTERFACE)
target_include_directories(rbl_geo_headers SYSTEM INTERFACE $<TARGET_PROPERTY:GDAL::GDAL,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:PROJ::proj,INTERFACE_INCLUDE_DIRECTORIES>)

# PLplot's headers without its library: the plot code (sim/rbl_plplot.h) reaches it through the plugin
# libribbonlap-plot.so
add_library(rbl_plplot_headers INTERFACE)
target_include_directories(rbl_plplot_headers SYSTEM INTERFACE $<TARGET_PROPERTY:PkgConfig::PLPLOT,INTERFACE_INCLUDE_DIRECTORIES>)
