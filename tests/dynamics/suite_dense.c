/*
 * suite_dense.c — tests of the dense output that lib/dynamics/sim.c evaluates itself
 * for ARKODE with erk_order 5 (ERKStep's degree-4 Hermite interpolant with its f_a computed
 * once per step and f_new taken from the step's last right-hand side), through the public API.
 *
 * - Accuracy: samples at rtol 1e-6 against a reference at rtol 1e-10; the interpolated
 *   normal forces and coordinates are within the integration error (docs/dynamics.md
 *   "Accuracy of the tolerances": 1e-5 of the range for N at rtol 1e-6). A wrong coefficient,
 *   a stale f_a or f_old would show errors of the order of a step's change (1e-2 of the
 *   range and more).
 * - Independence of the output grid: the solver's steps do not depend on dt_out, so samples
 *   at the times common to dt_out = 1e-4 s and 5e-5 s are bit for bit the same (the second
 *   grid puts samples into steps the first leaves empty: f_a must be recomputed per step).
 * - Restart: pw_sim_restart to the same state reproduces the first run bit for bit (the
 *   interpolant's history is reset with the solver).
 * - fast_math: within the integration error of the default run; bad values refused.
 * - Per-state absolute tolerances (atol_omega_ref): omega_ref = 1 rad/s is the scalar atol
 *   for every state, so the run is bit for bit the scalar one (the vector path is the same
 *   error weights); omega_ref = 2 pi 250 rad/s takes fewer steps and stays within the
 *   integration error of an rtol 1e-10 reference; bad values refused.
 * - The wear preset (pw_sim_config_preset_wear): sets the documented fields and nothing
 *   else, takes well under 0.6 of the default's steps, and its N is within 5e-3 of the
 *   range of the rtol 1e-10 reference (measured 1.9e-3 on this short run with its 12 ms
 *   ramp; docs/dynamics.md: 2e-4 on the 0.5 s benchmark case).
 */
#include "polywear/dynamics.h"
#include "polywear/model.h"

#include "dynamics_test.h"
#include "pw_check.h"
#include "pw_test_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

#define MODEL_PATH  PW_TEST_METRO_LIM
#define MAX_SAMPLES 2048
#define MAX_DOF     256

typedef struct {
    size_t n, n_wheels, n_dof;
    double t[MAX_SAMPLES];
    double N[MAX_SAMPLES][8];
    double fy[MAX_SAMPLES][8];
    double q[MAX_SAMPLES][MAX_DOF];
} record;

static pw_status rec_sample(void *user, const pw_sim_sample *s)
{
    record *r = user;
    if (r->n >= MAX_SAMPLES || s->n_dof > MAX_DOF) {
        return PW_EINVAL;
    }
    r->t[r->n] = s->t;
    r->n_wheels = s->n_wheels < 8 ? s->n_wheels : 8;
    r->n_dof = s->n_dof;
    for (size_t w = 0; w < r->n_wheels; w++) {
        r->N[r->n][w] = s->wheels[w].normal_force;
        r->fy[r->n][w] = s->wheels[w].fy;
    }
    memcpy(r->q[r->n], s->q, s->n_dof * sizeof *s->q);
    r->n++;
    return PW_OK;
}

static pw_sim *make_sim(pw_context *ctx, const pw_model *m, double rtol, double dt, record *r)
{
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    cfg.solver.rtol = rtol;
    cfg.output.dt_s = dt;
    cfg.profile.ramp_s = 0.0123;
    pw_sim *sim = NULL;
    PW_CHECK(sim_create_with(ctx, (pw_model *)m, &cfg, &sim, rec_sample, r) == PW_OK, "create");
    if (!sim) {
        return NULL;
    }
    static double prof[1024];
    pw_polygon p[2] = {{8, 0.1e-3, 0.37}, {3, 0.021e-3, 1.9}};
    PW_CHECK(pw_polygon_profile(ctx, p, 2, 1024, prof) == PW_OK, "profile");
    for (size_t w = 0; w < pw_sim_wheel_count(sim); w++) {
        PW_CHECK(pw_sim_set_wheel_profile(sim, w, prof, 1024) == PW_OK, "set profile");
    }
    return sim;
}

