/*
 * bench_dynamics.c — cost of the short-term dynamics (lib/dynamics) against real time:
 * simulated running of the default metro vehicle (data-samples/models/metro-lim.yaml) at
 * 85 km/h on 8th-order wheels (0.1 mm), dt_out 1e-4 s, for several contact couplings. Not a
 * CTest; build and run as docs/dynamics.md "Performance" says:
 *   ./bench_dynamics [MODEL.yaml] [simulated_seconds] [erk_order] [repeats]
 *                    [match|scaling|accuracy|accuracy:match]
 * Prints one line per configuration: CPU time and wall time per simulated second (each the
 * best of `repeats` runs, default 3: the machine is shared, and the best run is the least
 * disturbed; CPU time of the process is less sensitive to other jobs than wall time), the
 * real-time factor from the CPU time, solver steps, RHS evaluations and contact solves per
 * simulated second. `match` runs only the configurations whose name contains it; `scaling`
 * runs the cost against duration (0.5, 1, 2, 4 s) and against the FASTSIM grid instead;
 * `accuracy[:match]` prints, for the (matching) ARKODE configurations, the largest error over
 * the run of N, Fy, P (per wheel, over its range) and of the motor acceleration against two
 * rtol 1e-9 references, the default coupling and FASTSIM 50 x 50 in the equations, with the
 * steps per second. BENCH_TRACK_AV=1.08e-6 in the environment runs every case on a rough rail.
 */
#define _POSIX_C_SOURCE 199309L
#include "polywear/dynamics.h"
#include "polywear/model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* pw_sim_create followed by pw_sim_set_sample_fn (the callback is installed on the object). */
static pw_status sim_create_with(pw_context *ctx, const pw_model *m, const pw_sim_config *cfg,
                                 pw_sim **out, pw_sim_sample_fn fn, void *user)
{
    pw_status st = pw_sim_create(ctx, m, cfg, out);
    if (st == PW_OK) {
        pw_sim_set_sample_fn(*out, fn, user);
    }
    return st;
}

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static pw_status sink(void *user, const pw_sim_sample *s)
{
    double *acc = user;
    *acc += s->wheels[0].power; /* touch the outputs so nothing is optimised away */
    return PW_OK;
}

typedef struct {
    const char *name;
    pw_sim_contact contact, output;
    size_t grid, out_grid;
    pw_sim_method method;
    double rtol;
    int fast_math;         /* pw_sim_config.solver.fast_math */
    double atol_omega_ref; /* pw_sim_config.solver.atol_omega_ref [rad/s] (0: scalar atol) */
    double atol;           /* pw_sim_config.solver.atol; 0: the default 1e-10 */
    int preset;            /* 1: pw_sim_config_preset_wear (then only the method and order) */
} bench_case;

/* Applies a case to a config (pw_sim_config_init'ed); BENCH_TRACK_AV (environment) sets
 * track.av [m rad] for every case, e.g. 1.08e-6 (German high), to bench a rough rail. */
static void apply_case(pw_sim_config *cfg, const bench_case *bc, int order)
{
    cfg->speed.v_mps = 85.0 / 3.6;
    if (bc->preset) {
        pw_sim_config_preset_wear(cfg);
    } else {
        cfg->contact.model = bc->contact;
        cfg->contact.output_model = bc->output;
        cfg->contact.fastsim.nx = cfg->contact.fastsim.ny = bc->grid;
        cfg->contact.output_fastsim.nx = cfg->contact.output_fastsim.ny = bc->out_grid;
        cfg->solver.rtol = bc->rtol;
        cfg->solver.fast_math = bc->fast_math;
        cfg->solver.atol_omega_ref = bc->atol_omega_ref;
        if (bc->atol > 0) {
            cfg->solver.atol = bc->atol;
        }
    }
    cfg->solver.method = bc->method;
    cfg->solver.erk_order = order;
    const char *tav = getenv("BENCH_TRACK_AV");
    if (tav) {
        cfg->track.av = atof(tav);
    }
}

