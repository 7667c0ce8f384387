/*
 * suite_profile.c — the wheel profile format (pw_wheel_profile): every column variant
 * converted to SI with the factor the callers used before (bit for bit), save -> load exact,
 * uniform grids, located errors (code, line:col, field) for each bad input, re-location of an
 * analysis error past comment lines, allocation failures at every k without leaks.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

/* A 12-point open profile of 30° steps; deviation 2.385 sin(2θ) + 0.5 cos(3θ) in `unit`
 * printed with 6 decimals (values are read back from the text, as the loader does). */
static const char *write_profile(const char *name, const char *head, const char *angle_fmt,
                                 double angle_step, const char *extra, int swap)
{
    char text[4096];
    size_t off = (size_t)snprintf(text, sizeof text, "%s%s\n", extra, head);
    for (int i = 0; i < 12; i++) {
        double th = 2.0 * M_PI * i / 12.0;
        double r = 2.385 * sin(2 * th) + 0.5 * cos(3 * th);
        if (swap) {
            off += (size_t)snprintf(text + off, sizeof text - off, "%d,%.6f,", i, r);
        }
        off += (size_t)snprintf(text + off, sizeof text - off, angle_fmt, angle_step * i);
        if (!swap) {
            off += (size_t)snprintf(text + off, sizeof text - off, ",%.6f", r);
        }
        off += (size_t)snprintf(text + off, sizeof text - off, "\n");
    }
    return io_write(name, text);
}

static void test_variants(void)
{
    pw_context *ctx = pw_context_create();
    const double D = 0.7342;
    struct {
        const char *head;
        const char *fmt;
        double step; /* angle step in the file's unit */
        double af;   /* factor to rad, as computed by the callers */
        double df;   /* factor to m */
        const char *acol, *dcol;
    } v[] = {
        {"angle_deg,deviation_mm", "%.4f", 30.0, M_PI / 180, 1e-3, "angle_deg", "deviation_mm"},
        {"angle_rad,deviation_um", "%.10f", 2 * M_PI / 12, 1.0, 1e-6, "angle_rad", "deviation_um"},
        {"arc_m,deviation_m", "%.6f", M_PI * 0.7342 / 12, 2.0 / 0.7342, 1.0, "arc_m",
         "deviation_m"},
        /* An extra column and the deviation first: the named columns count. */
        {"index,deviation_mm,angle_deg", "%.4f", 30.0, M_PI / 180, 1e-3, "angle_deg",
         "deviation_mm"},
    };
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        const char *p = write_profile("prof-var.csv", v[k].head, v[k].fmt, v[k].step, "", k == 3);
        pw_wheel_profile *pr = NULL;
        PW_CHECK(pw_wheel_profile_load(ctx, p, D, &pr) == PW_OK, "%s: %s", v[k].head,
                 pw_context_message(ctx));
        pw_table *t = NULL;
        pw_table_load(ctx, p, &t);
        if (!pr || !t) {
            pw_table_destroy(t);
            pw_wheel_profile_destroy(pr);
            continue;
        }
        PW_CHECK(pw_wheel_profile_size(pr) == 12, "%zu points", pw_wheel_profile_size(pr));
        PW_CHECK(strcmp(pw_wheel_profile_angle_column(pr), v[k].acol) == 0 &&
                     strcmp(pw_wheel_profile_deviation_column(pr), v[k].dcol) == 0,
                 "columns %s %s", pw_wheel_profile_angle_column(pr),
                 pw_wheel_profile_deviation_column(pr));
        PW_CHECK(pw_wheel_profile_diameter(pr) == D, "diameter");
        PW_CHECK(strcmp(pw_wheel_profile_source(pr), p) == 0, "source %s",
                 pw_wheel_profile_source(pr));
        const double *a = pw_table_column(ctx, t, v[k].acol);
        const double *d = pw_table_column(ctx, t, v[k].dcol);
        const double *th = pw_wheel_profile_angles(pr), *r = pw_wheel_profile_deviations(pr);
        int same = 1;
        for (size_t i = 0; i < 12; i++) {
            same &= th[i] == a[i] * v[k].af && r[i] == d[i] * v[k].df;
        }
        PW_CHECK(same, "%s: SI values bit for bit = value x factor", v[k].head);
        /* 30° in every unit: sample 3 at π/2 (arc printed with 6 decimals: 1e-6 m). */
        PW_CHECK_TOL(th[3], M_PI / 2, 0, k == 2 ? 5e-6 : 1e-9, "%s: angle of sample 3", v[k].head);
        PW_CHECK_TOL(r[1] / v[k].df, 2.385 * sin(M_PI / 3) + 0.5 * cos(M_PI / 2), 0, 1e-6,
                     "%s: deviation of sample 1 in the file's unit", v[k].head);
        PW_CHECK(pw_wheel_profile_line(pr, 0) == 2 && pw_wheel_profile_line(pr, 11) == 13,
                 "lines %zu %zu", pw_wheel_profile_line(pr, 0), pw_wheel_profile_line(pr, 11));
        PW_CHECK(!pw_wheel_profile_is_uniform(pr) || k == 1, "uniform flag");
        pw_table_destroy(t);
        pw_wheel_profile_destroy(pr);
    }
    /* Character columns of the cells: "  0.5000;0.002871" (semicolon, indented). */
    const char *p = io_write("prof-cols.csv", "# trolley, 2026-03-14\n\nangle_deg;deviation_mm\n"
                                              "0;1\n45;2\n90;3\n135;4\n180;5\n225;6\n270;7\n"
                                              "  315.5;8\n");
    pw_wheel_profile *pr = NULL;
    PW_CHECK(pw_wheel_profile_load(ctx, p, NAN, &pr) == PW_OK, "%s", pw_context_message(ctx));
    if (pr) {
        PW_CHECK(pw_wheel_profile_line(pr, 7) == 11 && pw_wheel_profile_column(pr, 7, 1) == 3 &&
                     pw_wheel_profile_column(pr, 7, 0) == 9,
                 "sample 8 at line %zu, cols %zu/%zu", pw_wheel_profile_line(pr, 7),
                 pw_wheel_profile_column(pr, 7, 1), pw_wheel_profile_column(pr, 7, 0));
        PW_CHECK(isnan(pw_wheel_profile_diameter(pr)), "diameter unknown");
        PW_CHECK(pw_wheel_profile_line(pr, 8) == 0, "out of range");
    }
    pw_wheel_profile_destroy(pr);
    pw_context_destroy(ctx);
}

