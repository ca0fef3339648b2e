/* Fuzz harness: the CSV reader (base/rbl_csv.c) and its number and range parsing over every cell. */
#include "fuzz_common.h"
#include "rbl_csv.h"
#include "rbl_range.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("input.csv", data, size);
    if (!path) return 0;
    rbl_csv csv;
    rbl_error err;
    if (rbl_csv_read(path, &csv, &err) == RBL_OK) {
        /* every cell as a number and against a range, every column by name */
        for (size_t r = 0; r < csv.row_count; ++r)
            for (size_t c = 0; c < csv.column_count; ++c) {
                double v;
                (void)rbl_csv_number_in(&csv, r, c, -1e7, 1e7, "m", &v, &err);
            }
        for (size_t c = 0; c < csv.column_count; ++c) (void)rbl_csv_column(&csv, csv.names[c]);
        rbl_csv_free(&csv);
    }
    return 0;
}