static void run(pw_context *ctx, const pw_model *m, double rtol, double dt, double T, record *r)
{
    r->n = 0;
    pw_sim *sim = make_sim(ctx, m, rtol, dt, r);
    PW_CHECK(sim && pw_sim_advance(sim, T) == PW_OK, "advance");
    pw_sim_destroy(sim);
}

static record *new_record(void)
{
    record *r = calloc(1, sizeof *r);
    if (!r) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    return r;
}

static int same_sample(const record *a, size_t i, const record *b, size_t k)
{
    return a->t[i] == b->t[k] && memcmp(a->N[i], b->N[k], sizeof a->N[i]) == 0 &&
           memcmp(a->fy[i], b->fy[k], sizeof a->fy[i]) == 0 &&
           memcmp(a->q[i], b->q[k], a->n_dof * sizeof a->q[i][0]) == 0;
}

static void test_accuracy(pw_context *ctx, const pw_model *m)
{
    record *a = new_record(), *ref = new_record();
    const double T = 0.0613;
    run(ctx, m, 1e-6, 1e-4, T, a);
    run(ctx, m, 1e-10, 1e-4, T, ref);
    PW_CHECK(a->n == ref->n && a->n == 614, "samples %zu %zu", a->n, ref->n);
    double nmin = INFINITY, nmax = -INFINITY, err = 0.0, qerr = 0.0, qrange = 0.0;
    for (size_t i = 0; i < a->n && i < ref->n; i++) {
        for (size_t w = 0; w < a->n_wheels; w++) {
            nmin = fmin(nmin, ref->N[i][w]);
            nmax = fmax(nmax, ref->N[i][w]);
            err = fmax(err, fabs(a->N[i][w] - ref->N[i][w]));
        }
        for (size_t j = 0; j < a->n_dof; j++) {
            qrange = fmax(qrange, fabs(ref->q[i][j]));
            qerr = fmax(qerr, fabs(a->q[i][j] - ref->q[i][j]));
        }
    }
    const double rel = err / (nmax - nmin), qrel = qerr / qrange;
    fprintf(stderr,
            "  dense output at rtol 1e-6 vs 1e-10: max |dN| %.3g N = %.2g of the range "
            "%.4g N; max |dq| = %.2g of max |q|\n",
            err, rel, nmax - nmin, qrel);
    PW_CHECK(nmax - nmin > 1e3, "the polygon excites the normal force: range %g N", nmax - nmin);
    PW_CHECK(rel < 2e-4, "N at the samples within the integration error: %.3g", rel);
    PW_CHECK(qrel < 2e-4, "q at the samples within the integration error: %.3g", qrel);
    free(a);
    free(ref);
}

static void test_output_grid(pw_context *ctx, const pw_model *m)
{
    record *a = new_record(), *b = new_record();
    const double T = 0.0401;
    run(ctx, m, 1e-6, 1e-4, T, a);
    run(ctx, m, 1e-6, 5e-5, T, b);
    PW_CHECK(a->n == 402 && b->n == 803, "samples %zu %zu", a->n, b->n);
    size_t differ = 0, compared = 0;
    for (size_t i = 0; i < a->n && 2 * i < b->n; i++) {
        /* k * 1e-4 and (2k) * 5e-5 are computed as different products: compare where the
         * times are the same number. */
        if (a->t[i] != b->t[2 * i]) {
            continue;
        }
        compared++;
        differ += !same_sample(a, i, b, 2 * i);
    }
    fprintf(stderr, "  dt_out 1e-4 vs 5e-5: %zu common samples, %zu differ\n", compared, differ);
    PW_CHECK(compared > 300, "common sample times %zu", compared);
    PW_CHECK(differ == 0, "samples independent of the output grid: %zu differ", differ);
    free(a);
    free(b);
}

