/*
 * suite_peaks.c — the peak table format (pw_peak_table): save -> load -> save gives the same
 * bytes and the printed values back, optional columns in any order, located errors (code,
 * line:col, field) for each bad input, allocation failures without leaks.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        return NULL;
    }
    static char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static void test_round_trip(void)
{
    pw_context *ctx = pw_context_create();
    pw_peak_table *t = NULL;
    PW_CHECK(pw_peak_table_create(ctx, &t) == PW_OK, "create");
    if (!t) {
        pw_context_destroy(ctx);
        return;
    }
    const pw_peak_row rows[] = {
        {"m01", "bogie_z", 10.43885, 2.385e-3, 12.25, 0.0213, -26.2251, 0.4447, 10.2165, 10.6612,
         2},
        {"m06", "motor_z", 41.41234567891, 1.1e-1, 31.5, NAN, -9.58607, NAN, 41.1, NAN, 1},
        {"m06", "carbody y", 1.5, 7.5e-7, 6.0, NAN, -61.249, NAN, NAN, NAN, 0},
    };
    for (size_t i = 0; i < 3; i++) {
        PW_CHECK(pw_peak_table_add(t, &rows[i]) == PW_OK, "add %zu", i);
    }
    pw_peak_row bad = rows[0];
    bad.channel = NULL;
    PW_CHECK(pw_peak_table_add(t, &bad) == PW_EINVAL && pw_peak_table_size(t) == 3, "NULL name");
    const char *p1 = io_path("peaks-1.csv"), *p2 = io_path("peaks-2.csv");
    FILE *f = fopen(p1, "w");
    PW_CHECK(f && pw_peak_table_save(ctx, t, f) == PW_OK, "save");
    fclose(f);
    char first[8192];
    snprintf(first, sizeof first, "%s", slurp(p1));
    PW_CHECK(strstr(first,
                    "run,channel,frequency_hz,psd,prominence_db,damping_ratio,level_db,"
                    "bandwidth_hz,f_low_hz,f_high_hz,half_power_sides\n"
                    "m01,bogie_z,10.43885,0.002385,12.25,0.0213,-26.2251,0.4447,10.2165,"
                    "10.6612,2\n"
                    "m06,motor_z,41.41234568,0.11,31.5,nan,-9.58607,nan,41.1,nan,1\n") == first,
             "text: %s", first);
    pw_peak_table *b = NULL;
    PW_CHECK(pw_peak_table_load(ctx, p1, &b) == PW_OK, "%s", pw_context_message(ctx));
    if (b) {
        PW_CHECK(pw_peak_table_size(b) == 3, "%zu rows", pw_peak_table_size(b));
        const pw_peak_row *r = pw_peak_table_row(b, 1);
        PW_CHECK(r && strcmp(r->run, "m06") == 0 && strcmp(r->channel, "motor_z") == 0, "names");
        PW_CHECK(r && r->frequency_hz == 41.41234568 && r->psd == 0.11 && isnan(r->damping_ratio) &&
                     r->f_low_hz == 41.1 && r->half_power_sides == 1,
                 "values to the printed precision");
        PW_CHECK(strcmp(pw_peak_table_row(b, 2)->channel, "carbody y") == 0, "space in a name");
        PW_CHECK(pw_peak_table_line(b, 2) == 4 && pw_peak_table_cell_column(b, 2, "channel") == 5 &&
                     pw_peak_table_cell_column(b, 1, "psd") == 25,
                 "locations %zu %zu %zu", pw_peak_table_line(b, 2),
                 pw_peak_table_cell_column(b, 2, "channel"),
                 pw_peak_table_cell_column(b, 1, "psd"));
        f = fopen(p2, "w");
        PW_CHECK(f && pw_peak_table_save(ctx, b, f) == PW_OK, "save again");
        fclose(f);
        PW_CHECK(strcmp(slurp(p2), first) == 0, "save -> load -> save: same bytes");
        PW_CHECK(strcmp(pw_peak_table_path(b), p1) == 0, "path");
    }
    pw_peak_table_destroy(b);
    pw_peak_table_destroy(t);
    pw_peak_table_destroy(NULL);

    /* Only the required columns, in another order, a blank line, a comment. */
    const char *p = io_write("peaks-min.csv", "# picked by hand\nfrequency_hz;channel\n"
                                              "20.9;frame_z\n\n31.1;\"frame,y\"\n");
    PW_CHECK(pw_peak_table_load(ctx, p, &b) == PW_OK, "%s", pw_context_message(ctx));
    if (b) {
        PW_CHECK(pw_peak_table_size(b) == 2 && pw_peak_table_row(b, 1)->frequency_hz == 31.1 &&
                     strcmp(pw_peak_table_row(b, 1)->channel, "frame,y") == 0 &&
                     strcmp(pw_peak_table_row(b, 0)->run, "") == 0 &&
                     isnan(pw_peak_table_row(b, 0)->prominence_db) &&
                     pw_peak_table_row(b, 0)->half_power_sides == -1,
                 "minimal table");
        PW_CHECK(!pw_peak_table_has_column(b, "prominence_db") &&
                     pw_peak_table_has_column(b, "channel") && pw_peak_table_line(b, 1) == 5,
                 "columns present; line %zu", pw_peak_table_line(b, 1));
    }
    pw_peak_table_destroy(b);
    pw_context_destroy(ctx);
}

