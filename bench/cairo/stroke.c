/* cairo-stroke: stroke polylines with Cairo, as a reference for splinetess.
 *
 * Build:  cc -O2 stroke.c $(pkg-config --cflags --libs cairo) -lm -o cairo-stroke
 * Usage:  cairo-stroke INPUT.bin OUTPUT.png [--repeat N]
 *
 * Input (little-endian, no padding; see README.md):
 *   header, 36 bytes:
 *     char  magic[4]   = "CSTK"
 *     u32   version    = 1
 *     u32   width, height          (pixels)
 *     f32   background[4]          straight RGBA in [0,1]
 *     u32   ncurves
 *   then per curve, a 56-byte record followed by its points:
 *     u32   n                      vertex count
 *     u32   flags                  bit 0: closed
 *                                  bits 4..7:  join  0 miter, 1 bevel, 2 round
 *                                  bits 8..11: cap   0 butt,  1 square, 2 round
 *                                  bits 12..15: fill 0 none, 1 nonzero, 2 evenodd
 *     f64   width                  line width in pixels
 *     f64   miter_limit            (Cairo/SVG meaning: miter length / line width)
 *     f32   stroke_rgba[4]         straight RGBA in [0,1]
 *     f32   fill_rgba[4]           used only when fill != 0 and fill alpha > 0
 *     f64   xy[2n]                 pixel-space points, y down, origin top-left
 *
 * Draw: ARGB32 surface cleared to the background (OPERATOR_SOURCE), then per curve:
 * move_to/line_to (close_path when closed), fill (preserve) when present, then stroke.
 * Antialias: Cairo's default.  stderr: "draw_s=... png_s=... total_s=..." where draw_s
 * is the median over --repeat N draws (default 1) of clear+draw+flush, png_s the time of
 * cairo_surface_write_to_png, total_s = draw_s + png_s.
 */
#include <cairo.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
    uint32_t n, flags;
    double width, miter;
    float stroke[4], fill[4];
    double *xy;
} curve_t;

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void die(const char *msg) {
    fprintf(stderr, "cairo-stroke: %s\n", msg);
    exit(2);
}

static void rd(void *dst, size_t size, FILE *f) {
    if (fread(dst, 1, size, f) != size) die("input truncated");
}

static void draw(cairo_surface_t *surface, const float *bg, const curve_t *curves,
                 uint32_t ncurves) {
    cairo_t *cr = cairo_create(surface);
    cairo_set_operator(cr, CAIRO_OPERATOR_SOURCE);
    cairo_set_source_rgba(cr, bg[0], bg[1], bg[2], bg[3]);
    cairo_paint(cr);
    cairo_set_operator(cr, CAIRO_OPERATOR_OVER);
    for (uint32_t c = 0; c < ncurves; c++) {
        const curve_t *cv = &curves[c];
        if (cv->n == 0) continue;
        unsigned join = (cv->flags >> 4) & 15, cap = (cv->flags >> 8) & 15,
                 fill = (cv->flags >> 12) & 15;
        cairo_new_path(cr);
        cairo_move_to(cr, cv->xy[0], cv->xy[1]);
        for (uint32_t i = 1; i < cv->n; i++) cairo_line_to(cr, cv->xy[2 * i], cv->xy[2 * i + 1]);
        if (cv->flags & 1) cairo_close_path(cr);
        if (fill && cv->fill[3] > 0) {
            cairo_set_fill_rule(cr, fill == 2 ? CAIRO_FILL_RULE_EVEN_ODD : CAIRO_FILL_RULE_WINDING);
            cairo_set_source_rgba(cr, cv->fill[0], cv->fill[1], cv->fill[2], cv->fill[3]);
            cairo_fill_preserve(cr);
        }
        cairo_set_line_width(cr, cv->width);
        cairo_set_line_join(cr, join == 0 ? CAIRO_LINE_JOIN_MITER
                                : join == 1 ? CAIRO_LINE_JOIN_BEVEL
                                            : CAIRO_LINE_JOIN_ROUND);
        cairo_set_line_cap(cr, cap == 0 ? CAIRO_LINE_CAP_BUTT
                               : cap == 1 ? CAIRO_LINE_CAP_SQUARE
                                          : CAIRO_LINE_CAP_ROUND);
        cairo_set_miter_limit(cr, cv->miter);
        cairo_set_source_rgba(cr, cv->stroke[0], cv->stroke[1], cv->stroke[2], cv->stroke[3]);
        cairo_stroke(cr);
    }
    cairo_destroy(cr);
    cairo_surface_flush(surface);
}

