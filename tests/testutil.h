/* Helpers shared by the tests: running the raysift command, temporary files, loading
 * scenes (skipping real ones that are absent), and ray sets. */
#ifndef RS_TESTUTIL_H
#define RS_TESTUTIL_H

#include <stddef.h>
#include "raysift.h"
#include "rayfile.h"
#include "scene_data.h"

/* Path of the raysift executable under test ($RAYSIFT, else build/raysift). */
const char *tu_raysift(void);
/* A fresh temporary directory for this test process (removed at exit). */
const char *tu_tmpdir(void);
/* tu_tmpdir()/name in a static buffer reused after 8 calls (tu_run uses one): copy it to keep it. */
const char *tu_path(const char *name);
/* Runs a shell command line; returns its exit status (-1 if it died by a signal) and
   copies up to errlen-1 bytes of its stderr into err (may be NULL). */
int tu_run(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* 1 if the file exists. */
int tu_exists(const char *path);
/* Writes len bytes to path. Returns 0 on success. */
int tu_write_file(const char *path, const void *data, size_t len);
/* Loads a scene argument; returns 0, or -1 (with a diag) when a real scene is absent. */
int tu_load(const char *arg, scene_data *sd, rs_scene **s);
/* One scene file of a loader corpus through the command line (issue 17): raysift info
   FILE, then raysift rays (random, aimed at it) and raysift trace of them, once strictly
   and once with --lenient --quiet. want_strict, want_lenient: the triangles the test
   computed itself (info's "triangles" and "in the BVH" lines; lenient: "in the BVH"), or -1
   for a refusal: exit status 2, one line on stderr naming the file, no output file. A
   loaded scene with triangles must give every ray a record and at least one hit. Emits
   TAP lines. */
void tu_cli_scene(const char *file, long want_strict, long want_lenient);
/* 1 when RAYSIFT_FAST is set (sanitizer runs): smaller workloads. */
int tu_fast(void);

/* Every kernel configuration the tests run, by index 0..TEST_KINDS-1: scalar, stream,
   packet, wide (stream phase only: single_below = 1), wide (single-ray phase only:
   single_below = SIZE_MAX), wide (default threshold), wide packets. */
#define TEST_KINDS 7
/* Default options with configuration kind at width w. */
void test_kind_options(rs_options *o, int kind, unsigned w);
/* A short name of configuration kind ("wide-single" ...). */
const char *test_kind_name(int kind);

#endif /* RS_TESTUTIL_H */
