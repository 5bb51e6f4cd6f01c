/* Command-line helpers shared by the raysift subcommands: every value is validated and a
 * bad one ends the program with a message saying what was expected, and exit status 2. */
#ifndef RS_CLI_H
#define RS_CLI_H

#include <stddef.h>
#include <stdint.h>
#include "raysift.h"
#include "scene_data.h"

/* Prints "raysift CMD: message" to stderr and exits with status 2; under raysift-mpi the
   hook takes the message instead (driver/mpi/: the ranks agree on a failure and the
   failing one reports it) and does not return. cli_rank: only rank 0 prints the usage. */
extern int cli_rank;
extern void (*cli_fail_hook)(const char *cmd, const char *msg);
void cli_fail(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3), noreturn));

/* The value after option argv[*i] (advancing *i), or a failure naming the option. */
const char *cli_value(const char *cmd, int argc, char **argv, int *i);
/* Whole number in [lo, hi], or a failure naming the option and the range. */
unsigned long long cli_uint(const char *cmd, const char *opt, const char *s, unsigned long long lo,
                            unsigned long long hi);
/* Finite number in [lo, hi]. */
double cli_double(const char *cmd, const char *opt, const char *s, double lo, double hi);
/* Index of s in the NULL-terminated list, or a failure listing the choices. */
int cli_choice(const char *cmd, const char *opt, const char *s, const char *const *choices);
/* "W" or "WxH" (each 1..16384) into *w, *h (H defaults to W). */
void cli_res(const char *cmd, const char *s, int *w, int *h);
/* "x y z" or "x,y,z" into v. */
void cli_vec3(const char *cmd, const char *opt, const char *s, float v[3]);

/* Every --kernel name of every command, in one table (cli.c): a library kernel, or one of
   Embree's two paths (embree: validated, for checking; embree-plain: the bench's timed
   yardstick, trace only). */
typedef struct cli_kernel {
    const char *name;
    int lib;          /* rs_kernel, or -1 for Embree */
    int embree_plain; /* 1: Embree called plainly */
} cli_kernel;
/* The entry named s, or a failure listing the names (embree-plain only if plain_ok). */
const cli_kernel *cli_kernel_parse(const char *cmd, const char *s, int plain_ok);

/* Loads a scene argument (flags: SCENE_QUIET, SCENE_LENIENT of scene_data.h) and builds
   the library scene; fails with exit 2 on any error. Unless quiet, warns how many
   triangles the library dropped. */
rs_scene *cli_load_scene(const char *cmd, const char *arg, scene_data *sd, unsigned threads,
                         unsigned flags);
/* The same, returning NULL with the reason in err instead of failing (raysift-mpi's
   ranks agree on the outcome first). */
rs_scene *cli_try_load_scene(const char *cmd, const char *arg, scene_data *sd, unsigned threads,
                             unsigned flags, char *err, size_t errlen);

int cmd_trace(int argc, char **argv);
int cmd_info(int argc, char **argv);
int cmd_rays(int argc, char **argv);
int cmd_scenes(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_render(int argc, char **argv);

#endif /* RS_CLI_H */
