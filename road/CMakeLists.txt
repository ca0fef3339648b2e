rbl_module(rbl_road
  SOURCES rbl_road.c rbl_road_io.c rbl_road_seam.c rbl_road_judge.c rbl_road_compare.c rbl_road_build.c rbl_road_input.c rbl_geo.c rbl_sparse.cpp
          rbl_road_internal.h
  HEADERS rbl_road.h rbl_road_build.h rbl_road_judge.h rbl_road_compare.h rbl_road_input.h rbl_sparse.h rbl_geo.h
  DEPS rbl_base Eigen3::Eigen rbl_geo_headers)

# libribbonlap-geo.so: GDAL and PROJ, opened by rbl_geo.c when geographic input is first read
rbl_plugin(geo rbl_geo_plugin.c GDAL::GDAL PROJ::proj)
