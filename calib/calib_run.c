/*
 * calib_run.c — objective, mode assignment and tracking, and the NLopt stages.
 *
 * Objective (docs/calibration.md): J = sum_t w_t r_t^2 / sum_t w_t, r_t = (f_t - f*_t)/f*_t,
 * f*_t the measured frequency of target t and f_t the undamped frequency of the model mode
 * that target follows.
 *
 * Mode tracking. Modal order and labels change while parameters move (modes cross, the
 * in-phase and anti-phase modes of two identical bogies swap order, a near-degenerate pair
 * such as motor roll 78.5 Hz / wheelset torsion 78.0 Hz can cross), so a target does not
 * follow "mode number k" or a label, but the mode whose shape is most similar to the target's
 * reference shape by the mass-weighted modal assurance criterion
 *     MAC(a, b) = (a^T W b)^2 / ((a^T W a)(b^T W b)),  W = diag(M) of the nominal model
 * (Allemang & Brown 1982). Modes closer than 1e-6 relative in frequency form a degenerate
 * subspace whose basis LAPACK chooses arbitrarily; there the MAC against the subspace (the sum
 * over its members) is used. Within one group of targets (one channel of one run, or the
 * listed targets) a mode serves at most one target: pairs are taken greedily by decreasing
 * MAC. Reference shapes are taken at the start (from the label or the automatic rule) and
 * again at the best point of the global stage, and kept fixed within each stage.
 *
 * Failures. A parameter combination where the model cannot be solved (a singular stiffness,
 * a value out of range) is not an error of the calibration: the evaluation returns a penalty
 * (10 + 10 J0, above any reachable objective since a lost mode costs r = 1) and is counted.
 */
#define _POSIX_C_SOURCE 200809L
#include "calib_impl.h"

#include <nlopt.h>

#include <fnmatch.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* ---- Labels --------------------------------------------------------------------------- */

/* Does a mode label "b1+b2.direction[:phase]" match a spec "body.direction[:phase]" (body may
 * be a pattern; without a phase in the spec any phase matches)? */
int pw_calib_label_matches_(const char *spec, const char *label)
{
    char sb[PW_MODE_LABEL_MAX], lb[PW_MODE_LABEL_MAX];
    snprintf(sb, sizeof sb, "%s", spec);
    snprintf(lb, sizeof lb, "%s", label);
    char *sdot = strchr(sb, '.'), *ldot = strchr(lb, '.');
    if (!sdot || !ldot) {
        return 0;
    }
    *sdot = *ldot = '\0';
    char *sdir = sdot + 1, *ldir = ldot + 1;
    char *sph = strchr(sdir, ':'), *lph = strchr(ldir, ':');
    if (sph) {
        *sph++ = '\0';
    }
    if (lph) {
        *lph++ = '\0';
    }
    if (strcmp(sdir, ldir) != 0) {
        return 0;
    }
    if (sph && (!lph || strcmp(sph, lph) != 0)) {
        return 0;
    }
    for (char *b = lb; b;) {
        char *plus = strchr(b, '+');
        if (plus) {
            *plus = '\0';
        }
        if (fnmatch(sb, b, 0) == 0) {
            return 1;
        }
        b = plus ? plus + 1 : NULL;
    }
    return 0;
}

/* ---- Shapes and MAC ------------------------------------------------------------------- */

static double wdot(const double *w, const double *a, const double *b, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        s += w[i] * a[i] * b[i];
    }
    return s;
}

/* Kinetic-energy fraction of a mode in a DOF set (nominal mass weights). */
static double energy_share(const pw_calib *cal, const double *phi, const unsigned char *mask)
{
    double in = 0, all = 0;
    for (size_t i = 0; i < cal->n_dof; i++) {
        double e = cal->mw[i] * phi[i] * phi[i];
        all += e;
        if (mask[i]) {
            in += e;
        }
    }
    return all > 0 ? in / all : 0;
}

/* Fill cal->mac (nt x n_modes) with MAC of every active target against every mode, summed
 * over degenerate clusters. */
