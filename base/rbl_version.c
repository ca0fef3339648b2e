/* The library's version at run time (rbl_version.h is generated from the CMake project version). */
#include "rbl_version.h"

const char *rbl_version(void) { return RBL_VERSION_STRING; }

int rbl_version_number(void) { return RBL_VERSION_NUMBER; }
