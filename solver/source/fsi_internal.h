// What the parts of the FSI problem share and the class's users need not see: the AD number
// type of the Jacobian, a point's state and residual, the evaluation of a cell's unknowns,
// the binary pieces of a checkpoint, and the scratch and copy data of the assembly loops.
// Included by the source files of FSIProblem only.
#pragma once

#include <aortic/constitutive.h>
#include <aortic/fsi.h>
#include <aortic/kinematics.h>
#include <aortic/mesh.h>
#include <aortic/tags.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/work_stream.h>
#include <deal.II/differentiation/ad.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <type_traits>

#include <Sacado.hpp>

#include "cell_shapes.h"

// deal.II's tensors know Sacado's dynamic Fad numbers (DFad); the same for the static ones
// (SFad): a scalar, whose products with double, int and itself are SFad again, not the
// expression templates of Sacado.
DEAL_II_NAMESPACE_OPEN
template <typename T, int N>
struct EnableIfScalar<Sacado::Fad::SFad<T, N>>
{
  using type = Sacado::Fad::SFad<T, N>;
};
namespace internal
{
  template <typename T, int N, typename U>
  struct ProductTypeImpl<Sacado::Fad::SFad<T, N>, U>
  {
    using type = Sacado::Fad::SFad<T, N>;
  };
  template <typename T, int N, typename U>
  struct ProductTypeImpl<U, Sacado::Fad::SFad<T, N>>
  {
    using type = Sacado::Fad::SFad<T, N>;
  };
  template <typename T, int N>
  struct ProductTypeImpl<Sacado::Fad::SFad<T, N>, Sacado::Fad::SFad<T, N>>
  {
    using type = Sacado::Fad::SFad<T, N>;
  };
} // namespace internal
DEAL_II_NAMESPACE_CLOSE

namespace aortic
{
  using namespace dealii;
  using namespace constitutive;

  namespace internal
  {
    // Forward-mode AD (Sacado) for the exact cell Jacobian: the derivative count fixed at
    // compile time for the default element (Q2^dim x Q2^dim x P1disc: 39 DoFs per cell in
    // 2D, 166 in 3D), whose derivative arrays live on the stack (no allocation per
    // operation, the compiler unrolls their loops); a run-time count for other degrees.
    using ADNumber = Sacado::Fad::DFad<double>;
    template <int dim>
    constexpr unsigned int q2_cell_dofs = dim == 2 ? 39 : 166;
    template <int dim>
    using StaticADNumber = Sacado::Fad::SFad<double, q2_cell_dofs<dim>>;

    /** Values and reference gradients of (v, u, p) at one point. */
    template <int dim, typename Number>
    struct PointState
    {
      Tensor<1, dim, Number> v, u;
      Tensor<2, dim, Number> grad_v, grad_u; // grad[i][j] = d(.)_i / dX_j
      Number                 p = Number(0.);
    };

    // The terms of the weak form at one quadrature point, sorted by the test function they
    // multiply: R_v = M_v . psi_v + P_v : grad psi_v, R_u likewise, R_p = M_p psi_p.
    template <int dim, typename Number>
    struct PointResidual
    {
      Tensor<1, dim, Number> M_v, M_u;
      Tensor<2, dim, Number> P_v, P_u;
      Number                 M_p = Number(0.);
    };

    /** The coefficients of one cell's terms. */
    struct CellCoefficients
    {
      double dt;       // s, the step (unused when steady)
      double th;       // 1, the implicit weight theta (1 for forces)
      double rho_f;    // kg/m^3
      double rho_nu;   // Pa s, rho_f nu_f
      double rho_s;    // kg/m^3
      double mu_s;     // Pa
      double lambda_s; // Pa
      double kappa_s;  // Pa/m^2, the solid's foundation stiffness
      double eta_s;    // Pa s/m^2, its foundation damping
      double alpha_K;  // this cell's mesh-motion coefficient [alpha_u]
      bool   transient;
      bool   jacobian_stiffening;      // the J^-1 factor of the mesh motion
      bool   motion_at_lobatto_points; // the mesh motion at the Gauss-Lobatto points instead
      bool   supg;                     // Fluid/Convection stabilization = SUPG
      double nu;                       // m^2/s, nu_f
      double degree;                   // 1, the velocity's polynomial degree k
    };