static void compute_mac(pw_calib *cal)
{
    size_t nm = cal->n_modes, n = cal->n_dof;
    for (size_t t = 0; t < cal->nt; t++) {
        const cal_target *tg = &cal->tg[t];
        double *row = &cal->mac[t * nm];
        if (!tg->active) {
            continue;
        }
        double rr = wdot(cal->mw, tg->ref, tg->ref, n);
        for (size_t i = 0; i < nm; i++) {
            const double *phi = pw_modal_shape(cal->md, i);
            double ab = wdot(cal->mw, tg->ref, phi, n), bb = wdot(cal->mw, phi, phi, n);
            row[i] = rr > 0 && bb > 0 ? ab * ab / (rr * bb) : 0;
        }
        for (size_t i = 0; i < nm;) {
            size_t j = i + 1;
            double fi = pw_modal_mode(cal->md, i)->frequency_hz;
            while (j < nm && pw_modal_mode(cal->md, j)->frequency_hz - fi <= 1e-6 * fi) {
                j++;
            }
            if (j - i > 1) {
                double s = 0;
                for (size_t k = i; k < j; k++) {
                    s += row[k];
                }
                s = s > 1 ? 1 : s;
                for (size_t k = i; k < j; k++) {
                    row[k] = s;
                }
            }
            i = j;
        }
    }
}

static void pair_damped(pw_calib *cal);

/* Greedy one-to-one pairing per group by decreasing MAC; updates f_cur, mac_cur, mode. */
void pw_calib_track_(pw_calib *cal)
{
    size_t nm = cal->n_modes;
    compute_mac(cal);
    memset(cal->used, 0, cal->n_groups * nm);
    for (size_t t = 0; t < cal->nt; t++) {
        cal->tg[t].mode = SIZE_MAX;
    }
    for (;;) {
        double best = -1;
        size_t bt = SIZE_MAX, bi = SIZE_MAX;
        for (size_t t = 0; t < cal->nt; t++) {
            const cal_target *tg = &cal->tg[t];
            if (!tg->active || tg->mode != SIZE_MAX) {
                continue;
            }
            const unsigned char *used = &cal->used[tg->group * nm];
            const double *row = &cal->mac[t * nm];
            for (size_t i = 0; i < nm; i++) {
                /* Ties (degenerate clusters) go to the mode nearest the target frequency. */
                if (!used[i] &&
                    (row[i] > best ||
                     (row[i] == best && bt == t &&
                      fabs(pw_modal_mode(cal->md, i)->frequency_hz - tg->frequency_hz) <
                          fabs(pw_modal_mode(cal->md, bi)->frequency_hz - tg->frequency_hz)))) {
                    best = row[i];
                    bt = t;
                    bi = i;
                }
            }
        }
        if (bt == SIZE_MAX) {
            break;
        }
        cal_target *tg = &cal->tg[bt];
        tg->mode = bi;
        tg->mac_cur = best;
        cal->used[tg->group * nm + bi] = 1;
        const pw_mode *m = pw_modal_mode(cal->md, bi);
        tg->f_cur = m->frequency_hz;
        snprintf(tg->label_cur, sizeof tg->label_cur, "%s", m->label);
    }
    pair_damped(cal);
}

/* Damped partner of each tracked mode: the damped mode with the same label nearest in
 * frequency, else the nearest within 15 % (labels of heavily damped modes can differ). */
static void pair_damped(pw_calib *cal)
{
    size_t nd = cal->md_damped ? pw_modal_damped_count(cal->md) : 0;
    for (size_t t = 0; t < cal->nt; t++) {
        cal_target *tg = &cal->tg[t];
        tg->zeta_cur = NAN;
        if (!tg->active || tg->mode == SIZE_MAX || nd == 0) {
            continue;
        }
        double best = INFINITY, best_any = INFINITY, z = NAN, z_any = NAN;
        for (size_t i = 0; i < nd; i++) {
            const pw_mode *d = pw_modal_damped_mode(cal->md, i);
            double c = fabs(log(d->frequency_hz / tg->f_cur));
            if (strcmp(d->label, tg->label_cur) == 0 && c < best) {
                best = c;
                z = d->damping_ratio;
            }
            if (c < best_any) {
                best_any = c;
                z_any = d->damping_ratio;
            }
        }
        tg->zeta_cur = isfinite(best) ? z : (best_any <= log(1.15) ? z_any : NAN);
    }
}

