/* A minimal TAP producer for prove (Test Anything Protocol, testanything.org), one counter
 * per test program across all its files (tap.c).
 * ok() prints "ok N - name" or "not ok N - name"; tap_skip() prints "ok N # SKIP reason"
 * (a check that cannot run here, e.g. a real scene that is absent); diag() prints
 * "# ..." comments; tap_done() prints the plan and returns the exit status (1 if
 * anything failed). */
#ifndef RS_TAP_H
#define RS_TAP_H

/* Reports one check; returns cond. */
int ok(int cond, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Reports one check as skipped, with the reason. */
void tap_skip(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A comment line. */
void diag(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* The plan line; 0 if every check passed, else 1. */
int tap_done(void);

#endif /* RS_TAP_H */
