/*
 * profile.c — wheel circumferential profiles from polygon harmonics on a uniform grid.
 *
 * Validation of the polygon terms (a closed wheel has integer orders; a depth below 5 cm; an
 * order below the grid's Nyquist order) and their synthesis through the periodic-profile core
 * of lib/signal (pw_harmonic_add: r += depth cos(order θ − phase), the one harmonic convention
 * of signal.h). The simulation interpolates the grid with the core's periodic cubic spline
 * (pw_periodic_spline_fit / _eval_d), C² across 0/2π. A measured profile (pw_wheel_profile of
 * lib/io) comes onto the grid the same way: its orders from the roughness analysis (resampled
 * onto a uniform grid by periodic linear interpolation when its angles are not one), each
 * synthesised by pw_harmonic_add from its (d, phi).
 */
#include "dynamics_impl.h"

#include <math.h>
#include <string.h>

pw_status pw_polygon_profile(pw_context *ctx, const pw_polygon *terms, size_t n_terms,
                             size_t n_points, double *radius_dev)
{
    if (n_points < 8) {
        return PW_FAIL(ctx, PW_EINVAL, "profile grid of %zu points: need at least 8", n_points);
    }
    if (!radius_dev || (n_terms && !terms)) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL profile or terms array");
    }
    for (size_t i = 0; i < n_terms; i++) {
        const pw_polygon *p = &terms[i];
        if (!(p->order >= 1) || p->order != floor(p->order) || !isfinite(p->order)) {
            return PW_FAIL(ctx, PW_EINVAL,
                           "polygon term %zu: order %g must be an integer >= 1 (a closed wheel)",
                           i + 1, p->order);
        }
        if (!(p->depth >= 0) || !isfinite(p->depth) || p->depth >= 0.05) {
            return PW_FAIL(ctx, PW_EINVAL, "polygon term %zu: depth %g m must be in [0, 0.05)",
                           i + 1, p->depth);
        }
        if (!isfinite(p->phase)) {
            return PW_FAIL(ctx, PW_EINVAL, "polygon term %zu: phase must be finite", i + 1);
        }
        if (2.0 * p->order >= (double)n_points) {
            return PW_FAIL(ctx, PW_EINVAL,
                           "polygon term %zu: order %g needs a grid of more than %g points (have "
                           "%zu)",
                           i + 1, p->order, 2.0 * p->order, n_points);
        }
    }
    /* Term by term onto zeros: every grid value sums the terms in the order given, so the
     * profile has the bits of a point-by-point sum. */
    memset(radius_dev, 0, n_points * sizeof *radius_dev);
    for (size_t i = 0; i < n_terms; i++) {
        pw_harmonic_add(n_points, terms[i].order, terms[i].depth, terms[i].phase, radius_dev);
    }
    return PW_OK;
}

pw_status pw_sim_profile_from_wheel(pw_context *ctx, const pw_wheel_profile *profile,
                                    double diameter_m, size_t max_order, size_t n_points,
                                    double *radius_dev, pw_roughness_summary *summary)
{
    if (!profile || !radius_dev) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL wheel profile or grid");
    }
    if (n_points < 8) {
        return PW_FAIL(ctx, PW_EINVAL, "profile grid of %zu points: need at least 8", n_points);
    }
    if (max_order < 1) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel profile orders: need at least 1, got 0");
    }
    size_t n = pw_wheel_profile_size(profile);
    const double *th = pw_wheel_profile_angles(profile);
    const double *dv = pw_wheel_profile_deviations(profile);
    pw_roughness_config rc;
    pw_roughness_config_init(&rc);
    rc.wheel_diameter_m = diameter_m;
    rc.data_file = pw_wheel_profile_source(profile);
    rc.angle_field = pw_wheel_profile_angle_column(profile);
    rc.deviation_field = pw_wheel_profile_deviation_column(profile);
    /* Orders above the input's resolution do not exist, nor those the grid cannot carry: keep
     * at most (n - 1)/2 and (n_points - 1)/2. */
    rc.max_order = n >= 3 && max_order > (n - 1) / 2 ? (n - 1) / 2 : max_order;
    if (2 * rc.max_order >= n_points) {
        rc.max_order = (n_points - 1) / 2;
    }
    pw_roughness_order *ord = pw_calloc(ctx, max_order, sizeof *ord);
    if (!ord) {
        return PW_ENOMEM;
    }
    pw_roughness *ra = NULL;
    pw_roughness_summary sum;
    pw_status st = pw_roughness_create(ctx, &rc, n < 8 ? 8 : n, &ra);
    st = st ? st : pw_roughness_execute(ra, th, dv, n, ord, max_order, &sum);
    if (st != PW_OK) {
        st = pw_wheel_profile_locate_error(ctx, profile, rc.first_line);
        goto done;
    }
    /* Order by order through the one synthesis of the harmonic convention (d, phi of
     * pw_roughness_order, as pw_polygon_profile with (depth, phase)). */
    for (size_t i = 0; i < sum.n_orders; i++) {
        pw_harmonic_add(n_points, (double)ord[i].order, ord[i].amplitude_m, ord[i].phase_rad,
                        radius_dev);
    }
    if (summary) {
        *summary = sum;
    }
done:
    pw_roughness_destroy(ra);
    pw_free(ctx, ord);
    return st;
}
