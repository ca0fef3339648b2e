rbl_module(rbl_vehicle
  SOURCES rbl_vehicle.c rbl_vehicle_io.c rbl_vehicle_keys.c
  HEADERS rbl_vehicle.h rbl_vehicle_keys.h rbl_vehicle_param.h
  DEPS rbl_base)
