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
void rbl_sim_free(rbl_sim_run *run);
void rbl_sim_print_summary(FILE *f, const rbl_sim_run *run, const rbl_lap *lap, double seconds);
void rbl_sim_summary_json(rbl_text *t, const rbl_sim_run *run, const rbl_lap *lap);

/* Plots of one lap into dir (created if missing), in the options' format and units: <prefix>_speed (with
 * lean, gear, engine speed and active limit), _map, _map_gear, _map_limit, _gg (with the envelope), _loads,
 * _road, _sectors, and the tables <prefix>_sectors.csv, <prefix>_corners.csv (rbl_lap_figures.h). sector_at:
 * sector boundaries along the spine (NULL: thirds). rbl_sim_plot_lap: the same with the default options. */
#include "rbl_plot.h"
rbl_status rbl_sim_plots(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, const char *prefix,
                         const rbl_plot_options *options, const double *sector_at, size_t sector_count, rbl_error *err);
rbl_status rbl_sim_plot_lap(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, rbl_plot_format format,
                            const char *prefix, rbl_error *err);
/* mkdir -p */
rbl_status rbl_sim_mkdir(const char *dir, rbl_error *err);

#endif