static void test_round_trip(void)
{
    pw_context *ctx = pw_context_create();
    pw_wheel_profile *g = NULL;
    PW_CHECK(pw_wheel_profile_create(ctx, 720, 0.73, "polygon list", &g) == PW_OK, "%s",
             pw_context_message(ctx));
    if (!g) {
        pw_context_destroy(ctx);
        return;
    }
    PW_CHECK(pw_wheel_profile_is_uniform(g) && pw_wheel_profile_size(g) == 720, "uniform 720");
    double *r = pw_wheel_profile_deviations_mut(g);
    const double *th = pw_wheel_profile_angles(g);
    PW_CHECK(th[180] == 2.0 * M_PI * 180 / 720, "grid angle 180: %.17g", th[180]);
    for (size_t k = 0; k < 720; k++) {
        r[k] = 1e-4 * cos(9 * th[k] - 2.385) + 3.7e-5 * cos(8 * th[k] + 0.1);
    }
    const char *p = io_path("prof-round.csv");
    FILE *f = fopen(p, "w");
    PW_CHECK(f && pw_wheel_profile_save(ctx, g, f) == PW_OK, "save");
    if (f) {
        fclose(f);
    }
    pw_wheel_profile *b = NULL;
    PW_CHECK(pw_wheel_profile_load(ctx, p, 0.73, &b) == PW_OK, "%s", pw_context_message(ctx));
    if (b) {
        int same = pw_wheel_profile_size(b) == 720;
        for (size_t k = 0; same && k < 720; k++) {
            same =
                pw_wheel_profile_angles(b)[k] == th[k] && pw_wheel_profile_deviations(b)[k] == r[k];
        }
        PW_CHECK(same, "save -> load gives the same doubles (17 digits)");
        PW_CHECK(pw_wheel_profile_is_uniform(b), "the saved grid is read back as uniform");
        PW_CHECK(strcmp(pw_wheel_profile_angle_column(b), "angle_rad") == 0 &&
                     strcmp(pw_wheel_profile_deviation_column(b), "deviation_m") == 0,
                 "SI columns");
        PW_CHECK(pw_wheel_profile_line(b, 0) == 3, "comment line first: sample 0 on line %zu",
                 pw_wheel_profile_line(b, 0));
    }
    pw_wheel_profile_destroy(b);
    PW_CHECK(pw_wheel_profile_create(ctx, 7, 0.73, NULL, &b) == PW_EINVAL && !b, "7 points");
    PW_CHECK(pw_wheel_profile_create(ctx, 8, -1, NULL, &b) == PW_EINVAL, "negative diameter");
    pw_wheel_profile_destroy(g);
    pw_wheel_profile_destroy(NULL);
    pw_context_destroy(ctx);
}

