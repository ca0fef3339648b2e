rbl_module(rbl_vehicle
  SOURCES rbl_vehicle.c rbl_vehicle_io.c
  HEADERS rbl_vehicle.h
  DEPS rbl_base)