    /** The old time level at one quadrature point: what every residual and Jacobian of a
     *  step reads of it, computed once per step and cell (OldLevel) instead of in each of
     *  them. Fluid cells fill all of it, solid cells v, u, J, F_inv and P. */
    template <int dim>
    struct OldPoint
    {
      Tensor<1, dim> v;        // m/s
      Tensor<1, dim> u;        // m
      double         J = 1.;   // 1, det F_old
      Tensor<2, dim> F_inv;    // 1, F_old^-1
      Tensor<2, dim> grad_x_v; // 1/s, grad_X v_old F_old^-1
      Tensor<1, dim> conv;     // Pa/m, rho_f J_old (grad_x v_old) v_old
      Tensor<2, dim> P;        // Pa, the viscous Piola stress (fluid) or the SVK one (solid)
      Tensor<1, dim> visc;     // 1/(m s), div_x 2 eps(v_old) (SUPG only)
    };

    /** A cell's old level and what it was computed from: it is valid while the cell's old
     *  coefficients, its kind (fluid or solid) and SUPG are those it holds, so that a changed
     *  old state (a new step, a restart, a step retried at another size, a conversion) can
     *  never be read stale. */
    template <int dim>
    struct OldLevel
    {
      std::vector<double>         old_local; // the cell's old coefficients it was made from
      bool                        fluid = false;
      bool                        supg  = false; // visc computed (SUPG's second derivatives)
      std::vector<OldPoint<dim>> points;    // one per quadrature point
    };

    /** The vector component (v: 0..dim-1, u: dim..2dim-1, p: 2dim) of each of a cell's
     *  DoFs, as the point evaluations below read them. */
    template <int dim>
    std::vector<unsigned int>
    dof_components(const FiniteElement<dim> &fe)
    {
      std::vector<unsigned int> component(fe.n_dofs_per_cell());
      for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
        component[i] = fe.system_to_component_index(i).first;
      return component;
    }

    // grad u at point q of @p fe_values from the cell's coefficients @p local: the displacement
    // alone, for the det F check and the mesh-motion term at the Gauss-Lobatto points.
    template <typename Values, typename Number, int dim = int(Values::dimension)>
    Tensor<2, dim, Number>
    displacement_gradient(const Values &fe_values, const unsigned int q,
                          const std::vector<unsigned int> &component,
                          const std::vector<Number>       &local)
    {
      Tensor<2, dim, Number> grad_u;
      if constexpr (std::is_same_v<Values, typename CellShapes<dim>::View>)
        {
          for (unsigned int c = 0; c < dim; ++c)
            for (unsigned int m = fe_values.component_begin(dim + c);
                 m < fe_values.component_end(dim + c); ++m)
              {
                const Tensor<1, dim> &g = fe_values.scalar_grad(fe_values.entry_scalar(m), q);
                const Number         &x = local[fe_values.entry_dof(m)];
                for (unsigned int j = 0; j < dim; ++j)
                  grad_u[c][j] += x * g[j];
              }
          return grad_u;
        }
      for (unsigned int i = 0; i < local.size(); ++i)
        if (component[i] >= dim && component[i] < 2 * dim)
          {
            const Tensor<1, dim> g = fe_values.shape_grad(i, q);
            for (unsigned int j = 0; j < dim; ++j)
              grad_u[component[i] - dim][j] += local[i] * g[j];
          }
      return grad_u;
    }

