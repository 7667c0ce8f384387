/*
 * suite_sim_settings.c — the settings tables of the simulation's configuration parts: their
 * defaults are those of pw_sim_config_init (and the documented values), pw_sim_config_check
 * (what pw_sim_create runs) refuses every field outside its row's range with the row's key in
 * the message, keys of every part are reached through pw_sim_config_set (with a suggestion for
 * a misspelt one), and the YAML lines read back to the same configuration.
 */
#include "pw_check.h"
#include "pw_test_common.h"

#include "polywear/dynamics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void test_defaults(void)
{
    pw_sim_config init, filled;
    pw_sim_config_init(&init);
    memset(&filled, 0xA5, sizeof filled);
    size_t rows = 0;
    for (size_t p = 0; p < pw_sim_settings_part_count(); p++) {
        const pw_setting *t;
        size_t n;
        const char *name = pw_sim_settings_part(p, &t, &n);
        PW_CHECK(name && n > 0, "part %zu", p);
        pw_settings_defaults(t, n, pw_sim_config_part(&filled, p));
        const char *a = pw_sim_config_part_const(&init, p);
        const char *b = pw_sim_config_part_const(&filled, p);
        for (size_t i = 0; i < n; i++) {
            size_t len = strlen(name);
            PW_CHECK(strncmp(t[i].key, name, len) == 0 && t[i].key[len] == '.', "key %s in %s",
                     t[i].key, name);
            PW_CHECK(memcmp(a + t[i].offset, b + t[i].offset, pw_test_setting_size(t[i].type)) == 0,
                     "default of %s = pw_sim_config_init", t[i].key);
            PW_CHECK(t[i].help && t[i].help[0], "help of %s", t[i].key);
            rows++;
        }
    }
    PW_CHECK(rows >= 30, "%zu settings", rows);
    PW_CHECK(pw_sim_settings_part(99, NULL, NULL) == NULL, "part out of range");
    /* The documented defaults (polywear/dynamics.h). */
    PW_CHECK(init.solver.method == PW_SIM_ARKODE && init.solver.erk_order == 5 &&
                 init.solver.rtol == 1e-6 && init.solver.atol == 1e-10 &&
                 init.solver.atol_omega_ref == 0 && init.solver.max_step_s == 0 &&
                 init.solver.max_steps == 10000000 && init.solver.fast_math == 0,
             "solver defaults");
    PW_CHECK(init.contact.model == PW_SIM_CONTACT_POLACH &&
                 init.contact.output_model == PW_SIM_CONTACT_FASTSIM &&
                 init.contact.fastsim.nx == 12 && init.contact.fastsim.ny == 12 &&
                 init.contact.output_fastsim.nx == 20 && init.contact.output_fastsim.ny == 20 &&
                 isnan(init.contact.angle_rad) && init.contact.creep_speed_floor_mps == 1.0 &&
                 init.contact.polach.k_a == 1 && init.contact.polach.with_spin == 1,
             "contact defaults");
    PW_CHECK(init.track.av == 0 && isnan(init.track.aa) && init.track.length_m == 1000 &&
                 init.track.lambda_min_m == 1 && init.track.lambda_max_m == 120 &&
                 init.track.seed == 1 && init.track.components == PW_TRACK_ALL &&
                 init.track.harmonic_wavelength_m == 0,
             "track defaults");
    PW_CHECK(init.speed.v_mps == 85.0 / 3.6 && init.speed.n_profile == 0 && !init.speed.profile_t &&
                 init.profile.max_points == 8192 && init.profile.ramp_s == 0.1 &&
                 init.output.dt_s == 1e-4,
             "speed, profile, output defaults");
    size_t n;
    PW_CHECK(pw_sim_solver_settings(&n) && n == 8 && pw_sim_contact_settings(&n) &&
                 pw_sim_track_settings(&n) && pw_sim_speed_settings(&n) && n == 1 &&
                 pw_sim_profile_settings(&n) && pw_sim_output_settings(&n) && n == 1,
             "part tables");
}