static void test_errors(void)
{
    static const struct {
        const char *name, *text;
        pw_status code;
        size_t line, col;
        const char *field, *msg;
    } cases[] = {
        {"pk-cols.csv", "run,chan,frequency_hz\nr1,z,10\n", PW_EDATA, 1, 1, "channel",
         "needs the columns channel and frequency_hz"},
        {"pk-freq.csv", "run,channel,frequency_hz\nr1,z,10\nr1,z,-3\n", PW_EDATA, 3, 6,
         "frequency_hz", "bad frequency '-3'"},
        {"pk-freqtext.csv", "run,channel,frequency_hz\nr1,z,10 Hz\n", PW_EDATA, 2, 6,
         "frequency_hz", "bad frequency '10 Hz'"},
        {"pk-fields.csv", "run,channel,frequency_hz\nr1,z,10\nr2,z\n", PW_EDATA, 3, 1, NULL,
         "2 fields, the header has 3"},
        {"pk-num.csv", "channel,frequency_hz,prominence_db\nz,10,12dB\n", PW_EDATA, 2, 6,
         "prominence_db", "non-numeric value '12dB' in column prominence_db"},
        {"pk-sides.csv", "channel,frequency_hz,half_power_sides\nz,10,3\n", PW_EDATA, 2, 6,
         "half_power_sides", "must be 0, 1 or 2"},
    };
    pw_context *ctx = pw_context_create();
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const char *p = io_write(cases[k].name, cases[k].text);
        pw_peak_table *t = NULL;
        pw_status st = pw_peak_table_load(ctx, p, &t);
        PW_CHECK(st == cases[k].code && !t, "%s: status %d", cases[k].name, (int)st);
        PW_CHECK(pw_context_data_line(ctx) == cases[k].line &&
                     pw_context_data_column(ctx) == cases[k].col,
                 "%s: at %zu:%zu, want %zu:%zu", cases[k].name, pw_context_data_line(ctx),
                 pw_context_data_column(ctx), cases[k].line, cases[k].col);
        PW_CHECK(!cases[k].field || strcmp(pw_context_data_field(ctx), cases[k].field) == 0,
                 "%s: field %s", cases[k].name, pw_context_data_field(ctx));
        PW_CHECK(strstr(pw_context_message(ctx), cases[k].msg) != NULL, "%s: %s", cases[k].name,
                 pw_context_message(ctx));
        pw_peak_table_destroy(t);
    }
    pw_peak_table *t = NULL;
    PW_CHECK(pw_peak_table_load(ctx, io_path("pk-none.csv"), &t) == PW_ENOENT, "missing file");
    pw_context_destroy(ctx);
}

static void test_alloc(void)
{
    char text[4096];
    size_t off = (size_t)snprintf(text, sizeof text, "run,channel,frequency_hz,prominence_db\n");
    for (int i = 0; i < 100; i++) {
        off += (size_t)snprintf(text + off, sizeof text - off, "run%d,ch%d,%d.5,%d\n", i % 3, i % 5,
                                i + 1, i);
    }
    const char *p = io_write("pk-alloc.csv", text);
    int ok = 0, clean = 1;
    for (long k = 0; k < 400 && !ok; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc cnt;
        pw_test_alloc_use(ctx, &cnt, k, 0);
        pw_peak_table *t = NULL;
        pw_status st = pw_peak_table_load(ctx, p, &t);
        ok = st == PW_OK && cnt.failures == 0 && pw_peak_table_size(t) == 100;
        clean &= st == PW_OK || (st == PW_ENOMEM && !t);
        pw_peak_table_destroy(t);
        clean &= cnt.live == 0;
        pw_context_destroy(ctx);
    }
    PW_CHECK(ok && clean, "allocation failure at every k: PW_ENOMEM, nothing leaked");
}

int suite_peaks(void)
{
    test_round_trip();
    test_errors();
    test_alloc();
    return pw_check_summary("io/peaks");
}