    template <int dim, typename Number, typename Values>
    void
    evaluate_state(const Values &fe_values, const unsigned int q,
                   const std::vector<unsigned int> &component, const std::vector<Number> &local,
                   PointState<dim, Number> &s)
    {
      s = PointState<dim, Number>();
      if constexpr (std::is_same_v<Values, typename CellShapes<dim>::View>)
        {
          // Component by component: v, u (value and gradient), then p.
          for (unsigned int c = 0; c < 2 * dim; ++c)
            {
              Tensor<1, dim, Number> &value = c < dim ? s.v : s.u;
              Tensor<2, dim, Number> &grad  = c < dim ? s.grad_v : s.grad_u;
              const unsigned int      a     = c < dim ? c : c - dim;
              Number                  val   = Number(0.);
              Tensor<1, dim, Number>  g_sum;
              for (unsigned int m = fe_values.component_begin(c); m < fe_values.component_end(c);
                   ++m)
                {
                  const unsigned int    k = fe_values.entry_scalar(m);
                  const Number         &x = local[fe_values.entry_dof(m)];
                  const Tensor<1, dim> &g = fe_values.scalar_grad(k, q);
                  val += x * fe_values.scalar_value(k, q);
                  for (unsigned int j = 0; j < dim; ++j)
                    g_sum[j] += x * g[j];
                }
              value[a] = val;
              grad[a]  = g_sum;
            }
          for (unsigned int m = fe_values.component_begin(2 * dim);
               m < fe_values.component_end(2 * dim); ++m)
            s.p += local[fe_values.entry_dof(m)] * fe_values.scalar_value(fe_values.entry_scalar(m), q);
          return;
        }
      for (unsigned int i = 0; i < local.size(); ++i)
        {
          const unsigned int c = component[i];
          if (c < dim)
            {
              s.v[c] += local[i] * fe_values.shape_value(i, q);
              const Tensor<1, dim> g = fe_values.shape_grad(i, q);
              for (unsigned int j = 0; j < dim; ++j)
                s.grad_v[c][j] += local[i] * g[j];
            }
          else if (c < 2 * dim)
            {
              s.u[c - dim] += local[i] * fe_values.shape_value(i, q);
              const Tensor<1, dim> g = fe_values.shape_grad(i, q);
              for (unsigned int j = 0; j < dim; ++j)
                s.grad_u[c - dim][j] += local[i] * g[j];
            }
          else
            s.p += local[i] * fe_values.shape_value(i, q);
        }
    }

    /** evaluate_state for a cell's linearization, where each local coefficient is the
     *  independent variable of its own index (local[i] = Number(n, i, values[i])): the
     *  values from the doubles @p values, and each derivative by coefficient i set to the
     *  shape function i's value or gradient, instead of summed over all n coefficients'
     *  n-long derivative arrays. Equal to the last bit to evaluate_state on those numbers. */
    template <int dim, typename Number, typename Values>
    void
    evaluate_seeded_state(const Values &fe_values, const unsigned int q,
                          const std::vector<unsigned int> &component,
                          const std::vector<double> &values, PointState<dim, Number> &s)
    {
      PointState<dim, double> d;
      evaluate_state(fe_values, q, component, values, d);
      const unsigned int n = values.size();
      for (unsigned int a = 0; a < dim; ++a)
        {
          s.v[a] = Number(n, d.v[a]);
          s.u[a] = Number(n, d.u[a]);
          for (unsigned int b = 0; b < dim; ++b)
            {
              s.grad_v[a][b] = Number(n, d.grad_v[a][b]);
              s.grad_u[a][b] = Number(n, d.grad_u[a][b]);
            }
        }
      s.p = Number(n, d.p);
      for (unsigned int i = 0; i < n; ++i)
        {
          const unsigned int c = component[i];
          if (c < 2 * dim)
            {
              const bool         is_v = c < dim;
              const unsigned int a    = is_v ? c : c - dim;
              (is_v ? s.v : s.u)[a].fastAccessDx(i) = fe_values.shape_value(i, q);
              const Tensor<1, dim> &g = fe_values.shape_grad(i, q);
              for (unsigned int b = 0; b < dim; ++b)
                (is_v ? s.grad_v : s.grad_u)[a][b].fastAccessDx(i) = g[b];
            }
          else
            s.p.fastAccessDx(i) = fe_values.shape_value(i, q);
        }
    }

