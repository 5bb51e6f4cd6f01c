/* Command-line helpers (see cli.h). */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int cli_rank = 0;
void (*cli_fail_hook)(const char *cmd, const char *msg) = NULL;

void cli_fail(const char *cmd, const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (cli_fail_hook) cli_fail_hook(cmd, msg);
    fprintf(stderr, "raysift%s%s: %s\n", cmd ? " " : "", cmd ? cmd : "", msg);
    exit(2);
}

const char *cli_value(const char *cmd, int argc, char **argv, int *i)
{
    if (*i + 1 >= argc) cli_fail(cmd, "%s needs a value (see 'raysift %s --help')", argv[*i], cmd);
    return argv[++*i];
}

unsigned long long cli_uint(const char *cmd, const char *opt, const char *s, unsigned long long lo,
                            unsigned long long hi)
{
    char *end;
    errno = 0;
    if (*s < '0' || *s > '9') cli_fail(cmd, "%s expects a whole number %llu..%llu, got '%s'", opt, lo, hi, s);
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end || v < lo || v > hi)
        cli_fail(cmd, "%s expects a whole number %llu..%llu, got '%s'", opt, lo, hi, s);
    return v;
}

double cli_double(const char *cmd, const char *opt, const char *s, double lo, double hi)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v) || v < lo || v > hi)
        cli_fail(cmd, "%s expects a number in [%g, %g], got '%s'", opt, lo, hi, s);
    return v;
}

int cli_choice(const char *cmd, const char *opt, const char *s, const char *const *choices)
{
    char list[256] = "";
    for (int i = 0; choices[i]; i++) {
        if (strcmp(s, choices[i]) == 0) return i;
        strncat(list, i ? "|" : "", sizeof list - strlen(list) - 1);
        strncat(list, choices[i], sizeof list - strlen(list) - 1);
    }
    cli_fail(cmd, "%s expects one of %s, got '%s'", opt, list, s);
}

void cli_res(const char *cmd, const char *s, int *w, int *h)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%s", s);
    char *x = strchr(buf, 'x');
    if (x) *x = 0;
    *w = (int)cli_uint(cmd, "--res", buf, 1, 16384);
    *h = x ? (int)cli_uint(cmd, "--res", x + 1, 1, 16384) : *w;
}

void cli_vec3(const char *cmd, const char *opt, const char *s, float v[3])
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    for (char *p = buf; *p; p++)
        if (*p == ',') *p = ' ';
    char *p = buf, *end;
    for (int k = 0; k < 3; k++) {
        errno = 0;
        double x = strtod(p, &end);
        if (end == p || errno || !isfinite(x)) cli_fail(cmd, "%s expects three numbers \"x,y,z\", got '%s'", opt, s);
        v[k] = (float)x;
        p = end;
    }
    while (*p == ' ') p++;
    if (*p) cli_fail(cmd, "%s expects three numbers \"x,y,z\", got '%s'", opt, s);
}

static const cli_kernel cli_kernels[] = {
    { "wide", RS_KERNEL_WIDE, 0 },
    { "stream", RS_KERNEL_STREAM, 0 },
    { "packet", RS_KERNEL_PACKET, 0 },
    { "wide-packet", RS_KERNEL_WIDE_PACKET, 0 },
    { "scalar", RS_KERNEL_SCALAR, 0 },
    { "embree", -1, 0 },
    { "embree-plain", -1, 1 },
};

const cli_kernel *cli_kernel_parse(const char *cmd, const char *s, int plain_ok)
{
    const size_t n = sizeof cli_kernels / sizeof *cli_kernels;
    char names[256] = "";
    for (size_t i = 0; i < n; i++) {
        if (cli_kernels[i].embree_plain && !plain_ok) continue;
        if (strcmp(s, cli_kernels[i].name) == 0) return &cli_kernels[i];
        snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", names[0] ? "|" : "", cli_kernels[i].name);
    }
    cli_fail(cmd, "--kernel expects one of %s, got '%s'", names, s);
}

rs_scene *cli_try_load_scene(const char *cmd, const char *arg, scene_data *sd, unsigned threads,
                             unsigned flags, char *err, size_t errlen)
{
    const int quiet = (flags & SCENE_QUIET) != 0;
    if (scene_load(arg, sd, flags, err, errlen) != 0) return NULL;
    rs_build_options bo;
    rs_build_options_default(&bo);
    bo.threads = threads ? threads : 2;
    rs_mesh m = scene_data_mesh(sd);
    rs_scene *s = NULL;
    rs_status st = rs_scene_create(&m, &bo, &s);
    if (st != RS_OK) {
        snprintf(err, errlen, "%s: cannot build the scene: %s", arg, rs_status_string(st));
        scene_data_free(sd);
        return NULL;
    }
    rs_scene_info info;
    rs_scene_get_info(s, &info);
    if (!quiet && (info.dropped_index || info.dropped_nonfinite))
        fprintf(stderr, "raysift %s: warning: %s: dropped %zu triangles with out-of-range indices and %zu with NaN/Inf/huge vertices\n",
                cmd, arg, info.dropped_index, info.dropped_nonfinite);
    return s;
}

rs_scene *cli_load_scene(const char *cmd, const char *arg, scene_data *sd, unsigned threads,
                         unsigned flags)
{
    char err[1024];
    rs_scene *s = cli_try_load_scene(cmd, arg, sd, threads, flags, err, sizeof err);
    if (!s) cli_fail(cmd, "%s", err);
    return s;
}
