/*
 * gen_campaign.c — deterministic generator of large campaign CSVs for the ingest benchmark
 * (`--bench-mb`, tests/bench/run_ingest_bench.sh, docs/benchmarks.md): a fast modal stand-in
 * (~1 GiB in seconds) with the columns of the sample campaign.
 *
 * It does not make data-samples/campaign/: the sample campaign is simulated with the vehicle
 * model by `polywear synth data-samples/synth/metro-3runs.yaml`. The OUTDIR mode writes a
 * modal stand-in campaign (three 90 s runs) for
 * comparisons and for the benchmark's small-file case; nothing committed is made by it.
 *
 * The "vehicle" is a superposition of damped modal responses: each mode k is a single-degree-
 * of-freedom resonator
 *
 *     z'' + 2 zeta w z' + w^2 z = w u(t),   y = z'                              (1)
 *
 * whose output y has peak gain 1/(2 zeta) at w (like the base-excitation transmissibility of an
 * SDOF) and an exact half-power bandwidth of 2 zeta w, so a half-power damping estimate from the
 * PSD recovers zeta. Eq. (1) is integrated exactly for a piecewise-constant (zero-order hold)
 * input by its state-transition matrix, so the discrete filter is stable for any step.
 *
 * The modes are driven by (a) broadband track irregularity (Gaussian white noise whose rms
 * grows linearly with speed; vertical, lateral and cross-level) and (b) the polygonal wheel: a
 * radius deviation sum_n d_n cos(n theta + phi_n), theta the wheel rotation angle, imposed at the
 * contact acts as a base acceleration d_n (n Omega)^2 cos(n theta + phi_n) with Omega = 2 V / D,
 * i.e. order n excites f = n V / (pi D) (Fu, Bruni & Luo, wheel polygonization of a metro
 * vehicle). Modal frequencies are the measured bogie peaks of that paper (bogie frame roll 10.4,
 * bounce 20.9, yaw 31.1 Hz, motor bounce 41.4 Hz) plus carbody bounce 1.2 Hz, carbody lateral
 * 0.9 Hz and bogie lateral 33 Hz; see data-samples/README.md for the table, the channel gains and
 * the seeds.
 *
 * Everything is deterministic: a xoshiro256** generator seeded through splitmix64 (Vigna), the
 * Box–Muller transform for Gaussians, one fixed order of draws, numbers printed with an integer
 * fixed-point formatter (no locale, no printf rounding differences).
 *
 * Usage:
 *   gen_campaign OUTDIR                  the modal stand-in campaign: OUTDIR/campaign.yaml +
 *                                        three run CSVs (not the committed sample campaign)
 *   gen_campaign --bench-mb N FILE       write one large CSV of >= N MiB (repeated trips)
 *   gen_campaign --help
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FS_HZ            500.0             /* sample rate [Hz] */
#define WHEEL_DIAMETER_M 0.73              /* nominal wheel diameter D [m] (docs/design.md §7) */
#define TRIP_DURATION_S  90.0              /* one station-to-station trip [s] */
#define CRUISE_KMH       85.0              /* cruise speed [km/h] */
#define G0               9.80665           /* standard gravity [m/s^2] (CGPM 1901) */
#define TWO_PI           6.283185307179586 /* 2 pi */
#define BASE_SEED        UINT64_C(20260210)

/* ---- PRNG: splitmix64 seeding + xoshiro256** (Blackman & Vigna 2018) ------------------- */

typedef struct {
    uint64_t s[4];
} rng;

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

