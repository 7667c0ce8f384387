/*
 * suite_settings.c — settings tables (polywear/core.h): defaults, parsing of every type, range
 * errors with their exact messages, unknown keys with a suggestion, the whole-struct check, the
 * help lines, and the YAML lines read back bit for bit.
 */
#include "pw_check.h"
#include "pw_internal.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

typedef enum { M_ARKODE, M_CVODE } method_;

typedef struct {
    double rtol;
    double atol;
    double speed; /* [m/s], text in km/h */
    double angle; /* NaN = auto */
    size_t nx;
    int order;
    long steps;
    unsigned long long seed;
    int fast;
    method_ method;
    unsigned parts;
} thing;

static const pw_setting_choice methods[] = {{"arkode", M_ARKODE}, {"cvode", M_CVODE}};
static const pw_setting_choice parts[] = {{"a", 1}, {"b", 2}, {"c", 4}, {"all", 7}, {"none", 0}};

static const pw_setting rows[] = {
    {"t.rtol", offsetof(thing, rtol), PW_SETTING_DOUBLE, "", NULL, 1.0, 1e-12, 1e-2, 0, 1e-6, NULL,
     0, "relative tolerance"},
    {"t.atol", offsetof(thing, atol), PW_SETTING_DOUBLE, "m", NULL, 1.0, 0, HUGE_VAL,
     PW_SETTING_MIN_OPEN | PW_SETTING_MAX_OPEN, 1e-10, NULL, 0, "absolute tolerance"},
    {"t.speed", offsetof(thing, speed), PW_SETTING_DOUBLE, "m/s", "km/h", 3.6, 0, 150, 0,
     85.0 / 3.6, NULL, 0, "forward speed"},
    {"t.angle", offsetof(thing, angle), PW_SETTING_DOUBLE, "rad", NULL, 1.0, -0.5, 0.5,
     PW_SETTING_MIN_OPEN | PW_SETTING_MAX_OPEN | PW_SETTING_NAN_AUTO, NAN, NULL, 0, "angle"},
    {"t.nx", offsetof(thing, nx), PW_SETTING_SIZE, "", NULL, 1.0, 1, 1000, 0, 12, NULL, 0,
     "elements"},
    {"t.order", offsetof(thing, order), PW_SETTING_INT, "", NULL, 1.0, -3, 8, 0, 5, NULL, 0,
     "order"},
    {"t.steps", offsetof(thing, steps), PW_SETTING_LONG, "", NULL, 1.0, 1, 1e12, 0, 10000000, NULL,
     0, "steps"},
    {"t.seed", offsetof(thing, seed), PW_SETTING_U64, "", NULL, 1.0, 0, 18446744073709551615.0, 0,
     1, NULL, 0, "seed"},
    {"t.fast", offsetof(thing, fast), PW_SETTING_BOOL, "", NULL, 1.0, 0, 1, 0, 0, NULL, 0,
     "faster forms"},
    {"t.method", offsetof(thing, method), PW_SETTING_ENUM, "", NULL, 1.0, -HUGE_VAL, HUGE_VAL, 0,
     M_ARKODE, methods, 2, "integrator"},
    {"t.parts", offsetof(thing, parts), PW_SETTING_FLAGS, "", NULL, 1.0, -HUGE_VAL, HUGE_VAL, 0, 7,
     parts, 5, "parts used"},
};
#define NROWS (sizeof rows / sizeof *rows)

/* set() must fail with code and exactly this message. */
static void expect_fail(pw_context *ctx, thing *t, const char *key, const char *text,
                        pw_status code, const char *msg)
{
    thing before = *t;
    pw_status st = pw_settings_set(ctx, rows, NROWS, t, key, text);
    PW_CHECK(st == code, "%s=%s: status %d, want %d", key, text, (int)st, (int)code);
    PW_CHECK(strcmp(pw_context_message(ctx), msg) == 0, "%s=%s: message '%s', want '%s'", key, text,
             pw_context_message(ctx), msg);
    PW_CHECK(memcmp(&before, t, sizeof before) == 0, "%s=%s: object unchanged", key, text);
    pw_context_clear(ctx);
}

