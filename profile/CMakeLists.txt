rbl_module(rbl_profile
  SOURCES rbl_path.c rbl_path_xy.c rbl_profile.c rbl_profile_bounds.c rbl_profile_grid.c rbl_profile_cvode.c rbl_profile_merge.c rbl_profile_launch.c
          rbl_profile_adjoint.c
          rbl_profile_channels.c rbl_profile_internal.h
  HEADERS rbl_path.h rbl_profile.h
  DEPS rbl_road rbl_vehicle ${RBL_CVODE} ${RBL_NVECSERIAL})
