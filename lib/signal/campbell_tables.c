/*
 * campbell_tables.c — the CSV tables of the Campbell map and the order spectrum exactly as
 * `polywear campbell` writes them (docs/campbell.md), numbers %.10g.
 */
#include "pw_internal.h"

#include "polywear/signal.h"

#include <math.h>
#include <stdio.h>

pw_status pw_campbell_table_write(pw_context *ctx, FILE *f, const pw_campbell *c,
                                  const double *speed_mps, const double *freq_hz,
                                  const double *level_db, const size_t *counts, double fmax_hz)
{
    if (!f || !c || !speed_mps || !freq_hz || !level_db || !counts) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file, Campbell map or map array");
    }
    size_t ns = pw_campbell_speed_bins(c), nb = pw_campbell_bins(c);
    /* The frequency cut keeps at least two bins, so that a map always has an axis. */
    size_t kmax = nb;
    if (!isnan(fmax_hz)) {
        while (kmax > 2 && freq_hz[kmax - 1] > fmax_hz) {
            kmax--;
        }
    }
    fprintf(f, "speed_mps,speed_kmh,frequency_hz,level_db,segments\n");
    for (size_t b = 0; b < ns; b++) {
        if (counts[b] == 0) {
            continue;
        }
        for (size_t k = 0; k < kmax; k++) {
            fprintf(f, "%.10g,%.10g,%.10g,%.10g,%zu\n", speed_mps[b], speed_mps[b] * 3.6,
                    freq_hz[k], level_db[b * nb + k], counts[b]);
        }
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the Campbell map failed") : PW_OK;
}

pw_status pw_order_spectrum_table_write(pw_context *ctx, FILE *f, const double *order,
                                        const double *psd, size_t n)
{
    if (!f || (n && (!order || !psd))) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file or order spectrum");
    }
    fprintf(f, "order,psd_per_order\n");
    for (size_t k = 0; k < n; k++) {
        fprintf(f, "%.10g,%.10g\n", order[k], psd[k]);
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the order spectrum failed") : PW_OK;
}
