/* sim/: logs in geographic coordinates (GPS loggers), and the one entry point that reads every log format.
 *
 * Formats (docs/telemetry.md):
 *  - CSV with named columns: a header row holding a latitude and a longitude column (lat, latitude, Latitude,
 *    lat_deg, "GPS Latitude", ...), a time column (time, t_s, timestamp, Time, ...; seconds, or ISO 8601 text),
 *    and optionally a speed column (speed_kph, "Speed (km/h)", speed_mps, speed, "GPS Speed", ...). Lines before
 *    the header (a logger's key,value preamble) are skipped, and so are non-numeric rows right after it (a units
 *    row, whose text sets the speed and time units, and a source row). This covers RaceChrono's CSV v3 export
 *    (timestamp, latitude, longitude, speed in m/s under a units row and a source row) and AiM's CSV export
 *    ("Time", "GPS Latitude", "GPS Longitude", "GPS Speed" under a units row). Rows with an empty position are
 *    skipped (channels logged at other rates).
 *  - GPX tracks (track points with <time>, optional <speed> in m/s), read through GDAL/OGR.
 *  - VBOX .vbo (Racelogic's text format): [column names] and [data] sections, UTC time HHMMSS.SS, latitude in
 *    minutes (+ north), longitude in minutes (+ WEST), velocity in km/h (knots when the [header] says so).
 * Without a speed channel the speed comes from the positions (central differences of the projected track).
 * Every other file goes to rbl_log_read (CSV with x/y, FastF1 JSON). */
#ifndef RBL_TELEMETRY_GPS_H
#define RBL_TELEMETRY_GPS_H

#include "rbl_road.h"
#include "rbl_telemetry.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read a log of any supported format; frame set (RBL_FRAME_WGS84 logs need rbl_log_project before use).
 * columns: as rbl_log_read's, plus lat=COL,lon=COL for lat/lon CSV. */
rbl_status rbl_log_read_any(const char *path, const char *columns, rbl_log *log, rbl_error *err);

/* Project a WGS84 log to metres: with a valid georef (a ribbon's header) into that ribbon's ENU frame (its UTM
 * zone, about its origin), else about the UTM zone and position of geo_out's origin when geo_out->valid, else
 * about the log's own first point (then geo_out is filled, so further logs can share the frame). Fills x, y,
 * has_positions, and the speed from the positions when the log had none. */
rbl_status rbl_log_project(rbl_log *log, const rbl_georef *georef, rbl_georef *geo_out, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
