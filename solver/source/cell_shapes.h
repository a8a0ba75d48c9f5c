// The shape functions of the FSI element at one quadrature rule on every cell this process
// owns, computed once per mesh. The weak form is posed on the reference configuration (ALE:
// the mesh's motion enters through u, never through the cells' geometry), so the values,
// gradients, Hessians and quadrature data a cell's FEValues gives are the same in every
// assembly of a run; recomputing them (the mapping, the gradients' and Hessians' push
// forward) in every residual and Jacobian cost a fifth of a residual. The shape functions'
// values are those of the reference cell (FE_Q and FE_DGP are defined there) and are held
// once; the Hessians (SUPG's strong residual) only for the cells that need them, computed
// the first time one does.
#pragma once

#include <deal.II/base/derivative_form.h>
#include <deal.II/base/exceptions.h>
#include <deal.II/base/point.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>

#include <limits>
#include <vector>

namespace aortic::internal
{
  using namespace dealii;

  template <int dim>
  class CellShapes
  {
  public:
    /** One cell's entry, read through the part of FEValues' interface the assembly uses.
     *  Shape functions are those of the FESystem (index i of the cell's DoFs); the copies of
     *  one base element in the system (the 2 dim components of v and u) share their data. */
    class View
    {
    public:
      static constexpr unsigned int dimension = dim;

      double
      shape_value(const unsigned int i, const unsigned int q) const
      {
        return values[owner->scalar[i] * n_quadrature_points + q];
      }
      const Tensor<1, dim> &
      shape_grad(const unsigned int i, const unsigned int q) const
      {
        return gradients[owner->scalar[i] * n_quadrature_points + q];
      }
      const Tensor<2, dim> &
      shape_hessian(const unsigned int i, const unsigned int q) const
      {
        Assert(hessians != nullptr, ExcMessage("CellShapes: no Hessians for this cell"));
        return hessians[owner->scalar[i] * n_quadrature_points + q];
      }
      double
      JxW(const unsigned int q) const
      {
        return JxW_values[q];
      }
      const Point<dim> &
      quadrature_point(const unsigned int q) const
      {
        return points[q];
      }
      const DerivativeForm<1, dim, dim> &
      inverse_jacobian(const unsigned int q) const
      {
        Assert(inverse_jacobians != nullptr,
               ExcMessage("CellShapes: built without inverse Jacobians"));
        return inverse_jacobians[q];
      }

      /** The scalar shape functions' data, and for each vector component of the system its
       *  DoFs with their scalar functions, in the order of the cell's DoFs (which is that of
       *  the base element's index): a point evaluation sums each component over its own
       *  DoFs in registers, in the order a loop over all DoFs has, so to the last bit. */
      double
      scalar_value(const unsigned int k, const unsigned int q) const
      {
        return values[k * n_quadrature_points + q];
      }
      const Tensor<1, dim> &
      scalar_grad(const unsigned int k, const unsigned int q) const
      {
        return gradients[k * n_quadrature_points + q];
      }
      const Tensor<2, dim> &
      scalar_hessian(const unsigned int k, const unsigned int q) const
      {
        return hessians[k * n_quadrature_points + q];
      }
      unsigned int
      component_begin(const unsigned int c) const
      {
        return owner->component_start[c];
      }
      unsigned int
      component_end(const unsigned int c) const
      {
        return owner->component_start[c + 1];
      }
      /** Entry m of a component's list: its DoF in the cell and its scalar function. */
      unsigned int
      entry_dof(const unsigned int m) const
      {
        return owner->entry_dof[m];
      }
      unsigned int
      entry_scalar(const unsigned int m) const
      {
        return owner->scalar[owner->entry_dof[m]];
      }

      unsigned int n_quadrature_points = 0;

    private:
      friend class CellShapes;
      const CellShapes                  *owner             = nullptr;
      const double                      *values            = nullptr;
      const Tensor<1, dim>              *gradients         = nullptr;
      const Tensor<2, dim>              *hessians          = nullptr;
      const double                      *JxW_values        = nullptr;
      const Point<dim>                  *points            = nullptr;
      const DerivativeForm<1, dim, dim> *inverse_jacobians = nullptr;
    };

