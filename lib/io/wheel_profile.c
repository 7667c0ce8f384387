/*
 * wheel_profile.c — the wheel circumferential profile (radius deviation against angle or arc
 * length) and its CSV format, both directions (docs/formats.md).
 *
 * The loader is the only reader of wheel out-of-roundness files: `polywear roughness`,
 * `polywear simulate --wheel-profile` and the `oor_file` of a synth spec all come here. It
 * names the columns by their units, converts once to SI (θ [rad], r [m]) and checks what the
 * format promises (numbers, strictly increasing angles, at least 8 points); whether the
 * samples span one revolution, close, or need resampling is the analysis's business
 * (pw_roughness_execute), which reports sample indices that pw_wheel_profile_locate_error
 * turns back into file locations.
 */
#include "io_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PROFILE_MIN_POINTS 8
#define PROFILE_MAX_POINTS 100000000u

struct pw_wheel_profile {
    pw_context *ctx;
    size_t n;
    double *angle_rad;
    double *dev_m;
    double diameter_m;
    char *source;
    const char *angle_column; /* static names of the accepted columns */
    const char *dev_column;
    size_t *lines;   /* file line per sample, NULL when not loaded */
    size_t *columns; /* 2 per sample: angle cell, deviation cell */
    int uniform;
};

/* The accepted columns and their factors to SI. Arc length needs the diameter (θ = 2 s / D). */
static const char *const angle_names[] = {"angle_deg", "angle_rad", "arc_m"};
static const char *const dev_names[] = {"deviation_mm", "deviation_um", "deviation_m"};
static const double dev_to_si[] = {1e-3, 1e-6, 1.0};

static pw_wheel_profile *profile_alloc(pw_context *ctx, size_t n, int located)
{
    pw_wheel_profile *p = pw_calloc(ctx, 1, sizeof *p);
    if (!p) {
        return NULL;
    }
    p->ctx = ctx;
    p->n = n;
    p->angle_rad = pw_calloc(ctx, n, sizeof *p->angle_rad);
    p->dev_m = pw_calloc(ctx, n, sizeof *p->dev_m);
    if (located) {
        p->lines = pw_calloc(ctx, n, sizeof *p->lines);
        p->columns = pw_calloc(ctx, 2 * n, sizeof *p->columns);
    }
    if (!p->angle_rad || !p->dev_m || (located && (!p->lines || !p->columns))) {
        pw_wheel_profile_destroy(p);
        return NULL;
    }
    return p;
}

static int grid_is_uniform(const double *theta, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        if (theta[k] != 2.0 * PW_PI * (double)k / (double)n) {
            return 0;
        }
    }
    return 1;
}

pw_status pw_wheel_profile_create(pw_context *ctx, size_t n, double diameter_m, const char *source,
                                  pw_wheel_profile **out)
{
    *out = NULL;
    if (n < PROFILE_MIN_POINTS || n > PROFILE_MAX_POINTS) {
        return PW_FAIL(ctx, PW_EINVAL, "a wheel profile needs 8..%u points, got %zu",
                       PROFILE_MAX_POINTS, n);
    }
    if (!isnan(diameter_m) && !(diameter_m > 0 && isfinite(diameter_m))) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel diameter %g m must be > 0 (or NaN: unknown)",
                       diameter_m);
    }
    pw_wheel_profile *p = profile_alloc(ctx, n, 0);
    if (!p) {
        return PW_ENOMEM;
    }
    p->source = pw_strdup(ctx, source ? source : "");
    if (!p->source) {
        pw_wheel_profile_destroy(p);
        return PW_ENOMEM;
    }
    for (size_t k = 0; k < n; k++) {
        p->angle_rad[k] = 2.0 * PW_PI * (double)k / (double)n;
    }
    p->diameter_m = diameter_m;
    p->angle_column = angle_names[1];
    p->dev_column = dev_names[2];
    p->uniform = 1;
    *out = p;
    return PW_OK;
}

/* Index in names[0..3) of the header cell, -1 when none. */
static int name_index(const char *cell, const char *const *names)
{
    for (int k = 0; k < 3; k++) {
        if (strcmp(cell, names[k]) == 0) {
            return k;
        }
    }
    return -1;
}

/* The header names a quantity ("angle_", "deviation_", "arc_") with a unit we do not know. */
static int has_prefix(const char *cell, const char *prefix)
{
    return strncmp(cell, prefix, strlen(prefix)) == 0;
}

