/* The library's symbols: the shared library exports the public API and nothing else (the
 * functions include/raysift.h marks RS_API), and the static library defines every kernel
 * entry point of the list in kernels/kernels.h, under the names its header comment lists. */
#include <ctype.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"
#include "tap.h"
#include "testutil.h"

#define MAXN 512

typedef struct names {
    char *v[MAXN];
    int n;
} names;

static void add(names *s, const char *name)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->v[i], name)) return;
    if (s->n < MAXN) s->v[s->n++] = strdup(name);
}

static void names_free(names *s)
{
    for (int i = 0; i < s->n; i++) free(s->v[i]);
    s->n = 0;
}

static int has(const names *s, const char *name)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->v[i], name)) return 1;
    return 0;
}

/* Defined symbols of a library, from nm (dynamic: the exported ones); names starting with
   '_' (the linker's _init, _fini, _edata ...) left out. -1 if nm could not run. */
static int nm_defined(const char *lib, int dynamic, names *out)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "nm %s --defined-only '%s' 2>/dev/null", dynamic ? "-D" : "", lib);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    char line[1024];
    int lines = 0;
    while (fgets(line, sizeof line, p)) {
        char addr[64], type[8], name[512];
        if (sscanf(line, "%63s %7s %511s", addr, type, name) != 3) continue;
        lines++;
        if (name[0] == '_' || !strchr("TtDdBbRrWV", type[0])) continue;
        if (!dynamic && islower((unsigned char)type[0])) continue; /* local to an object */
        add(out, name);
    }
    return pclose(p) == 0 && lines > 0 ? 0 : -1;
}

/* Identifiers name in "RS_API ... name(" declarations of the public header. */
static int api_names(const char *header, names *out)
{
    FILE *f = fopen(header, "r");
    if (!f) return -1;
    char line[1024];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "RS_API ", 7) != 0) continue;
        char *paren = strchr(line, '(');
        if (!paren) continue;
        char *e = paren;
        while (e > line && (isalnum((unsigned char)e[-1]) || e[-1] == '_')) e--;
        *paren = 0;
        add(out, e);
    }
    fclose(f);
    return 0;
}

/* Every token rs_..._w<digits> in the header comment of kernels.h (before its guard). */
static int listed_kernel_names(const char *header, names *out)
{
    FILE *f = fopen(header, "r");
    if (!f) return -1;
    char line[1024];
    while (fgets(line, sizeof line, f) && strncmp(line, "#ifndef", 7) != 0) {
        for (char *p = line; (p = strstr(p, "rs_")) != NULL;) {
            char tok[128];
            size_t k = 0;
            while ((isalnum((unsigned char)p[k]) || p[k] == '_') && k + 1 < sizeof tok) { tok[k] = p[k]; k++; }
            tok[k] = 0;
            char *w = strrchr(tok, 'w');
            /* the kernels' entry points; the tests' and the bench's helpers (rs_filter_*,
               rs_frustum_*) are checked below */
            if (w && w > tok && w[-1] == '_' && isdigit((unsigned char)w[1]) && strncmp(tok, "rs_filter", 9) != 0 &&
                strncmp(tok, "rs_frustum", 10) != 0)
                add(out, tok);
            p += k ? k : 1;
        }
    }
    fclose(f);
    return 0;
}

#define NAME_(kind, W) "rs_" #kind "_closest_w" #W, "rs_" #kind "_any_w" #W,
static const char *const kernel_names[] = { RS_KERNEL_LIST(NAME_) };

int main(void)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", tu_raysift());
    const char *d = dirname(dir);
    char so[4200], ar[4200];
    snprintf(so, sizeof so, "%s/libraysift.so", d);
    snprintf(ar, sizeof ar, "%s/libraysift.a", d);

    names api = { { 0 }, 0 }, exported = { { 0 }, 0 };
    if (api_names("include/raysift.h", &api) != 0) {
        tap_skip("include/raysift.h not found from %s (run from the project root)", ".");
        names_free(&api);
        return tap_done();
    }
    /* 13 through 0.2; 0.3 adds rs_trace_all_list, rs_trace_all_list_arrays, rs_hit_list_free,
       rs_trace_arrays_shifted, rs_trace_all_list_arrays_shifted, rs_hit_list_columns,
       rs_trace_all_parts, rs_hit_parts_size, rs_hit_parts_columns, rs_hit_parts_free */
    ok(api.n == 23, "include/raysift.h marks %d functions RS_API (23: the API)", api.n);
    if (nm_defined(so, 1, &exported) != 0) {
        ok(0, "nm -D %s", so);
        names_free(&api);
        names_free(&exported);
        return tap_done();
    }
    int extra = 0, missing = 0;
    for (int i = 0; i < exported.n; i++)
        if (!has(&api, exported.v[i])) { extra++; diag("exported but not RS_API: %s", exported.v[i]); }
    for (int i = 0; i < api.n; i++)
        if (!has(&exported, api.v[i])) { missing++; diag("RS_API but not exported: %s", api.v[i]); }
    ok(extra == 0 && missing == 0, "libraysift.so exports exactly the %d API functions (%d symbols: %d extra, %d missing)",
       api.n, exported.n, extra, missing);

    names_free(&api);
    names_free(&exported);
    names defined = { { 0 }, 0 }, listed = { { 0 }, 0 };
    if (nm_defined(ar, 0, &defined) != 0) {
        ok(0, "nm %s", ar);
        names_free(&defined);
        return tap_done();
    }
    const int nk = (int)(sizeof kernel_names / sizeof *kernel_names);
    int absent = 0;
    for (int i = 0; i < nk; i++) {
        char s[160];
        snprintf(s, sizeof s, "%ss", kernel_names[i]);
        if (!has(&defined, kernel_names[i])) { absent++; diag("not defined: %s", kernel_names[i]); }
        if (!has(&defined, s)) { absent++; diag("not defined: %s", s); }
    }
    ok(absent == 0, "libraysift.a defines all %d kernel entry points of RS_KERNEL_LIST, plain and counting", 2 * nk);
    ok(has(&defined, "rs_frustum_check_w4") && has(&defined, "rs_frustum_check_w8") && has(&defined, "rs_frustum_check_w16") &&
           has(&defined, "rs_frustum_cull_check_w4") && has(&defined, "rs_frustum_cull_check_w8") &&
           has(&defined, "rs_frustum_cull_check_w16"),
       "libraysift.a defines the tests' frustum check and leaf cull check at every width");
    if (listed_kernel_names("kernels/kernels.h", &listed) == 0) {
        int off = listed.n != nk;
        for (int i = 0; i < nk; i++) off |= !has(&listed, kernel_names[i]);
        ok(!off, "kernels/kernels.h's comment lists exactly those names (%d listed, %d in the list)", listed.n, nk);
    }
    names_free(&defined);
    names_free(&listed);
    return tap_done();
}