double pw_calib_objective_(const pw_calib *cal)
{
    double sw = 0, s = 0;
    for (size_t t = 0; t < cal->nt; t++) {
        const cal_target *tg = &cal->tg[t];
        if (!tg->active) {
            continue;
        }
        double r = 1.0; /* lost mode */
        if (tg->mode != SIZE_MAX && tg->mac_cur >= cal->cfg.mac_min) {
            r = (tg->f_cur - tg->frequency_hz) / tg->frequency_hz;
        }
        s += tg->weight * r * r;
        if (cal->cfg.damping_weight > 0 && tg->damping_ratio > 0) {
            double q =
                isnan(tg->zeta_cur) ? 1.0 : (tg->zeta_cur - tg->damping_ratio) / tg->damping_ratio;
            s += tg->weight * cal->cfg.damping_weight * q * q;
        }
        sw += tg->weight;
    }
    return sw > 0 ? s / sw : 0;
}

/* ---- Parameters ----------------------------------------------------------------------- */

pw_status pw_calib_apply_factors_(pw_calib *cal, const double *factors)
{
    for (size_t j = 0; j < cal->np; j++) {
        cal_param *p = &cal->par[j];
        for (size_t k = 0; k < p->n_paths; k++) {
            pw_status st =
                pw_model_set_param(cal->ctx, cal->model, p->paths[k], p->nominal[k] * factors[j]);
            if (st != PW_OK) {
                return st;
            }
        }
        p->factor = factors[j];
    }
    return PW_OK;
}

static double x_to_factor(const cal_param *p, double x)
{
    return p->log_scale ? exp(x) : x;
}

static double factor_to_x(const cal_param *p, double f)
{
    return p->log_scale ? log(f) : f;
}

/* One model evaluation at optimiser point x (scaled variables). */
double pw_calib_eval_(pw_calib *cal, const double *x, int *failed)
{
    double *fac = cal->x_tmp;
    for (size_t j = 0; j < cal->np; j++) {
        fac[j] = x_to_factor(&cal->par[j], x[j]);
    }
    *failed = 0;
    if (pw_calib_apply_factors_(cal, fac) != PW_OK ||
        pw_modal_execute(cal->md, cal->model) != PW_OK) {
        pw_context_clear(cal->ctx);
        *failed = 1;
        return NAN;
    }
    pw_calib_track_(cal);
    return pw_calib_objective_(cal);
}

/* ---- Assignment at a point ------------------------------------------------------------ */

/* Assign every active target a mode of the current analysis by its rule (label spec, or
 * channel energy + frequency window), greedily by frequency distance, one mode per target
 * within a group; then take the reference shapes. */