static pw_status header_error(pw_context *ctx, const char *path, const pw_table *t, int need_angle,
                              int need_dev)
{
    size_t nc = pw_table_columns(t);
    size_t hl = pw_table_header_line(t);
    /* A column that names the quantity but not a known unit: say which units are known. */
    for (size_t j = 0; j < nc; j++) {
        const char *cell = pw_table_column_name(t, j);
        int angle = need_angle && (has_prefix(cell, "angle_") || has_prefix(cell, "arc_"));
        int dev = need_dev && has_prefix(cell, "deviation_");
        if (angle || dev) {
            return PW_FAIL_AT(ctx, PW_EDATA, path, hl, pw_table_header_column(t, j), cell,
                              "unknown unit in column '%s'; accepted: %s", cell,
                              angle ? "angle_deg, angle_rad or arc_m"
                                    : "deviation_mm, deviation_um or deviation_m");
        }
    }
    char found[512];
    size_t off = 0;
    found[0] = '\0';
    for (size_t j = 0; j < nc && off < sizeof found; j++) {
        int w = snprintf(found + off, sizeof found - off, "%s %s", j ? "," : "",
                         pw_table_column_name(t, j));
        off += w > 0 ? (size_t)w : 0;
    }
    return PW_FAIL_AT(ctx, PW_EDATA, path, hl, 1, NULL,
                      "the header needs an angle column (angle_deg, angle_rad or arc_m) and a "
                      "deviation column (deviation_mm, deviation_um or deviation_m); found%s",
                      found);
}

pw_status pw_wheel_profile_load(pw_context *ctx, const char *path, double diameter_m,
                                pw_wheel_profile **out)
{
    *out = NULL;
    if (!path) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel profile path is NULL");
    }
    if (!isnan(diameter_m) && !(diameter_m > 0 && isfinite(diameter_m))) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel diameter %g m must be > 0 (or NaN: unknown)",
                       diameter_m);
    }
    pw_table *t = NULL;
    pw_status st = pw_table_load_located(ctx, path, &t);
    if (st != PW_OK) {
        return st;
    }
    pw_wheel_profile *p = NULL;
    int ia = -1, id = -1;
    size_t ja = 0, jd = 0;
    for (size_t j = 0; j < pw_table_columns(t); j++) {
        const char *cell = pw_table_column_name(t, j);
        int k;
        if (ia < 0 && (k = name_index(cell, angle_names)) >= 0) {
            ia = k;
            ja = j;
        }
        if (id < 0 && (k = name_index(cell, dev_names)) >= 0) {
            id = k;
            jd = j;
        }
    }
    if (ia < 0 || id < 0) {
        st = header_error(ctx, path, t, ia < 0, id < 0);
        goto done;
    }
    size_t n = pw_table_rows(t);
    if (n < PROFILE_MIN_POINTS) {
        st = PW_FAIL_AT(ctx, PW_EDATA, path, pw_table_header_line(t), 1, NULL,
                        "a wheel profile needs at least %d points, got %zu", PROFILE_MIN_POINTS, n);
        goto done;
    }
    if (ia == 2 && !(diameter_m > 0)) {
        st = PW_FAIL_AT(ctx, PW_EINVAL, path, pw_table_header_line(t),
                        pw_table_header_column(t, ja), angle_names[ia],
                        "an arc_m column needs the nominal wheel diameter (θ = 2 s / D)");
        goto done;
    }
    p = profile_alloc(ctx, n, 1);
    if (!p || !(p->source = pw_strdup(ctx, path))) {
        st = PW_ENOMEM;
        goto done;
    }
    p->diameter_m = diameter_m;
    p->angle_column = angle_names[ia];
    p->dev_column = dev_names[id];
    const double *ac = pw_table_column(ctx, t, angle_names[ia]);
    const double *dc = pw_table_column(ctx, t, dev_names[id]);
    /* Conversion at the I/O edge: one product per value with a factor computed once. */
    const double af = ia == 0 ? PW_PI / 180 : ia == 1 ? 1.0 : 2.0 / diameter_m;
    const double df = dev_to_si[id];
    for (size_t i = 0; i < n; i++) {
        p->angle_rad[i] = ac[i] * af;
        p->dev_m[i] = dc[i] * df;
        p->lines[i] = pw_table_row_line(t, i);
        p->columns[2 * i] = pw_table_cell_column(t, i, ja);
        p->columns[2 * i + 1] = pw_table_cell_column(t, i, jd);
    }
    for (size_t i = 1; i < n; i++) {
        if (!(p->angle_rad[i] > p->angle_rad[i - 1])) {
            st = PW_FAIL_AT(ctx, PW_EDATA, path, p->lines[i], p->columns[2 * i], angle_names[ia],
                            "angles must increase strictly (sample %zu: %.10g after %.10g)", i + 1,
                            ac[i], ac[i - 1]);
            goto done;
        }
    }
    p->uniform = grid_is_uniform(p->angle_rad, n);
    st = PW_OK;
