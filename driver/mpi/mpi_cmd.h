/* raysift-mpi's commands: raysift render and raysift trace across the ranks of an MPI job
 * (docs/distributed.md). Each takes exactly its raysift command's options. */
#ifndef RS_MPI_CMD_H
#define RS_MPI_CMD_H

int mpi_render(int argc, char **argv);
int mpi_trace(int argc, char **argv);

#endif /* RS_MPI_CMD_H */