static pw_status assign(pw_calib *cal)
{
    size_t nm = cal->n_modes;
    memset(cal->used, 0, cal->n_groups * nm);
    /* cost matrix in cal->mac: |ln(f_i/f_t)|, or -1 when not a candidate */
    for (size_t t = 0; t < cal->nt; t++) {
        cal_target *tg = &cal->tg[t];
        tg->mode = SIZE_MAX;
        for (size_t i = 0; i < nm; i++) {
            const pw_mode *m = pw_modal_mode(cal->md, i);
            double c = fabs(log(m->frequency_hz / tg->frequency_hz));
            int ok;
            if (tg->spec) {
                ok = pw_calib_label_matches_(tg->spec, m->label);
            } else {
                ok = fabs(m->frequency_hz / tg->frequency_hz - 1) <= cal->cfg.auto_window &&
                     energy_share(cal, pw_modal_shape(cal->md, i), tg->dof_mask) >=
                         cal->cfg.auto_min_energy;
            }
            cal->mac[t * nm + i] = ok && tg->active ? c : -1;
        }
    }
    for (;;) {
        double best = INFINITY;
        size_t bt = SIZE_MAX, bi = SIZE_MAX;
        for (size_t t = 0; t < cal->nt; t++) {
            const cal_target *tg = &cal->tg[t];
            if (!tg->active || tg->mode != SIZE_MAX) {
                continue;
            }
            for (size_t i = 0; i < nm; i++) {
                double c = cal->mac[t * nm + i];
                if (c >= 0 && c < best && !cal->used[tg->group * nm + i]) {
                    best = c;
                    bt = t;
                    bi = i;
                }
            }
        }
        if (bt == SIZE_MAX) {
            break;
        }
        cal->tg[bt].mode = bi;
        cal->used[cal->tg[bt].group * nm + bi] = 1;
    }
    size_t active = 0;
    for (size_t t = 0; t < cal->nt; t++) {
        cal_target *tg = &cal->tg[t];
        if (!tg->active) {
            continue;
        }
        if (tg->mode == SIZE_MAX) {
            int any = 0;
            for (size_t i = 0; i < nm; i++) {
                any |= cal->mac[t * nm + i] >= 0;
            }
            const char *why = any ? "its candidate modes are taken by nearer targets of the "
                                    "same channel"
                                  : (tg->spec ? "no mode has a matching label"
                                              : "no mode in the frequency window has enough "
                                                "kinetic energy in the channel's body and "
                                                "direction");
            if (cal->cfg.unmatched_is_error || (tg->spec && !any)) {
                /* A label that matches nothing is a typo, never dropped silently. */
                size_t nl = nm < 256 ? nm : 256;
                const char *cand[256];
                for (size_t i = 0; i < nl; i++) {
                    cand[i] = pw_modal_mode(cal->md, i)->label;
                }
                const char *s = tg->spec ? pw_suggest(tg->spec, cand, nl) : NULL;
                return PW_FAIL_AT(cal->ctx, PW_EDATA, tg->file, tg->line, tg->column,
                                  tg->spec ? "mode" : "frequency_hz",
                                  "target %s (%.6g Hz): no model mode: %s%s%s%s", tg->name,
                                  tg->frequency_hz, why, s ? " (did you mean '" : "", s ? s : "",
                                  s ? "'?)" : "");
            }
            pw_message(cal->ctx, PW_MSG_WARNING, "%s:%zu: target %s (%.6g Hz) dropped: %s",
                       tg->file, tg->line, tg->name, tg->frequency_hz, why);
            tg->active = 0;
            cal->sum.dropped_targets++;
            continue;
        }
        memcpy(tg->ref, pw_modal_shape(cal->md, tg->mode), cal->n_dof * sizeof *tg->ref);
        active++;
    }
    if (active == 0) {
        return PW_FAIL_AT(cal->ctx, PW_EDATA, cal->file, 0, 0, "targets",
                          "no target could be assigned to a model mode");
    }
    return PW_OK;
}

/* Take the current tracked modes as new reference shapes. */
static void retake_references(pw_calib *cal)
{
    for (size_t t = 0; t < cal->nt; t++) {
        cal_target *tg = &cal->tg[t];
        if (tg->active && tg->mode != SIZE_MAX) {
            memcpy(tg->ref, pw_modal_shape(cal->md, tg->mode), cal->n_dof * sizeof *tg->ref);
        }
    }
}