    /** What the strong residual of the momentum equation needs beyond a point's state (the
     *  SUPG stabilisation): the second reference derivatives of v and u,
     *  hess[i][j][l] = d^2(.)_i / dX_j dX_l, and the pressure's reference gradient. */
    template <int dim, typename Number>
    struct PointSecondDerivatives
    {
      Tensor<3, dim, Number> hess_v, hess_u;
      Tensor<1, dim, Number> grad_p;
    };

    template <int dim, typename Number, typename Values>
    void
    evaluate_second_derivatives(const Values &fe_values, const unsigned int q,
                                const std::vector<unsigned int> &component,
                                const std::vector<Number> &local, PointSecondDerivatives<dim, Number> &s)
    {
      s = PointSecondDerivatives<dim, Number>();
      for (unsigned int i = 0; i < local.size(); ++i)
        {
          const unsigned int c = component[i];
          if (c < 2 * dim)
            {
              const Tensor<2, dim> h = fe_values.shape_hessian(i, q);
              Tensor<3, dim, Number> &target = c < dim ? s.hess_v : s.hess_u;
              const unsigned int       row    = c < dim ? c : c - dim;
              for (unsigned int j = 0; j < dim; ++j)
                for (unsigned int l = 0; l < dim; ++l)
                  target[row][j][l] += local[i] * h[j][l];
            }
          else
            {
              const Tensor<1, dim> g = fe_values.shape_grad(i, q);
              for (unsigned int j = 0; j < dim; ++j)
                s.grad_p[j] += local[i] * g[j];
            }
        }
    }

    /** evaluate_second_derivatives for a cell's linearization (see evaluate_seeded_state). */
    template <int dim, typename Number, typename Values>
    void
    evaluate_seeded_second_derivatives(const Values &fe_values, const unsigned int q,
                                       const std::vector<unsigned int> &component,
                                       const std::vector<double>       &values,
                                       PointSecondDerivatives<dim, Number> &s)
    {
      PointSecondDerivatives<dim, double> d;
      evaluate_second_derivatives(fe_values, q, component, values, d);
      const unsigned int n = values.size();
      for (unsigned int a = 0; a < dim; ++a)
        {
          s.grad_p[a] = Number(n, d.grad_p[a]);
          for (unsigned int b = 0; b < dim; ++b)
            for (unsigned int l = 0; l < dim; ++l)
              {
                s.hess_v[a][b][l] = Number(n, d.hess_v[a][b][l]);
                s.hess_u[a][b][l] = Number(n, d.hess_u[a][b][l]);
              }
        }
      for (unsigned int i = 0; i < n; ++i)
        {
          const unsigned int c = component[i];
          if (c < 2 * dim)
            {
              const Tensor<2, dim> &h      = fe_values.shape_hessian(i, q);
              auto                 &target = c < dim ? s.hess_v : s.hess_u;
              const unsigned int    row    = c < dim ? c : c - dim;
              for (unsigned int j = 0; j < dim; ++j)
                for (unsigned int l = 0; l < dim; ++l)
                  target[row][j][l].fastAccessDx(i) = h[j][l];
            }
          else
            {
              const Tensor<1, dim> &g = fe_values.shape_grad(i, q);
              for (unsigned int j = 0; j < dim; ++j)
                s.grad_p[j].fastAccessDx(i) = g[j];
            }
        }
    }

    // One parsed vector expression of x,y,(z),t with the user constants.
    template <int dim>
    std::unique_ptr<FunctionParser<dim>>
    make_parser(const std::vector<std::string> &components, const unsigned int n_components,
                const unsigned int first, const std::map<std::string, double> &constants)
    {
      std::vector<std::string> expr(n_components, "0");
      for (unsigned int c = 0; c < components.size(); ++c)
        expr[first + c] = components[c];
      auto f = std::make_unique<FunctionParser<dim>>(n_components);
      f->initialize(dim == 2 ? "x,y,t" : "x,y,z,t", expr, constants, true);
      return f;
    }

