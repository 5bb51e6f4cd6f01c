/* raysift-mpi's job (see job.h). */
#include "job.h"
#include "cli.h"

#include <mpi.h>
#include <limits.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

job job_self = { 0, 1, NULL };

static char temp_path[4096]; /* read by the signal handler */

static void on_term(int sig)
{
    (void)sig;
    if (temp_path[0]) unlink(temp_path);
    _exit(2);
}

static void fail_hook(const char *cmd, const char *msg)
{
    if (cmd) job_self.cmd = cmd;
    job_agree(0, msg);
    exit(2); /* not reached */
}

void job_init(int *argc, char ***argv)
{
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "raysift-mpi: MPI_Init_thread failed\n");
        exit(2);
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &job_self.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &job_self.size);
    cli_rank = job_self.rank;
    cli_fail_hook = fail_hook;
    if (provided < MPI_THREAD_SERIALIZED)
        job_agree(0, "this MPI library does not support MPI_THREAD_SERIALIZED (threads calling MPI in turn)");
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
}

void job_finalize(void)
{
    MPI_Finalize();
}

void job_temp(const char *path)
{
    snprintf(temp_path, sizeof temp_path, "%s", path ? path : "");
}

void job_wait(void *request)
{
    MPI_Request *r = request;
    for (;;) {
        int done = 0;
        MPI_Test(r, &done, MPI_STATUS_IGNORE);
        if (done) return;
        struct timespec ts = { 0, 200000 }; /* 0.2 ms */
        nanosleep(&ts, NULL);
    }
}

void job_agree(int ok, const char *msg)
{
    int in[2] = { ok ? INT_MAX : job_self.rank, ok ? 0 : 1 }, lowest = INT_MAX, failed = 0;
    MPI_Request r[2];
    MPI_Iallreduce(&in[0], &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &r[0]);
    job_wait(&r[0]);
    MPI_Iallreduce(&in[1], &failed, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD, &r[1]);
    job_wait(&r[1]);
    if (lowest == INT_MAX) return;
    if (job_self.rank == lowest) {
        const char *cmd = job_self.cmd;
        if (failed == job_self.size)
            fprintf(stderr, "raysift-mpi%s%s: %s\n", cmd ? " " : "", cmd ? cmd : "", msg ? msg : "failed");
        else
            fprintf(stderr, "raysift-mpi%s%s: rank %d: %s\n", cmd ? " " : "", cmd ? cmd : "", job_self.rank,
                    msg ? msg : "failed");
        fflush(stderr);
    }
    if (temp_path[0]) unlink(temp_path);
    MPI_Finalize();
    exit(2);
}

void job_check_binding(unsigned threads, int quiet)
{
    cpu_set_t set;
    int mine = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : (int)threads, fewest = 0;
    MPI_Allreduce(&mine, &fewest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (!quiet && job_self.rank == 0 && fewest < (int)threads)
        fprintf(stderr, "raysift-mpi %s: warning: a rank may run on %d core%s for --threads %u (mpirun binds each rank to "
                "a core by default): run mpirun --bind-to none, or --map-by slot:PE=%u\n",
                job_self.cmd ? job_self.cmd : "", fewest, fewest == 1 ? "" : "s", threads, threads);
}

int job_fault(const char *point)
{
    const char *f = getenv("RAYSIFT_MPI_FAULT");
    if (!f || !*f) return 0;
    char buf[128];
    snprintf(buf, sizeof buf, "%s", f);
    char *p = strchr(buf, ':');
    if (!p) return 0;
    *p++ = 0;
    char *mode = strchr(p, ':');
    if (mode) *mode++ = 0;
    if (atoi(buf) != job_self.rank || strcmp(p, point) != 0) return 0;
    if (mode && !strcmp(mode, "kill")) {
        fprintf(stderr, "raysift-mpi: rank %d: killing itself at '%s' (RAYSIFT_MPI_FAULT)\n", job_self.rank, point);
        fflush(stderr);
        raise(SIGKILL);
    }
    return 1;
}