pw_status pw_calib_prepare_(pw_calib *cal)
{
    pw_context *ctx = cal->ctx;
    pw_modal_config mc;
    pw_modal_config_init(&mc);
    mc.damped = cal->cfg.damping_weight > 0;
    cal->md_damped = mc.damped;
    pw_status st = pw_modal_create(ctx, cal->model, &mc, &cal->md);
    if (st != PW_OK) {
        return st;
    }
    size_t n = cal->n_dof;
    double *M = pw_alloc(ctx, n * n * sizeof *M);
    cal->mw = pw_alloc(ctx, n * sizeof *cal->mw);
    if (!M || !cal->mw) {
        pw_free(ctx, M);
        return PW_ENOMEM;
    }
    st = pw_model_assemble(ctx, cal->model, M, NULL, NULL, NULL, NULL);
    for (size_t i = 0; st == PW_OK && i < n; i++) {
        cal->mw[i] = M[i * n + i];
    }
    pw_free(ctx, M);
    if (st != PW_OK || (st = pw_modal_execute(cal->md, cal->model)) != PW_OK) {
        return st;
    }
    cal->n_modes = pw_modal_count(cal->md);
    cal->mac = pw_calloc(ctx, (cal->nt ? cal->nt : 1) * cal->n_modes, sizeof *cal->mac);
    cal->used = pw_calloc(ctx, (cal->n_groups ? cal->n_groups : 1) * cal->n_modes, 1);
    cal->x_best = pw_calloc(ctx, cal->np, sizeof *cal->x_best);
    cal->x_tmp = pw_calloc(ctx, cal->np, sizeof *cal->x_tmp);
    if (!cal->mac || !cal->used || !cal->x_best || !cal->x_tmp) {
        return PW_ENOMEM;
    }
    for (size_t t = 0; t < cal->nt; t++) {
        if (!(cal->tg[t].ref = pw_calloc(ctx, n, sizeof *cal->tg[t].ref))) {
            return PW_ENOMEM;
        }
    }
    if ((st = assign(cal)) != PW_OK) {
        return st;
    }
    pw_calib_track_(cal);
    for (size_t t = 0; t < cal->nt; t++) {
        cal_target *tg = &cal->tg[t];
        tg->f_before = tg->active ? tg->f_cur : NAN;
        snprintf(tg->label_before, sizeof tg->label_before, "%s", tg->active ? tg->label_cur : "");
    }
    cal->sum.objective_before = pw_calib_objective_(cal);
    cal->sum.objective_global = NAN;
    cal->sum.objective_after = NAN;
    cal->sum.global_result = cal->global_result;
    cal->sum.local_result = cal->local_result;
    return PW_OK;
}

/* ---- Config --------------------------------------------------------------------------- */

void pw_calib_get_config(const pw_calib *cal, pw_calib_config *cfg)
{
    *cfg = cal->cfg;
}

static int algorithm_ok(const char *name, char kind)
{
    if (strcmp(name, "none") == 0) {
        return 1;
    }
    int a = (int)nlopt_algorithm_from_string(name);
    if (a < 0) {
        return 0;
    }
    /* Derivative-free only: the objective has no gradient ("GN_" global, "LN_" local). */
    return name[0] == kind && name[1] == 'N' && name[2] == '_';
}

pw_status pw_calib_set_config(pw_calib *cal, const pw_calib_config *cfg)
{
    pw_context *ctx = cal->ctx;
    if (!algorithm_ok(cfg->global_algorithm, 'G')) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "global algorithm '%s': expected a derivative-free global NLopt "
                       "algorithm (GN_CRS2_LM, GN_DIRECT_L, GN_ISRES, GN_ESCH) or none",
                       cfg->global_algorithm);
    }
    if (!algorithm_ok(cfg->local_algorithm, 'L')) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "local algorithm '%s': expected a derivative-free local NLopt algorithm "
                       "(LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA) or none",
                       cfg->local_algorithm);
    }
    if (cfg->global_max_evals < 1 || cfg->local_max_evals < 1) {
        return PW_FAIL(ctx, PW_EINVAL, "evaluation budgets must be >= 1");
    }
    if (!(cfg->mac_min > 0 && cfg->mac_min <= 1) || !(cfg->auto_window > 0) ||
        !(cfg->auto_min_energy > 0 && cfg->auto_min_energy <= 1) ||
        !(cfg->fd_step > 0 && cfg->fd_step <= 0.1) ||
        !(cfg->svd_rel_tol > 0 && cfg->svd_rel_tol < 1) || !(cfg->frequency_uncertainty > 0) ||
        !(cfg->xtol_rel >= 0) || !(cfg->ftol_abs >= 0)) {
        return PW_FAIL(ctx, PW_EINVAL, "calibration config value out of range (see calib.h)");
    }
    if (!(cfg->damping_weight >= 0 && cfg->damping_weight <= 1e6)) {
        return PW_FAIL(ctx, PW_EINVAL, "damping_weight %g: must be in [0, 1e6]",
                       cfg->damping_weight);
    }
    int want_damped = cfg->damping_weight > 0;
    if (want_damped && !cal->md_damped) {
        /* The damped problem needs its own workspace: a new modal object (at the current
         * parameter values, so the tracking state stays valid after one execution). */
        pw_modal_config mc;
        pw_modal_config_init(&mc);
        mc.damped = 1;
        pw_modal *md = NULL;
        pw_status st = pw_modal_create(ctx, cal->model, &mc, &md);
        if (st == PW_OK && (st = pw_modal_execute(md, cal->model)) != PW_OK) {
            pw_modal_destroy(md);
        }
        if (st != PW_OK) {
            return st;
        }
        pw_modal_destroy(cal->md);
        cal->md = md;
        cal->md_damped = 1;
    }
    cal->cfg = *cfg;
    if (cal->md && cal->n_modes) {
        pw_calib_track_(cal);
        if (!cal->ran) {
            cal->sum.objective_before = pw_calib_objective_(cal);
        }
    }
    return PW_OK;
}

