/*
 * profile.c — wheel circumferential profiles from polygon harmonics on a uniform grid.
 *
 * Validation of the polygon terms (a closed wheel has integer orders; a depth below 5 cm; an
 * order below the grid's Nyquist order) and their synthesis through the periodic-profile core
 * of lib/signal (pw_harmonic_add: r += depth cos(order θ − phase), the one harmonic convention
 * of signal.h). The simulation interpolates the grid with the core's periodic cubic spline
 * (pw_periodic_spline_fit / _eval_d), C² across 0/2π.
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