    // Whether an expression of make_parser may vary in place or time: it names x, y, z or t,
    // or calls the parser's random numbers. Otherwise its value is a constant.
    inline bool
    varies(const std::vector<std::string> &components)
    {
      for (const std::string &expression : components)
        for (std::size_t i = 0; i < expression.size();)
          if (std::isalpha(static_cast<unsigned char>(expression[i])) || expression[i] == '_')
            {
              std::size_t end = i;
              while (end < expression.size() &&
                     (std::isalnum(static_cast<unsigned char>(expression[end])) ||
                      expression[end] == '_'))
                ++end;
              const std::string name = expression.substr(i, end - i);
              if (name == "x" || name == "y" || name == "z" || name == "t" || name == "rand" ||
                  name == "rand_seed")
                return true;
              i = end;
            }
          else
            ++i;
      return false;
    }

    inline std::string
    format_point(const Point<2> &p)
    {
      std::ostringstream s;
      s << "(" << p[0] << ", " << p[1] << ") m";
      return s.str();
    }
    inline std::string
    format_point(const Point<3> &p)
    {
      std::ostringstream s;
      s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ") m";
      return s.str();
    }

    // Binary pieces of a checkpoint's small part (CheckpointFile): a length-prefixed string.
    inline void
    put_string(std::ostream &out, const std::string &text)
    {
      const std::uint64_t n = text.size();
      out.write(reinterpret_cast<const char *>(&n), sizeof n);
      out.write(text.data(), n);
    }
    inline std::string
    get_string(std::istream &in)
    {
      std::uint64_t n = 0;
      in.read(reinterpret_cast<char *>(&n), sizeof n);
      if (!in || n > (std::uint64_t(1) << 32))
        throw std::runtime_error("the checkpoint is truncated");
      std::string text(n, '\0');
      in.read(text.data(), n);
      return text;
    }
    // A length-prefixed list of numbers (the Windkessel pressures), its length checked.
    inline void
    put_doubles(std::ostream &out, const std::vector<double> &v)
    {
      const std::uint64_t n = v.size();
      out.write(reinterpret_cast<const char *>(&n), sizeof n);
      out.write(reinterpret_cast<const char *>(v.data()), n * sizeof(double));
    }
    inline void
    get_doubles(std::istream &in, std::vector<double> &v, const std::string &what)
    {
      std::uint64_t n = 0;
      in.read(reinterpret_cast<char *>(&n), sizeof n);
      if (!in || n != v.size())
        throw std::runtime_error("the checkpoint has " + std::to_string(n) + " " + what +
                                 ", this run has " + std::to_string(v.size()));
      in.read(reinterpret_cast<char *>(v.data()), n * sizeof(double));
    }

    // What a checkpoint file begins with; a new layout gets a new number.
    inline const std::string checkpoint_magic = "aortic_solver checkpoint 8";

    // The leading part of a checkpoint, after its magic (the state that follows is run()'s):
    // the parameters it was written with (restart_fingerprint), the step it was written
    // after, the largest step residual so far and the last step's size [s].
    struct CheckpointHeader
    {
      std::string   fingerprint;
      std::uint64_t step                  = 0;
      double        time                  = 0.; // s, of the state
      double        largest_step_residual = 0.;
      double        last_step_size        = 0.;
    };
    inline void
    put_checkpoint_header(std::ostream &out, const CheckpointHeader &h)
    {
      put_string(out, checkpoint_magic);
      put_string(out, h.fingerprint);
      out.write(reinterpret_cast<const char *>(&h.step), sizeof h.step);
      out.write(reinterpret_cast<const char *>(&h.time), sizeof(double));
      out.write(reinterpret_cast<const char *>(&h.largest_step_residual), sizeof(double));
      out.write(reinterpret_cast<const char *>(&h.last_step_size), sizeof(double));
    }
    inline CheckpointHeader
    get_checkpoint_header(std::istream &in)
    {
      if (get_string(in) != checkpoint_magic)
        throw std::runtime_error("not a checkpoint of this version of the solver");
      CheckpointHeader h;
      h.fingerprint = get_string(in);
      in.read(reinterpret_cast<char *>(&h.step), sizeof h.step);
      in.read(reinterpret_cast<char *>(&h.time), sizeof(double));
      in.read(reinterpret_cast<char *>(&h.largest_step_residual), sizeof(double));
      in.read(reinterpret_cast<char *>(&h.last_step_size), sizeof(double));
      if (!in)
        throw std::runtime_error("the checkpoint is truncated");
      return h;
    }