static void test_restart(pw_context *ctx, const pw_model *m)
{
    record *a = new_record(), *b = new_record();
    const double T = 0.0317;
    pw_sim *sim = make_sim(ctx, m, 1e-6, 1e-4, a);
    PW_CHECK(sim && pw_sim_advance(sim, T) == PW_OK, "advance 1");
    pw_sim_stats st1, st2;
    pw_sim_get_stats(sim, &st1);
    /* Same sim, second recorder: the callback's user pointer is fixed, so copy out. */
    memcpy(b, a, sizeof *b);
    a->n = 0;
    PW_CHECK(sim && pw_sim_restart(sim, NULL, NULL) == PW_OK, "restart");
    PW_CHECK(sim && pw_sim_advance(sim, T) == PW_OK, "advance 2");
    pw_sim_get_stats(sim, &st2);
    PW_CHECK(a->n == b->n && a->n == 318, "samples %zu %zu", a->n, b->n);
    size_t differ = 0;
    for (size_t i = 0; i < a->n && i < b->n; i++) {
        differ += !same_sample(a, i, b, i);
    }
    PW_CHECK(differ == 0, "restart reproduces the run: %zu samples differ", differ);
    PW_CHECK(st1.steps == st2.steps && st1.rhs_evals == st2.rhs_evals &&
                 st1.contact_evals == st2.contact_evals,
             "stats after restart: steps %ld/%ld rhs %ld/%ld contact %ld/%ld", st1.steps, st2.steps,
             st1.rhs_evals, st2.rhs_evals, st1.contact_evals, st2.contact_evals);
    /* The interpolant's own right-hand sides are counted: at least one per step that holds
     * a sample, besides the six of each Cash-Karp step. */
    PW_CHECK(st1.rhs_evals >= 6 * st1.steps + st1.steps / 2, "rhs %ld for %ld steps", st1.rhs_evals,
             st1.steps);
    pw_sim_destroy(sim);
    free(a);
    free(b);
}

/* pw_sim_config.fast_math: other rounding in the right-hand side, so another step sequence,
 * but the same accuracy: the two runs agree within the integration error (the N error of
 * the default run against rtol 1e-10 is 1.1e-5 of the range, see test_accuracy); fast_math
 * other than 0 or 1 is refused. */
static void test_fast_math(pw_context *ctx, const pw_model *m)
{
    record *a = new_record(), *f = new_record();
    const double T = 0.0409;
    run(ctx, m, 1e-6, 1e-4, T, a);
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    PW_CHECK(cfg.solver.fast_math == 0, "default fast_math 0");
    cfg.solver.fast_math = 1;
    cfg.profile.ramp_s = 0.0123;
    pw_sim *sim = NULL;
    PW_CHECK(sim_create_with(ctx, (pw_model *)m, &cfg, &sim, rec_sample, f) == PW_OK,
             "create fast_math");
    static double prof[1024];
    pw_polygon p[2] = {{8, 0.1e-3, 0.37}, {3, 0.021e-3, 1.9}};
    PW_CHECK(pw_polygon_profile(ctx, p, 2, 1024, prof) == PW_OK, "profile");
    for (size_t w = 0; sim && w < pw_sim_wheel_count(sim); w++) {
        PW_CHECK(pw_sim_set_wheel_profile(sim, w, prof, 1024) == PW_OK, "set profile");
    }
    PW_CHECK(sim && pw_sim_advance(sim, T) == PW_OK, "advance fast_math");
    pw_sim_destroy(sim);
    PW_CHECK(a->n == f->n && a->n == 410, "samples %zu %zu", a->n, f->n);
    double nmin = INFINITY, nmax = -INFINITY, err = 0.0;
    for (size_t i = 0; i < a->n && i < f->n; i++) {
        for (size_t w = 0; w < a->n_wheels; w++) {
            nmin = fmin(nmin, a->N[i][w]);
            nmax = fmax(nmax, a->N[i][w]);
            err = fmax(err, fabs(a->N[i][w] - f->N[i][w]));
        }
    }
    const double rel = err / (nmax - nmin);
    fprintf(stderr, "  fast_math vs default: max |dN| = %.2g of the range\n", rel);
    PW_CHECK(rel < 2e-4, "fast_math within the integration error: %.3g", rel);
    PW_CHECK(rel > 0.0, "fast_math changes the rounding (else the option does nothing)");
    cfg.solver.fast_math = 3;
    sim = NULL;
    PW_CHECK(pw_sim_create(ctx, (pw_model *)m, &cfg, &sim) == PW_EINVAL, "fast_math 3 refused");
    pw_sim_destroy(sim);
    free(a);
    free(f);
}