static void test_defaults_and_parse(pw_context *ctx)
{
    thing t;
    memset(&t, 0xA5, sizeof t);
    pw_settings_defaults(rows, NROWS, &t);
    PW_CHECK(t.rtol == 1e-6 && t.atol == 1e-10 && t.speed == 85.0 / 3.6 && isnan(t.angle) &&
                 t.nx == 12 && t.order == 5 && t.steps == 10000000 && t.seed == 1 && t.fast == 0 &&
                 t.method == M_ARKODE && t.parts == 7,
             "defaults");
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &t) == PW_OK, "defaults pass the check");
    PW_CHECK(pw_settings_find(rows, NROWS, "t.seed") == &rows[7], "find");
    PW_CHECK(pw_settings_find(rows, NROWS, "t.sed") == NULL, "find unknown");

    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.rtol", "2.385e-7") == PW_OK &&
                 t.rtol == 2.385e-7,
             "double");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.speed", "61.3") == PW_OK &&
                 t.speed == 61.3 / 3.6,
             "km/h -> m/s: %.17g", t.speed);
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.angle", "-0.0523") == PW_OK &&
                 t.angle == -0.0523,
             "angle");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.angle", "auto") == PW_OK && isnan(t.angle),
             "auto");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.nx", "37") == PW_OK && t.nx == 37, "size");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.order", "-3") == PW_OK && t.order == -3,
             "int");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.steps", "123456789012") == PW_OK &&
                 t.steps == 123456789012L,
             "long");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.seed", "18446744073709551615") == PW_OK &&
                 t.seed == 18446744073709551615ULL,
             "u64 max: %llu", t.seed);
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.fast", "yes") == PW_OK && t.fast == 1,
             "bool yes");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.fast", "off") == PW_OK && t.fast == 0,
             "bool off");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.method", "cvode") == PW_OK &&
                 t.method == M_CVODE,
             "enum");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.parts", "c,a") == PW_OK && t.parts == 5,
             "flags");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, &t, "t.parts", "none") == PW_OK && t.parts == 0,
             "flags none");
    PW_CHECK(pw_context_status(ctx) == PW_OK, "no error recorded");
}

static void test_errors(pw_context *ctx)
{
    thing t;
    pw_settings_defaults(rows, NROWS, &t);
    expect_fail(ctx, &t, "t.rtl", "1e-7", PW_EINVAL,
                "unknown setting 't.rtl' (did you mean 't.rtol'?)");
    expect_fail(ctx, &t, "zzz.qqqq", "1", PW_EINVAL, "unknown setting 'zzz.qqqq'");
    expect_fail(ctx, &t, "t.rtol", "0.5", PW_ERANGE, "t.rtol = 0.5: must be in [1e-12, 0.01]");
    expect_fail(ctx, &t, "t.rtol", "1e-6x", PW_EINVAL, "t.rtol: '1e-6x' is not a number");
    expect_fail(ctx, &t, "t.rtol", "nan", PW_ERANGE, "t.rtol = nan: must be in [1e-12, 0.01]");
    expect_fail(ctx, &t, "t.atol", "0", PW_ERANGE, "t.atol = 0 m: must be finite and > 0 m");
    expect_fail(ctx, &t, "t.atol", "inf", PW_ERANGE, "t.atol = inf m: must be finite and > 0 m");
    expect_fail(ctx, &t, "t.speed", "600", PW_ERANGE,
                "t.speed = 600 km/h: must be in [0, 540] km/h");
    expect_fail(ctx, &t, "t.angle", "0.5", PW_ERANGE,
                "t.angle = 0.5 rad: must be in (-0.5, 0.5) rad or auto");
    expect_fail(ctx, &t, "t.nx", "-3", PW_EINVAL, "t.nx: '-3' is not a non-negative integer");
    expect_fail(ctx, &t, "t.nx", "0", PW_ERANGE, "t.nx = 0: must be in [1, 1000]");
    expect_fail(ctx, &t, "t.nx", "2.5", PW_EINVAL, "t.nx: '2.5' is not a non-negative integer");
    expect_fail(ctx, &t, "t.order", "9", PW_ERANGE, "t.order = 9: must be in [-3, 8]");
    expect_fail(ctx, &t, "t.order", "99999999999999999999", PW_ERANGE,
                "t.order = 99999999999999999999: must be in [-3, 8]");
    expect_fail(ctx, &t, "t.steps", "0", PW_ERANGE, "t.steps = 0: must be in [1, 1e+12]");
    expect_fail(ctx, &t, "t.fast", "2", PW_EINVAL,
                "t.fast: '2' is not 0/1, true/false, yes/no or on/off");
    expect_fail(ctx, &t, "t.method", "cvod", PW_EINVAL,
                "t.method: value 'cvod' is not one of arkode, cvode (did you mean 'cvode'?)");
    expect_fail(ctx, &t, "t.parts", "a,bb,c", PW_EINVAL,
                "t.parts: name 'bb' is not one of a, b, c, all, none (did you mean 'b'?)");
    expect_fail(ctx, &t, "t.parts", "a,,c", PW_EINVAL,
                "t.parts: 'a,,c' is not a comma list of names");
    PW_CHECK(pw_settings_set(ctx, rows, NROWS, NULL, "t.rtol", "1") == PW_EINVAL, "NULL object");
    pw_context_clear(ctx);

    /* The whole-struct check: the same ranges, the value in the input unit. */
    thing b = t;
    b.rtol = 0.5;
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "t.rtol = 0.5: must be in [1e-12, 0.01]") == 0,
             "check rtol: %s", pw_context_message(ctx));
    b = t;
    b.speed = 151.0;
    PW_CHECK(
        pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL &&
            strcmp(pw_context_message(ctx), "t.speed = 543.6 km/h: must be in [0, 540] km/h") == 0,
        "check speed: %s", pw_context_message(ctx));
    b = t;
    b.angle = INFINITY;
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL, "check angle inf");
    b = t;
    b.method = (method_)7;
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "t.method = 7: not one of arkode, cvode") == 0,
             "check enum: %s", pw_context_message(ctx));
    b = t;
    b.parts = 9;
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx),
                        "t.parts = 0x9: not a combination of a, b, c, all, none") == 0,
             "check flags: %s", pw_context_message(ctx));
    b = t;
    b.fast = 2;
    PW_CHECK(pw_settings_check(ctx, rows, NROWS, &b) == PW_EINVAL, "check bool 2");
    pw_context_clear(ctx);
}

