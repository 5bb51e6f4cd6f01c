/* raysift-mpi's job: the ranks of MPI_COMM_WORLD running one command together, and how they
 * fail together. Every rank passes the same checkpoints (job_agree) in the same order;
 * a rank that fails anywhere between two checkpoints (cli_fail, through its hook) goes to
 * its next checkpoint with the failure, so the other ranks learn of it there: the lowest
 * failing rank prints its one line and every rank ends with exit status 2, leaving no
 * output. A rank that dies (killed, crashed) ends the job through mpirun (status != 0);
 * rank 0's temporary output file is removed when mpirun terminates it (SIGTERM). */
#ifndef RS_MPI_JOB_H
#define RS_MPI_JOB_H

#include <stddef.h>

typedef struct job {
    int rank, size;
    const char *cmd;            /* "render" or "trace": the messages' prefix */
} job;

extern job job_self;

/* MPI_Init_thread (MPI_THREAD_SERIALIZED: one thread at a time calls MPI); installs the
   failure hook of cli.c and the SIGTERM handler. Fails with one line if MPI cannot. */
void job_init(int *argc, char ***argv);
/* MPI_Finalize. */
void job_finalize(void);

/* A checkpoint: every rank calls it with its outcome since the last one. Returns only if
   every rank's ok is 1; else the lowest failing rank prints "raysift-mpi CMD: rank R: msg"
   (without "rank R:" when every rank failed alike, as bad options do) and every rank
   exits with status 2 after removing its registered temporary file. */
void job_agree(int ok, const char *msg);

/* The temporary file this rank removes if the job fails or is terminated (NULL: none). */
void job_temp(const char *path);

/* The test switch RAYSIFT_MPI_FAULT=RANK:POINT[:kill] (docs/distributed.md): 1 if this
   rank is to fail at POINT (load, read, tile, write) as if it had an error there; with
   ":kill" the rank kills itself there instead (SIGKILL), as a crashed node would. */
int job_fault(const char *point);

/* Every rank: warns once (rank 0, unless quiet) if a rank may use fewer cores than its
   threads (mpirun's default binding of a rank to one core serialises the threads). */
void job_check_binding(unsigned threads, int quiet);

/* Waits for a nonblocking MPI operation without spinning a core (the ranks oversubscribe
   the cores in the tests). The request is an MPI_Request. */
void job_wait(void *request);

#endif /* RS_MPI_JOB_H */