    // A parameter fingerprint (restart_fingerprint) as entry -> value, e.g.
    // "Time/Time step" -> "0.001".
    inline std::map<std::string, std::string>
    fingerprint_entries(const std::string &fingerprint)
    {
      std::map<std::string, std::string> entries;
      std::istringstream                 lines(fingerprint);
      std::string                        line;
      while (std::getline(lines, line))
        if (const auto eq = line.find(" = "); eq != std::string::npos)
          entries[line.substr(0, eq)] = line.substr(eq + 3);
      return entries;
    }
  } // namespace internal
  using namespace internal;

  // ------------------------------------------------------------------ scratch / copy data

  template <int dim>
  struct FSIProblem<dim>::ScratchData
  {
    /** @p supg: the SUPG term is assembled on fluid cells (the old level then holds the
     *  viscous term's divergence, from the second derivatives the cell shapes hold). */
    ScratchData(const Mapping<dim> &mapping, const FiniteElement<dim> &fe,
                const Quadrature<dim - 1> &face_quad, const bool supg)
      : fe_face_values(mapping, fe, face_quad,
                       update_values | update_gradients | update_quadrature_points |
                         update_JxW_values | update_normal_vectors)
      , supg(supg)
      , component(dof_components(fe))
      , old_local(fe.n_dofs_per_cell())
      , local(fe.n_dofs_per_cell())
    {
      if (supg) // at the cell quadrature of the assembly and of CellShapes
        fe_values_hessians.emplace(mapping, fe, QGauss<dim>(fe.degree + 1), update_hessians);
    }
    ScratchData(const ScratchData &o)
      : ScratchData(o.fe_face_values.get_mapping(), o.fe_face_values.get_fe(),
                    o.fe_face_values.get_quadrature(), o.supg)
    {}

    /** The current cell's shape functions at the cell quadrature (set by begin_cell). */
    const typename CellShapes<dim>::View &
    values() const
    {
      return cell_values;
    }

    typename CellShapes<dim>::View cell_values;
    typename CellShapes<dim>::View det_F_values;  // at the Gauss-Lobatto det F samples
    // Computes a fluid cell's Hessians the first time SUPG needs them (CellShapes).
    std::optional<FEValues<dim>> fe_values_hessians;
    typename CellShapes<dim>::View motion_values; // Gauss-Lobatto, for Mesh motion/Quadrature
    FEFaceValues<dim>              fe_face_values;
    bool                           supg;
    std::vector<unsigned int> component;
    std::vector<double>       old_local;
    std::vector<double>       local, R; // the residual's cell coefficients and cell vector
    // Set by the Jacobian's assembly: the AD coefficients cell_residual gets are the cell's
    // independent variables, of the values in local (evaluate_seeded_state).
    bool seeded = false;
    // Set per cell by the caller of cell_residual.
    typename DoFHandler<dim>::active_cell_iterator cell;
    bool                                           fluid = true;
    // Factor of alpha_u from the cell's reference size (Mesh motion/Cell size stiffening).
    double motion_stiffness = 1.;
    // Smallest J at the det F sample points of this cell and where (filled by cell_min_J).
    double     min_J = std::numeric_limits<double>::max();
    Point<dim> min_J_point;
  };

  template <int dim>
  struct FSIProblem<dim>::CopyData
  {
    FullMatrix<double>                   matrix;
    Vector<double>                       vector;
    std::vector<types::global_dof_index> dofs;
    double                               min_J = std::numeric_limits<double>::max();
    Point<dim>                           min_J_point;
  };

} // namespace aortic
