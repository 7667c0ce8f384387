/*
 * io_test.h — helpers of the io test suites: scratch files, reading a whole run (the counting
 * allocator is the shared one of tests/common/pw_test_common.h).
 */
#ifndef IO_TEST_H
#define IO_TEST_H

#define _POSIX_C_SOURCE 200809L
#include "polywear/polywear.h"
#include "pw_test_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <sys/stat.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Scratch folder for generated files: <build>/io-test-work. */
static inline const char *io_work_dir(void)
{
    static char dir[1024];
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "%s/io-test-work", PW_BINARY_DIR);
        mkdir(dir, 0777);
    }
    return dir;
}

/* Path of a scratch file (static buffer rotated over 8 slots). */
static inline const char *io_path(const char *name)
{
    static char bufs[8][1200];
    static int slot = 0;
    char *b = bufs[slot++ % 8];
    int n = snprintf(b, 1200, "%s/%s", io_work_dir(), name);
    if (n < 0 || n >= 1200) {
        b[0] = '\0'; /* too long: the test that uses it fails to open the file */
    }
    return b;
}

static inline const char *io_write(const char *name, const char *text)
{
    const char *p = io_path(name);
    FILE *f = fopen(p, "wb");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", p);
        exit(2);
    }
    fwrite(text, 1, strlen(text), f);
    fclose(f);
    return p;
}

/* Read every frame of run `run` (all channels). Arrays are malloc'ed (caller frees). */
typedef struct {
    size_t n, nch;
    double *acc, *speed, *time;
    double fs;
    pw_ingest_report rep;
    pw_status st;
    size_t early_errors; /* reads that returned PW_OK while the context already held an error */
} io_frames;

static inline io_frames io_read_all(pw_context *ctx, const pw_campaign *c, size_t run,
                                    const pw_run_reader_config *cfg)
{
    io_frames fr;
    memset(&fr, 0, sizeof fr);
    pw_run_reader *rd = NULL;
    fr.st = pw_run_reader_open(ctx, c, run, NULL, 0, cfg, &rd);
    if (fr.st != PW_OK) {
        return fr;
    }
    fr.nch = pw_run_reader_channel_count(rd);
    fr.fs = pw_run_reader_fs(rd);
    size_t cap = 1024;
    fr.acc = malloc(cap * fr.nch * sizeof(double));
    fr.speed = malloc(cap * sizeof(double));
    fr.time = malloc(cap * sizeof(double));
    for (;;) {
        if (fr.n + 100 > cap) {
            cap *= 2;
            fr.acc = realloc(fr.acc, cap * fr.nch * sizeof(double));
            fr.speed = realloc(fr.speed, cap * sizeof(double));
            fr.time = realloc(fr.time, cap * sizeof(double));
        }
        size_t got = 0;
        /* Odd block size on purpose: frames must not depend on how they are requested. */
        fr.st = pw_run_reader_read(rd, 37, fr.acc + fr.n * fr.nch, fr.speed + fr.n, fr.time + fr.n,
                                   &got);
        if (fr.st != PW_OK || got == 0) {
            break;
        }
        fr.early_errors += pw_context_status(ctx) != PW_OK;
        fr.n += got;
    }
    fr.rep = *pw_run_reader_report(rd);
    pw_run_reader_destroy(rd);
    return fr;
}

static inline void io_frames_free(io_frames *fr)
{
    free(fr->acc);
    free(fr->speed);
    free(fr->time);
    memset(fr, 0, sizeof *fr);
}

/* Plain CSV campaign with a time column, all channels. */
static inline pw_status io_plain(pw_context *ctx, const char *path, const char *time_column,
                                 pw_campaign **out)
{
    pw_plain_csv_config cfg;
    pw_plain_csv_config_init(&cfg);
    cfg.csv_path = path;
    cfg.time_column = time_column;
    return pw_campaign_from_csv(ctx, &cfg, out);
}

#endif
