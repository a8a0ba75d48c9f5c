// A checkpoint's file: the first process writes its small part, every process the values
// of its own DoFs (MPI-IO, at their canonical places); see checkpoint_file.h for the layout.
#include <aortic/checkpoint_file.h>

#include <boost/crc.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <numeric>
#include <stdexcept>

namespace aortic
{
  namespace fs = std::filesystem;

  namespace
  {
    const char          file_tag[8]      = {'A', 'O', 'R', 'T', 'I', 'C', 'C', 'K'};
    const std::uint32_t byte_order_mark  = 0x01020304u;
    const std::uint32_t other_byte_order = 0x04030201u;

    std::uint64_t
    crc32(const std::string &bytes)
    {
      boost::crc_32_type crc;
      crc.process_bytes(bytes.data(), bytes.size());
      return crc.checksum();
    }

    // A 64-bit mix (splitmix64's finaliser): every input bit changes about half the output's.
    std::uint64_t
    mix(std::uint64_t x)
    {
      x += 0x9E3779B97F4A7C15ull;
      x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
      x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
      return x ^ (x >> 31);
    }

    // One value's term of a vector's checksum: its bits keyed with its canonical index, so
    // that a changed bit and two values swapped both change the sum.
    std::uint64_t
    term(const std::uint64_t index, const double value)
    {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &value, sizeof bits);
      return mix(bits ^ mix(index));
    }

    template <typename T>
    void
    append(std::string &bytes, const T &value)
    {
      bytes.append(reinterpret_cast<const char *>(&value), sizeof value);
    }

    // An MPI-IO call's error as an exception that names the file and the call's job.
    void
    check(const int code, const std::string &what, const fs::path &path)
    {
      if (code == MPI_SUCCESS)
        return;
      char text[MPI_MAX_ERROR_STRING];
      int  length = 0;
      MPI_Error_string(code, text, &length);
      throw std::runtime_error("cannot " + what + " " + path.string() + ": " +
                               std::string(text, length));
    }

