/* raysift-mpi: raysift render and raysift trace across the ranks of an MPI job
 * (docs/distributed.md): mpirun -np N raysift-mpi render|trace [raysift's options]. Every
 * rank runs --threads OpenMP threads; rank 0 writes the output, the same bytes as raysift's. */
#include "cli.h"
#include "job.h"
#include "mpi_cmd.h"

#include <stdio.h>
#include <string.h>

static void usage(void)
{
    printf("raysift-mpi %s: raysift render and trace across the ranks of an MPI job\n"
           "\n"
           "usage: mpirun -np N raysift-mpi render [the options of raysift render]\n"
           "       mpirun -np N raysift-mpi trace  [the options of raysift trace]\n"
           "\n"
           "Every rank loads the scene and runs --threads OpenMP threads. render: tiles are\n"
           "dealt to the ranks on demand and rank 0 writes the image; trace: each rank traces\n"
           "its slice of the rays into one hits file. Either output is the same bytes as\n"
           "raysift's with the same options, for any N. A failing rank ends the job (exit\n"
           "status 2, one line from it, no output). See docs/distributed.md.\n",
           RAYSIFT_VERSION);
}

int main(int argc, char **argv)
{
    job_init(&argc, &argv);
    int rc;
    const char *c = argc >= 2 ? argv[1] : "";
    if (!strcmp(c, "render")) rc = mpi_render(argc - 1, argv + 1);
    else if (!strcmp(c, "trace")) rc = mpi_trace(argc - 1, argv + 1);
    else if (!strcmp(c, "--help") || !strcmp(c, "-h") || !strcmp(c, "help")) {
        if (job_self.rank == 0) usage();
        rc = 0;
    } else if (!strcmp(c, "version") || !strcmp(c, "--version")) {
        if (job_self.rank == 0) printf("raysift-mpi %s\n", RAYSIFT_VERSION);
        rc = 0;
    } else {
        if (!*c) {
            if (job_self.rank == 0) usage();
            job_agree(0, "a command is required: render or trace");
        }
        char msg[300];
        snprintf(msg, sizeof msg, "unknown command '%s' (render or trace; see 'raysift-mpi --help')", c);
        job_agree(0, msg);
        rc = 2;
    }
    job_finalize();
    return rc;
}