/* A value just outside the row's range (or a value without a name). */
static void break_field(const pw_setting *s, void *part)
{
    char *f = (char *)part + s->offset;
    double bad = isfinite(s->max)   ? s->max + fabs(s->max) + 1.0
                 : isfinite(s->min) ? s->min - 1.0
                                    : HUGE_VAL;
    if ((s->flags & PW_SETTING_MIN_OPEN) && isfinite(s->min) && s->min == 0 && !isfinite(s->max)) {
        bad = 0; /* > 0: zero is out */
    }
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        *(double *)f = isfinite(s->max) || isfinite(s->min) ? bad : NAN;
        if (!isfinite(s->max) && (s->flags & PW_SETTING_MAX_OPEN)) {
            *(double *)f = HUGE_VAL; /* must be finite */
        }
        break;
    case PW_SETTING_SIZE:
        *(size_t *)f = isfinite(s->max) ? (size_t)bad : 0;
        break;
    case PW_SETTING_LONG:
        *(long *)f = 0;
        break;
    case PW_SETTING_U64:
        break; /* every value is in range */
    case PW_SETTING_INT:
    case PW_SETTING_BOOL:
        *(int *)f = 2;
        break;
    case PW_SETTING_ENUM:
        *(int *)f = 77;
        break;
    case PW_SETTING_FLAGS:
        *(unsigned *)f = 0x80;
        break;
    }
}

static void test_check(pw_context *ctx)
{
    pw_sim_config ok;
    pw_sim_config_init(&ok);
    PW_CHECK(pw_sim_config_check(ctx, &ok) == PW_OK, "defaults pass: %s", pw_context_message(ctx));
    size_t tested = 0;
    for (size_t p = 0; p < pw_sim_settings_part_count(); p++) {
        const pw_setting *t;
        size_t n;
        pw_sim_settings_part(p, &t, &n);
        for (size_t i = 0; i < n; i++) {
            if (t[i].type == PW_SETTING_U64) {
                continue;
            }
            pw_sim_config c = ok;
            break_field(&t[i], pw_sim_config_part(&c, p));
            pw_context_clear(ctx);
            pw_status st = pw_sim_config_check(ctx, &c);
            size_t kl = strlen(t[i].key);
            PW_CHECK(st == PW_EINVAL && strncmp(pw_context_message(ctx), t[i].key, kl) == 0 &&
                         pw_context_message(ctx)[kl] == ' ',
                     "%s out of range refused: %d '%s'", t[i].key, (int)st,
                     pw_context_message(ctx));
            tested++;
        }
    }
    PW_CHECK(tested >= 30, "%zu fields provoked", tested);
    /* What a row cannot say. */
    pw_sim_config c = ok;
    c.contact.model = PW_SIM_CONTACT_SAME;
    PW_CHECK(pw_sim_config_check(ctx, &c) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx),
                        "contact.model = 4: not one of polach, fastsim, linear, none") == 0,
             "contact.model same: %s", pw_context_message(ctx));
    c = ok;
    c.contact.polach.k_s = 0.7;
    c.contact.polach.k_a = 0.5;
    PW_CHECK(pw_sim_config_check(ctx, &c) == PW_EINVAL, "k_s > k_a");
    c = ok;
    c.track.av = 4.032e-7;
    c.track.lambda_max_m = 2000;
    PW_CHECK(pw_sim_config_check(ctx, &c) == PW_EINVAL &&
                 strstr(pw_context_message(ctx), "lambda_max (2000) <= length (1000)"),
             "band: %s", pw_context_message(ctx));
    c = ok;
    c.solver.rtol = 0.5;
    PW_CHECK(pw_sim_config_check(ctx, &c) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "solver.rtol = 0.5: must be in [1e-12, 0.01]") ==
                     0,
             "rtol message: %s", pw_context_message(ctx));
    c = ok;
    c.speed.v_mps = 151;
    PW_CHECK(
        pw_sim_config_check(ctx, &c) == PW_EINVAL &&
            strcmp(pw_context_message(ctx), "speed.v = 543.6 km/h: must be in [0, 540] km/h") == 0,
        "speed message: %s", pw_context_message(ctx));
    pw_context_clear(ctx);
}