done:
    pw_table_destroy(t);
    if (st != PW_OK) {
        pw_wheel_profile_destroy(p);
        return st;
    }
    *out = p;
    return PW_OK;
}

pw_status pw_wheel_profile_save(pw_context *ctx, const pw_wheel_profile *p, FILE *f)
{
    /* The provenance goes into a comment; newlines in it would end the comment. */
    fputs("# wheel profile: ", f);
    for (const char *s = p->source; *s; s++) {
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    if (!isnan(p->diameter_m)) {
        fprintf(f, "; nominal diameter %.17g m", p->diameter_m);
    }
    fputs("\nangle_rad,deviation_m\n", f);
    for (size_t i = 0; i < p->n; i++) {
        fprintf(f, "%.17g,%.17g\n", p->angle_rad[i], p->dev_m[i]);
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "wheel profile: write failed") : PW_OK;
}

void pw_wheel_profile_destroy(pw_wheel_profile *p)
{
    if (!p) {
        return;
    }
    pw_context *ctx = p->ctx;
    pw_free(ctx, p->angle_rad);
    pw_free(ctx, p->dev_m);
    pw_free(ctx, p->lines);
    pw_free(ctx, p->columns);
    pw_free(ctx, p->source);
    pw_free(ctx, p);
}

size_t pw_wheel_profile_size(const pw_wheel_profile *p)
{
    return p->n;
}

const double *pw_wheel_profile_angles(const pw_wheel_profile *p)
{
    return p->angle_rad;
}

const double *pw_wheel_profile_deviations(const pw_wheel_profile *p)
{
    return p->dev_m;
}

double *pw_wheel_profile_deviations_mut(pw_wheel_profile *p)
{
    return p->dev_m;
}

int pw_wheel_profile_is_uniform(const pw_wheel_profile *p)
{
    return p->uniform;
}

double pw_wheel_profile_diameter(const pw_wheel_profile *p)
{
    return p->diameter_m;
}

const char *pw_wheel_profile_source(const pw_wheel_profile *p)
{
    return p->source;
}

const char *pw_wheel_profile_angle_column(const pw_wheel_profile *p)
{
    return p->angle_column;
}

const char *pw_wheel_profile_deviation_column(const pw_wheel_profile *p)
{
    return p->dev_column;
}

size_t pw_wheel_profile_line(const pw_wheel_profile *p, size_t i)
{
    return p->lines && i < p->n ? p->lines[i] : 0;
}

size_t pw_wheel_profile_column(const pw_wheel_profile *p, size_t i, int angle)
{
    return p->columns && i < p->n ? p->columns[2 * i + (angle ? 0 : 1)] : 0;
}

pw_status pw_wheel_profile_locate_error(pw_context *ctx, const pw_wheel_profile *p,
                                        size_t first_line)
{
    pw_status st = pw_context_status(ctx);
    size_t dl = pw_context_data_line(ctx);
    const char *file = pw_context_data_file(ctx);
    if (st == PW_OK || !p->lines || dl < first_line || dl - first_line >= p->n ||
        strcmp(file, p->source) != 0) {
        return st;
    }
    size_t i = dl - first_line;
    const char *field = pw_context_data_field(ctx);
    int angle = strcmp(field, p->angle_column) == 0;
    char msg[1024], fld[64];
    snprintf(msg, sizeof msg, "%s", pw_context_message(ctx));
    snprintf(fld, sizeof fld, "%s", angle ? p->angle_column : p->dev_column);
    return PW_FAIL_AT(ctx, st, p->source, p->lines[i], pw_wheel_profile_column(p, i, angle), fld,
                      "%s", msg);
}
