#pragma once
// mapg::mpi::Communicator: MPI's start and end held by one object, and the few collectives mapg's data-parallel
// training uses, each throwing mapg::Error that names the MPI call and MPI's own error string.
// Optional: this header needs MPI (link the CMake target mapg::mpi); nothing else in mapg includes it.

// Without MPI's headers this says so, and nothing else: the whole header stands under the check. MPI's header is
// <mpi.h> under mpicxx or mapg::mpi, and <mpi/mpi.h> on Debian's multiarch path (its default MPI, mpi-default-dev).
#if !__has_include(<mpi.h>) && !__has_include(<mpi/mpi.h>)
#error "mapg/distributed/communicator.hpp needs MPI's headers: link the target mapg::mpi (find_package(mapg COMPONENTS mpi)), or compile with mpicxx"
#else

#include "mapg/core/error.hpp"

// The C API only: MPI's deprecated C++ bindings (which Open MPI and MPICH still ship) are not used.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#if __has_include(<mpi.h>)
#include <mpi.h>
#else
#include <mpi/mpi.h>
#endif

#include <climits>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <span>
#include <string>

namespace mapg::mpi {

namespace detail {

/// The MPI datatype of the element types mapg sends.
template <class T>
MPI_Datatype datatype() {
  if constexpr (std::same_as<T, float>) {
    return MPI_FLOAT;
  } else if constexpr (std::same_as<T, double>) {
    return MPI_DOUBLE;
  } else if constexpr (std::same_as<T, std::int32_t>) {
    return MPI_INT32_T;
  } else if constexpr (std::same_as<T, std::int64_t>) {
    return MPI_INT64_T;
  } else {
    static_assert(std::same_as<T, std::uint64_t>,
                  "mapg::mpi: collectives take float, double, int32_t, int64_t or uint64_t elements");
    return MPI_UINT64_T;
  }
}

/// MPI's sentence for an error code.
inline std::string error_string(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  if (MPI_Error_string(code, text, &length) != MPI_SUCCESS) return "unknown MPI error";
  return std::string(text, static_cast<std::size_t>(length));
}

/// Throws mapg::Error for `call` ("MPI_Allreduce") unless `code` is MPI_SUCCESS.
inline void check(int code, const char* call) {
  if (code != MPI_SUCCESS) mapg::fail(call, error_string(code), " (MPI error code ", code, ")");
}

/// A buffer's length as MPI's int count.
inline int count(std::size_t size, const char* call) {
  if (size > static_cast<std::size_t>(INT_MAX)) {
    mapg::fail(call, "a buffer of ", size, " elements is more than MPI's int count can describe (", INT_MAX, ")");
  }
  return static_cast<int>(size);
}

}  // namespace detail

/// One process's membership of an MPI communicator: its rank, the number of ranks, and the collectives of a
/// data-parallel run. Construct one at the top of main (it starts MPI unless the program already did, and then
/// finalizes it) and pass it to what trains; it must outlive them. It works on its own duplicate of the
/// communicator, whose errors return to it (MPI_ERRORS_RETURN) and are thrown as mapg::Error.
class Communicator {
public:
  /// MPI_COMM_WORLD, starting MPI with `argc`/`argv` (as MPI_Init takes them) if it has not been started.
  Communicator() : Communicator(nullptr, nullptr) {}
  Communicator(int* argc, char*** argv) {
    if (finalized()) mapg::fail("MPI_Init", "MPI was already finalized in this process; it cannot start again");
    if (!initialized()) {
      detail::check(MPI_Init(argc, argv), "MPI_Init");
      owns_mpi_ = true;
    }
    join(MPI_COMM_WORLD);
  }
  /// A duplicate of `comm` (MPI_COMM_WORLD, MPI_COMM_SELF, a split...) of an MPI the caller started and ends.
  explicit Communicator(MPI_Comm comm) {
    if (!initialized() || finalized()) {
      mapg::fail("mapg::mpi::Communicator", "MPI is not running; start it first (MPI_Init or Communicator())");
    }
    join(comm);
  }

  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  Communicator(Communicator&& other) noexcept
      : comm_(other.comm_), rank_(other.rank_), size_(other.size_), owns_mpi_(other.owns_mpi_),
        exceptions_at_start_(other.exceptions_at_start_) {
    other.comm_ = MPI_COMM_NULL;
    other.owns_mpi_ = false;
  }
  Communicator& operator=(Communicator&&) = delete;

  /// Frees the duplicate and, if this object started MPI, finalizes it. Not while an exception unwinds: the other
  /// ranks may be waiting in a collective that this rank will never join, and MPI_Finalize would wait for them;
  /// a process that ends without it makes mpirun end the whole job instead.
  ~Communicator() {
    if (std::uncaught_exceptions() > exceptions_at_start_ || finalized()) return;
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
    if (owns_mpi_) MPI_Finalize();
  }

  [[nodiscard]] static bool initialized() {
    int flag = 0;
    MPI_Initialized(&flag);
    return flag != 0;
  }
  [[nodiscard]] static bool finalized() {
    int flag = 0;
    MPI_Finalized(&flag);
    return flag != 0;
  }

  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  /// The duplicate communicator itself, for MPI calls of one's own.
  [[nodiscard]] MPI_Comm handle() const noexcept { return comm_; }

  void barrier() const { detail::check(MPI_Barrier(comm_), "MPI_Barrier"); }

  /// Every rank's `values` become rank `root`'s.
  template <class T>
  void broadcast(std::span<T> values, int root = 0) const {
    detail::check(MPI_Bcast(values.data(), detail::count(values.size(), "MPI_Bcast"), detail::datatype<T>(), root,
                            comm_),
                  "MPI_Bcast");
  }

  /// Every rank's `values` become the element-wise sum over the ranks (in place).
  template <class T>
  void sum(std::span<T> values) const {
    detail::check(MPI_Allreduce(MPI_IN_PLACE, values.data(), detail::count(values.size(), "MPI_Allreduce"),
                                detail::datatype<T>(), MPI_SUM, comm_),
                  "MPI_Allreduce");
  }

  /// `all` (size() · mine.size() elements) receives every rank's `mine`, rank 0's first.
  template <class T>
  void gather(std::span<const T> mine, std::span<T> all) const {
    if (all.size() != mine.size() * static_cast<std::size_t>(size_)) {
      mapg::fail("MPI_Allgather", "the receive buffer holds ", all.size(), " elements; ", size_, " ranks of ",
                 mine.size(), " need ", mine.size() * static_cast<std::size_t>(size_));
    }
    const int n = detail::count(mine.size(), "MPI_Allgather");
    detail::check(MPI_Allgather(mine.data(), n, detail::datatype<T>(), all.data(), n, detail::datatype<T>(), comm_),
                  "MPI_Allgather");
  }

private:
  void join(MPI_Comm comm) {
    detail::check(MPI_Comm_dup(comm, &comm_), "MPI_Comm_dup");
    detail::check(MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
    detail::check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    detail::check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  int size_ = 1;
  bool owns_mpi_ = false;
  int exceptions_at_start_ = std::uncaught_exceptions();
};

}  // namespace mapg::mpi

#endif  // MPI's headers
