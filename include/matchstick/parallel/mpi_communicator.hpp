// matchstick/parallel/mpi_communicator.hpp — MpiCommunicator: the Communicator of
// coupling/slab_decomposition.hpp over an MPI communicator (issue 16). The only header of the
// library that includes <mpi.h>; built and tested when CMake finds MPI (MATCHSTICK_WITH_MPI).
//
// exchange() is an all-to-all of byte counts (MPI_Alltoall) and then of the bytes
// (MPI_Alltoallv); allgather() likewise (MPI_Allgather, MPI_Allgatherv); broadcast() is
// MPI_Bcast; sum() is MPI_Allreduce of unsigned 64-bit integers (exact: the order of the
// additions does not matter), max() of one double (order-free as well). Every message is bytes, so
// nothing here depends on the layout of what is sent. MPI itself must be initialised (MpiSession
// does it) before one is built.
#pragma once

#include <matchstick/coupling/slab_decomposition.hpp>

#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1 // Open MPI's deprecated C++ bindings: not used, and they warn
#endif
#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchstick::parallel {

/// MPI_Init / MPI_Finalize for the life of main (MPI_Init_thread, funneled: the OpenMP threads do
/// not call MPI).
class MpiSession {
public:
  MpiSession(int& argc, char**& argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  }
  ~MpiSession() { MPI_Finalize(); }
  /// Whether this process was started by an MPI launcher (mpirun/mpiexec of Open MPI or MPICH,
  /// or srun): the variables they set for their processes. A program started alone skips
  /// MPI_Init: Open MPI's singleton start forks a daemon (orted) at every run, about a second.
  static bool launched() noexcept {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE",
                          "MPI_LOCALNRANKS", "MV2_COMM_WORLD_SIZE"})
      if (std::getenv(v)) return true;
    return false;
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

class MpiCommunicator final : public coupling::Communicator {
public:
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD) : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  int rank() const noexcept override { return rank_; }
  int size() const noexcept override { return size_; }

  void exchange(const std::vector<std::vector<char>>& send,
                std::vector<std::vector<char>>& recv) override {
    const auto P = static_cast<std::size_t>(size_);
    if (send.size() != P)
      throw std::invalid_argument("MpiCommunicator::exchange: one buffer per rank");
    std::vector<int> sc(P), rc(P), sd(P), rd(P);
    for (std::size_t r = 0; r < P; ++r) sc[r] = count(send[r].size());
    MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm_);
    std::vector<char> sb, rb;
    int so = 0, ro = 0;
    for (std::size_t r = 0; r < P; ++r) {
      sd[r] = so;
      so += sc[r];
      rd[r] = ro;
      ro += rc[r];
      sb.insert(sb.end(), send[r].begin(), send[r].end());
    }
    rb.resize(static_cast<std::size_t>(ro));
    MPI_Alltoallv(sb.data(), sc.data(), sd.data(), MPI_BYTE, rb.data(), rc.data(), rd.data(),
                  MPI_BYTE, comm_);
    recv.assign(P, {});
    for (std::size_t r = 0; r < P; ++r)
      recv[r].assign(rb.begin() + rd[r], rb.begin() + rd[r] + rc[r]);
  }

  std::vector<char> allgather(const std::vector<char>& mine) override {
    const auto P = static_cast<std::size_t>(size_);
    int n = count(mine.size());
    std::vector<int> rc(P), rd(P);
    MPI_Allgather(&n, 1, MPI_INT, rc.data(), 1, MPI_INT, comm_);
    long total = 0;
    for (std::size_t r = 0; r < P; ++r) {
      rd[r] = static_cast<int>(total);
      total += rc[r];
    }
    if (total > INT_MAX) throw std::runtime_error("MpiCommunicator::allgather: over 2 GB");
    std::vector<char> out(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), n, MPI_BYTE, out.data(), rc.data(), rd.data(), MPI_BYTE, comm_);
    return out;
  }

  void broadcast(void* data, std::size_t bytes, int from) override {
    MPI_Bcast(data, count(bytes), MPI_BYTE, from, comm_);
  }

  void sum(std::uint64_t* v, std::size_t n) override {
    MPI_Allreduce(MPI_IN_PLACE, v, count(n), MPI_UINT64_T, MPI_SUM, comm_);
  }

  double max(double x) override {
    double m = x;
    MPI_Allreduce(&x, &m, 1, MPI_DOUBLE, MPI_MAX, comm_);
    return m;
  }

private:
  static int count(std::size_t n) {
    if (n > static_cast<std::size_t>(INT_MAX))
      throw std::runtime_error("MpiCommunicator: a message of " + std::to_string(n) +
                               " bytes is over MPI's int count");
    return static_cast<int>(n);
  }
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

} // namespace matchstick::parallel