void pw_calib_set_progress_fn(pw_calib *cal, pw_calib_progress_fn fn, void *user)
{
    cal->progress = fn;
    cal->progress_user = user;
}

void pw_calib_set_progress_every(pw_calib *cal, size_t every)
{
    cal->progress_every = every ? every : 100;
}

/* ---- NLopt ---------------------------------------------------------------------------- */

static void report_progress(pw_calib *cal)
{
    /* Once the callback has stopped the run it is not called again. */
    if (!cal->progress || cal->stop_requested) {
        return;
    }
    pw_calib_progress p = {cal->stage, cal->stage_evals, cal->stage_budget, cal->n_hist,
                           cal->best_j};
    pw_status st = cal->progress(cal->progress_user, &p);
    if (st != PW_OK && !cal->stop_requested) {
        cal->stop_requested = 1;
        cal->stop_status = st;
        if (cal->opt) {
            nlopt_force_stop((nlopt_opt)cal->opt);
        }
    }
}

static double nlopt_objective(unsigned n, const double *x, double *grad, void *data)
{
    pw_calib *cal = data;
    (void)grad;
    int failed;
    double j = pw_calib_eval_(cal, x, &failed);
    if (failed) {
        cal->sum.failed_evals++;
        j = 10.0 + 10.0 * cal->sum.objective_before;
    }
    for (size_t t = 0; !failed && t < cal->nt; t++) {
        if (cal->tg[t].active && !(cal->tg[t].mac_cur >= cal->cfg.mac_min)) {
            cal->sum.lost_modes++;
        }
    }
    if (j < cal->best_j) {
        cal->best_j = j;
        memcpy(cal->x_best, x, n * sizeof *x);
    }
    if (cal->n_hist == cal->cap_hist) {
        size_t nc = cal->cap_hist ? 2 * cal->cap_hist : 1024;
        double *h = pw_realloc(cal->ctx, cal->hist, nc * sizeof *h);
        if (h) {
            cal->hist = h;
            cal->cap_hist = nc;
        }
        pw_context_clear(cal->ctx);
    }
    if (cal->n_hist < cal->cap_hist) {
        cal->hist[cal->n_hist++] = cal->best_j;
    }
    cal->stage_evals++;
    if (cal->stage_evals % cal->progress_every == 0) {
        report_progress(cal);
    }
    return j;
}

static const char *result_text(nlopt_result r)
{
    const char *s = nlopt_result_to_string(r);
    return s ? s : "UNKNOWN";
}

