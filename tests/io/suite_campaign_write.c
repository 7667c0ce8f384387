/*
 * suite_campaign_write.c — pw_campaign_save: the YAML it writes loads back (pw_campaign_load)
 * to the same names, units, locations, directions, runs and numbers; text that needs quoting
 * survives; incomplete descriptions are refused with PW_EINVAL before anything is written.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

static void test_round_trip(void)
{
    io_write("cw-a.csv", "time_s,speed_kmh,acc\n0,1,2\n");
    io_write("cw-b.csv", "time_s,speed_kmh,acc\n0,1,2\n");
    pw_channel_info ch[2];
    memset(ch, 0, sizeof ch);
    ch[0] = (pw_channel_info){"bogie_z",
                              "acc_bogie_z_g",
                              "g",
                              0,
                              PW_LOCATION_BOGIE_FRAME,
                              PW_DIRECTION_VERTICAL,
                              "bogie 1, \"front\""};
    ch[1] = (pw_channel_info){"carbody y",         "acc [m/s^2]",        "m/s^2", 0,
                              PW_LOCATION_CARBODY, PW_DIRECTION_LATERAL, ""};
    pw_run_info runs[2] = {
        {"m01", "cw-a.csv", "2026-03-14", 1.2385, "Line 2: depot-A", "synthetic; wheels: all"},
        {"yes", "cw-b.csv", "", NAN, "", ""},
    };
    pw_campaign_spec spec;
    pw_campaign_spec_init(&spec);
    spec.comment = "Written by the io tests\n(round trip)";
    spec.name = "cw: test";
    spec.vehicle_name = "metro LIM";
    spec.wheel_diameter_m = 0.7342;
    spec.time_column = "time_s";
    spec.speed_column = "speed_kmh";
    spec.speed_unit = "km/h";
    spec.channels = ch;
    spec.n_channels = 2;
    spec.runs = runs;
    spec.n_runs = 2;
    pw_context *ctx = pw_context_create();
    const char *p = io_path("cw.yaml");
    FILE *f = fopen(p, "w");
    PW_CHECK(f && pw_campaign_save(ctx, &spec, f) == PW_OK, "save: %s", pw_context_message(ctx));
    fclose(f);
    pw_campaign *c = NULL;
    PW_CHECK(pw_campaign_load(ctx, p, &c) == PW_OK, "load back: %s", pw_context_message(ctx));
    if (c) {
        PW_CHECK(strcmp(pw_campaign_name(c), "cw: test") == 0, "name '%s'", pw_campaign_name(c));
        PW_CHECK(pw_campaign_wheel_diameter(c) == 0.7342 && pw_campaign_has_speed(c), "vehicle");
        PW_CHECK(pw_campaign_channel_count(c) == 2 && pw_campaign_run_count(c) == 2, "counts");
        for (size_t i = 0; i < 2 && pw_campaign_channel_count(c) == 2; i++) {
            const pw_channel_info *g = pw_campaign_channel(c, i);
            PW_CHECK(strcmp(g->name, ch[i].name) == 0 && strcmp(g->column, ch[i].column) == 0 &&
                         strcmp(g->unit, ch[i].unit) == 0 && g->location == ch[i].location &&
                         g->direction == ch[i].direction &&
                         strcmp(g->position, ch[i].position) == 0,
                     "channel %zu: %s %s %s '%s'", i, g->name, g->column, g->unit, g->position);
        }
        PW_CHECK_TOL(pw_campaign_channel(c, 0)->to_si, 9.80665, 0, 0, "g -> m/s^2");
        for (size_t i = 0; i < 2 && pw_campaign_run_count(c) == 2; i++) {
            const pw_run_info *r = pw_campaign_run(c, i);
            PW_CHECK(strcmp(r->name, runs[i].name) == 0 && strcmp(r->date, runs[i].date) == 0 &&
                         strcmp(r->zone, runs[i].zone) == 0 &&
                         strcmp(r->notes, runs[i].notes) == 0 &&
                         strstr(r->csv_path, runs[i].csv_path) != NULL,
                     "run %zu: %s %s %s %s", i, r->name, r->date, r->zone, r->notes);
            /* A run without months is NaN on both sides: asked for explicitly. */
            if (isnan(runs[i].months_since_reprofiling)) {
                PW_CHECK_NAN(r->months_since_reprofiling, "months of run %zu unknown", i);
            } else {
                PW_CHECK_TOL(r->months_since_reprofiling, runs[i].months_since_reprofiling, 0, 0,
                             "months of run %zu", i);
            }
        }
        pw_campaign_destroy(c);
    }
    /* A uniform time base instead of a time column; no vehicle, no speed. */
    pw_campaign_spec_init(&spec);
    spec.fs_hz = 2385.5;
    spec.channels = ch;
    spec.n_channels = 1;
    spec.runs = runs;
    spec.n_runs = 1;
    f = fopen(p, "w");
    PW_CHECK(f && pw_campaign_save(ctx, &spec, f) == PW_OK, "save fs: %s", pw_context_message(ctx));
    fclose(f);
    c = NULL;
    PW_CHECK(pw_campaign_load(ctx, p, &c) == PW_OK, "load fs: %s", pw_context_message(ctx));
    if (c) {
        PW_CHECK(!pw_campaign_has_speed(c) && isnan(pw_campaign_wheel_diameter(c)), "minimal");
        pw_campaign_destroy(c);
    }
    /* Refused: no runs, no time base, unknown unit, diameter out of range. */
    f = fopen(p, "w");
    pw_campaign_spec bad = spec;
    bad.n_runs = 0;
    PW_CHECK(pw_campaign_save(ctx, &bad, f) == PW_EINVAL, "no runs");
    bad = spec;
    bad.fs_hz = NAN;
    PW_CHECK(pw_campaign_save(ctx, &bad, f) == PW_EINVAL, "no time base");
    bad = spec;
    bad.wheel_diameter_m = 7.0;
    PW_CHECK(pw_campaign_save(ctx, &bad, f) == PW_EINVAL, "diameter 7 m");
    pw_channel_info odd = ch[0];
    odd.unit = "km/h";
    bad = spec;
    bad.channels = &odd;
    PW_CHECK(pw_campaign_save(ctx, &bad, f) == PW_EINVAL &&
                 strstr(pw_context_message(ctx), "acceleration unit") != NULL,
             "speed unit on a channel: %s", pw_context_message(ctx));
    PW_CHECK(ftell(f) == 0, "nothing written on refusal");
    fclose(f);
    pw_context_destroy(ctx);
}

int suite_campaign_write(void)
{
    test_round_trip();
    return pw_check_summary("io/campaign_write");
}
