/*
 * model_tables.c — the CSV tables of the model module exactly as `polywear modes` writes them
 * (docs/model.md): the mode table (with the what-if comparison against a nominal model and the
 * excitation speeds of polygon orders) and the parameter list.
 */
#include "model_impl.h"

#include <stdio.h>
#include <string.h>

void pw_modal_table_config_init(pw_modal_table_config *cfg)
{
    cfg->damped = 0;
    cfg->nominal = NULL;
    cfg->orders = NULL;
    cfg->n_orders = 0;
    cfg->wheel_diameter_m = 0.0;
}

static const pw_mode *get_mode(const pw_modal *md, int damped, size_t i)
{
    return damped ? pw_modal_damped_mode(md, i) : pw_modal_mode(md, i);
}

/* The nominal mode paired with mode i of md: the k-th occurrence of the same label. */
static const pw_mode *nominal_partner(const pw_modal *md, const pw_modal *nom, int damped, size_t i)
{
    const pw_mode *m = get_mode(md, damped, i);
    size_t k = 0;
    for (size_t j = 0; j < i; j++) {
        k += strcmp(get_mode(md, damped, j)->label, m->label) == 0;
    }
    size_t n = damped ? pw_modal_damped_count(nom) : pw_modal_count(nom);
    for (size_t j = 0; j < n; j++) {
        const pw_mode *q = get_mode(nom, damped, j);
        if (strcmp(q->label, m->label) == 0 && k-- == 0) {
            return q;
        }
    }
    return NULL;
}

pw_status pw_modal_table_write(pw_context *ctx, FILE *f, const pw_modal *md,
                               const pw_modal_table_config *cfg)
{
    if (!f || !md || !cfg || (cfg->n_orders && !cfg->orders)) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file, modal analysis, config or orders");
    }
    for (size_t o = 0; o < cfg->n_orders; o++) {
        if (!(cfg->orders[o] > 0)) {
            return PW_FAIL(ctx, PW_EINVAL, "order %zu: %g must be > 0", o + 1, cfg->orders[o]);
        }
    }
    if (cfg->n_orders && !(cfg->wheel_diameter_m > 0)) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel diameter %g m must be > 0 with orders",
                       cfg->wheel_diameter_m);
    }
    int damped = cfg->damped != 0;
    fprintf(f, "mode,frequency_hz,damping_ratio,label,energy_share");
    if (cfg->nominal) {
        fprintf(f, ",nominal_frequency_hz,shift_hz,shift_percent");
    }
    for (size_t o = 0; o < cfg->n_orders; o++) {
        fprintf(f, ",speed_kmh_order_%g", cfg->orders[o]);
    }
    fprintf(f, "\n");
    size_t n = damped ? pw_modal_damped_count(md) : pw_modal_count(md);
    for (size_t i = 0; i < n; i++) {
        const pw_mode *m = get_mode(md, damped, i);
        fprintf(f, "%zu,%.12g,%.12g,%s,%.6f", i + 1, m->frequency_hz, m->damping_ratio, m->label,
                m->energy_share);
        if (cfg->nominal) {
            const pw_mode *q = nominal_partner(md, cfg->nominal, damped, i);
            if (q) {
                fprintf(f, ",%.12g,%.10g,%.10g", q->frequency_hz, m->frequency_hz - q->frequency_hz,
                        100.0 * (m->frequency_hz / q->frequency_hz - 1.0));
            } else {
                fprintf(f, ",,,"); /* label not present in the nominal model */
            }
        }
        for (size_t o = 0; o < cfg->n_orders; o++) {
            /* f = n V / (pi D)  =>  V = pi D f / n [m/s], x 3.6 for km/h */
            fprintf(f, ",%.10g",
                    3.6 * PW_PI * cfg->wheel_diameter_m * m->frequency_hz / cfg->orders[o]);
        }
        fprintf(f, "\n");
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the mode table failed") : PW_OK;
}

pw_status pw_model_params_table_write(pw_context *ctx, FILE *f, const pw_model *model)
{
    if (!f || !model) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file or model");
    }
    fprintf(f, "path,value,unit\n");
    for (size_t i = 0; i < pw_model_param_count(model); i++) {
        fprintf(f, "%s,%.17g,%s\n", pw_model_param_path(model, i), pw_model_param_value(model, i),
                pw_model_param_unit(model, i));
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the parameter list failed") : PW_OK;
}