typedef struct {
    double cpu, wall; /* best of the repeats [s] */
    pw_sim_stats st;
} bench_result;

static int run_case(pw_context *ctx, pw_model *m, const bench_case *bc, double T, int order,
                    int reps, bench_result *out)
{
    out->cpu = out->wall = 1e300;
    for (int r = 0; r < reps; r++) {
        pw_sim_config cfg;
        pw_sim_config_init(&cfg);
        apply_case(&cfg, bc, order);
        double acc = 0;
        pw_sim *sim = NULL;
        if (sim_create_with(ctx, m, &cfg, &sim, sink, &acc) != PW_OK) {
            fprintf(stderr, "create: %s\n", pw_context_message(ctx));
            return 1;
        }
        static double prof[2048];
        pw_polygon p = {8, 0.1e-3, 0};
        pw_polygon_profile(ctx, &p, 1, 2048, prof);
        for (size_t w = 0; w < pw_sim_wheel_count(sim); w++) {
            pw_sim_set_wheel_profile(sim, w, prof, 2048);
        }
        double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID), w0 = clock_s(CLOCK_MONOTONIC);
        if (pw_sim_advance(sim, T) != PW_OK) {
            fprintf(stderr, "advance: %s\n", pw_context_message(ctx));
            pw_sim_destroy(sim);
            return 1;
        }
        double cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0, wall = clock_s(CLOCK_MONOTONIC) - w0;
        out->cpu = cpu < out->cpu ? cpu : out->cpu;
        out->wall = wall < out->wall ? wall : out->wall;
        pw_sim_get_stats(sim, &out->st);
        pw_sim_destroy(sim);
    }
    return 0;
}

static void print_header(void)
{
    printf("%-40s %9s %9s %7s %8s %8s %10s\n", "configuration", "cpu/sim", "wall/sim", "x real",
           "steps/s", "rhs/s", "contact/s");
}

static void print_line(const char *name, double T, const bench_result *r)
{
    printf("%-40s %8.4fs %8.4fs %7.2f %8.0f %8.0f %10.0f\n", name, r->cpu / T, r->wall / T,
           T / r->cpu, r->st.steps / T, r->st.rhs_evals / T, r->st.contact_evals / T);
}

/* ---- accuracy against a tight reference (mode "accuracy") ------------------------------- */

/* Recorded per sample: N, Fy, P of every wheel and the motor's vertical acceleration. */
typedef struct {
    size_t nw, ns, motor, cap, n;
    double *v; /* n samples x (3 nw + 1) */
} acc_rec;

static pw_status rec_sink(void *user, const pw_sim_sample *s)
{
    acc_rec *r = user;
    if (r->n >= r->cap || s->n_wheels > 64) {
        return PW_OK;
    }
    r->nw = s->n_wheels;
    double *row = r->v + r->n * (3 * r->nw + 1);
    for (size_t w = 0; w < r->nw; w++) {
        row[3 * w] = s->wheels[w].normal_force;
        row[3 * w + 1] = s->wheels[w].fy;
        row[3 * w + 2] = s->wheels[w].power;
    }
    row[3 * r->nw] = s->sensor_acc[r->motor];
    r->n++;
    return PW_OK;
}

static int record_case(pw_context *ctx, pw_model *m, const bench_case *bc, double T, int order,
                       acc_rec *r, pw_sim_stats *st)
{
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    apply_case(&cfg, bc, order);
    r->n = 0;
    pw_sim *sim = NULL;
    if (sim_create_with(ctx, m, &cfg, &sim, rec_sink, r) != PW_OK) {
        fprintf(stderr, "create: %s\n", pw_context_message(ctx));
        return 1;
    }
    static double prof[2048];
    pw_polygon p = {8, 0.1e-3, 0};
    pw_polygon_profile(ctx, &p, 1, 2048, prof);
    for (size_t w = 0; w < pw_sim_wheel_count(sim); w++) {
        pw_sim_set_wheel_profile(sim, w, prof, 2048);
    }
    int bad = pw_sim_advance(sim, T) != PW_OK;
    if (bad) {
        fprintf(stderr, "advance: %s\n", pw_context_message(ctx));
    }
    pw_sim_get_stats(sim, st);
    pw_sim_destroy(sim);
    return bad;
}

