/*
 * contact_impl.h — private declarations of the contact module (not installed).
 */
#ifndef POLYWEAR_CONTACT_IMPL_H
#define POLYWEAR_CONTACT_IMPL_H

#include "polywear/contact.h"
#include "pw_internal.h"

#define PW_KALKER_ROWS 10

/* One row of Kalker's Table E.3: coefficients at nu = 0, 0.25, 0.5. */
typedef struct {
    double g; /* a/b (block 0) or b/a (block 1) */
    double c11[3], c22[3], c23[3], c33[3];
} pw_kalker_row;

/* Generated from lib/contact/data/kalker-coefficients.csv (kalker_table.c). */
extern const pw_kalker_row pw_kalker_table[2][PW_KALKER_ROWS];

/* Validate a patch and look up its Kalker coefficients (c33 may be NULL). */
pw_status pw_contact_patch_check(pw_context *ctx, const pw_contact_patch *patch,
                                 const pw_creepage *creep, double *c11, double *c22, double *c23,
                                 double *c33);

/* The field checks of pw_contact_patch_check without the Kalker lookup (for callers that
 * hold the coefficients of this a/b and nu already, which were range-checked then). */
pw_status pw_contact_patch_check_fields(pw_context *ctx, const pw_contact_patch *patch,
                                        const pw_creepage *creep);

/* Frictional power |Fx xi V + Fy eta V + Mz phi V| (the paper's wear law, Eq. 2-4; docs/design.md
 * §8). */
double pw_contact_power(const pw_creep_result *r, const pw_creepage *creep);

#endif
