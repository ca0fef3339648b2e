/* sim/: loading a run (road, vehicle, path, workspace) and summarising laps, shared by the commands. */
#ifndef RBL_SIM_H
#define RBL_SIM_H

#include <stdio.h>

#include "rbl_json.h"
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_vehicle.h"

typedef struct rbl_sim_inputs {
    const char *road_path;    /* ribbon file */
    const char *vehicle_path; /* vehicle YAML */
    const char *path_path;    /* path file or NULL (centreline) */
    rbl_path_options path;
    rbl_profile_options profile;
    int cog_terms;            /* 1: path.cog_height from the vehicle (a motorcycle), MODEL §2.3 (iii) */
    const char *const *set;   /* set_count "key=value" changes of the vehicle file (rbl_vehicle_keys.h), or NULL */
    int set_count;
} rbl_sim_inputs;

typedef struct rbl_sim_run {
    rbl_road *road;
    rbl_vehicle *vehicle;
    rbl_path *path;
    rbl_profile *profile;
    rbl_sim_inputs inputs;
} rbl_sim_run;

void rbl_sim_inputs_default(rbl_sim_inputs *in);
/* Parse "none"/"long"/"full" (NULL keeps the default); 0 on success. */
int rbl_sim_parse_jerk(const char *s, rbl_jerk_level *out);
const char *rbl_sim_jerk_name(rbl_jerk_level j);
rbl_status rbl_sim_load(const rbl_sim_inputs *in, rbl_sim_run *run, rbl_error *err);
/* Apply "key=value" changes to a loaded vehicle definition and validate it again (file names the vehicle). */
rbl_status rbl_sim_apply_set(rbl_vehicle_def *def, const char *const *set, int count, const char *file, rbl_error *err);
void rbl_sim_free(rbl_sim_run *run);
void rbl_sim_print_summary(FILE *f, const rbl_sim_run *run, const rbl_lap *lap, double seconds);
void rbl_sim_summary_json(rbl_text *t, const rbl_sim_run *run, const rbl_lap *lap);

/* Plots of one lap into dir (created if missing): <prefix>_speed, _map, _gg, _loads, _road. */
#include "rbl_plot.h"
rbl_status rbl_sim_plot_lap(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, rbl_plot_format format,
                            const char *prefix, rbl_error *err);
/* mkdir -p */
rbl_status rbl_sim_mkdir(const char *dir, rbl_error *err);

#endif
