/*
 * suite_stream.c — the streaming pass pw_stream: every consumer sees every frame exactly once
 * and in file order, with and without the read-ahead thread and with 0, 1 or 2 parse workers
 * (the frames must equal a plain pw_run_reader read bit for bit); a consumer's error stops
 * the pass with its own message; a read error in a late chunk surfaces through the read-ahead
 * thread exactly as without it; settings and attachment are checked.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

#define N_ROWS 60000 /* about 2.7 MB: several 1 MiB read chunks, so the workers engage */

static uint64_t lcg;
static double urand(void) /* uniform [-1, 1), fixed-seed 64-bit LCG */
{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* A campaign over one CSV (time, speed, three channels); bad_line > 0 puts a non-numeric cell
 * on that line (1-based, header = line 1). */
static const char *stream_campaign(const char *stem, size_t bad_line)
{
    char csv[64], yaml[64];
    snprintf(csv, sizeof csv, "%s.csv", stem);
    snprintf(yaml, sizeof yaml, "%s.yaml", stem);
    FILE *f = fopen(io_path(csv), "wb");
    if (!f) {
        exit(2);
    }
    lcg = 20261222;
    fprintf(f, "time_s,speed_kmh,acc_a,acc_b,acc_c\n");
    for (size_t i = 0; i < N_ROWS; i++) {
        double t = (double)i / 200.0;
        if (i + 2 == bad_line) {
            fprintf(f, "%.6f,%.3f,%.7g,x1.5,%.7g\n", t, 40 + 0.1 * t, urand(), urand());
            continue;
        }
        fprintf(f, "%.6f,%.3f,%.7g,%.7g,%.7g\n", t, 40 + 0.1 * t, 2.385 * urand(), urand(),
                0.5 * urand());
    }
    fclose(f);
    char text[1200];
    snprintf(text, sizeof text,
             "campaign: stream\nvehicle:\n  wheel_diameter_m: 0.73\ntime:\n  column: time_s\n"
             "speed:\n  column: speed_kmh\n  unit: km/h\nchannels:\n"
             "  - {name: a, column: acc_a, unit: m/s^2, location: carbody, direction: vertical}\n"
             "  - {name: b, column: acc_b, unit: m/s^2, location: carbody, direction: lateral}\n"
             "  - {name: c, column: acc_c, unit: g, location: bogie_frame, direction: vertical}\n"
             "runs:\n  - {name: r1, file: %s}\n  - {name: r2, file: %s}\n",
             csv, csv);
    return io_write(yaml, text);
}

/* A consumer that checks what it is handed against the reference frames. */
typedef struct {
    const io_frames *ref;
    const size_t *chan; /* reader channel k is reference channel chan[k] */
    size_t n_ch;
    size_t begins, ends, chunks, frames;
    size_t mismatches; /* frames that differ from the reference (bits) or come out of order */
    size_t col_errors; /* planar columns that differ from the interleaved frames */
    double fs;
    size_t end_samples;
    size_t fail_at_chunk; /* 1-based chunk whose push fails (0 = never) */
    int fail_quietly;     /* fail without recording a message */
    int planar;
} recorder;

static pw_status rec_begin(void *user, pw_context *ctx, const pw_stream_run *run)
{
    (void)ctx;
    recorder *r = user;
    r->begins++;
    r->fs = run->fs_hz;
    r->frames = 0;
    return PW_OK;
}

static pw_status rec_push(void *user, pw_context *ctx, const pw_stream_chunk *ch)
{
    recorder *r = user;
    r->chunks++;
    if (r->fail_at_chunk && r->chunks == r->fail_at_chunk) {
        if (r->fail_quietly) {
            return PW_ERANGE;
        }
        return pw_context_set_error(ctx, PW_EDATA, "consumer.dat", "stopped at chunk %zu",
                                    r->chunks);
    }
    for (size_t i = 0; i < ch->n_frames; i++) {
        size_t g = r->frames + i; /* global frame index: must follow the previous chunk */
        if (g >= r->ref->n) {
            r->mismatches++;
            continue;
        }
        int same = memcmp(&ch->time_s[i], &r->ref->time[g], sizeof(double)) == 0 &&
                   memcmp(&ch->speed_mps[i], &r->ref->speed[g], sizeof(double)) == 0;
        for (size_t k = 0; k < ch->n_channels; k++) {
            const double *want = &r->ref->acc[g * r->ref->nch + r->chan[k]];
            same &= memcmp(&ch->acc[i * ch->n_channels + k], want, sizeof(double)) == 0;
            if (r->planar) {
                r->col_errors += !ch->col || ch->col[k][i] != ch->acc[i * ch->n_channels + k];
            }
        }
        r->mismatches += !same;
    }
    r->frames += ch->n_frames;
    return PW_OK;
}

static pw_status rec_end(void *user, pw_context *ctx, const pw_stream_run *run)
{
    (void)ctx;
    recorder *r = user;
    r->ends++;
    r->end_samples = run->samples;
    return PW_OK;
}

static void recorder_init(recorder *r, const io_frames *ref, const size_t *chan, size_t n_ch)
{
    memset(r, 0, sizeof *r);
    r->ref = ref;
    r->chan = chan;
    r->n_ch = n_ch;
}

static pw_status run_pass(pw_context *ctx, const pw_campaign *c, int read_ahead, size_t workers,
                          size_t frames, recorder *recs, size_t n_recs, const size_t *channels,
                          size_t n_ch, pw_stream_run *info)
{
    pw_stream_config cfg;
    pw_stream_config_init(&cfg);
    cfg.read_ahead = read_ahead;
    cfg.reader.parse_workers = workers;
    cfg.frames_per_chunk = frames;
    pw_stream *s = NULL;
    pw_status st = pw_stream_create(ctx, &cfg, &s);
    for (size_t k = 0; k < n_recs && st == PW_OK; k++) {
        pw_stream_consumer fns = {rec_begin, rec_push, rec_end, recs[k].planar};
        st = pw_stream_add_consumer(s, &fns, &recs[k]);
    }
    if (st == PW_OK) {
        st = pw_stream_execute(s, c, 1, 7, channels, n_ch, info);
    }
    pw_stream_destroy(s);
    return st;
}

static void test_every_frame_once(void)
{
    const char *yaml = stream_campaign("stream-ok", 0);
    pw_context *ctx = pw_context_create();
    pw_campaign *c = NULL;
    PW_CHECK(pw_campaign_load(ctx, yaml, &c) == PW_OK, "%s", pw_context_message(ctx));
    if (!c) {
        pw_context_destroy(ctx);
        return;
    }
    pw_run_reader_config rcfg;
    pw_run_reader_config_init(&rcfg);
    rcfg.parse_workers = 0;
    io_frames ref = io_read_all(ctx, c, 1, &rcfg);
    PW_CHECK(ref.st == PW_OK && ref.n == N_ROWS, "reference read: %zu frames, %s", ref.n,
             pw_context_message(ctx));
    /* Channels in another order than the file's: c, a. */
    const size_t channels[] = {2, 0};
    const size_t all[] = {0, 1, 2};
    static const size_t frames_per_chunk[] = {8192, 1000, 37};
    for (int ra = 0; ra <= 1; ra++) {
        for (size_t w = 0; w <= 2; w++) {
            for (size_t fi = 0; fi < 3; fi++) {
                size_t fpc = frames_per_chunk[fi];
                recorder recs[2];
                recorder_init(&recs[0], &ref, all, 3);
                recorder_init(&recs[1], &ref, all, 3);
                recs[1].planar = 1;
                pw_stream_run info;
                pw_status st = run_pass(ctx, c, ra, w, fpc, recs, 2, NULL, 0, &info);
                PW_CHECK(st == PW_OK, "read_ahead %d, workers %zu, %zu frames: %s", ra, w, fpc,
                         pw_context_message(ctx));
                for (int k = 0; k < 2; k++) {
                    PW_CHECK(recs[k].begins == 1 && recs[k].ends == 1,
                             "read_ahead %d workers %zu: begin %zu end %zu", ra, w, recs[k].begins,
                             recs[k].ends);
                    PW_CHECK(recs[k].frames == ref.n && recs[k].mismatches == 0,
                             "read_ahead %d workers %zu chunk %zu consumer %d: %zu frames of "
                             "%zu, %zu differ",
                             ra, w, fpc, k, recs[k].frames, ref.n, recs[k].mismatches);
                    PW_CHECK(recs[k].chunks == (ref.n + fpc - 1) / fpc, "%zu chunks of %zu",
                             recs[k].chunks, fpc);
                    PW_CHECK(recs[k].end_samples == ref.n && recs[k].fs == ref.fs,
                             "samples %zu fs %g at end", recs[k].end_samples, recs[k].fs);
                }
                PW_CHECK(recs[1].col_errors == 0, "%zu planar values differ", recs[1].col_errors);
                PW_CHECK(info.samples == ref.n && info.slot == 7 && info.run == 1 &&
                             info.report.rows_read == N_ROWS && info.fs_hz == ref.fs,
                         "info: samples %zu slot %zu rows %zu", info.samples, info.slot,
                         info.report.rows_read);
            }
            /* A subset in another order: reader channel k is campaign channel channels[k]. */
            recorder sub;
            recorder_init(&sub, &ref, channels, 2);
            sub.planar = 1;
            pw_status st = run_pass(ctx, c, ra, w, 4096, &sub, 1, channels, 2, NULL);
            PW_CHECK(st == PW_OK && sub.frames == ref.n && sub.mismatches == 0 &&
                         sub.col_errors == 0,
                     "subset, read_ahead %d workers %zu: %zu frames, %zu differ", ra, w, sub.frames,
                     sub.mismatches);
        }
    }
    io_frames_free(&ref);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

static void test_consumer_error(void)
{
    const char *yaml = stream_campaign("stream-err", 0);
    pw_context *ctx = pw_context_create();
    pw_campaign *c = NULL;
    PW_CHECK(pw_campaign_load(ctx, yaml, &c) == PW_OK, "%s", pw_context_message(ctx));
    if (!c) {
        pw_context_destroy(ctx);
        return;
    }
    io_frames ref = io_read_all(ctx, c, 1, NULL);
    const size_t all[] = {0, 1, 2};
    for (int ra = 0; ra <= 1; ra++) {
        recorder recs[2];
        recorder_init(&recs[0], &ref, all, 3);
        recorder_init(&recs[1], &ref, all, 3);
        recs[0].fail_at_chunk = 3;
        pw_status st = run_pass(ctx, c, ra, 2, 1000, recs, 2, NULL, 0, NULL);
        PW_CHECK(st == PW_EDATA && pw_context_status(ctx) == PW_EDATA, "read_ahead %d: status %s",
                 ra, pw_status_str(st));
        PW_CHECK(strcmp(pw_context_message(ctx), "stopped at chunk 3") == 0 &&
                     strcmp(pw_context_data_file(ctx), "consumer.dat") == 0,
                 "read_ahead %d: message '%s' file '%s'", ra, pw_context_message(ctx),
                 pw_context_data_file(ctx));
        /* The pass stops at once: the second consumer never sees chunk 3, no end is called. */
        PW_CHECK(recs[0].chunks == 3 && recs[1].chunks == 2 && recs[1].frames == 2000,
                 "read_ahead %d: chunks %zu / %zu", ra, recs[0].chunks, recs[1].chunks);
        PW_CHECK(recs[0].ends == 0 && recs[1].ends == 0, "end called after an error");

        /* A failure without a message gets one naming the consumer. */
        pw_context_clear(ctx);
        recorder_init(&recs[0], &ref, all, 3);
        recorder_init(&recs[1], &ref, all, 3);
        recs[1].fail_at_chunk = 1;
        recs[1].fail_quietly = 1;
        st = run_pass(ctx, c, ra, 0, 1000, recs, 2, NULL, 0, NULL);
        PW_CHECK(st == PW_ERANGE && strstr(pw_context_message(ctx), "stream consumer 1") &&
                     strstr(pw_context_message(ctx), "push"),
                 "read_ahead %d: '%s'", ra, pw_context_message(ctx));
        pw_context_clear(ctx);
    }
    io_frames_free(&ref);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

static void test_read_error(void)
{
    /* A bad cell far into the file (well past the first read chunk and many frame chunks):
     * the read-ahead thread meets it; the pass must report it as the plain reader does,
     * after every earlier frame reached the consumers. */
    const size_t bad_line = 41234;
    const char *yaml = stream_campaign("stream-bad", bad_line);
    pw_context *ctx = pw_context_create();
    pw_campaign *c = NULL;
    PW_CHECK(pw_campaign_load(ctx, yaml, &c) == PW_OK, "%s", pw_context_message(ctx));
    if (!c) {
        pw_context_destroy(ctx);
        return;
    }
    io_frames ref = io_read_all(ctx, c, 1, NULL);
    PW_CHECK(ref.st == PW_EDATA, "reference read: %s", pw_status_str(ref.st));
    char want[600];
    snprintf(want, sizeof want, "%s", pw_context_message(ctx));
    size_t want_line = pw_context_data_line(ctx), want_col = pw_context_data_column(ctx);
    PW_CHECK(want_line == bad_line, "error line %zu, want %zu", want_line, bad_line);
    pw_context_clear(ctx);
    const size_t all[] = {0, 1, 2};
    for (int ra = 0; ra <= 1; ra++) {
        for (size_t w = 0; w <= 2; w += 2) {
            recorder rec;
            recorder_init(&rec, &ref, all, 3);
            pw_status st = run_pass(ctx, c, ra, w, 1000, &rec, 1, NULL, 0, NULL);
            PW_CHECK(st == PW_EDATA && strcmp(pw_context_message(ctx), want) == 0 &&
                         pw_context_data_line(ctx) == want_line &&
                         pw_context_data_column(ctx) == want_col,
                     "read_ahead %d workers %zu: %s '%s' at %zu:%zu", ra, w, pw_status_str(st),
                     pw_context_message(ctx), pw_context_data_line(ctx),
                     pw_context_data_column(ctx));
            PW_CHECK(rec.mismatches == 0 && rec.ends == 0 && rec.frames <= ref.n &&
                         rec.frames + 1000 >= ref.n,
                     "read_ahead %d: %zu frames before the error (reader gave %zu), %zu differ", ra,
                     rec.frames, ref.n, rec.mismatches);
            pw_context_clear(ctx);
        }
    }
    /* A run file that is gone by the time it is read: the error of the open, from either
     * context. */
    io_write("stream-gone.csv", "time_s,acc_a\n0,1\n0.005,2\n0.01,3\n");
    char text[400];
    snprintf(text, sizeof text,
             "campaign: gone\ntime:\n  column: time_s\nchannels:\n"
             "  - {name: a, column: acc_a, unit: m/s^2, location: carbody, direction: vertical}\n"
             "runs:\n  - {name: r, file: stream-gone.csv}\n");
    pw_campaign *gone = NULL;
    if (pw_campaign_load(ctx, io_write("stream-gone.yaml", text), &gone) == PW_OK) {
        remove(io_path("stream-gone.csv"));
        for (int ra = 0; ra <= 1; ra++) {
            recorder rec;
            recorder_init(&rec, &ref, all, 1);
            pw_stream_config cfg;
            pw_stream_config_init(&cfg);
            cfg.read_ahead = ra;
            pw_stream *s = NULL;
            pw_stream_consumer fns = {rec_begin, rec_push, rec_end, 0};
            pw_status st = pw_stream_create(ctx, &cfg, &s);
            st = st == PW_OK ? pw_stream_add_consumer(s, &fns, &rec) : st;
            st = st == PW_OK ? pw_stream_execute(s, gone, 0, 0, NULL, 0, NULL) : st;
            PW_CHECK(st == PW_ENOENT && strstr(pw_context_message(ctx), "stream-gone.csv") &&
                         rec.begins == 0,
                     "read_ahead %d: %s '%s' file '%s'", ra, pw_status_str(st),
                     pw_context_message(ctx), pw_context_data_file(ctx));
            pw_stream_destroy(s);
            pw_context_clear(ctx);
        }
        pw_campaign_destroy(gone);
    } else {
        PW_CHECK(0, "campaign with a missing run: %s", pw_context_message(ctx));
    }
    io_frames_free(&ref);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

static void test_settings(void)
{
    pw_context *ctx = pw_context_create();
    pw_stream_config cfg;
    pw_stream_config_init(&cfg);
    PW_CHECK(cfg.frames_per_chunk == PW_STREAM_DEFAULT_FRAMES && cfg.read_ahead == 1 &&
                 cfg.reader.parse_workers == 2,
             "defaults %zu %d %zu", cfg.frames_per_chunk, cfg.read_ahead, cfg.reader.parse_workers);
    pw_stream *s = NULL;
    cfg.frames_per_chunk = 0;
    PW_CHECK(pw_stream_create(ctx, &cfg, &s) == PW_EINVAL && !s, "frames_per_chunk 0");
    cfg.frames_per_chunk = 16;
    cfg.read_ahead = 2;
    PW_CHECK(pw_stream_create(ctx, &cfg, &s) == PW_EINVAL && !s, "read_ahead 2");
    PW_CHECK(pw_stream_create(ctx, NULL, &s) == PW_OK && s, "defaults");
    pw_stream_consumer none = {NULL, NULL, NULL, 0};
    PW_CHECK(pw_stream_add_consumer(s, &none, NULL) == PW_EINVAL, "consumer without push");
    pw_stream_consumer fns = {NULL, rec_push, NULL, 0};
    size_t added = 0;
    while (pw_stream_add_consumer(s, &fns, NULL) == PW_OK && added < 100) {
        added++;
    }
    PW_CHECK(added == 16 && pw_stream_consumer_count(s) == 16, "%zu consumers attached", added);
    pw_stream_destroy(s);
    pw_stream_destroy(NULL);
    /* parse_workers out of range is the reader's error. */
    const char *yaml = stream_campaign("stream-cfg", 0);
    pw_campaign *c = NULL;
    if (pw_campaign_load(ctx, yaml, &c) == PW_OK) {
        pw_stream_config_init(&cfg);
        cfg.reader.parse_workers = 9;
        PW_CHECK(pw_stream_create(ctx, &cfg, &s) == PW_OK, "create");
        PW_CHECK(pw_stream_execute(s, c, 0, 0, NULL, 0, NULL) == PW_EINVAL &&
                     strstr(pw_context_message(ctx), "parse_workers"),
                 "'%s'", pw_context_message(ctx));
        pw_stream_destroy(s);
        /* Wear order: months ascending, unknown last, stable. */
        size_t runs[] = {0, 1};
        pw_campaign_order_runs(c, runs, 2);
        PW_CHECK(runs[0] == 0 && runs[1] == 1, "unknown months keep their order");
        pw_campaign_destroy(c);
    }
    pw_context_destroy(ctx);
}

/* Every allocation of a pass (stream, buffers, reader) failing in turn: PW_ENOMEM or success,
 * never a leak. Without read-ahead everything goes through the context's allocator. */
static void test_alloc_failures(void)
{
    char text[600];
    FILE *f = fopen(io_path("stream-small.csv"), "wb");
    if (!f) {
        exit(2);
    }
    fprintf(f, "time_s,acc_a,acc_b\n");
    for (int i = 0; i < 3000; i++) {
        fprintf(f, "%.4f,%.5f,%.5f\n", i / 100.0, sin(0.1 * i), cos(0.37 * i));
    }
    fclose(f);
    snprintf(text, sizeof text,
             "campaign: small\ntime:\n  column: time_s\nchannels:\n"
             "  - {name: a, column: acc_a, unit: m/s^2, location: carbody, direction: vertical}\n"
             "  - {name: b, column: acc_b, unit: m/s^2, location: carbody, direction: lateral}\n"
             "runs:\n  - {name: r, file: stream-small.csv}\n");
    pw_context *cctx = pw_context_create();
    pw_campaign *c = NULL;
    if (pw_campaign_load(cctx, io_write("stream-small.yaml", text), &c) != PW_OK) {
        PW_CHECK(0, "%s", pw_context_message(cctx));
        pw_context_destroy(cctx);
        return;
    }
    io_frames ref = io_read_all(cctx, c, 0, NULL);
    const size_t all[] = {0, 1};
    int completed = 0;
    for (long k = 0; k < 200 && !completed; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc cnt;
        pw_test_alloc_use(ctx, &cnt, k, 0);
        pw_stream_config cfg;
        pw_stream_config_init(&cfg);
        cfg.read_ahead = 0;
        cfg.frames_per_chunk = 500;
        pw_stream *s = NULL;
        recorder rec;
        recorder_init(&rec, &ref, all, 2);
        rec.planar = 1;
        pw_stream_consumer fns = {rec_begin, rec_push, rec_end, 1};
        pw_status st = pw_stream_create(ctx, &cfg, &s);
        st = st == PW_OK ? pw_stream_add_consumer(s, &fns, &rec) : st;
        st = st == PW_OK ? pw_stream_execute(s, c, 0, 0, NULL, 0, NULL) : st;
        pw_stream_destroy(s);
        PW_CHECK(st == PW_OK || (st == PW_ENOMEM && (cnt.failures > 0)),
                 "allocation %ld failing: %s (%s)", k, pw_status_str(st), pw_context_message(ctx));
        PW_CHECK(cnt.live == 0, "allocation %ld failing: %ld blocks leaked", k, cnt.live);
        if (st == PW_OK) {
            completed = !(cnt.failures > 0);
            PW_CHECK(rec.frames == ref.n && rec.mismatches == 0, "frames after recovery");
        }
        pw_context_destroy(ctx);
    }
    PW_CHECK(completed, "a pass without failing allocations completed");
    io_frames_free(&ref);
    pw_campaign_destroy(c);
    pw_context_destroy(cctx);
}

int suite_stream(void)
{
    test_every_frame_once();
    test_consumer_error();
    test_read_error();
    test_settings();
    test_alloc_failures();
    return pw_check_summary("io/stream");
}
