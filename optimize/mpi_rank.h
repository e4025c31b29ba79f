// Which of the MPI ranks this process is, from the launcher's environment (no MPI library:
// the ranks share work through files, optimize/montecarlo_study.h).
#pragma once

#include <utility>

namespace sepsim::optimize {

/// The MPI rank of this process from the launcher's environment (OpenMPI's
/// OMPI_COMM_WORLD_RANK/SIZE, else PMI_RANK/PMI_SIZE of MPICH/Hydra); {0, 1} when alone.
std::pair<int, int> RankFromEnvironment();

}  // namespace sepsim::optimize