static void rng_seed(rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&x);
    }
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t rng_next(rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

/* Uniform on (0, 1): the top 53 bits, offset by half a step so that log() never sees 0. */
static double rng_uniform(rng *r)
{
    return ((double)(rng_next(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* Standard normal by Box–Muller; both values of a pair are used, in a fixed order. */
typedef struct {
    rng r;
    double spare;
    int has_spare;
} gauss;

static double gauss_next(gauss *g)
{
    if (g->has_spare) {
        g->has_spare = 0;
        return g->spare;
    }
    double u1 = rng_uniform(&g->r);
    double u2 = rng_uniform(&g->r);
    double rad = sqrt(-2.0 * log(u1));
    g->spare = rad * sin(TWO_PI * u2);
    g->has_spare = 1;
    return rad * cos(TWO_PI * u2);
}

/* ---- Modal resonators, Eq. (1), exact ZOH discretisation -------------------------------- */

typedef struct {
    double phi[2][2]; /* state transition e^{A T} */
    double gam[2];    /* input vector A^{-1} (e^{A T} - I) B */
    double x[2];      /* state (z, z') */
} resonator;

static void resonator_init(resonator *m, double f_hz, double zeta, double dt)
{
    double w = TWO_PI * f_hz;
    double sigma = zeta * w;
    double wd = w * sqrt(1.0 - zeta * zeta);
    double e = exp(-sigma * dt);
    double c = cos(wd * dt);
    double s = sin(wd * dt);
    /* e^{At} for A = [[0, 1], [-w^2, -2 zeta w]] (underdamped). */
    m->phi[0][0] = e * (c + sigma / wd * s);
    m->phi[0][1] = e * (s / wd);
    m->phi[1][0] = -e * (w * w / wd) * s;
    m->phi[1][1] = e * (c - sigma / wd * s);
    /* B = [0, w]: Gamma = A^{-1}(Phi - I)B = [(1 - Phi22 - 2 zeta w Phi12)/w, w Phi12]. */
    m->gam[0] = (1.0 - m->phi[1][1] - 2.0 * zeta * w * m->phi[0][1]) / w;
    m->gam[1] = w * m->phi[0][1];
    m->x[0] = 0.0;
    m->x[1] = 0.0;
}

/* Advance one sample with input u held over the step; returns the output y = z' before the
 * step (so output and input of one sample are those of the same instant). */
static double resonator_step(resonator *m, double u)
{
    double y = m->x[1];
    double x0 = m->phi[0][0] * m->x[0] + m->phi[0][1] * m->x[1] + m->gam[0] * u;
    double x1 = m->phi[1][0] * m->x[0] + m->phi[1][1] * m->x[1] + m->gam[1] * u;
    m->x[0] = x0;
    m->x[1] = x1;
    return y;
}

/* ---- The vehicle: modes, inputs, channels ---------------------------------------------- */

enum { IN_Z, IN_Y, IN_ROLL, N_IN };
enum { M_CB_LAT, M_CB_BOUNCE, M_BF_ROLL, M_BF_BOUNCE, M_BF_YAW, M_BF_LAT, M_MOTOR_BOUNCE, N_MODES };
enum { CH_CB_Z, CH_CB_Y, CH_BF_Z, CH_BF_Y, CH_MOTOR_Z, N_CH };

typedef struct {
    const char *label;
    double f_hz;     /* undamped natural frequency [Hz] */
    double zeta;     /* damping ratio [-] */
    double in[N_IN]; /* weights of the vertical, lateral and cross-level inputs */
} mode_def;

/* The "true" vehicle. Frequencies: measured bogie peaks of Fu, Bruni & Luo (10.4, 20.9, 31.1,
 * 41.4 Hz) and typical carbody/bogie lateral values; damping ratios of a few per cent for the
 * bogie and motor, larger for the carbody (secondary dampers). */
static const mode_def modes[N_MODES] = {
    [M_CB_LAT] = {"carbody_lateral", 0.9, 0.08, {[IN_Y] = 1.0}},
    [M_CB_BOUNCE] = {"carbody_bounce", 1.2, 0.08, {[IN_Z] = 1.0}},
    [M_BF_ROLL] = {"bogie_frame_roll", 10.4, 0.05, {[IN_Y] = 0.5, [IN_ROLL] = 1.0}},
    [M_BF_BOUNCE] = {"bogie_frame_bounce", 20.9, 0.04, {[IN_Z] = 1.0}},
    [M_BF_YAW] = {"bogie_frame_yaw", 31.1, 0.03, {[IN_Y] = 1.0}},
    [M_BF_LAT] = {"bogie_frame_lateral", 33.0, 0.03, {[IN_Y] = 1.0}},
    [M_MOTOR_BOUNCE] = {"motor_bounce", 41.4, 0.025, {[IN_Z] = 1.0}},
};

typedef struct {
    const char *name;   /* campaign channel name */
    const char *column; /* CSV column */
    const char *unit;   /* unit written in the CSV */
    const char *location;
    const char *direction;
    const char *position;
    double gain[N_MODES]; /* modal participation [-] */
    double direct_z;      /* direct (non-resonant) share of the vertical input [-] */
    double direct_y;      /* direct share of the lateral input [-] */
    double noise_rms;     /* sensor noise floor, rms over 0..fs/2 [m/s^2] */
    int decimals;         /* printed decimals in the CSV unit */
} channel_def;

/* Gains chosen for realistic levels (carbody rms ~0.1-0.3 m/s^2, bogie frame ~1-3 m/s^2 at
 * cruise) and a structure-borne share of the bogie/motor modes on the carbody floor, so the
 * polygon resonance is visible in the carbody ride index too. */
static const channel_def channels[N_CH] = {
    [CH_CB_Z] = {.name = "carbody_z",
                 .column = "acc_carbody_z",
                 .unit = "m/s^2",
                 .location = "carbody",
                 .direction = "vertical",
                 .position = "car 1 floor above bogie 1",
                 .gain = {[M_CB_BOUNCE] = 0.065, [M_BF_BOUNCE] = 0.020, [M_MOTOR_BOUNCE] = 0.005},
                 .noise_rms = 0.004,
                 .decimals = 6},
    [CH_CB_Y] =
        {.name = "carbody_y",
         .column = "acc_carbody_y",
         .unit = "m/s^2",
         .location = "carbody",
         .direction = "lateral",
         .position = "car 1 floor above bogie 1",
         .gain = {[M_CB_LAT] = 0.070, [M_BF_ROLL] = 0.010, [M_BF_YAW] = 0.004, [M_BF_LAT] = 0.004},
         .noise_rms = 0.004,
         .decimals = 6},
    [CH_BF_Z] = {.name = "bogie_z",
                 .column = "acc_bogie_z",
                 .unit = "m/s^2",
                 .location = "bogie_frame",
                 .direction = "vertical",
                 .position = "bogie 1 frame, left side beam above axle 1",
                 .gain = {[M_BF_ROLL] = 0.030, [M_BF_BOUNCE] = 0.080, [M_MOTOR_BOUNCE] = 0.045},
                 .direct_z = 0.015,
                 .noise_rms = 0.010,
                 .decimals = 5},
    [CH_BF_Y] = {.name = "bogie_y",
                 .column = "acc_bogie_y",
                 .unit = "m/s^2",
                 .location = "bogie_frame",
                 .direction = "lateral",
                 .position = "bogie 1 frame, left side beam above axle 1",
                 .gain = {[M_BF_ROLL] = 0.080, [M_BF_YAW] = 0.050, [M_BF_LAT] = 0.060},
                 .direct_y = 0.020,
                 .noise_rms = 0.010,
                 .decimals = 5},
    [CH_MOTOR_Z] = {.name = "motor_z",
                    .column = "acc_motor_z_g",
                    .unit = "g",
                    .location = "motor",
                    .direction = "vertical",
                    .position = "linear motor of bogie 1, front end",
                    .gain = {[M_BF_BOUNCE] = 0.030, [M_MOTOR_BOUNCE] = 0.150},
                    .direct_z = 0.25,
                    .noise_rms = 0.020,
                    .decimals = 5},
};

/* Track irregularity, as base acceleration at the wheel: white Gaussian noise of rms
 * track_rms_85 at 85 km/h, scaled with (V / 85 km/h)^1.5 (an irregularity displacement spectrum
 * falling as Omega^-4 gives an acceleration PSD growing with V^3) and low-passed by one pole at
 * f_c = V / TRACK_LAMBDA_C: wavelengths shorter than TRACK_LAMBDA_C are small on a good track, so
 * at low speed the bogie modes are excited mainly by the polygon. */
static const double track_rms_85[N_IN] = {10.0, 8.0, 4.5}; /* [m/s^2]: vertical, lateral, roll */
#define TRACK_LAMBDA_C 1.0                                 /* [m] */

/* Wheel polygon: orders and phases; the depth (peak radius deviation) grows with service. */
#define N_ORDERS 3
static const int poly_order[N_ORDERS] = {4, 8, 9};
static const double poly_phase[N_ORDERS] = {0.61, 2.35, 4.02}; /* [rad] */
/* Lateral share of the polygon excitation (through creepage), and its phase lag [rad]. */
#define POLY_LATERAL_SHARE 0.45
#define POLY_LATERAL_LAG   0.7

typedef struct {
    const char *name;
    const char *file;
    const char *date;
    double months;
    double depth_mm[N_ORDERS]; /* depth of orders 4, 8, 9 [mm] */
    double accel;              /* traction acceleration [m/s^2] */
    double brake;              /* service braking deceleration [m/s^2] */
} run_def;

static const run_def runs[3] = {
    {"m01", "run-m01.csv", "2026-02-10", 1.0, {0.004, 0.020, 0.015}, 0.70, 0.80},
    {"m02", "run-m02.csv", "2026-03-12", 2.0, {0.007, 0.040, 0.030}, 0.67, 0.83},
    {"m06", "run-m06.csv", "2026-07-09", 6.0, {0.015, 0.100, 0.075}, 0.72, 0.78},
};

/* ---- Speed profile of one trip: standstill, jerk-limited traction, cruise, braking ------- */

#define STAND_S 2.0 /* standstill at each end [s] */
#define JERK    0.7 /* jerk of the acceleration ramps [m/s^3] */

/* Speed [m/s] at time s into a jerk-limited trapezoidal acceleration phase of rate a from 0 to
 * vc (ramps of tau = a / JERK; total duration vc/a + tau). */
static double ramp_speed(double s, double a, double vc)
{
    double tau = a / JERK;
    double total = vc / a + tau;
    if (s <= 0.0) {
        return 0.0;
    }
    if (s < tau) {
        return a * s * s / (2.0 * tau);
    }
    if (s < total - tau) {
        return a * tau / 2.0 + a * (s - tau);
    }
    if (s < total) {
        double r = total - s;
        return vc - a * r * r / (2.0 * tau);
    }
    return vc;
}

static double trip_speed(double t, double accel, double brake)
{
    double vc = CRUISE_KMH / 3.6;
    double ta = vc / accel + accel / JERK;
    double tb = vc / brake + brake / JERK;
    double t_cruise0 = STAND_S + ta;
    double t_brake0 = TRIP_DURATION_S - STAND_S - tb;
    if (t < t_cruise0) {
        return ramp_speed(t - STAND_S, accel, vc);
    }
    if (t < t_brake0) {
        /* A gentle wander of the speed controller, zero at both ends of the cruise. */
        double s = t - t_cruise0;
        double len = t_brake0 - t_cruise0;
        return vc + (0.3 / 3.6) * sin(0.5 * TWO_PI * s / len) * sin(TWO_PI * s / 6.1);
    }
    return ramp_speed(TRIP_DURATION_S - STAND_S - t, brake, vc);
}

/* ---- Fixed-point number formatting (exact, locale-free) --------------------------------- */

static char *put_fixed(char *p, double v, int decimals)
{
    static const double scale[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
    long long q = llround(v * scale[decimals]);
    if (q < 0) {
        *p++ = '-';
        q = -q;
    }
    char tmp[32];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + (int)(q % 10));
        q /= 10;
    } while (q > 0 || n <= decimals);
    for (int i = n - 1; i >= 0; i--) {
        *p++ = tmp[i];
        if (i == decimals && decimals > 0) {
            *p++ = '.';
        }
    }
    return p;
}

/* ---- One simulated record ---------------------------------------------------------------- */

typedef struct {
    resonator m[N_MODES];
    gauss g;
    double lp[N_IN]; /* one-pole low-pass states of the track inputs [m/s^2] */
    double theta;    /* wheel rotation angle [rad], wrapped to [0, 2 pi) */
    double v_prev;
} sim;

static void sim_init(sim *s, uint64_t seed)
{
    double dt = 1.0 / FS_HZ;
    for (int k = 0; k < N_MODES; k++) {
        resonator_init(&s->m[k], modes[k].f_hz, modes[k].zeta, dt);
    }
    rng_seed(&s->g.r, seed);
    s->g.has_spare = 0;
    for (int i = 0; i < N_IN; i++) {
        s->lp[i] = 0.0;
    }
    s->theta = 0.0;
    s->v_prev = 0.0;
}

/* Produce the 5 channel values [m/s^2] for one sample at speed v [m/s]. */
static void sim_step(sim *s, double v, const double depth_mm[N_ORDERS], double acc[N_CH])
{
    double dt = 1.0 / FS_HZ;
    /* Wheel angle by the trapezoidal rule on the speed. */
    s->theta += 0.5 * (s->v_prev + v) * dt * 2.0 / WHEEL_DIAMETER_M;
    s->theta = fmod(s->theta, TWO_PI);
    s->v_prev = v;

    double in[N_IN];
    double vs = pow(v / (CRUISE_KMH / 3.6), 1.5);
    double alpha = exp(-TWO_PI * (v / TRACK_LAMBDA_C) * dt);
    for (int i = 0; i < N_IN; i++) {
        /* Draw even at standstill, so the noise sequence does not depend on the speed. */
        double w = track_rms_85[i] * vs * gauss_next(&s->g);
        s->lp[i] = alpha * s->lp[i] + (1.0 - alpha) * w;
        /* One-pole low-pass of white noise keeps the PSD level below f_c; at f_c << fs the
         * rms shrinks by sqrt((1 - alpha) / (1 + alpha)), which is the intended attenuation
         * of the short wavelengths (the level of the long waves is what track_rms_85 sets). */
        in[i] = s->lp[i];
    }
    double omega = 2.0 * v / WHEEL_DIAMETER_M;
    double pz = 0.0, py = 0.0;
    for (int j = 0; j < N_ORDERS; j++) {
        double n = (double)poly_order[j];
        double amp = depth_mm[j] * 1e-3 * (n * omega) * (n * omega);
        double ph = fmod(n * s->theta + poly_phase[j], TWO_PI);
        pz += amp * cos(ph);
        py += POLY_LATERAL_SHARE * amp * sin(ph + POLY_LATERAL_LAG);
    }
    in[IN_Z] += pz;
    in[IN_Y] += py;

    double y[N_MODES];
    for (int k = 0; k < N_MODES; k++) {
        double u = 0.0;
        for (int i = 0; i < N_IN; i++) {
            u += modes[k].in[i] * in[i];
        }
        y[k] = resonator_step(&s->m[k], u);
    }
    for (int c = 0; c < N_CH; c++) {
        double a = channels[c].direct_z * in[IN_Z] + channels[c].direct_y * in[IN_Y];
        for (int k = 0; k < N_MODES; k++) {
            a += channels[c].gain[k] * y[k];
        }
        acc[c] = a + channels[c].noise_rms * gauss_next(&s->g);
    }
}

/* Returns the number of bytes written. */
static long long write_header(FILE *f)
{
    int n = fprintf(f, "time_s,speed_kmh");
    for (int c = 0; c < N_CH; c++) {
        n += fprintf(f, ",%s", channels[c].column);
    }
    n += fprintf(f, "\n");
    return n;
}

/* Format one CSV row; t_ms is the time in milliseconds (exact: fs = 500 Hz). */
static size_t format_row(char *buf, long long t_ms, double v, const double acc[N_CH])
{
    char *p = buf;
    p = put_fixed(p, (double)t_ms / 1000.0, 3);
    *p++ = ',';
    p = put_fixed(p, v * 3.6, 2);
    for (int c = 0; c < N_CH; c++) {
        double a = acc[c];
        if (strcmp(channels[c].unit, "g") == 0) {
            a /= G0;
        }
        *p++ = ',';
        p = put_fixed(p, a, channels[c].decimals);
    }
    *p++ = '\n';
    return (size_t)(p - buf);
}

/* Write n_trips consecutive trips (time continuing) of run r into f; stop early once
 * max_bytes have been written (0 = no limit). Returns bytes written, or -1 on error. */
static long long write_record(FILE *f, const run_def *r, uint64_t seed, long long n_trips,
                              long long max_bytes)
{
    sim s;
    sim_init(&s, seed);
    long long written = write_header(f);
    long long per_trip = (long long)llround(TRIP_DURATION_S * FS_HZ);
    char row[256];
    double acc[N_CH];
    for (long long trip = 0; trip < n_trips; trip++) {
        /* The last sample of a trip is the first of the next (both at standstill). */
        long long first = (trip == 0) ? 0 : 1;
        for (long long i = first; i <= per_trip; i++) {
            double t_in_trip = (double)i / FS_HZ;
            double v = trip_speed(t_in_trip, r->accel, r->brake);
            sim_step(&s, v, r->depth_mm, acc);
            long long t_ms = (trip * per_trip + i) * 2;
            size_t len = format_row(row, t_ms, v, acc);
            if (fwrite(row, 1, len, f) != len) {
                return -1;
            }
            written += (long long)len;
        }
        if (max_bytes > 0 && written >= max_bytes) {
            break;
        }
    }
    return ferror(f) ? -1 : written;
}

static int write_file(const char *path, const run_def *r, uint64_t seed, long long n_trips,
                      long long max_bytes)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        fprintf(stderr, "gen_campaign: error: path too long: %s\n", path);
        return 73;
    }
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        fprintf(stderr, "gen_campaign: error: cannot create %s: %s\n", tmp, strerror(errno));
        return 73;
    }
    static char buf[1 << 20];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    long long n = write_record(f, r, seed, n_trips, max_bytes);
    if (fclose(f) != 0 || n < 0) {
        fprintf(stderr, "gen_campaign: error: writing %s failed\n", tmp);
        remove(tmp);
        return 74;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "gen_campaign: error: cannot rename %s: %s\n", tmp, strerror(errno));
        remove(tmp);
        return 73;
    }
    fprintf(stderr, "gen_campaign: wrote %s (%lld bytes)\n", path, n);
    return 0;
}

