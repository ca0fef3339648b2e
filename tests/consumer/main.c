#include <stdio.h>
#include "rbl_vehicle.h"
int main(void) {
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_vehicle *v = rbl_vehicle_create(&d);
    rbl_bounds b;
    rbl_vehicle_bounds(v, 20.0, 9.81, 0.0, &b);
    printf("ax_min at 20 m/s: %.4f g (%s)\n", b.ax_min / 9.81, rbl_limit_name(b.limit_min));
    rbl_vehicle_destroy(v);
    return 0;
}
