/*
 * roughness_tables.c — the CSV tables of the wheel roughness analysis exactly as `polywear
 * roughness` writes them (docs/roughness.md): the per-order table and the one-third-octave band
 * table, numbers %.10g.
 */
#include "pw_internal.h"

#include "polywear/signal.h"

#include <stdio.h>

pw_status pw_roughness_orders_table_write(pw_context *ctx, FILE *f, const pw_roughness_order *o,
                                          size_t n)
{
    if (!f || (n && !o)) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file or orders");
    }
    fprintf(f, "order,wavelength_m,amplitude_m,level_db,level_rms_db,a_m,b_m,phase_rad\n");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%zu,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", o[i].order, o[i].wavelength_m,
                o[i].amplitude_m, o[i].level_db, o[i].level_rms_db, o[i].a_m, o[i].b_m,
                o[i].phase_rad);
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the order table failed") : PW_OK;
}

pw_status pw_roughness_bands_table_write(pw_context *ctx, FILE *f, const pw_roughness_band *b,
                                         size_t n)
{
    if (!f || (n && !b)) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file or bands");
    }
    fprintf(f, "wavelength_centre_m,wavelength_lower_m,wavelength_upper_m,order_min,order_max,"
               "n_orders,rms_m,level_db\n");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%.10g,%.10g,%.10g,%zu,%zu,%zu,%.10g,%.10g\n", b[i].centre_m, b[i].lower_m,
                b[i].upper_m, b[i].order_min, b[i].order_max, b[i].n_orders, b[i].rms_m,
                b[i].level_db);
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the band table failed") : PW_OK;
}