/* Max |got - ref| over samples and wheels / range of ref (per wheel), for N, Fy, P, acc. */
static void rec_errors(const acc_rec *got, const acc_rec *ref, double err[4])
{
    const size_t nc = 3 * ref->nw + 1, n = got->n < ref->n ? got->n : ref->n;
    for (int q = 0; q < 4; q++) {
        err[q] = 0;
    }
    for (size_t c = 0; c < nc; c++) {
        double lo = 1e300, hi = -1e300, e = 0;
        for (size_t k = 0; k < n; k++) {
            const double rv = ref->v[k * nc + c], d = fabs(got->v[k * nc + c] - rv);
            lo = rv < lo ? rv : lo;
            hi = rv > hi ? rv : hi;
            e = d > e ? d : e;
        }
        const int q = c == nc - 1 ? 3 : (int)(c % 3);
        const double rel = hi > lo ? e / (hi - lo) : e;
        err[q] = rel > err[q] ? rel : err[q];
    }
}

static int accuracy(pw_context *ctx, pw_model *m, const bench_case *cases, size_t nc, double T,
                    int order)
{
    const size_t nw = 64, ns = pw_model_sensor_count(m); /* nw: room; set by the samples */
    size_t motor = 0;
    for (size_t i = 0; i < ns; i++) {
        if (strcmp(pw_model_sensor_name(m, i), "motor_z") == 0) {
            motor = i;
        }
    }
    const size_t cap = (size_t)(T / 1e-4) + 2;
    acc_rec r[3];
    for (int i = 0; i < 3; i++) {
        r[i] = (acc_rec){nw, ns, motor, cap, 0, calloc(cap * (3 * nw + 1), sizeof(double))};
    }
    /* References: the default coupling and FASTSIM 50 x 50 in the equations, rtol 1e-9. */
    const bench_case ref_def = {"ref: default coupling, rtol 1e-9",
                                PW_SIM_CONTACT_POLACH,
                                PW_SIM_CONTACT_FASTSIM,
                                12,
                                20,
                                PW_SIM_ARKODE,
                                1e-9,
                                0,
                                0,
                                0,
                                0};
    const bench_case ref_f50 = {"ref: fastsim 50x50 in RHS, rtol 1e-9",
                                PW_SIM_CONTACT_FASTSIM,
                                PW_SIM_CONTACT_SAME,
                                50,
                                50,
                                PW_SIM_ARKODE,
                                1e-9,
                                0,
                                0,
                                0,
                                0};
    pw_sim_stats st;
    if (record_case(ctx, m, &ref_def, T, order, &r[0], &st) ||
        record_case(ctx, m, &ref_f50, T, order, &r[1], &st)) {
        return 1;
    }
    printf("# %g s, max error / range (per wheel, max over wheels) of N, Fy, P and motor_z "
           "acceleration against rtol 1e-9 references: default coupling | FASTSIM 50x50 in the "
           "equations\n",
           T);
    printf("%-40s %8s %8s %8s %8s | %8s %8s %8s %8s %8s\n", "configuration", "N", "Fy", "P", "acc",
           "N", "Fy", "P", "acc", "steps/s");
    double e[4];
    rec_errors(&r[0], &r[1], e);
    printf("%-40s %8s %8s %8s %8s | %8.1e %8.1e %8.1e %8.1e\n", ref_def.name, "", "", "", "", e[0],
           e[1], e[2], e[3]);
    for (size_t c = 0; c < nc; c++) {
        if (record_case(ctx, m, &cases[c], T, order, &r[2], &st)) {
            return 1;
        }
        double f[4];
        rec_errors(&r[2], &r[0], e);
        rec_errors(&r[2], &r[1], f);
        printf("%-40s %8.1e %8.1e %8.1e %8.1e | %8.1e %8.1e %8.1e %8.1e %8.0f\n", cases[c].name,
               e[0], e[1], e[2], e[3], f[0], f[1], f[2], f[3], st.steps / T);
        fflush(stdout);
    }
    for (int i = 0; i < 3; i++) {
        free(r[i].v);
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "data-samples/models/metro-lim.yaml";
    double T = argc > 2 ? atof(argv[2]) : 1.0;
    int order = argc > 3 ? atoi(argv[3]) : 5;
    int reps = argc > 4 ? atoi(argv[4]) : 3;
    const char *match = argc > 5 ? argv[5] : "";
    if (reps < 1) {
        reps = 1;
    }
    pw_context *ctx = pw_context_create();
    pw_model *m = NULL;
    if (pw_model_load(ctx, path, &m) != PW_OK) {
        fprintf(stderr, "cannot load %s: %s\n", path, pw_context_message(ctx));
        return 1;
    }
    static const bench_case cases[] = {
        {"fastsim 12x12 in RHS", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50, PW_SIM_ARKODE,
         1e-6, 0},
        {"fastsim 20x20 in RHS", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 20, 50, PW_SIM_ARKODE,
         1e-6, 0},
        {"fastsim 50x50 in RHS", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 50, 50, PW_SIM_ARKODE,
         1e-6, 0},
        {"polach RHS + fastsim 50x50 outputs", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         50, PW_SIM_ARKODE, 1e-6, 0},
        {"polach + fastsim 20x20 out (default)", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         20, PW_SIM_ARKODE, 1e-6, 0},
        {"polach in RHS", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_SAME, 12, 50, PW_SIM_ARKODE, 1e-6,
         0},
        {"linear (SHE) in RHS", PW_SIM_CONTACT_LINEAR, PW_SIM_CONTACT_SAME, 12, 50, PW_SIM_ARKODE,
         1e-6, 0},
        {"no creep (normal contact only)", PW_SIM_CONTACT_NONE, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-6, 0},
        {"fastsim 12x12, rtol 1e-5", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-5, 0},
        {"fastsim 20x20, rtol 1e-5", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 20, 50,
         PW_SIM_ARKODE, 1e-5, 0},
        {"polach + fastsim 20x20 out, rtol 1e-5", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         20, PW_SIM_ARKODE, 1e-5, 0},
        {"fastsim 12x12, rtol 1e-4", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-4, 0},
        {"polach + fastsim 20x20 out, rtol 1e-4", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         20, PW_SIM_ARKODE, 1e-4, 0},
        {"polach in RHS, rtol 1e-4", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-4, 0},
        {"fastsim 12x12, CVODE BDF", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_CVODE, 1e-6, 0},
        {"polach + fastsim 20x20 out, fast_math", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         20, PW_SIM_ARKODE, 1e-6, 1},
        {"fastsim 12x12 in RHS, fast_math", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-6, 1},
        {"polach + fastsim 20x20 out, 1e-5, fast", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM,
         12, 20, PW_SIM_ARKODE, 1e-5, 1},
        /* Per-state absolute tolerances: velocities atol * 2 pi 250 rad/s. */
        {"polach + fastsim 20x20 out, sv-atol", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12,
         20, PW_SIM_ARKODE, 1e-6, 0, 1570.796326794897},
        {"polach + fastsim 20x20 out, 1e-5, sv-atol", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM,
         12, 20, PW_SIM_ARKODE, 1e-5, 0, 1570.796326794897},
        {"fastsim 12x12 in RHS, sv-atol", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-6, 0, 1570.796326794897},
        {"fastsim 12x12, 1e-5, sv-atol", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-5, 0, 1570.796326794897},
        {"fastsim 12x12, 1e-5, fast, sv-atol", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME, 12, 50,
         PW_SIM_ARKODE, 1e-5, 1, 1570.796326794897},
        {"polach + fastsim 20x20 out, 1e-5, fast, sv", PW_SIM_CONTACT_POLACH,
         PW_SIM_CONTACT_FASTSIM, 12, 20, PW_SIM_ARKODE, 1e-5, 1, 1570.796326794897},
        {"1e-5, atol 1e-9, sv-atol", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12, 20,
         PW_SIM_ARKODE, 1e-5, 0, 1570.796326794897, 1e-9},
        {"1e-5, atol 1e-9 (scalar)", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12, 20,
         PW_SIM_ARKODE, 1e-5, 0, 0, 1e-9},
        {"1e-4, atol 1e-9, sv-atol", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12, 20,
         PW_SIM_ARKODE, 1e-4, 0, 1570.796326794897, 1e-9},
        {"1e-5, atol 1e-8, sv-atol", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM, 12, 20,
         PW_SIM_ARKODE, 1e-5, 0, 1570.796326794897, 1e-8},
        {"fastsim 12x12, 1e-5, atol 1e-9, sv, fast", PW_SIM_CONTACT_FASTSIM, PW_SIM_CONTACT_SAME,
         12, 50, PW_SIM_ARKODE, 1e-5, 1, 1570.796326794897, 1e-9},
        {"wear preset (pw_sim_config_preset_wear)", PW_SIM_CONTACT_POLACH, PW_SIM_CONTACT_FASTSIM,
         12, 20, PW_SIM_ARKODE, 1e-5, 1, 0, 0, 1},
    };
    bench_result r;
    if (strncmp(match, "accuracy", 8) == 0) {
        /* "accuracy" or "accuracy:SUBSTRING" (only the matching configurations). */
        const char *sub = match[8] == ':' ? match + 9 : "";
        bench_case sel[sizeof cases / sizeof *cases];
        size_t ns = 0;
        for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
            if (strstr(cases[c].name, sub) && cases[c].method == PW_SIM_ARKODE) {
                sel[ns++] = cases[c];
            }
        }
        if (accuracy(ctx, m, sel, ns, T, order)) {
            return 1;
        }
    } else if (strcmp(match, "scaling") == 0) {
        static const double durations[] = {0.5, 1.0, 2.0, 4.0};
        printf("# cost against duration, 85 km/h, 8th order 0.1 mm, ERK order %d, best of %d\n",
               order, reps);
        print_header();
        for (int c = 0; c < 2; c++) {
            const bench_case *bc = &cases[c == 0 ? 4 : 0]; /* default, fastsim 12x12 */
            for (size_t d = 0; d < sizeof durations / sizeof *durations; d++) {
                char name[64];
                snprintf(name, sizeof name, "%.20s, %.1f s", bc->name, durations[d]);
                if (run_case(ctx, m, bc, durations[d], order, reps, &r)) {
                    return 1;
                }
                print_line(name, durations[d], &r);
            }
        }
        static const size_t grids[] = {8, 12, 20, 30, 50};
        printf("# cost against the FASTSIM grid, %g s\n", T);
        print_header();
        for (int c = 0; c < 2; c++) {
            for (size_t g = 0; g < sizeof grids / sizeof *grids; g++) {
                bench_case bc = cases[c == 0 ? 0 : 4];
                char name[64];
                if (c == 0) {
                    bc.grid = grids[g];
                    snprintf(name, sizeof name, "fastsim %zux%zu in RHS", grids[g], grids[g]);
                } else {
                    bc.out_grid = grids[g];
                    snprintf(name, sizeof name, "polach + fastsim %zux%zu out", grids[g], grids[g]);
                }
                if (run_case(ctx, m, &bc, T, order, reps, &r)) {
                    return 1;
                }
                print_line(name, T, &r);
            }
        }
    } else {
        printf("# %g s at 85 km/h, 8th-order 0.1 mm on all wheels, dt_out 1e-4 s, atol 1e-10, "
               "ERK order %d, best of %d\n",
               T, order, reps);
        print_header();
        for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
            if (!strstr(cases[c].name, match)) {
                continue;
            }
            if (run_case(ctx, m, &cases[c], T, order, reps, &r)) {
                return 1;
            }
            print_line(cases[c].name, T, &r);
        }
    }
    pw_model_destroy(m);
    pw_context_destroy(ctx);
    return 0;
}