static void test_help(void)
{
    char buf[256];
    struct {
        size_t row;
        const char *want;
    } cases[] = {
        {0, "relative tolerance, in [1e-12, 0.01]; default 1e-06"},
        {1, "absolute tolerance [m], finite and > 0; default 1e-10"},
        {2, "forward speed [km/h], in [0, 540]; default 85"},
        {3, "angle [rad], in (-0.5, 0.5) or auto; default auto"},
        {8, "faster forms: 0 or 1; default 0"},
        {9, "integrator: arkode | cvode; default arkode"},
        {10, "parts used, a comma list of a, b, c, all, none; default a,b,c"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        size_t len = pw_setting_format_help(&rows[cases[i].row], buf, sizeof buf);
        PW_CHECK(strcmp(buf, cases[i].want) == 0 && len == strlen(cases[i].want),
                 "help '%s', want '%s'", buf, cases[i].want);
    }
    /* A short buffer is cut and NUL-terminated; the wanted length is returned. */
    char small[8];
    size_t want = pw_setting_format_help(&rows[0], small, sizeof small);
    PW_CHECK(want == strlen(cases[0].want) && strcmp(small, "relativ") == 0, "cut: '%s' %zu", small,
             want);
}

/* Read YAML lines "key: value[  # unit]" back through pw_settings_set. */
static int read_back(pw_context *ctx, const char *yaml, thing *t)
{
    int n = 0;
    const char *p = yaml;
    while (*p) {
        const char *e = strchr(p, '\n');
        char line[256], *colon, *hash;
        size_t len = e ? (size_t)(e - p) : strlen(p);
        snprintf(line, sizeof line, "%.*s", (int)len, p);
        p += len + (e != NULL);
        hash = strstr(line, "  #");
        if (hash) {
            *hash = '\0';
        }
        colon = strstr(line, ": ");
        if (!colon) {
            return -1;
        }
        *colon = '\0';
        if (pw_settings_set(ctx, rows, NROWS, t, line, colon + 2) != PW_OK) {
            return -1;
        }
        n++;
    }
    return n;
}

static void test_yaml(pw_context *ctx)
{
    thing t;
    pw_settings_defaults(rows, NROWS, &t);
    char yaml[2048];
    size_t len = pw_settings_format_yaml(rows, NROWS, &t, "", yaml, sizeof yaml);
    PW_CHECK(len == strlen(yaml), "length");
    PW_CHECK(strstr(yaml, "t.rtol: 1e-06\n") && strstr(yaml, "t.atol: 1e-10  # m\n") &&
                 strstr(yaml, "t.speed: 85  # km/h\n") && strstr(yaml, "t.angle: auto  # rad\n") &&
                 strstr(yaml, "t.method: arkode\n") && strstr(yaml, "t.parts: a,b,c\n") &&
                 strstr(yaml, "t.fast: 0\n"),
             "default lines:\n%s", yaml);
    /* High-entropy values of every type come back bit for bit. */
    thing a = t;
    a.rtol = 2.385e-7 / 3.0;
    a.atol = 1.0 / 7.0;
    a.speed = 61.3 / 3.6;
    a.angle = -0.0523598775598;
    a.nx = 37;
    a.order = -2;
    a.steps = 987654321;
    a.seed = 9007199254740993ULL;
    a.fast = 1;
    a.method = M_CVODE;
    a.parts = 6;
    len = pw_settings_format_yaml(rows, NROWS, &a, "", yaml, sizeof yaml);
    thing b;
    pw_settings_defaults(rows, NROWS, &b);
    PW_CHECK(read_back(ctx, yaml, &b) == (int)NROWS, "read back: %s", pw_context_message(ctx));
    PW_CHECK(b.rtol == a.rtol && b.atol == a.atol && b.speed == a.speed && b.angle == a.angle &&
                 b.nx == a.nx && b.order == a.order && b.steps == a.steps && b.seed == a.seed &&
                 b.fast == a.fast && b.method == a.method && b.parts == a.parts,
             "round trip:\n%s", yaml);
    /* Indent and a buffer too small for everything. */
    char small[16];
    size_t want = pw_settings_format_yaml(rows, 1, &a, "  ", small, sizeof small);
    PW_CHECK(want > sizeof small && strlen(small) == sizeof small - 1 &&
                 strncmp(small, "  t.rtol: ", 10) == 0,
             "indent and cut: '%s'", small);
}

int suite_settings(void)
{
    int before = pw_check_failures_;
    pw_context *ctx = pw_context_create();
    test_defaults_and_parse(ctx);
    test_errors(ctx);
    test_help();
    test_yaml(ctx);
    pw_context_destroy(ctx);
    fprintf(stderr, "suite_settings: %d checks\n", pw_check_count_);
    return pw_check_failures_ - before;
}