static int write_yaml(const char *dir)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/campaign.yaml", dir);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "gen_campaign: error: cannot create %s: %s\n", tmp, strerror(errno));
        return 73;
    }
    fprintf(f,
            "# Modal stand-in campaign of the linear-motor metro (synthetic, benchmark helper).\n"
            "# Generated by data-samples/generators/gen_campaign.c: NOT the committed sample\n"
            "# campaign (that is `polywear synth`, data-samples/README.md).\n"
            "campaign: metro-standin-2026\n"
            "vehicle:\n"
            "  name: \"linear-motor metro\"\n"
            "  wheel_diameter_m: %.2f\n"
            "time:\n"
            "  column: time_s\n"
            "speed:\n"
            "  column: speed_kmh\n"
            "  unit: km/h\n"
            "channels:\n",
            WHEEL_DIAMETER_M);
    for (int c = 0; c < N_CH; c++) {
        fprintf(f,
                "  - name: %s\n    column: %s\n    unit: %s\n    location: %s\n"
                "    direction: %s\n    position: \"%s\"\n",
                channels[c].name, channels[c].column, channels[c].unit, channels[c].location,
                channels[c].direction, channels[c].position);
    }
    fprintf(f, "runs:\n");
    for (int r = 0; r < 3; r++) {
        fprintf(f,
                "  - name: %s\n    file: %s\n    date: %s\n    months_since_reprofiling: %g\n"
                "    zone: \"Station A - Station B\"\n",
                runs[r].name, runs[r].file, runs[r].date, runs[r].months);
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "gen_campaign: error: writing %s failed\n", tmp);
        remove(tmp);
        return 74;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "gen_campaign: error: cannot rename %s: %s\n", tmp, strerror(errno));
        remove(tmp);
        return 73;
    }
    fprintf(stderr, "gen_campaign: wrote %s\n", path);
    return 0;
}

