# All third-party dependencies, from Debian packages, found by CMake and exposed as targets.
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(GDAL REQUIRED)
find_package(PROJ REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CYAML REQUIRED IMPORTED_TARGET libcyaml)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_library(RBL_MATH_LIB m)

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
target_link_libraries(rbl_deps_all INTERFACE ${RBL_CVODE} ${RBL_NVECSERIAL} Eigen3::Eigen fcl GDAL::GDAL PROJ::proj
                      PkgConfig::CYAML PkgConfig::PLPLOT ${RBL_MATH_LIB})