static pw_status run_stage(pw_calib *cal, const char *algo_name, const char *stage, size_t budget,
                           double *x, char *result, size_t result_size)
{
    pw_context *ctx = cal->ctx;
    unsigned n = (unsigned)cal->np;
    nlopt_algorithm algo = nlopt_algorithm_from_string(algo_name);
    nlopt_opt opt = nlopt_create(algo, n);
    if (!opt) {
        return PW_FAIL(ctx, PW_EEXTERNAL, "NLopt: cannot create %s for %u parameters", algo_name,
                       n);
    }
    double lo[64], hi[64];
    double *plo = n <= 64 ? lo : NULL, *phi = n <= 64 ? hi : NULL;
    if (!plo) {
        nlopt_destroy(opt);
        return PW_FAIL(ctx, PW_EINVAL, "at most 64 calibration parameters");
    }
    for (unsigned j = 0; j < n; j++) {
        plo[j] = factor_to_x(&cal->par[j], cal->par[j].lo_f);
        phi[j] = factor_to_x(&cal->par[j], cal->par[j].hi_f);
        if (x[j] < plo[j]) {
            x[j] = plo[j];
        }
        if (x[j] > phi[j]) {
            x[j] = phi[j];
        }
    }
    nlopt_result r = nlopt_set_lower_bounds(opt, plo);
    if (r > 0) {
        r = nlopt_set_upper_bounds(opt, phi);
    }
    if (r > 0) {
        r = nlopt_set_min_objective(opt, nlopt_objective, cal);
    }
    if (r > 0) {
        r = nlopt_set_maxeval(opt, (int)(budget > 2000000000 ? 2000000000 : budget));
    }
    if (r > 0 && stage[0] == 'l') {
        r = nlopt_set_xtol_rel(opt, cal->cfg.xtol_rel);
        if (r > 0) {
            r = nlopt_set_ftol_abs(opt, cal->cfg.ftol_abs);
        }
        /* Initial step: 5 % of the range or less, so BOBYQA starts near the global point. */
        double step[64];
        for (unsigned j = 0; r > 0 && j < n; j++) {
            step[j] = 0.05 * (phi[j] - plo[j]);
        }
        if (r > 0) {
            r = nlopt_set_initial_step(opt, step);
        }
    }
    if (r > 0 && stage[0] == 'g') {
        r = nlopt_set_stopval(opt, 0.0);
    }
    if (r > 0 && cal->cfg.population > 0) {
        r = nlopt_set_population(opt, (unsigned)cal->cfg.population);
    }
    if (r < 0) {
        nlopt_destroy(opt);
        return PW_FAIL(ctx, PW_EEXTERNAL, "NLopt: setting up %s failed: %s", algo_name,
                       result_text(r));
    }
    cal->opt = opt;
    cal->stage = stage;
    cal->stage_evals = 0;
    cal->stage_budget = budget;
    double fmin = 0;
    r = nlopt_optimize(opt, x, &fmin);
    cal->opt = NULL;
    snprintf(result, result_size, "%s", result_text(r));
    nlopt_destroy(opt);
    report_progress(cal);
    if (r < 0 && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED) {
        return PW_FAIL(ctx, PW_EEXTERNAL, "NLopt %s (%s stage) failed: %s", algo_name, stage,
                       result_text(r));
    }
    return PW_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Evaluate at the best point, leaving model and tracking there. */
static pw_status goto_best(pw_calib *cal)
{
    int failed;
    double j = pw_calib_eval_(cal, cal->x_best, &failed);
    if (failed) {
        return PW_FAIL(cal->ctx, PW_EINTERNAL, "the best point cannot be re-evaluated");
    }
    cal->best_j = j;
    return PW_OK;
}

pw_status pw_calib_run(pw_calib *cal)
{
    double t0 = now_s();
    size_t n = cal->np;
    double x[64];
    if (n > 64) {
        return PW_FAIL(cal->ctx, PW_EINVAL, "at most 64 calibration parameters");
    }
    /* Start from the nominal point (factor 1) every time. */
    for (size_t j = 0; j < n; j++) {
        x[j] = factor_to_x(&cal->par[j], 1.0);
    }
    cal->n_hist = 0;
    cal->best_j = INFINITY;
    cal->stop_requested = 0;
    cal->stop_status = PW_OK;
    cal->sum.failed_evals = cal->sum.lost_modes = 0;
    cal->sum.evals_global = cal->sum.evals_local = 0;
    cal->global_result[0] = cal->local_result[0] = '\0';
    nlopt_srand(cal->cfg.seed);
    pw_status st = PW_OK;
    memcpy(cal->x_best, x, n * sizeof *x);
    if (strcmp(cal->cfg.global_algorithm, "none") != 0) {
        st = run_stage(cal, cal->cfg.global_algorithm, "global", cal->cfg.global_max_evals, x,
                       cal->global_result, sizeof cal->global_result);
        cal->sum.evals_global = cal->n_hist;
        cal->sum.objective_global = cal->best_j;
        if (st == PW_OK) {
            st = goto_best(cal);
        }
        if (st == PW_OK) {
            /* New reference shapes at the global optimum, for the local stage. */
            retake_references(cal);
            pw_calib_track_(cal);
            cal->best_j = pw_calib_objective_(cal);
        }
    }
    cal->stage_switch = cal->n_hist;
    if (st == PW_OK && !cal->stop_requested && strcmp(cal->cfg.local_algorithm, "none") != 0) {
        memcpy(x, cal->x_best, n * sizeof *x);
        st = run_stage(cal, cal->cfg.local_algorithm, "local", cal->cfg.local_max_evals, x,
                       cal->local_result, sizeof cal->local_result);
        cal->sum.evals_local = cal->n_hist - cal->stage_switch;
    }
    if (st == PW_OK) {
        st = goto_best(cal);
    }
    cal->sum.objective_after = cal->best_j;
    cal->sum.stopped = cal->stop_requested;
    if (st == PW_OK && cal->stop_requested) {
        st = cal->stop_status; /* the progress callback's status */
    }
    cal->sum.wall_time_s = now_s() - t0;
    cal->ran = 1;
    cal->analysed = 0;
    return st;
}

pw_status pw_calib_set_factors(pw_calib *cal, const double *factors)
{
    double x[64];
    if (cal->np > 64) {
        return PW_FAIL(cal->ctx, PW_EINVAL, "at most 64 calibration parameters");
    }
    for (size_t j = 0; j < cal->np; j++) {
        const cal_param *p = &cal->par[j];
        if (!(factors[j] >= p->lo_f && factors[j] <= p->hi_f)) {
            return PW_FAIL(cal->ctx, PW_ERANGE, "factor %.10g of %s is outside its bounds [%g, %g]",
                           factors[j], p->name, p->lo_f, p->hi_f);
        }
        x[j] = factor_to_x(p, factors[j]);
    }
    int failed;
    double j = pw_calib_eval_(cal, x, &failed);
    if (failed) {
        return PW_FAIL(cal->ctx, PW_EDATA, "the model cannot be solved at these factors");
    }
    memcpy(cal->x_best, x, cal->np * sizeof *x);
    cal->best_j = j;
    cal->analysed = 0;
    return PW_OK;
}

/* ---- Accessors ------------------------------------------------------------------------ */

const char *pw_calib_name(const pw_calib *cal)
{
    return cal->name;
}

const char *pw_calib_model_path(const pw_calib *cal)
{
    return cal->model_path;
}

pw_model *pw_calib_model(pw_calib *cal)
{
    return cal->model;
}

size_t pw_calib_param_count(const pw_calib *cal)
{
    return cal->np;
}

void pw_calib_param(const pw_calib *cal, size_t i, pw_calib_param_info *info)
{
    const cal_param *p = &cal->par[i];
    info->name = p->name;
    info->path = p->pattern;
    info->n_paths = p->n_paths;
    info->unit = p->unit;
    info->log_scale = p->log_scale;
    info->nominal = p->nominal[0];
    info->lower = p->lo_f * p->nominal[0];
    info->upper = p->hi_f * p->nominal[0];
    if (info->lower > info->upper) {
        double t = info->lower;
        info->lower = info->upper;
        info->upper = t;
    }
    info->factor = p->factor;
    info->value = p->factor * p->nominal[0];
}

size_t pw_calib_target_count(const pw_calib *cal)
{
    return cal->nt;
}

void pw_calib_target(const pw_calib *cal, size_t i, pw_calib_target_info *info)
{
    const cal_target *t = &cal->tg[i];
    static const char *auto_spec = "auto";
    info->name = t->name;
    info->source = t->source;
    info->mode_spec = t->spec ? t->spec : (t->channel ? t->channel : auto_spec);
    info->frequency_hz = t->frequency_hz;
    info->damping_ratio = t->damping_ratio;
    info->weight = t->weight;
    info->f_before_hz = t->f_before;
    info->f_after_hz = t->active ? t->f_cur : NAN;
    info->mac = t->active ? t->mac_cur : NAN;
    info->label_before = t->label_before;
    info->label_after = t->active ? t->label_cur : "";
    info->active = t->active;
    info->channel = t->channel;
    info->damping_after = t->active ? t->zeta_cur : NAN;
}

const pw_calib_summary *pw_calib_get_summary(const pw_calib *cal)
{
    return &cal->sum;
}

const double *pw_calib_history(const pw_calib *cal, size_t *n)
{
    *n = cal->n_hist;
    return cal->hist;
}