typedef struct {
    const char *name, *text;
    pw_status code;
    size_t line, col;
    const char *field; /* NULL: not checked */
    const char *msg;
} bad_case;

static void test_errors(void)
{
    static const char rows[] = "0,1\n45,2\n90,3\n135,4\n180,5\n225,6\n270,7\n315,8\n";
    char buf[8][512];
    snprintf(buf[0], sizeof buf[0], "angle_deg,deviation_mm\n0,1\n45,2\n90,x1\n%s", rows + 12);
    snprintf(buf[1], sizeof buf[1],
             "# measured\nangle_deg,deviation_mm\n0,1\n45,2\n90,3\n45,4\n"
             "180,5\n225,6\n270,7\n315,8\n");
    snprintf(buf[2], sizeof buf[2], "angle_deg,deviation_mm\n0,1\n45,2\n90,3\n");
    snprintf(buf[3], sizeof buf[3], "angle_grad,deviation_mm\n%s", rows);
    snprintf(buf[4], sizeof buf[4], "angle_deg, deviation_in\n%s", rows);
    snprintf(buf[5], sizeof buf[5], "theta,r\n%s", rows);
    snprintf(buf[6], sizeof buf[6], "arc_m,deviation_mm\n%s", rows);
    snprintf(buf[7], sizeof buf[7], "angle_deg,deviation_mm\n0,1\n45,2,7\n%s", rows + 8);
    const bad_case cases[] = {
        {"pb-nonnum.csv", buf[0], PW_EDATA, 4, 4, "deviation_mm", "non-numeric value 'x1'"},
        {"pb-back.csv", buf[1], PW_EDATA, 6, 1, "angle_deg", "angles must increase strictly"},
        {"pb-few.csv", buf[2], PW_EDATA, 1, 1, NULL, "at least 8 points, got 3"},
        {"pb-unit-a.csv", buf[3], PW_EDATA, 1, 1, "angle_grad", "unknown unit in column"},
        {"pb-unit-d.csv", buf[4], PW_EDATA, 1, 12, "deviation_in", "deviation_mm, deviation_um"},
        {"pb-cols.csv", buf[5], PW_EDATA, 1, 1, NULL, "the header needs an angle column"},
        {"pb-arc.csv", buf[6], PW_EINVAL, 1, 1, "arc_m", "needs the nominal wheel diameter"},
        {"pb-long.csv", buf[7], PW_EDATA, 3, 0, NULL, "overlong row"},
    };
    pw_context *ctx = pw_context_create();
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const bad_case *c = &cases[k];
        const char *p = io_write(c->name, c->text);
        pw_wheel_profile *pr = NULL;
        pw_status st = pw_wheel_profile_load(ctx, p, k == 6 ? NAN : 0.73, &pr);
        PW_CHECK(st == c->code && !pr, "%s: status %d, want %d", c->name, (int)st, (int)c->code);
        PW_CHECK(pw_context_data_line(ctx) == c->line &&
                     (c->col == 0 || pw_context_data_column(ctx) == c->col),
                 "%s: at %zu:%zu, want %zu:%zu", c->name, pw_context_data_line(ctx),
                 pw_context_data_column(ctx), c->line, c->col);
        PW_CHECK(!c->field || strcmp(pw_context_data_field(ctx), c->field) == 0,
                 "%s: field '%s', want '%s'", c->name, pw_context_data_field(ctx),
                 c->field ? c->field : "");
        PW_CHECK(strstr(pw_context_message(ctx), c->msg) != NULL, "%s: message '%s'", c->name,
                 pw_context_message(ctx));
        PW_CHECK(strcmp(pw_context_data_file(ctx), p) == 0, "%s: file", c->name);
        pw_wheel_profile_destroy(pr);
    }
    pw_wheel_profile *pr = NULL;
    PW_CHECK(pw_wheel_profile_load(ctx, io_path("pb-none.csv"), 0.73, &pr) == PW_ENOENT,
             "missing file");
    pw_context_destroy(ctx);
}

