/*
 * gen_wheel_oor.c — sample wheel out-of-roundness (OOR) measurements for `polywear roughness`
 * (data-samples/wheels/, described in data-samples/wheels/README.md).
 *
 * Each wheel is a radius deviation r(θ) = Σ_n d_n cos(nθ − φ_n): a few polygon orders of known
 * depth and phase (the truth a roughness analysis must recover) plus a broadband roughness of
 * random phases with amplitude 6 µm / (1 + n/3) for orders 1..150 (a falling spectrum like that
 * of a tread after some running; about 1 µm at order 15), and a white measurement noise of
 * 0.3 µm rms per point. Depths are of the size measured on metro wheels by Fu, Bruni & Luo
 * (8th/9th-order polygons of 0.05–0.1 mm; a 4th order of 0.1 mm).
 *
 * Usage: gen_wheel_oor OUTDIR   (writes the four CSV files; deterministic: splitmix64 seeded
 * per file, Box–Muller Gaussians, fixed draw order, numbers printed with %.6f / %.4f).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI               3.14159265358979323846
#define WHEEL_DIAMETER_M 0.73 /* the linear-motor metro of docs/design.md §7 */
#define MAX_ROUGH_ORDER  150

typedef struct {
    uint64_t s;
} rng;

static double rng_uniform(rng *g)
{
    uint64_t z = (g->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double rng_gauss(rng *g)
{
    double u1 = rng_uniform(g), u2 = rng_uniform(g);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}

typedef struct {
    int order;
    double depth_m; /* peak radius deviation d_n [m] */
    double phase_rad;
} polygon;

typedef struct {
    const char *file;
    uint64_t seed;
    const polygon *poly;
    size_t n_poly;
    double roughness_scale; /* × the broadband roughness */
    size_t points;          /* measurement points per revolution */
    int closed;             /* 1: repeat the first point at 360° */
    int by_arc;             /* 1: arc length [m] with jittered spacing instead of angle */
    const char *unit;       /* "mm" or "um" */
} wheel;

static const polygon new_wheel[] = {{1, 8e-6, 0.42}};
static const polygon poly9[] = {{1, 15e-6, 2.2}, {8, 35e-6, 2.35}, {9, 75e-6, 4.02}};
static const polygon poly4[] = {{1, 20e-6, 0.9}, {3, 18e-6, 5.1}, {4, 100e-6, 0.61}};
static const polygon poly8arc[] = {{1, 12e-6, 1.3}, {8, 60e-6, 2.35}, {16, 6e-6, 0.2}};

static const wheel wheels[] = {
    {"new_wheel.csv", 1001, new_wheel, 1, 0.5, 720, 0, 0, "mm"},
    {"polygon_9th.csv", 1002, poly9, 3, 1.0, 720, 1, 0, "mm"},
    {"polygon_4th.csv", 1003, poly4, 3, 1.0, 360, 0, 0, "um"},
    {"polygon_8th_arc.csv", 1004, poly8arc, 3, 1.0, 764, 0, 1, "mm"},
};

static int write_wheel(const char *dir, const wheel *w)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/%s", dir, w->file);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    rng g = {w->seed};
    /* Draw order: roughness phases (orders 1..150), then per point the position jitter (arc
     * files only) and the measurement noise. */
    double rough_phase[MAX_ROUGH_ORDER + 1];
    for (int n = 1; n <= MAX_ROUGH_ORDER; n++) {
        rough_phase[n] = 2.0 * PI * rng_uniform(&g);
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "gen_wheel_oor: cannot create %s\n", tmp);
        return 1;
    }
    const double scale = strcmp(w->unit, "mm") == 0 ? 1e3 : 1e6;
    fprintf(f, "%s,deviation_%s\n", w->by_arc ? "arc_m" : "angle_deg", w->unit);
    const double circumference = PI * WHEEL_DIAMETER_M;
    size_t count = w->points + (w->closed ? 1 : 0);
    double r_first = 0;
    for (size_t i = 0; i < count; i++) {
        double frac = (double)i / (double)w->points;
        if (w->by_arc && i > 0) {
            /* A measuring trolley: nominal 3 mm steps with ±25 % spacing jitter. */
            frac += 0.25 * (rng_uniform(&g) - 0.5) / (double)w->points;
        }
        double theta = 2.0 * PI * frac;
        double r = 0;
        for (size_t k = 0; k < w->n_poly; k++) {
            r += w->poly[k].depth_m * cos(w->poly[k].order * theta - w->poly[k].phase_rad);
        }
        for (int n = 1; n <= MAX_ROUGH_ORDER; n++) {
            double d = w->roughness_scale * 6e-6 / (1.0 + n / 3.0);
            r += d * cos(n * theta - rough_phase[n]);
        }
        if (!(w->closed && i == w->points)) {
            r += 0.3e-6 * rng_gauss(&g);
        }
        if (i == 0) {
            r_first = r;
        }
        if (w->closed && i == w->points) {
            r = r_first; /* the same point, measured again at 360° */
        }
        if (w->by_arc) {
            fprintf(f, "%.6f,%.6f\n", frac * circumference, r * scale);
        } else {
            fprintf(f, "%.4f,%.6f\n", frac * 360.0, r * scale);
        }
    }
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "gen_wheel_oor: cannot write %s\n", path);
        remove(tmp);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2 || strcmp(argv[1], "--help") == 0) {
        fprintf(argc == 2 ? stdout : stderr, "Usage: gen_wheel_oor OUTDIR\n"
                                             "Writes the sample wheel OOR profiles (see "
                                             "data-samples/wheels/README.md).\n");
        return argc == 2 ? 0 : 64;
    }
    int rc = 0;
    for (size_t i = 0; i < sizeof wheels / sizeof wheels[0]; i++) {
        rc |= write_wheel(argv[1], &wheels[i]);
    }
    return rc ? 74 : 0;
}