/* One run of cfg (on_sample, user, ramp and the test's profile set here). */
static void run_cfg(pw_context *ctx, const pw_model *m, const pw_sim_config *base, double T,
                    record *r, pw_sim_stats *st)
{
    pw_sim_config cfg = *base;
    cfg.profile.ramp_s = 0.0123;
    r->n = 0;
    pw_sim *sim = NULL;
    PW_CHECK(sim_create_with(ctx, (pw_model *)m, &cfg, &sim, rec_sample, r) == PW_OK, "create: %s",
             pw_context_message(ctx));
    static double prof[1024];
    pw_polygon p[2] = {{8, 0.1e-3, 0.37}, {3, 0.021e-3, 1.9}};
    PW_CHECK(pw_polygon_profile(ctx, p, 2, 1024, prof) == PW_OK, "profile");
    for (size_t w = 0; sim && w < pw_sim_wheel_count(sim); w++) {
        PW_CHECK(pw_sim_set_wheel_profile(sim, w, prof, 1024) == PW_OK, "set profile");
    }
    PW_CHECK(sim && pw_sim_advance(sim, T) == PW_OK, "advance");
    memset(st, 0, sizeof *st);
    if (sim) {
        pw_sim_get_stats(sim, st);
    }
    pw_sim_destroy(sim);
}

/* Max |dN| over samples and wheels / range of ref's N. */
static double n_error(const record *a, const record *ref)
{
    double nmin = INFINITY, nmax = -INFINITY, err = 0.0;
    for (size_t i = 0; i < a->n && i < ref->n; i++) {
        for (size_t w = 0; w < a->n_wheels; w++) {
            nmin = fmin(nmin, ref->N[i][w]);
            nmax = fmax(nmax, ref->N[i][w]);
            err = fmax(err, fabs(a->N[i][w] - ref->N[i][w]));
        }
    }
    return nmax > nmin ? err / (nmax - nmin) : INFINITY;
}

static void test_atol_vector(pw_context *ctx, const pw_model *m)
{
    record *a = new_record(), *v1 = new_record(), *v = new_record(), *ref = new_record();
    const double T = 0.0613;
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    PW_CHECK(cfg.solver.atol_omega_ref == 0.0, "default: one scalar atol");
    pw_sim_stats sa, s1, sv, sr;
    run_cfg(ctx, m, &cfg, T, a, &sa);
    cfg.solver.atol_omega_ref = 1.0;
    run_cfg(ctx, m, &cfg, T, v1, &s1);
    size_t differ = a->n == v1->n ? 0 : 1;
    for (size_t i = 0; i < a->n && i < v1->n; i++) {
        differ += !same_sample(a, i, v1, i);
    }
    PW_CHECK(differ == 0 && sa.steps == s1.steps,
             "omega_ref 1 rad/s = the scalar atol: %zu samples differ, steps %ld/%ld", differ,
             sa.steps, s1.steps);
    cfg.solver.atol_omega_ref = 2.0 * 3.14159265358979323846 * 250.0;
    run_cfg(ctx, m, &cfg, T, v, &sv);
    pw_sim_config_init(&cfg);
    cfg.solver.rtol = 1e-10;
    run_cfg(ctx, m, &cfg, T, ref, &sr);
    const double e_a = n_error(a, ref), e_v = n_error(v, ref);
    fprintf(stderr,
            "  per-state atol (omega_ref 2 pi 250): %ld steps (scalar %ld), max |dN| vs rtol "
            "1e-10 %.2g of the range (scalar %.2g)\n",
            sv.steps, sa.steps, e_v, e_a);
    PW_CHECK(v->n == a->n && v->n == 614, "samples %zu", v->n);
    PW_CHECK(sv.steps < 0.8 * (double)sa.steps, "fewer steps: %ld vs %ld", sv.steps, sa.steps);
    /* Measured 1.6e-4 on this short run (its 12 ms ramp is the hardest part); 2.1e-5 on the
     * 0.5 s benchmark case. */
    PW_CHECK(e_v < 5e-4, "within the integration error: %.3g", e_v);
    const double bad[] = {-1.0, NAN, 1e8};
    for (size_t k = 0; k < 3; k++) {
        pw_sim_config_init(&cfg);
        cfg.solver.atol_omega_ref = bad[k];
        pw_sim *sim = NULL;
        PW_CHECK(pw_sim_create(ctx, (pw_model *)m, &cfg, &sim) == PW_EINVAL && !sim,
                 "atol_omega_ref %g refused", bad[k]);
        PW_CHECK(strstr(pw_context_message(ctx), "atol_omega_ref") != NULL, "field named: %s",
                 pw_context_message(ctx));
        pw_sim_destroy(sim);
    }
    free(a);
    free(v1);
    free(v);
    free(ref);
}