    // Runs @p job on every process; when it throws on any, every process throws the first
    // failing process's message, so that none waits in a collective call the others left.
    template <typename Job>
    void
    on_all_or_none(MPI_Comm communicator, Job &&job)
    {
      std::string error;
      try
        {
          job();
        }
      catch (const std::exception &e)
        {
          error = *e.what() ? e.what() : "failed";
        }
      const int rank   = dealii::Utilities::MPI::this_mpi_process(communicator);
      const int n      = dealii::Utilities::MPI::n_mpi_processes(communicator);
      const int failed = dealii::Utilities::MPI::min(error.empty() ? n : rank, communicator);
      if (failed == n)
        return;
      std::uint64_t length = error.size();
      MPI_Bcast(&length, 1, MPI_UINT64_T, failed, communicator);
      error.resize(length);
      MPI_Bcast(error.data(), static_cast<int>(length), MPI_CHAR, failed, communicator);
      throw std::runtime_error(error);
    }
  } // namespace


  CheckpointFile::CheckpointFile(
    MPI_Comm                                                      communicator,
    std::shared_ptr<const dealii::Utilities::MPI::Partitioner>    layout,
    const std::vector<dealii::types::global_dof_index>           &owned_canonical)
    : communicator(communicator)
    , layout(std::move(layout))
    , n_dofs(this->layout->size())
  {
    AssertThrow(owned_canonical.size() == this->layout->locally_owned_size(),
                dealii::ExcMessage("a canonical index per owned DoF"));
    local_of_sorted.resize(owned_canonical.size());
    std::iota(local_of_sorted.begin(), local_of_sorted.end(), std::size_t(0));
    std::sort(local_of_sorted.begin(), local_of_sorted.end(),
              [&](const std::size_t a, const std::size_t b) {
                return owned_canonical[a] < owned_canonical[b];
              });
    sorted_canonical.resize(owned_canonical.size());
    for (std::size_t j = 0; j < local_of_sorted.size(); ++j)
      sorted_canonical[j] = owned_canonical[local_of_sorted[j]];
    // Consecutive canonical indices are mostly one process's (the cells' order is the
    // partition's): a few runs, not one MPI-IO block per DoF.
    for (std::size_t j = 0; j < sorted_canonical.size(); ++j)
      if (j > 0 && sorted_canonical[j] == sorted_canonical[j - 1] + 1)
        ++run_length.back();
      else
        {
          run_start.push_back(static_cast<long long>(sorted_canonical[j]));
          run_length.push_back(1);
        }
  }


  // A file type of this process's runs of doubles (MPI-IO's view), released at the end.
  struct CheckpointFile::OwnedPlaces
  {
    MPI_Datatype type = MPI_DATATYPE_NULL;
    explicit OwnedPlaces(const CheckpointFile &file)
    {
      std::vector<int>      lengths(file.run_length.begin(), file.run_length.end());
      std::vector<MPI_Aint> places(file.run_start.size());
      for (std::size_t r = 0; r < places.size(); ++r)
        places[r] = static_cast<MPI_Aint>(file.run_start[r]) * MPI_Aint(sizeof(double));
      MPI_Type_create_hindexed(static_cast<int>(lengths.size()), lengths.data(), places.data(),
                               MPI_DOUBLE, &type);
      MPI_Type_commit(&type);
    }
    ~OwnedPlaces()
    {
      MPI_Type_free(&type);
    }
  };


  void
  CheckpointFile::write(const fs::path &path, const std::string &small_part,
                        const std::vector<const Values *> &vectors) const
  {
    AssertThrow(layout, dealii::ExcMessage("a checkpoint's vectors need the DoFs' layout"));
    const bool          first  = dealii::Utilities::MPI::this_mpi_process(communicator) == 0;
    const std::uint64_t n_vectors = vectors.size();

    // The first part (whole on the first process; its length on every one).
    std::string head(file_tag, sizeof file_tag);
    if (first)
      {
        append(head, byte_order_mark);
        append(head, std::uint64_t(small_part.size()));
        head += small_part;
        append(head, n_vectors);
        append(head, std::uint64_t(n_dofs));
        append(head, crc32(head));
      }
    std::uint64_t head_size = head.size();
    MPI_Bcast(&head_size, 1, MPI_UINT64_T, 0, communicator);

    // Each vector's checksum, added up over the processes' own DoFs.
    std::vector<std::uint64_t> checksums(n_vectors, 0);
    for (std::uint64_t k = 0; k < n_vectors; ++k)
      {
        AssertThrow(vectors[k]->locally_owned_size() == sorted_canonical.size(),
                    dealii::ExcMessage("a vector of another layout"));
        for (std::size_t j = 0; j < sorted_canonical.size(); ++j)
          checksums[k] += term(sorted_canonical[j], vectors[k]->local_element(local_of_sorted[j]));
      }
    MPI_Allreduce(MPI_IN_PLACE, checksums.data(), static_cast<int>(n_vectors), MPI_UINT64_T,
                  MPI_SUM, communicator);

    const fs::path tmp = path.string() + ".tmp";
    MPI_File       fh  = MPI_FILE_NULL;
    on_all_or_none(communicator, [&] {
      check(MPI_File_open(communicator, tmp.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY,
                          MPI_INFO_NULL, &fh),
            "write", tmp);
    });
    try
      {
        const MPI_Offset vectors_offset = static_cast<MPI_Offset>(head_size);
        const MPI_Offset vector_bytes   = static_cast<MPI_Offset>(n_dofs * sizeof(double));
        const MPI_Offset total          = vectors_offset + n_vectors * vector_bytes +
                                 n_vectors * MPI_Offset(sizeof(std::uint64_t));
        on_all_or_none(communicator, [&] {
          // an earlier, longer .tmp cut to this one's size
          check(MPI_File_set_size(fh, total), "write", tmp);
          if (first)
            check(MPI_File_write_at(fh, 0, head.data(), static_cast<int>(head.size()), MPI_BYTE,
                                    MPI_STATUS_IGNORE),
                  "write", tmp);
        });
        const OwnedPlaces places(*this);
        std::vector<double> values(sorted_canonical.size());
        for (std::uint64_t k = 0; k < n_vectors; ++k)
          {
            for (std::size_t j = 0; j < values.size(); ++j)
              values[j] = vectors[k]->local_element(local_of_sorted[j]);
            on_all_or_none(communicator, [&] {
              check(MPI_File_set_view(fh, vectors_offset + k * vector_bytes, MPI_DOUBLE,
                                      places.type, "native", MPI_INFO_NULL),
                    "write", tmp);
              check(MPI_File_write_all(fh, values.data(), static_cast<int>(values.size()),
                                       MPI_DOUBLE, MPI_STATUS_IGNORE),
                    "write", tmp);
            });
          }
        on_all_or_none(communicator, [&] {
          check(MPI_File_set_view(fh, 0, MPI_BYTE, MPI_BYTE, "native", MPI_INFO_NULL), "write",
                tmp);
          if (first)
            check(MPI_File_write_at(fh, vectors_offset + n_vectors * vector_bytes,
                                    checksums.data(),
                                    static_cast<int>(n_vectors * sizeof(std::uint64_t)), MPI_BYTE,
                                    MPI_STATUS_IGNORE),
                  "write", tmp);
          check(MPI_File_sync(fh), "flush to disk", tmp); // what the rename names is whole
        });
      }
    catch (...)
      {
        MPI_File_close(&fh);
        throw;
      }
    on_all_or_none(communicator, [&] {
      check(MPI_File_close(&fh), "write", tmp);
      if (first)
        {
          fs::rename(tmp, path);
          // the rename itself on disk: the folder's entry
          const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
          if (const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY); dir >= 0)
            {
              ::fsync(dir);
              ::close(dir);
            }
        }
    });
  }


  CheckpointFile::Contents
  CheckpointFile::read_contents(const fs::path &path)
  {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw std::runtime_error("cannot read " + path.string());
    in.seekg(0, std::ios::end);
    const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    const auto take = [&](const std::uint64_t n) {
      std::string bytes(n, '\0');
      if (n > file_size || !in.read(bytes.data(), static_cast<std::streamsize>(n)))
        throw std::runtime_error("the checkpoint is truncated");
      return bytes;
    };
    const auto number = [](const std::string &bytes, const std::size_t at) {
      std::uint64_t x = 0;
      std::memcpy(&x, bytes.data() + at, sizeof x);
      return x;
    };
    std::string head;
    try
      {
        head = take(sizeof file_tag);
      }
    catch (const std::runtime_error &)
      {
        throw std::runtime_error("not a checkpoint of this version of the solver");
      }
    if (head.compare(0, sizeof file_tag, file_tag, sizeof file_tag) != 0)
      throw std::runtime_error("not a checkpoint of this version of the solver");
    head += take(sizeof(std::uint32_t));
    std::uint32_t order = 0;
    std::memcpy(&order, head.data() + sizeof file_tag, sizeof order);
    if (order == other_byte_order)
      throw std::runtime_error("it was written on a machine of the other byte order");
    if (order != byte_order_mark)
      throw std::runtime_error("not a checkpoint of this version of the solver");
    head += take(sizeof(std::uint64_t));
    Contents c;
    c.path                   = path;
    const std::uint64_t size = number(head, head.size() - sizeof(std::uint64_t));
    c.small_part             = take(size);
    head += c.small_part;
    head += take(2 * sizeof(std::uint64_t));
    c.n_vectors = number(head, head.size() - 2 * sizeof(std::uint64_t));
    c.n_dofs    = number(head, head.size() - sizeof(std::uint64_t));
    const std::uint64_t stored = number(take(sizeof(std::uint64_t)), 0);
    if (crc32(head) != stored)
      throw std::runtime_error("its checksum does not match its contents (the file is "
                               "damaged or truncated)");
    c.vectors_offset = head.size() + sizeof stored;
    if (file_size != c.vectors_offset + c.n_vectors * (c.n_dofs + 1) * sizeof(double))
      throw std::runtime_error("the checkpoint is truncated (" + std::to_string(file_size) +
                               " bytes where its first part says " +
                               std::to_string(c.vectors_offset +
                                              c.n_vectors * (c.n_dofs + 1) * sizeof(double)) +
                               ")");
    in.seekg(static_cast<std::streamoff>(c.vectors_offset + c.n_vectors * c.n_dofs * sizeof(double)));
    c.checksums.resize(c.n_vectors);
    for (auto &s : c.checksums)
      s = number(take(sizeof s), 0);
    return c;
  }


  namespace
  {
    void
    check_vector(const CheckpointFile::Contents &c, const unsigned int k,
                 const std::uint64_t n_dofs)
    {
      if (k >= c.n_vectors)
        throw std::runtime_error("the checkpoint has " + std::to_string(c.n_vectors) +
                                 " vectors, not " + std::to_string(k + 1));
      if (c.n_dofs != n_dofs)
        throw std::runtime_error("the checkpoint has " + std::to_string(c.n_dofs) +
                                 " unknowns, this mesh and element have " +
                                 std::to_string(n_dofs));
    }

    std::runtime_error
    damaged(const CheckpointFile::Contents &c, const unsigned int k)
    {
      return std::runtime_error("its checksum does not match its contents (vector " +
                                std::to_string(k + 1) + " of " + c.path.string() +
                                " is damaged)");
    }
  } // namespace


  void
  CheckpointFile::read_vector(const Contents &contents, const unsigned int k, Values &v) const
  {
    AssertThrow(layout, dealii::ExcMessage("a checkpoint's vectors need the DoFs' layout"));
    check_vector(contents, k, n_dofs);
    std::vector<double> values(sorted_canonical.size());
    {
      MPI_File fh = MPI_FILE_NULL;
      on_all_or_none(communicator, [&] {
        check(MPI_File_open(communicator, contents.path.c_str(), MPI_MODE_RDONLY, MPI_INFO_NULL,
                            &fh),
              "read", contents.path);
      });
      const OwnedPlaces places(*this);
      try
        {
          on_all_or_none(communicator, [&] {
            check(MPI_File_set_view(fh,
                                    static_cast<MPI_Offset>(contents.vectors_offset +
                                                            k * n_dofs * sizeof(double)),
                                    MPI_DOUBLE, places.type, "native", MPI_INFO_NULL),
                  "read", contents.path);
            check(MPI_File_read_all(fh, values.data(), static_cast<int>(values.size()),
                                    MPI_DOUBLE, MPI_STATUS_IGNORE),
                  "read", contents.path);
          });
        }
      catch (...)
        {
          MPI_File_close(&fh);
          throw;
        }
      MPI_File_close(&fh);
    }
    std::uint64_t sum = 0;
    for (std::size_t j = 0; j < values.size(); ++j)
      sum += term(sorted_canonical[j], values[j]);
    MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, communicator);
    if (sum != contents.checksums[k])
      throw damaged(contents, k);
    v.reinit(layout);
    for (std::size_t j = 0; j < values.size(); ++j)
      v.local_element(local_of_sorted[j]) = values[j];
    v.update_ghost_values();
  }


  dealii::Vector<double>
  CheckpointFile::read_whole_vector(const Contents &contents, const unsigned int k)
  {
    check_vector(contents, k, contents.n_dofs);
    dealii::Vector<double> v(contents.n_dofs);
    std::ifstream          in(contents.path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(contents.vectors_offset +
                                         k * contents.n_dofs * sizeof(double)));
    if (!in.read(reinterpret_cast<char *>(v.begin()),
                 static_cast<std::streamsize>(contents.n_dofs * sizeof(double))))
      throw std::runtime_error("the checkpoint is truncated");
    std::uint64_t sum = 0;
    for (std::uint64_t i = 0; i < contents.n_dofs; ++i)
      sum += term(i, v[i]);
    if (sum != contents.checksums[k])
      throw damaged(contents, k);
    return v;
  }
} // namespace aortic