int main(int argc, char **argv) {
    const char *in = NULL, *out = NULL;
    int repeat = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc) {
            repeat = atoi(argv[++i]);
            if (repeat < 1) die("--repeat needs N >= 1");
        } else if (!in) in = argv[i];
        else if (!out) out = argv[i];
        else die("usage: cairo-stroke INPUT.bin OUTPUT.png [--repeat N]");
    }
    if (!in || !out) die("usage: cairo-stroke INPUT.bin OUTPUT.png [--repeat N]");

    double t_read = now();
    FILE *f = strcmp(in, "-") ? fopen(in, "rb") : stdin;
    if (!f) die("cannot open input");
    char magic[4];
    uint32_t version, width, height, ncurves;
    float bg[4];
    rd(magic, 4, f);
    if (memcmp(magic, "CSTK", 4)) die("not a CSTK file");
    rd(&version, 4, f);
    if (version != 1) die("unsupported version");
    rd(&width, 4, f);
    rd(&height, 4, f);
    rd(bg, 16, f);
    rd(&ncurves, 4, f);
    if (width == 0 || height == 0 || width > 32767 || height > 32767) die("bad image size");
    curve_t *curves = calloc(ncurves ? ncurves : 1, sizeof *curves);
    if (!curves) die("out of memory");
    uint64_t nverts = 0;
    for (uint32_t c = 0; c < ncurves; c++) {
        curve_t *cv = &curves[c];
        rd(&cv->n, 4, f);
        rd(&cv->flags, 4, f);
        rd(&cv->width, 8, f);
        rd(&cv->miter, 8, f);
        rd(cv->stroke, 16, f);
        rd(cv->fill, 16, f);
        cv->xy = malloc(cv->n ? (size_t)cv->n * 16 : 1);
        if (!cv->xy) die("out of memory");
        rd(cv->xy, (size_t)cv->n * 16, f);
        nverts += cv->n;
    }
    if (f != stdin) fclose(f);
    t_read = now() - t_read;

    cairo_surface_t *surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) die("cannot create surface");
    double *times = malloc(sizeof(double) * repeat);
    for (int r = 0; r < repeat; r++) {
        double t0 = now();
        draw(surface, bg, curves, ncurves);
        times[r] = now() - t0;
    }
    qsort(times, repeat, sizeof(double), cmp_double);
    double draw_s = repeat % 2 ? times[repeat / 2]
                               : 0.5 * (times[repeat / 2 - 1] + times[repeat / 2]);

    double t0 = now();
    cairo_status_t st = cairo_surface_write_to_png(surface, out);
    double png_s = now() - t0;
    if (st != CAIRO_STATUS_SUCCESS) die(cairo_status_to_string(st));

    fprintf(stderr, "draw_s=%.6f png_s=%.6f total_s=%.6f\n", draw_s, png_s, draw_s + png_s);
    fprintf(stderr, "read_s=%.6f curves=%u vertices=%llu repeat=%d draw_min_s=%.6f draw_max_s=%.6f\n",
            t_read, ncurves, (unsigned long long)nverts, repeat, times[0], times[repeat - 1]);
    cairo_surface_destroy(surface);
    for (uint32_t c = 0; c < ncurves; c++) free(curves[c].xy);
    free(curves);
    free(times);
    return 0;
}
