/* ribbonlap sensitivity (placeholder while it is written) */
#include "rbl_cli.h"
int rbl_cmd_sensitivity(int argc, char **argv) { (void)argc; (void)argv; return 2; }
