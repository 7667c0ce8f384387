/*
 * contact_report.c — the result of one wheel–rail contact (inputs, Hertz patch, Kalker
 * coefficients, creep forces) as the YAML document `polywear contact` writes
 * (docs/contact.md). Numbers are the shortest of %.10g .. %.17g that reads back to the same
 * double; NaN is null, infinities .inf / -.inf.
 */
#include "contact_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void put_num(FILE *f, const char *key, double v)
{
    if (isnan(v)) {
        fprintf(f, "%s: null\n", key);
    } else if (isinf(v)) {
        fprintf(f, "%s: %s\n", key, v > 0 ? ".inf" : "-.inf");
    } else {
        /* Shortest of %.10g ... %.17g that reads back exactly: 0.46, not 0.46000000000000002. */
        char buf[40];
        for (int prec = 10; prec <= 17; prec++) {
            snprintf(buf, sizeof buf, "%.*g", prec, v);
            if (strtod(buf, NULL) == v) {
                break;
            }
        }
        fprintf(f, "%s: %s\n", key, buf);
    }
}

const char *pw_creep_method_name(pw_creep_method method)
{
    switch (method) {
    case PW_CREEP_FASTSIM:
        return "fastsim";
    case PW_CREEP_POLACH:
        return "polach";
    case PW_CREEP_LINEAR:
        return "linear";
    }
    return "?";
}

pw_status pw_contact_report_write(pw_context *ctx, FILE *f, const pw_contact_report *r)
{
    if (!f || !r) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL file or contact report");
    }
    if (r->method != PW_CREEP_FASTSIM && r->method != PW_CREEP_POLACH &&
        r->method != PW_CREEP_LINEAR) {
        return PW_FAIL(ctx, PW_EINVAL, "unknown creep method %d", (int)r->method);
    }
    fprintf(f, "# polywear contact: wheel-rail contact patch and creep forces (docs/contact.md)\n"
               "# SI units; forces and moment on the wheel, Kalker's sign convention\n");
    fprintf(f, "version: \"%s\"\n", pw_version());
    fprintf(f, "geometry: %s\n", r->semi_axes ? "semi_axes" : "hertz");
    put_num(f, "normal_force_n", r->input.normal_force);
    if (!r->semi_axes) {
        put_num(f, "wheel_radius_m", r->input.wheel_rolling_radius);
        put_num(f, "wheel_transverse_radius_m", r->input.wheel_transverse_radius);
        put_num(f, "rail_crown_radius_m", r->input.rail_crown_radius);
    }
    put_num(f, "youngs_modulus_pa", r->input.youngs_modulus);
    put_num(f, "shear_modulus_pa", r->patch.shear_modulus);
    put_num(f, "poisson_ratio", r->input.poisson_ratio);
    put_num(f, "friction", r->patch.friction);
    put_num(f, "creepage_xi", r->creepage.xi);
    put_num(f, "creepage_eta", r->creepage.eta);
    put_num(f, "spin_per_m", r->creepage.phi);
    put_num(f, "speed_m_s", r->creepage.speed);
    fprintf(f, "method: %s\n", pw_creep_method_name(r->method));
    if (r->method == PW_CREEP_FASTSIM) {
        fprintf(f, "grid_nx: %zu\ngrid_ny: %zu\nbound: %s\n", r->fastsim.nx, r->fastsim.ny,
                r->fastsim.bound == PW_FASTSIM_BOUND_ELLIPTIC ? "elliptic" : "parabolic");
    } else if (r->method == PW_CREEP_POLACH) {
        put_num(f, "polach_k_a", r->polach.k_a);
        put_num(f, "polach_k_s", r->polach.k_s);
        fprintf(f, "polach_spin: %s\n", r->polach.with_spin ? "true" : "false");
    } else {
        fprintf(f, "saturation: %s\n", r->saturation == PW_LINEAR_SHE ? "she" : "none");
    }
    put_num(f, "a_m", r->hertz.a);
    put_num(f, "b_m", r->hertz.b);
    put_num(f, "p0_pa", r->hertz.p0);
    put_num(f, "approach_m", r->hertz.approach);
    put_num(f, "normal_stiffness_n_per_m", r->hertz.normal_stiffness);
    put_num(f, "kalker_c11", r->c11);
    put_num(f, "kalker_c22", r->c22);
    put_num(f, "kalker_c23", r->c23);
    put_num(f, "fx_n", r->result.fx);
    put_num(f, "fy_n", r->result.fy);
    put_num(f, "mz_nm", r->result.mz);
    put_num(f, "frictional_power_w", r->result.power);
    put_num(f, "adhesion_fraction", r->result.adhesion_fraction);
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "writing the contact result failed") : PW_OK;
}