static void usage(FILE *f)
{
    fputs("Usage: gen_campaign OUTDIR\n"
          "       gen_campaign --bench-mb N FILE\n\n"
          "Benchmark stand-in (modal superposition, not the vehicle model): with --bench-mb, one\n"
          "large CSV of at least N MiB (N >= 1) made of consecutive 90 s trips of run m06 (ingest\n"
          "benchmark); with OUTDIR, the modal stand-in campaign (campaign.yaml + run-m01.csv,\n"
          "run-m02.csv, run-m06.csv) into the existing folder OUTDIR. The committed sample\n"
          "campaign data-samples/campaign is made by `polywear synth` instead.\n"
          "See data-samples/README.md.\n",
          f);
}

int main(int argc, char **argv)
{
    if (argc == 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc == 4 && strcmp(argv[1], "--bench-mb") == 0) {
        char *end = NULL;
        errno = 0;
        long long mb = strtoll(argv[2], &end, 10);
        if (errno != 0 || end == argv[2] || *end != '\0' || mb < 1 || mb > 1000000) {
            fprintf(stderr, "gen_campaign: error: --bench-mb needs an integer >= 1, got '%s'\n",
                    argv[2]);
            return 64;
        }
        return write_file(argv[3], &runs[2], BASE_SEED + 1000, (long long)1 << 40,
                          mb * 1024 * 1024);
    }
    if (argc != 2 || argv[1][0] == '-') {
        usage(stderr);
        return 64;
    }
    const char *dir = argv[1];
    int rc = write_yaml(dir);
    for (int r = 0; r < 3 && rc == 0; r++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, runs[r].file);
        rc = write_file(path, &runs[r], BASE_SEED + (uint64_t)r, 1, 0);
    }
    return rc;
}
