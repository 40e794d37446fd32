#pragma once
// The processes of this run (docs/scale.md): MPI ranks when the app was launched by mpirun or
// srun and built with MPI, else this process alone. Only the app starts MPI; the libraries get
// the Cluster through their config structs.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include <obspace/obstacle_space/cluster.hpp>

namespace obspace::cli {

/// Starts MPI when a launcher started this process (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK or
/// PMI_SIZE in the environment); throws InvalidInput when launched as one of several ranks by a
/// build without MPI (every rank would run the whole job). Call once, before parsing.
void startProcesses(int& argc, char**& argv);

/// The run's processes (a cluster of one without a launcher).
const std::shared_ptr<const Cluster>& processes();

/// True on the process that writes outputs and prints results (rank 0).
bool writesOutputs();

/// Ends MPI: a clean finish for exit code 0; for any other code with several ranks, MPI_Abort
/// with that code, so no rank waits for one that failed. Returns the exit code.
int finishProcesses(int code);

/// Says on stderr which rank a message comes from when there are several ("[rank 1/3] ").
std::string rankPrefix();

/// Writes one progress line to stderr in a single write (lines of several ranks do not mix).
void progressLine(const std::string& line);

/// Adds --checkpoint DIR (per-shard checkpoints, cluster.hpp) to a sharded command.
void addCheckpointOption(CLI::App& app, Sharding& sharding);

/// The sharding of a parsed command: the processes, and with --checkpoint a key naming every
/// option given (output paths and thread counts aside) and the size and time of every input
/// file an option names.
Sharding shardingOf(const CLI::App& app, Sharding sharding);

}  // namespace obspace::cli