static void test_set_and_yaml(pw_context *ctx)
{
    pw_sim_config c;
    pw_sim_config_init(&c);
    PW_CHECK(pw_sim_config_set(ctx, &c, "solver.rtol", "1e-7") == PW_OK && c.solver.rtol == 1e-7,
             "solver.rtol");
    PW_CHECK(pw_sim_config_set(ctx, &c, "contact.output_model", "same") == PW_OK &&
                 c.contact.output_model == PW_SIM_CONTACT_SAME,
             "contact.output_model");
    PW_CHECK(pw_sim_config_set(ctx, &c, "track.components", "vertical,cross-level") == PW_OK &&
                 c.track.components == (PW_TRACK_VERTICAL | PW_TRACK_CROSS_LEVEL),
             "track.components");
    PW_CHECK(pw_sim_config_set(ctx, &c, "speed.v", "42.7") == PW_OK && c.speed.v_mps == 42.7 / 3.6,
             "speed.v in km/h");
    PW_CHECK(pw_sim_config_set(ctx, &c, "track.seed", "9007199254740993") == PW_OK &&
                 c.track.seed == 9007199254740993ULL,
             "64-bit seed");
    PW_CHECK(pw_sim_config_set(ctx, &c, "contact.angle_rad", "0.0412") == PW_OK, "angle");
    PW_CHECK(pw_sim_config_set(ctx, &c, "solver.rtl", "1e-7") == PW_EINVAL &&
                 strcmp(pw_context_message(ctx),
                        "unknown setting 'solver.rtl' (did you mean 'solver.rtol'?)") == 0,
             "suggestion: %s", pw_context_message(ctx));
    PW_CHECK(pw_sim_config_set(ctx, &c, "output.dt_s", "2") == PW_ERANGE &&
                 strcmp(pw_context_message(ctx), "output.dt_s = 2 s: must be in [1e-07, 1] s") == 0,
             "range: %s", pw_context_message(ctx));
    pw_context_clear(ctx);
    /* The YAML lines of every part read back to the same settings. */
    char yaml[16384];
    size_t len = pw_sim_config_format_yaml(&c, "", yaml, sizeof yaml);
    PW_CHECK(len < sizeof yaml && strstr(yaml, "solver.rtol: 1e-07\n") &&
                 strstr(yaml, "speed.v: 42.7  # km/h\n") &&
                 strstr(yaml, "track.components: vertical,cross-level\n") &&
                 strstr(yaml, "contact.angle_rad: 0.0412  # rad\n"),
             "yaml:\n%s", yaml);
    pw_sim_config d;
    pw_sim_config_init(&d);
    int lines = 0;
    for (char *line = strtok(yaml, "\n"); line; line = strtok(NULL, "\n")) {
        char *hash = strstr(line, "  #"), *colon = strstr(line, ": ");
        if (hash) {
            *hash = '\0';
        }
        if (!colon) {
            PW_CHECK(0, "line '%s'", line);
            continue;
        }
        *colon = '\0';
        PW_CHECK(pw_sim_config_set(ctx, &d, line, colon + 2) == PW_OK, "%s: %s", line,
                 pw_context_message(ctx));
        lines++;
    }
    PW_CHECK(memcmp(&c.solver, &d.solver, sizeof c.solver) == 0 &&
                 memcmp(&c.track, &d.track, sizeof c.track) == 0 &&
                 c.speed.v_mps == d.speed.v_mps && c.output.dt_s == d.output.dt_s &&
                 c.contact.output_model == d.contact.output_model &&
                 c.contact.angle_rad == d.contact.angle_rad,
             "round trip of %d lines", lines);
}

int suite_sim_settings(void)
{
    int before = pw_check_failures_;
    pw_context *ctx = pw_context_create();
    test_defaults();
    test_check(ctx);
    test_set_and_yaml(ctx);
    pw_context_destroy(ctx);
    fprintf(stderr, "suite_sim_settings: %d checks, %d failed\n", pw_check_count_,
            pw_check_failures_ - before);
    return pw_check_failures_ - before;
}
