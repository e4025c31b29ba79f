#include "optimize/mpi_rank.h"

#include <cstdlib>
#include <optional>

namespace sepsim::optimize {

std::pair<int, int> RankFromEnvironment() {
  auto read = [](const char* rank_name, const char* size_name) -> std::optional<std::pair<int, int>> {
    const char* r = std::getenv(rank_name);
    const char* s = std::getenv(size_name);
    if (!r || !s) return std::nullopt;
    const int rank = std::atoi(r), size = std::atoi(s);
    if (size < 1 || rank < 0 || rank >= size) return std::nullopt;
    return std::make_pair(rank, size);
  };
  if (auto p = read("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE")) return *p;
  if (auto p = read("PMI_RANK", "PMI_SIZE")) return *p;
  return {0, 1};
}

}  // namespace sepsim::optimize
