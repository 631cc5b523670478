#pragma once
// `--nproc N`: this process starts N ranks of its own command on this machine, as torchrun
// --nproc-per-node does (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR=127.0.0.1 and a free
// MASTER_PORT set for each), forwards SIGINT and SIGTERM to them, and when one fails ends
// the others (SIGTERM, then SIGKILL after a grace period). The children die with it.
#include <string>
#include <vector>

namespace ftquad::cli {

// main's argv, kept for the launcher.
void set_command_line(int argc, char** argv);

// Runs the ranks of this command line without its --nproc option; returns the job's exit
// code: 0 when every rank ended well, else the first failed rank's (a rank ended by a
// signal counts as 128 + the signal). Prints one line naming the failed rank and why.
int run_ranks(int nproc);

}  // namespace ftquad::cli