static void test_preset_wear(pw_context *ctx, const pw_model *m)
{
    pw_sim_config d, p;
    pw_sim_config_init(&d);
    d.speed.v_mps = 71.3 / 3.6;
    d.output.dt_s = 2.5e-4;
    p = d;
    pw_sim_config_preset_wear(&p);
    PW_CHECK(p.solver.rtol == 1e-5 && p.solver.atol == 1e-9 &&
                 fabs(p.solver.atol_omega_ref - 1570.796326794897) < 1e-9 &&
                 p.solver.fast_math == 1,
             "preset tolerances: rtol %g atol %g omega %.17g fast_math %d", p.solver.rtol,
             p.solver.atol, p.solver.atol_omega_ref, p.solver.fast_math);
    PW_CHECK(p.contact.model == PW_SIM_CONTACT_POLACH &&
                 p.contact.output_model == PW_SIM_CONTACT_FASTSIM &&
                 p.contact.output_fastsim.nx == 20 && p.contact.output_fastsim.ny == 20,
             "preset coupling");
    /* Nothing else: with the preset's fields put back, the configs are the same bytes. */
    pw_sim_config q = p;
    q.solver.rtol = d.solver.rtol;
    q.solver.atol = d.solver.atol;
    q.solver.atol_omega_ref = d.solver.atol_omega_ref;
    q.solver.fast_math = d.solver.fast_math;
    PW_CHECK(memcmp(&q, &d, sizeof q) == 0, "the preset changes only its documented fields");

    record *a = new_record(), *w = new_record(), *ref = new_record();
    const double T = 0.0613;
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    pw_sim_stats sa, sw, sr;
    run_cfg(ctx, m, &cfg, T, a, &sa);
    pw_sim_config_preset_wear(&cfg);
    run_cfg(ctx, m, &cfg, T, w, &sw);
    pw_sim_config_init(&cfg);
    cfg.solver.rtol = 1e-10;
    run_cfg(ctx, m, &cfg, T, ref, &sr);
    const double e = n_error(w, ref);
    fprintf(stderr,
            "  wear preset: %ld steps (default %ld), max |dN| vs rtol 1e-10 %.2g of the "
            "range\n",
            sw.steps, sa.steps, e);
    PW_CHECK(w->n == 614, "samples %zu", w->n);
    PW_CHECK(sw.steps < 0.6 * (double)sa.steps, "preset steps %ld vs default %ld", sw.steps,
             sa.steps);
    /* Measured 1.9e-3 here (the short ramp), 2e-4 on the 0.5 s benchmark case. */
    PW_CHECK(e < 5e-3, "preset N within 5e-3 of the range: %.3g", e);
    PW_CHECK(e > 1e-9, "the preset changes the result (else it does nothing)");
    free(a);
    free(w);
    free(ref);
}

int suite_dense(void)
{
    pw_context *ctx = pw_context_create();
    pw_model *m = NULL;
    if (pw_model_load(ctx, MODEL_PATH, &m) != PW_OK) {
        fprintf(stderr, "cannot load %s: %s\n", MODEL_PATH, pw_context_message(ctx));
        return 1;
    }
    test_accuracy(ctx, m);
    test_output_grid(ctx, m);
    test_restart(ctx, m);
    test_fast_math(ctx, m);
    test_atol_vector(ctx, m);
    test_preset_wear(ctx, m);
    pw_model_destroy(m);
    pw_context_destroy(ctx);
    return pw_check_summary("dynamics dense output");
}
