/*
 * hertz.c — Hertz contact of two elastic bodies of the same material (docs/contact.md).
 *
 * Johnson, Contact Mechanics (1985), §3.5 (eq. 3.58-3.60, semi-axes along x and y, gap
 * A x^2 + B y^2 with A <= B putting the major axis a_maj along x):
 *   B/A = [E(e)/g^2 - K(e)]/[K(e) - E(e)],  g = b_min/a_maj,  e^2 = 1 - g^2,
 *   a_maj^3 = 3 N E(e)/(2 pi g^2 (A+B) E*),  E* = E/(2(1 - nu^2)),
 *   p0 = 3 N/(2 pi a b),  delta = p0 b_min K(e)/E*.
 * With the AGM sum S (E = K(1 - S)) the ratio is (e^2 - S)/(g^2 S): no cancellation of K - E
 * near the circle. The eccentricity is found in u = ln g, where the log of the ratio is
 * smooth and nearly linear (it tends to -2u for slender ellipses, -1.5u near the circle), by
 * the Illinois variant of regula falsi with a bisection safeguard.
 */
#include "contact_impl.h"
#include "hertz_impl.h"

#include <math.h>

#define HERTZ_G_MIN     1e-6 /* curvature ratio ~7e10 at this g: beyond the supported 1e8 */
#define HERTZ_RATIO_MAX 1e8

void pw_hertz_input_init(pw_hertz_input *in)
{
    in->normal_force = NAN;
    in->wheel_rolling_radius = NAN;
    in->wheel_transverse_radius = INFINITY;
    in->rail_crown_radius = NAN;
    in->youngs_modulus = 210e9;
    in->poisson_ratio = 0.3;
}

/* ln of the curvature ratio B/A (>= 1) for axis ratio g = exp(u), 0 < g <= 1. */
static double log_ratio(double u)
{
    double g = exp(u);
    double e2 = (1.0 - g) * (1.0 + g);
    double K, S;
    pw_agm_kes(sqrt(e2), g, &K, &S);
    if (S <= 0.0) {
        return 0.0; /* the circle */
    }
    return log((e2 - S) / (g * g * S));
}

/* Solve ln ratio(u) = target for u in [ln g_min, 0]. */
static double solve_axis_ratio(double target)
{
    double lo = log(HERTZ_G_MIN), hi = 0.0;
    double flo = log_ratio(lo) - target, fhi = -target;
    int side = 0;
    double u = hi;
    for (int it = 0; it < 200 && hi - lo > 1e-15; it++) {
        u = (lo * fhi - hi * flo) / (fhi - flo);
        if (!(u > lo && u < hi)) {
            u = 0.5 * (lo + hi);
        }
        double fu = log_ratio(u) - target;
        if (fu == 0.0) {
            return u;
        }
        if ((fu > 0.0) == (flo > 0.0)) {
            lo = u;
            flo = fu;
            if (side == -1) {
                fhi *= 0.5; /* Illinois: keep the stale end from stalling convergence */
            }
            side = -1;
        } else {
            hi = u;
            fhi = fu;
            if (side == 1) {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    return u;
}

static pw_status bad(pw_context *ctx, const char *field, const char *what, double v)
{
    return PW_FAIL_AT(ctx, PW_EINVAL, NULL, 0, 0, field, "Hertz input %s = %g: %s", field, v, what);
}

pw_status pw_hertz_solve(pw_context *ctx, const pw_hertz_input *in, pw_hertz_result *out)
{
    if (!(in->normal_force > 0.0 && isfinite(in->normal_force))) {
        return bad(ctx, "normal_force", "must be finite and > 0 N", in->normal_force);
    }
    if (!(in->wheel_rolling_radius > 0.0 && isfinite(in->wheel_rolling_radius))) {
        return bad(ctx, "wheel_rolling_radius", "must be finite and > 0 m",
                   in->wheel_rolling_radius);
    }
    if (isnan(in->wheel_transverse_radius) || in->wheel_transverse_radius == 0.0) {
        return bad(ctx, "wheel_transverse_radius", "must be nonzero (INFINITY = straight)",
                   in->wheel_transverse_radius);
    }
    if (isnan(in->rail_crown_radius) || in->rail_crown_radius == 0.0) {
        return bad(ctx, "rail_crown_radius", "must be nonzero (INFINITY = flat)",
                   in->rail_crown_radius);
    }
    if (!(in->youngs_modulus > 0.0 && isfinite(in->youngs_modulus))) {
        return bad(ctx, "youngs_modulus", "must be finite and > 0 Pa", in->youngs_modulus);
    }
    if (!(in->poisson_ratio >= 0.0 && in->poisson_ratio < 0.5)) {
        return bad(ctx, "poisson_ratio", "must be in [0, 0.5)", in->poisson_ratio);
    }
    double A = 0.5 / in->wheel_rolling_radius;
    double B = 0.5 * (1.0 / in->wheel_transverse_radius + 1.0 / in->rail_crown_radius);
    if (!(B > 0.0)) {
        return PW_FAIL_AT(ctx, PW_ERANGE, NULL, 0, 0, "rail_crown_radius",
                          "lateral relative curvature B = %g 1/m is not positive: the contact "
                          "is not Hertzian (conformal or concave)",
                          B);
    }
    double cmin = A < B ? A : B, cmax = A < B ? B : A;
    double ratio = cmax / cmin;
    if (ratio > HERTZ_RATIO_MAX) {
        return PW_FAIL(ctx, PW_ERANGE,
                       "curvature ratio %g exceeds %g: contact ellipse too slender for Hertz",
                       ratio, HERTZ_RATIO_MAX);
    }
    double g = ratio == 1.0 ? 1.0 : exp(solve_axis_ratio(log(ratio)));
    double e2 = (1.0 - g) * (1.0 + g);
    double K, S;
    pw_agm_kes(sqrt(e2), g, &K, &S);
    double Ee = K * (1.0 - S);
    double nu = in->poisson_ratio;
    double estar = in->youngs_modulus / (2.0 * (1.0 - nu * nu));
    double N = in->normal_force;
    double amaj = cbrt(3.0 * N * Ee / (2.0 * PW_PI * g * g * (A + B) * estar));
    double bmin = g * amaj;
    double p0 = 3.0 * N / (2.0 * PW_PI * amaj * bmin);
    out->a = A <= B ? amaj : bmin;
    out->b = A <= B ? bmin : amaj;
    out->p0 = p0;
    out->approach = p0 * bmin * K / estar;
    out->normal_stiffness = 1.5 * N / out->approach;
    out->curvature_x = A;
    out->curvature_y = B;
    out->eccentricity = sqrt(e2);
    out->area = PW_PI * amaj * bmin;
    return PW_OK;
}
