/*
 * fuzz_campaign.c — libFuzzer harness for the campaign YAML loader (on the io YAML tree,
 * schema checks, did-you-mean), followed by opening and reading every run it accepts. The
 * YAML lives in a per-process scratch folder next to two small data files it may name
 * (d.csv with columns t,a,b,v and s.csv with t,v).
 */
#define _POSIX_C_SOURCE 200809L
#include "polywear/polywear.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char dir[64];

static void put(const char *name, const char *text)
{
    char p[128];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/pw-fuzz-yaml-%ld", (long)getpid());
        mkdir(dir, 0777);
        put("d.csv",
            "t,a,b,v\n0,1,2,30\n0.01,1.5,,31\n0.02,2,2.5,32\n0.02,2,2.5,32\n0.035,1,1,33\n");
        put("s.csv", "t,v\n-1,10\n5,20\n");
    }
    char path[128];
    snprintf(path, sizeof path, "%s/c.yaml", dir);
    FILE *f = fopen(path, "wb");
    if (!f) {
        return 0;
    }
    fwrite(data, 1, size, f);
    fclose(f);
    pw_context *ctx = pw_context_create();
    pw_campaign *c = NULL;
    if (pw_campaign_load(ctx, path, &c) == PW_OK) {
        size_t idx;
        (void)pw_campaign_find_run(ctx, c, "m01", &idx);
        (void)pw_campaign_find_channel(ctx, c, "carbody_z", &idx);
        for (size_t r = 0; r < pw_campaign_run_count(c) && r < 8; r++) {
            pw_run_reader *rd = NULL;
            if (pw_run_reader_open(ctx, c, r, NULL, 0, NULL, &rd) == PW_OK) {
                size_t nch = pw_run_reader_channel_count(rd);
                double *acc = malloc(sizeof(double) * 16 * (nch ? nch : 1));
                double sp[16];
                size_t got = 0, total = 0;
                while (total < 100000 && pw_run_reader_read(rd, 16, acc, sp, NULL, &got) == PW_OK &&
                       got) {
                    total += got;
                }
                free(acc);
                pw_run_reader_destroy(rd);
            }
        }
        pw_campaign_destroy(c);
    }
    char msg[2048];
    pw_context_format_error(ctx, msg, sizeof msg);
    pw_context_destroy(ctx);
    return 0;
}
