rbl_module(rbl_profile
  SOURCES rbl_path.c rbl_profile.c
  HEADERS rbl_path.h rbl_profile.h
  DEPS rbl_road rbl_vehicle ${RBL_CVODE} ${RBL_NVECSERIAL})