/* An analysis reports sample i at line first_line + i: re-located past comment lines. */
static void test_locate(void)
{
    pw_context *ctx = pw_context_create();
    const char *p = io_write("prof-loc.csv", "# a\n# b\nangle_deg,deviation_um\n0,1\n45,2\n"
                                             "90,3\n\n135,4\n180,5\n225,6\n270,7\n315,8\n");
    pw_wheel_profile *pr = NULL;
    PW_CHECK(pw_wheel_profile_load(ctx, p, 0.73, &pr) == PW_OK, "%s", pw_context_message(ctx));
    if (pr) {
        pw_roughness_config cfg;
        pw_roughness_config_init(&cfg);
        cfg.wheel_diameter_m = 0.73;
        cfg.data_file = p;
        cfg.angle_field = pw_wheel_profile_angle_column(pr);
        cfg.deviation_field = pw_wheel_profile_deviation_column(pr);
        cfg.closure_tolerance_m = 0;
        /* Move the last point to 360°: a closed profile whose last deviation (8 µm) does not
         * close on the first (1 µm): the analysis names sample 8 (index 7), deviation. */
        double th[8], r[8];
        for (size_t i = 0; i < 8; i++) {
            th[i] = pw_wheel_profile_angles(pr)[i];
            r[i] = pw_wheel_profile_deviations(pr)[i];
        }
        th[7] = 2.0 * M_PI;
        pw_roughness *rg = NULL;
        pw_roughness_order o[8];
        pw_roughness_summary s;
        PW_CHECK(pw_roughness_create(ctx, &cfg, 8, &rg) == PW_OK, "%s", pw_context_message(ctx));
        PW_CHECK(pw_roughness_execute(rg, th, r, 8, o, 8, &s) == PW_EDATA, "no closure");
        PW_CHECK(pw_context_data_line(ctx) == 2 + 7, "analysis line %zu",
                 pw_context_data_line(ctx));
        PW_CHECK(pw_wheel_profile_locate_error(ctx, pr, cfg.first_line) == PW_EDATA, "status kept");
        PW_CHECK(pw_context_data_line(ctx) == 12 && pw_context_data_column(ctx) == 5 &&
                     strcmp(pw_context_data_field(ctx), "deviation_um") == 0 &&
                     strstr(pw_context_message(ctx), "does not close") != NULL,
                 "re-located to %zu:%zu %s: %s", pw_context_data_line(ctx),
                 pw_context_data_column(ctx), pw_context_data_field(ctx), pw_context_message(ctx));
        /* An error of another file is left alone. */
        pw_table *t = NULL;
        pw_table_load(ctx, io_write("prof-other.csv", "a,b\n1,2\n3,x\n"), &t);
        PW_CHECK(pw_wheel_profile_locate_error(ctx, pr, 2) == PW_EDATA &&
                     pw_context_data_line(ctx) == 3,
                 "other file untouched: line %zu", pw_context_data_line(ctx));
        pw_roughness_destroy(rg);
    }
    pw_wheel_profile_destroy(pr);
    pw_context_destroy(ctx);
}

static void test_alloc(void)
{
    const char *p = write_profile("prof-alloc.csv", "angle_deg,deviation_mm", "%.4f", 30.0, "", 0);
    int clean = 1, ok = 0;
    for (long k = 0; k < 200 && !ok; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc cnt;
        pw_test_alloc_use(ctx, &cnt, k, 0);
        pw_wheel_profile *pr = NULL;
        pw_status st = pw_wheel_profile_load(ctx, p, 0.73, &pr);
        ok = st == PW_OK && cnt.failures == 0;
        clean &= st == PW_OK ? 1 : (st == PW_ENOMEM && !pr);
        pw_wheel_profile_destroy(pr);
        clean &= cnt.live == 0;
        pw_context_destroy(ctx);
    }
    PW_CHECK(ok && clean, "allocation failure at every k: PW_ENOMEM, nothing leaked");
}

int suite_profile(void)
{
    test_variants();
    test_round_trip();
    test_errors();
    test_locate();
    test_alloc();
    return pw_check_summary("io/profile");
}
