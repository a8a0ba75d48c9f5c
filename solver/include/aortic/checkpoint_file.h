// A checkpoint's file (checkpoint.bin): a small part that the first process writes (the
// run's state beside its DoF vectors: parameters, time, Windkessel pressures, cell states,
// the table's rows) and the DoF vectors, of which each process writes and reads the values
// of the DoFs it owns, at their places in an order of the cells (canonical), which does not
// depend on the process count. So no process holds a whole vector, and a run continues on
// another number of processes.
//
// Layout, numbers in the writer's byte order:
//   "AORTICCK" (8 bytes), the byte order mark 0x01020304 (uint32),
//   the small part's length (uint64) and its bytes, the number of vectors and of DoFs
//   (uint64 each), the CRC-32 of all of it so far (uint64);
//   the vectors, each whole in canonical order (n_dofs doubles);
//   per vector its checksum (uint64): the sum, modulo 2^64, of a 64-bit hash of each value's
//   bits keyed with its canonical index, which the processes add up from their own DoFs.
// Written under a temporary name, flushed to disk and renamed, so that a checkpoint under
// its own name is whole even after a crash of the machine.
#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/partitioner.h>
#include <deal.II/base/types.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/vector.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace aortic
{
  class CheckpointFile
  {
  public:
    using Values = dealii::LinearAlgebra::distributed::Vector<double>;

    /** What a checkpoint holds beside its vectors, and where its vectors are: read by every
     *  process from the file's first part, its byte order and CRC checked. */
    struct Contents
    {
      std::filesystem::path path;
      std::string           small_part;
      std::uint64_t         n_vectors = 0, n_dofs = 0;
      std::uint64_t         vectors_offset = 0; // bytes from the file's start
      std::vector<std::uint64_t> checksums;     // per vector
    };

    /** No vectors yet (before setup()): only whole files can be read. */
    CheckpointFile() = default;

    /** Vectors in the layout @p layout (the state vectors'), of whose owned DoFs
     *  @p owned_canonical gives the canonical indices, in the layout's order. */
    CheckpointFile(MPI_Comm                                                     communicator,
                   std::shared_ptr<const dealii::Utilities::MPI::Partitioner> layout,
                   const std::vector<dealii::types::global_dof_index>        &owned_canonical);

    /** @p path atomically: the first process's @p small_part (the others' is ignored) and
     *  @p vectors, each process its own DoFs. Collective. */
    void
    write(const std::filesystem::path &path, const std::string &small_part,
          const std::vector<const Values *> &vectors) const;

    /** The first part of the file @p path (each process reads it): std::runtime_error,
     *  saying what is wrong, for a file that is not a whole checkpoint. */
    static Contents
    read_contents(const std::filesystem::path &path);

    /** Vector @p k of @p contents into @p v (in the state layout this object was made
     *  for), its size and checksum checked, ghosts updated. Collective. */
    void
    read_vector(const Contents &contents, unsigned int k, Values &v) const;

    /** Vector @p k of @p contents whole, in canonical order, its checksum checked: for a
     *  checkpoint of another mesh, which every process reads. */
    static dealii::Vector<double>
    read_whole_vector(const Contents &contents, unsigned int k);

  private:
    struct OwnedPlaces;
    MPI_Comm                                                   communicator = MPI_COMM_SELF;
    std::shared_ptr<const dealii::Utilities::MPI::Partitioner> layout;
    dealii::types::global_dof_index                            n_dofs = 0;
    // This process's owned DoFs sorted by canonical index: their canonical indices and
    // where each is in the state vector's owned part.
    std::vector<dealii::types::global_dof_index> sorted_canonical;
    std::vector<std::size_t>                     local_of_sorted;
    // The file places of those DoFs as runs of consecutive canonical indices (MPI-IO).
    std::vector<long long> run_start, run_length;
  };
} // namespace aortic