    /** Computes the entries of every locally owned cell of @p dofs: values, gradients, JxW and
     *  quadrature points, and the inverse Jacobians if @p flags asks for them. With
     *  update_hessians in @p flags, Hessians can be had per cell (hessians_for). */
    void
    reinit(const Mapping<dim> &mapping, const DoFHandler<dim> &dofs, const Quadrature<dim> &quad,
           const UpdateFlags flags)
    {
      const FiniteElement<dim> &fe = dofs.get_fe();
      // One scalar shape function per (base element, index in it), and for each the first
      // system DoF that carries it, from which its data is read.
      std::vector<unsigned int> base_start(fe.n_base_elements() + 1, 0);
      for (unsigned int b = 0; b < fe.n_base_elements(); ++b)
        base_start[b + 1] = base_start[b] + fe.base_element(b).n_dofs_per_cell();
      n_scalar = base_start.back();
      scalar.resize(fe.n_dofs_per_cell());
      std::vector<unsigned int> representative(n_scalar, numbers::invalid_unsigned_int);
      for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
        {
          AssertThrow(fe.is_primitive(i), ExcMessage("CellShapes: a non-primitive shape function"));
          const auto index = fe.system_to_base_index(i);
          scalar[i]        = base_start[index.first.first] + index.second;
          if (representative[scalar[i]] == numbers::invalid_unsigned_int)
            representative[scalar[i]] = i;
        }
      representative_of = representative;

      // Each component's DoFs, in the order of the cell's DoFs.
      component_start.assign(fe.n_components() + 1, 0);
      for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
        ++component_start[fe.system_to_component_index(i).first + 1];
      for (unsigned int c = 0; c < fe.n_components(); ++c)
        component_start[c + 1] += component_start[c];
      entry_dof.resize(fe.n_dofs_per_cell());
      {
        std::vector<unsigned int> next(component_start.begin(), component_start.end() - 1);
        for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
          entry_dof[next[fe.system_to_component_index(i).first]++] = i;
      }

      n_q            = quad.size();
      with_hessians  = (flags & update_hessians) != update_default;
      with_inverse_J = (flags & update_inverse_jacobians) != update_default;
      const UpdateFlags all =
        update_values | update_gradients | update_JxW_values | update_quadrature_points |
        (with_inverse_J ? update_inverse_jacobians : update_default);
      FEValues<dim> fe_values(mapping, fe, quad, all);

      slot.assign(dofs.get_triangulation().n_active_cells(), numbers::invalid_unsigned_int);
      unsigned int n_cells = 0;
      for (const auto &cell : dofs.active_cell_iterators())
        if (cell->is_locally_owned())
          slot[cell->active_cell_index()] = n_cells++;
      const std::size_t per_cell = std::size_t(n_scalar) * n_q;
      values.assign(per_cell, 0.);
      gradients.assign(n_cells * per_cell, Tensor<1, dim>());
      hessians.assign(with_hessians ? n_cells : 0, {});
      JxW_values.assign(std::size_t(n_cells) * n_q, 0.);
      points.assign(std::size_t(n_cells) * n_q, Point<dim>());
      inverse_jacobians.assign(with_inverse_J ? std::size_t(n_cells) * n_q : 0,
                               DerivativeForm<1, dim, dim>());
      bool first = true;
      for (const auto &cell : dofs.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fe_values.reinit(cell);
            const std::size_t c = slot[cell->active_cell_index()];
            for (unsigned int k = 0; k < n_scalar; ++k)
              for (unsigned int q = 0; q < n_q; ++q)
                {
                  const std::size_t at = std::size_t(k) * n_q + q;
                  const double      value = fe_values.shape_value(representative[k], q);
                  if (first)
                    values[at] = value;
                  AssertThrow(value == values[at],
                              ExcMessage("CellShapes: shape values that differ from cell to "
                                         "cell (an element not defined on the reference cell)"));
                  gradients[c * per_cell + at] = fe_values.shape_grad(representative[k], q);
                }
            for (unsigned int q = 0; q < n_q; ++q)
              {
                JxW_values[c * n_q + q] = fe_values.JxW(q);
                points[c * n_q + q]     = fe_values.quadrature_point(q);
                if (with_inverse_J)
                  inverse_jacobians[c * n_q + q] = fe_values.inverse_jacobian(q);
              }
            first = false;
          }
    }

