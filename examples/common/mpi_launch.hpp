#pragma once
// Whether this process was started by an MPI launcher (mpirun, mpiexec, srun): train and mapg-experiment join MPI
// only then, so that a plain start never touches it.

#include <cstdlib>
#include <string>
#include <vector>

namespace mapg::examples {

/// What the environment says of an MPI launch that started this process: the variable that shows it (Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMIx's PMIX_RANK, PMI's PMI_SIZE or PMI_RANK) and, where it tells, the number of ranks
/// (0 where it does not). No variable: not launched by MPI.
struct MpiLaunch {
  std::string variable;
  int ranks = 0;
};

inline MpiLaunch mpi_launch_from_environment() {
  const auto value = [](const char* name) -> const char* { return std::getenv(name); };
  if (const char* size = value("OMPI_COMM_WORLD_SIZE")) return {"OMPI_COMM_WORLD_SIZE", std::atoi(size)};
  if (const char* size = value("PMI_SIZE")) return {"PMI_SIZE", std::atoi(size)};
  for (const char* name : {"PMIX_RANK", "PMI_RANK"}) {
    if (value(name) != nullptr) return {name, 0};
  }
  return {};
}

/// The prefixes of the launch's variables: a child of a rank leaves them out of its environment
/// (ProcessOptions::unset_environment_prefixes), so that it runs alone instead of taking itself for a rank.
inline std::vector<std::string> mpi_launch_variable_prefixes() { return {"OMPI_", "PMIX_", "PMI_"}; }

}  // namespace mapg::examples
