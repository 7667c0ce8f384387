/*
 * calib_impl.h — private structures of the calibration module (calib/).
 */
#ifndef POLYWEAR_CALIB_IMPL_H
#define POLYWEAR_CALIB_IMPL_H

#include "polywear/calib.h"
#include "polywear/model.h"

#include "pw_internal.h"

/* A calibrated factor, tied to one or more model parameter paths. */
typedef struct {
    char *name;
    char *pattern;
    size_t n_paths;
    char **paths;
    double *nominal; /* per path [unit] */
    const char *unit;
    int log_scale;
    double lo_f, hi_f; /* factor bounds [1] */
    double factor;     /* current factor [1] */
    size_t line, column;
} cal_param;

typedef struct {
    char *name;
    char *source;
    char *spec;              /* label spec, or NULL for automatic assignment */
    char *channel;           /* channel / dof-set name for automatic assignment (or NULL) */
    unsigned char *dof_mask; /* n_dof flags of the channel's DOFs (automatic), or NULL */
    double frequency_hz, damping_ratio, weight;
    size_t group;
    size_t line, column;
    const char *file; /* file for error locations (calibration YAML or peaks CSV) */
    /* state */
    int active;  /* 0 = dropped (no mode at load) */
    double *ref; /* reference shape (n_dof) */
    double f_before;
    char label_before[PW_MODE_LABEL_MAX];
    size_t mode; /* tracked mode index at the current point */
    double f_cur, mac_cur;
    double zeta_cur; /* damped partner's damping ratio (NaN: none / not solved) */
    char label_cur[PW_MODE_LABEL_MAX];
} cal_target;

struct pw_calib {
    pw_context *ctx;
    char *name;
    char *file;
    char *model_path;
    char *base_dir;
    char *peaks_path;
    pw_model *model;
    pw_modal *md;
    int md_damped; /* the modal object also solves the damped problem */
    size_t n_dof, n_modes;
    double *mw; /* diagonal of the nominal mass matrix: MAC weights */
    size_t np, nt, n_groups;
    cal_param *par;
    cal_target *tg;
    pw_calib_config cfg;
    pw_calib_progress_fn progress;
    void *progress_user;
    size_t progress_every;
    pw_status stop_status; /* the progress callback's status that stopped the run */
    /* optimiser state */
    double *x_best, *x_tmp;
    double best_j;
    double *hist;
    size_t n_hist, cap_hist;
    size_t stage_switch; /* evaluations of the global stage */
    const char *stage;
    size_t stage_evals, stage_budget;
    void *opt; /* the running nlopt_opt (for force-stop) */
    int stop_requested;
    double *mac;         /* nt x n_modes scratch */
    unsigned char *used; /* n_groups x n_modes scratch */
    int ran;
    pw_calib_summary sum;
    char global_result[48], local_result[48];
    /* analysis */
    double *sens, *sv, *vt, *corr, *lsig;
    double cond;
    size_t rank;
    int analysed;
};

/* calib_run.c */
pw_status pw_calib_prepare_(pw_calib *cal);
double pw_calib_eval_(pw_calib *cal, const double *x, int *failed);
pw_status pw_calib_apply_factors_(pw_calib *cal, const double *factors);
void pw_calib_track_(pw_calib *cal);
double pw_calib_objective_(const pw_calib *cal);
int pw_calib_label_matches_(const char *spec, const char *label);

#endif
