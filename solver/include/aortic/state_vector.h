// The type of a state of the FSI problem (v, u, p at every DoF) and of the vectors of its
// size: distributed over the MPI processes, each holding the DoFs it owns and, as ghosts,
// the others its cells touch. Cell loops read owned and ghost values; vector operations act
// on owned values and refresh the ghosts of a ghosted vector; a write to single entries
// needs update_ghost_values() before the next cell loop reads them.
#pragma once

#include <deal.II/lac/la_parallel_vector.h>

#include <stdexcept>
#include <string>

namespace aortic
{
  using StateVector = dealii::LinearAlgebra::distributed::Vector<double>;

  /** A cell loop named @p reader is about to read @p v's ghosts: they must have been
   *  updated (update_ghost_values(), or a vector operation on a ghosted vector). A state
   *  without them would read zeros on the other processes' DoFs, so this is a bug, said as
   *  such; it costs nothing. */
  inline void
  require_ghosts(const StateVector &v, const std::string &reader)
  {
    if (!v.has_ghost_elements())
      throw std::logic_error(reader + ": the state's ghost values are not current");
  }
} // namespace aortic