    /** Makes @p cell's entry hold its Hessians, computing them the first time with
     *  @p fe_values (of this quadrature, with update_hessians). Called by the assembly's
     *  threads, each on cells of its own: each cell's Hessians are a vector of their own. */
    void
    compute_hessians(const typename DoFHandler<dim>::active_cell_iterator &cell,
                     FEValues<dim>                                        &fe_values) const
    {
      AssertThrow(with_hessians && fe_values.n_quadrature_points == n_q,
                  ExcMessage("CellShapes: built without Hessians, or another quadrature"));
      std::vector<Tensor<2, dim>> &h = hessians[checked_slot(cell)];
      if (!h.empty())
        return;
      fe_values.reinit(cell);
      std::vector<Tensor<2, dim>> computed(std::size_t(n_scalar) * n_q);
      for (unsigned int k = 0; k < n_scalar; ++k)
        for (unsigned int q = 0; q < n_q; ++q)
          computed[std::size_t(k) * n_q + q] = fe_values.shape_hessian(representative_of[k], q);
      h.swap(computed);
    }

    /** @p cell's entry: a cell this process owns, of the mesh reinit saw. */
    View
    on(const typename DoFHandler<dim>::active_cell_iterator &cell) const
    {
      const std::size_t c        = checked_slot(cell);
      const std::size_t per_cell = std::size_t(n_scalar) * n_q;
      View              v;
      v.n_quadrature_points = n_q;
      v.owner               = this;
      v.values              = values.data();
      v.gradients           = gradients.data() + c * per_cell;
      v.hessians = with_hessians && !hessians[c].empty() ? hessians[c].data() : nullptr;
      v.JxW_values          = JxW_values.data() + c * n_q;
      v.points              = points.data() + c * n_q;
      v.inverse_jacobians   = with_inverse_J ? inverse_jacobians.data() + c * n_q : nullptr;
      return v;
    }

    /** Bytes held. */
    std::size_t
    memory_consumption() const
    {
      std::size_t bytes = values.size() * sizeof(double) +
                          gradients.size() * sizeof(Tensor<1, dim>) +
                          JxW_values.size() * sizeof(double) + points.size() * sizeof(Point<dim>) +
                          inverse_jacobians.size() * sizeof(DerivativeForm<1, dim, dim>) +
                          (slot.size() + scalar.size()) * sizeof(unsigned int);
      for (const auto &h : hessians)
        bytes += h.size() * sizeof(Tensor<2, dim>);
      return bytes;
    }

  private:
    std::size_t
    checked_slot(const typename DoFHandler<dim>::active_cell_iterator &cell) const
    {
      const unsigned int index = cell->active_cell_index();
      AssertThrow(index < slot.size() && slot[index] != numbers::invalid_unsigned_int,
                  ExcMessage("CellShapes: no entry for this cell (not owned here, or the "
                             "mesh changed since reinit)"));
      return slot[index];
    }

    unsigned int              n_q = 0, n_scalar = 0;
    bool                      with_hessians = false, with_inverse_J = false;
    std::vector<unsigned int> scalar; // per system DoF of a cell: its scalar shape function
    std::vector<unsigned int> representative_of; // per scalar function: a system DoF of it
    std::vector<unsigned int> slot;   // per active cell index: its entry, or invalid
    std::vector<unsigned int> component_start, entry_dof; // the DoFs of each component
    // Per scalar shape function and quadrature point, the same on every cell:
    std::vector<double> values;
    // Per entry, per scalar shape function, per quadrature point:
    std::vector<Tensor<1, dim>> gradients; // 1/m
    // Per entry: its Hessians [1/m^2] (scalar function, quadrature point), or none yet.
    mutable std::vector<std::vector<Tensor<2, dim>>> hessians;
    // Per entry, per quadrature point:
    std::vector<double>                      JxW_values; // m^dim
    std::vector<Point<dim>>                  points;     // m, reference coordinates
    std::vector<DerivativeForm<1, dim, dim>> inverse_jacobians;
  };
} // namespace aortic::internal
