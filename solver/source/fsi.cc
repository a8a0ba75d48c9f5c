// The monolithic ALE FSI problem: assembly, Newton, functionals, output.
//
// Notation: reference coordinates X, F = I + grad u, J = det F. Fluid cells carry
// ALE Navier-Stokes plus harmonic mesh motion, solid cells St. Venant-Kirchhoff in mixed
// v-u form with the pressure pinned to zero. All integrals are over the reference domain.
#include <aortic/fsi.h>
#include <aortic/kinematics.h>
#include <aortic/mesh.h>
#include <aortic/tags.h>

#include <deal.II/base/function_parser.h>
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
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace aortic
{
  using namespace dealii;

  namespace
  {
    using ADHelper =
      Differentiation::AD::ResidualLinearization<Differentiation::AD::NumberTypes::sacado_dfad,
                                                 double>;
    using ADNumber = typename ADHelper::ad_type;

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

    // ---- Kinematics and constitutive laws, written once for double and AD numbers ----

    template <int dim, typename Number>
    Tensor<2, dim, Number>
    deformation_gradient(const Tensor<2, dim, Number> &grad_u)
    {
      Tensor<2, dim, Number> F = grad_u;
      for (unsigned int d = 0; d < dim; ++d)
        F[d][d] += 1.;
      return F;
    }

    /**
     * Fluid Cauchy stress pulled back to the reference configuration (first Piola-Kirchhoff
     * form): J sigma_f F^-T, sigma_f = -p I + rho nu (grad v F^-1 + F^-T grad v^T) [Pa].
     */
    template <int dim, typename Number>
    Tensor<2, dim, Number>
    fluid_piola_stress(const Tensor<2, dim, Number> &F, const Number &J,
                       const Tensor<2, dim, Number> &F_inv, const Tensor<2, dim, Number> &grad_v,
                       const Number &p, const double rho_nu, const bool with_pressure)
    {
      const Tensor<2, dim, Number> F_inv_T   = transpose(F_inv);
      const Tensor<2, dim, Number> grad_x_v  = grad_v * F_inv; // spatial velocity gradient
      Tensor<2, dim, Number>       sigma     = rho_nu * (grad_x_v + transpose(grad_x_v));
      if (with_pressure)
        for (unsigned int d = 0; d < dim; ++d)
          sigma[d][d] -= p;
      (void)F;
      return J * sigma * F_inv_T;
    }

    /** St. Venant-Kirchhoff first Piola-Kirchhoff stress F Sigma, Sigma = 2 mu E + lambda tr E I. */
    template <int dim, typename Number>
    Tensor<2, dim, Number>
    svk_piola_stress(const Tensor<2, dim, Number> &F, const double mu, const double lambda)
    {
      Tensor<2, dim, Number> E = 0.5 * (transpose(F) * F);
      for (unsigned int d = 0; d < dim; ++d)
        E[d][d] -= 0.5;
      Number trace_E = trace(E);
      Tensor<2, dim, Number> S = 2. * mu * E;
      for (unsigned int d = 0; d < dim; ++d)
        S[d][d] += lambda * trace_E;
      return F * S;
    }

    // grad u at point q of @p fe_values from the cell's coefficients @p local: the displacement
    // alone, for the det F check and the mesh-motion term at the Gauss-Lobatto points.
    template <int dim, typename Number>
    Tensor<2, dim, Number>
    displacement_gradient(const FEValuesBase<dim> &fe_values, const unsigned int q,
                          const std::vector<unsigned int> &component,
                          const std::vector<Number>       &local)
    {
      Tensor<2, dim, Number> grad_u;
      for (unsigned int i = 0; i < local.size(); ++i)
        if (component[i] >= dim && component[i] < 2 * dim)
          {
            const Tensor<1, dim> g = fe_values.shape_grad(i, q);
            for (unsigned int j = 0; j < dim; ++j)
              grad_u[component[i] - dim][j] += local[i] * g[j];
          }
      return grad_u;
    }

    template <int dim, typename Number>
    void
    evaluate_state(const FEValuesBase<dim> &fe_values, const unsigned int q,
                   const std::vector<unsigned int> &component, const std::vector<Number> &local,
                   PointState<dim, Number> &s)
    {
      s = PointState<dim, Number>();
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

    std::string
    format_point(const Point<2> &p)
    {
      std::ostringstream s;
      s << "(" << p[0] << ", " << p[1] << ") m";
      return s.str();
    }
    std::string
    format_point(const Point<3> &p)
    {
      std::ostringstream s;
      s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ") m";
      return s.str();
    }

    // Binary pieces of a checkpoint: a length-prefixed string, a length-checked vector.
    void
    put_string(std::ostream &out, const std::string &text)
    {
      const std::uint64_t n = text.size();
      out.write(reinterpret_cast<const char *>(&n), sizeof n);
      out.write(text.data(), n);
    }
    std::string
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
    void
    put_vector(std::ostream &out, const Vector<double> &v)
    {
      const std::uint64_t n = v.size();
      out.write(reinterpret_cast<const char *>(&n), sizeof n);
      out.write(reinterpret_cast<const char *>(v.begin()), n * sizeof(double));
    }
    void
    get_vector(std::istream &in, Vector<double> &v)
    {
      std::uint64_t n = 0;
      in.read(reinterpret_cast<char *>(&n), sizeof n);
      if (!in || n != v.size())
        throw std::runtime_error("the checkpoint has " + std::to_string(n) +
                                 " unknowns, this mesh and element have " +
                                 std::to_string(v.size()));
      in.read(reinterpret_cast<char *>(v.begin()), n * sizeof(double));
    }

    // What a checkpoint file begins with; a new layout gets a new number.
    const std::string checkpoint_magic = "aortic_solver checkpoint 2";

    // The leading part of a checkpoint, after its magic (the state that follows is run()'s):
    // the parameters it was written with (restart_fingerprint), the step it was written
    // after, the largest step residual so far and the last step's size [s].
    struct CheckpointHeader
    {
      std::string   fingerprint;
      std::uint64_t step                  = 0;
      double        largest_step_residual = 0.;
      double        last_step_size        = 0.;
    };
    void
    put_checkpoint_header(std::ostream &out, const CheckpointHeader &h)
    {
      put_string(out, checkpoint_magic);
      put_string(out, h.fingerprint);
      out.write(reinterpret_cast<const char *>(&h.step), sizeof h.step);
      out.write(reinterpret_cast<const char *>(&h.largest_step_residual), sizeof(double));
      out.write(reinterpret_cast<const char *>(&h.last_step_size), sizeof(double));
    }
    CheckpointHeader
    get_checkpoint_header(std::istream &in)
    {
      if (get_string(in) != checkpoint_magic)
        throw std::runtime_error("not a checkpoint of this version of the solver");
      CheckpointHeader h;
      h.fingerprint = get_string(in);
      in.read(reinterpret_cast<char *>(&h.step), sizeof h.step);
      in.read(reinterpret_cast<char *>(&h.largest_step_residual), sizeof(double));
      in.read(reinterpret_cast<char *>(&h.last_step_size), sizeof(double));
      if (!in)
        throw std::runtime_error("the checkpoint is truncated");
      return h;
    }

    // A parameter fingerprint (restart_fingerprint) as entry -> value, e.g.
    // "Time/Time step" -> "0.001".
    std::map<std::string, std::string>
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
  } // namespace

  // ------------------------------------------------------------------ scratch / copy data

  template <int dim>
  struct FSIProblem<dim>::ScratchData
  {
    ScratchData(const Mapping<dim> &mapping, const FiniteElement<dim> &fe,
                const Quadrature<dim> &quad, const Quadrature<dim - 1> &face_quad)
      : fe_values(mapping, fe, quad,
                  update_values | update_gradients | update_quadrature_points |
                    update_JxW_values)
      , fe_face_values(mapping, fe, face_quad,
                       update_values | update_gradients | update_quadrature_points |
                         update_JxW_values | update_normal_vectors)
      , fe_values_J(mapping, fe, det_F_sample_points<dim>(fe.degree),
                    update_gradients | update_quadrature_points)
      , fe_values_motion(mapping, fe, QGaussLobatto<dim>(fe.degree + 2),
                         update_gradients | update_JxW_values)
      , component(fe.n_dofs_per_cell())
      , old_local(fe.n_dofs_per_cell())
    {
      for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
        component[i] = fe.system_to_component_index(i).first;
    }
    ScratchData(const ScratchData &o)
      : fe_values(o.fe_values.get_mapping(), o.fe_values.get_fe(), o.fe_values.get_quadrature(),
                  o.fe_values.get_update_flags())
      , fe_face_values(o.fe_face_values.get_mapping(), o.fe_face_values.get_fe(),
                       o.fe_face_values.get_quadrature(), o.fe_face_values.get_update_flags())
      , fe_values_J(o.fe_values_J.get_mapping(), o.fe_values_J.get_fe(),
                    o.fe_values_J.get_quadrature(), o.fe_values_J.get_update_flags())
      , fe_values_motion(o.fe_values_motion.get_mapping(), o.fe_values_motion.get_fe(),
                         o.fe_values_motion.get_quadrature(), o.fe_values_motion.get_update_flags())
      , component(o.component)
      , old_local(o.old_local)
    {}

    FEValues<dim>             fe_values;
    FEFaceValues<dim>         fe_face_values;
    FEValues<dim>             fe_values_J; // at the det F sample points
    FEValues<dim>             fe_values_motion; // Gauss-Lobatto, for Mesh motion/Quadrature
    std::vector<unsigned int> component;
    std::vector<double>       old_local;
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

  // ------------------------------------------------------------------ construction

  template <int dim>
  FSIProblem<dim>::FSIProblem(const parameters::All &prm_in)
    : prm(prm_in)
    , fe(FE_Q<dim>(prm_in.fe.degree), dim, FE_Q<dim>(prm_in.fe.degree), dim,
         FE_DGP<dim>(prm_in.fe.degree - 1), 1)
    , mapping(prm_in.fe.mapping_degree)
    , dof_handler(triangulation)
    , timer(std::cout, TimerOutput::never, TimerOutput::wall_times)
    , direct_control(1, 0)
  {
    fluid_materials.insert(prm.fluid.material_ids.begin(), prm.fluid.material_ids.end());
    solid_materials.insert(prm.solid.material_ids.begin(), prm.solid.material_ids.end());
    inactive_materials.insert(prm.inactive.material_ids.begin(), prm.inactive.material_ids.end());
    MultithreadInfo::set_thread_limit(prm.output.threads);
    cell_states.set_zones(prm.rupture, prm.bc.constants); // rupture branch
    for (unsigned int level = 0; level < 2; ++level)
      {
        body_force[0][level] = make_parser<dim>(prm.fluid.body_force, dim, 0, prm.bc.constants);
        body_force[1][level] = make_parser<dim>(prm.solid.body_force, dim, 0, prm.bc.constants);
      }
  }

  template <int dim>
  FSIProblem<dim>::~FSIProblem()
  {
    dof_handler.clear();
  }

  template <int dim>
  void
  FSIProblem<dim>::read_mesh()
  {
    TimerOutput::Scope t(timer, "mesh read");
    aortic::read_mesh<dim>(prm.mesh.file, triangulation);
  }

  template <int dim>
  void
  FSIProblem<dim>::setup()
  {
    TimerOutput::Scope t(timer, "setup");
    // --- the parameters must describe this mesh ---
    const MeshCensus census = take_census(triangulation);
    for (const auto &[m, n] : census.cells_per_material)
      if (!is_fluid(m) && solid_materials.count(m) == 0 && is_active(m))
        throw ParameterError("Fluid/Material ids, Solid/Material ids",
                             "the mesh has " + std::to_string(n) + " cells of material " +
                               material_name(m) + " (id " + std::to_string(m) +
                               ") that neither list classifies");
    auto require_material = [&](const types::material_id m, const std::string &entry) {
      if (census.cells_per_material.count(m) == 0)
        throw ParameterError(entry, "material " + material_name(m) + " (id " +
                                      std::to_string(m) + ") does not occur in the mesh");
    };
    auto require_boundary = [&](const types::boundary_id b, const std::string &entry) {
      if (census.faces_per_boundary.count(b) == 0)
        throw ParameterError(entry, "boundary " + boundary_name(b) + " (id " + std::to_string(b) +
                                      ") does not occur in the mesh");
    };
    for (const auto m : prm.output.force_materials)
      require_material(m, "Output/Force materials");
    for (const auto &be : prm.bc.velocity)
      require_boundary(be.boundary_id, "Boundary conditions/Velocity");
    for (const auto &be : prm.bc.displacement)
      require_boundary(be.boundary_id, "Boundary conditions/Displacement");
    for (const auto b : prm.bc.do_nothing)
      require_boundary(b, "Boundary conditions/Do-nothing outflow");
    for (const auto b : prm.output.force_boundaries)
      require_boundary(b, "Output/Force boundaries");
    for (const auto b : prm.mesh.spherical_manifold_boundaries)
      require_boundary(b, "Mesh/Spherical manifold boundaries");
    cell_states.check_against_mesh(census); // rupture branch

    // --- curved boundaries: faces on the cylinder follow a circle, also under refinement ---
    if (!prm.mesh.spherical_manifold_boundaries.empty())
      {
        Point<dim> center;
        for (unsigned int d = 0; d < dim; ++d)
          center[d] = prm.mesh.spherical_manifold_center[d];
        const std::set<types::boundary_id> curved(prm.mesh.spherical_manifold_boundaries.begin(),
                                                  prm.mesh.spherical_manifold_boundaries.end());
        for (const auto &cell : triangulation.active_cell_iterators())
          for (const auto &face : cell->face_iterators())
            if (face->at_boundary() && curved.count(face->boundary_id()))
              face->set_all_manifold_ids(1);
        triangulation.set_manifold(1, SphericalManifold<dim>(center));
      }
    if (prm.mesh.global_refinements > 0)
      triangulation.refine_global(prm.mesh.global_refinements);

    // Every probe point must lie in the mesh (the reference configuration), or each step's
    // point evaluation would fail after all the work before it.
    for (const auto &pp : prm.output.probe_points)
      {
        Point<dim> X;
        for (unsigned int d = 0; d < dim; ++d)
          X[d] = pp[d];
        bool inside = false;
        try
          {
            inside = GridTools::find_active_cell_around_point(mapping, triangulation, X).first.state() ==
                     IteratorState::valid;
          }
        catch (const std::exception &)
          {} // deal.II's "point not found"
        if (!inside)
          {
            const BoundingBox<dim> box = GridTools::compute_bounding_box(triangulation);
            std::ostringstream     msg;
            msg << "the point " << format_point(X) << " lies in no cell of the mesh, which spans "
                << format_point(box.get_boundary_points().first) << " to "
                << format_point(box.get_boundary_points().second)
                << " (holes, such as a rigid obstacle's, have no cells)";
            throw ParameterError("Output/Probe points", msg.str());
          }
      }

    // rupture branch: the per-cell state starts from the material ids
    cell_states.initialize(triangulation, [this](const types::material_id m) { return is_fluid(m); });
    smallest_cell_measure = std::numeric_limits<double>::max();
    for (const auto &cell : triangulation.active_cell_iterators())
      smallest_cell_measure = std::min(smallest_cell_measure, cell->measure());
    dof_handler.distribute_dofs(fe);
    solution.reinit(dof_handler.n_dofs());
    old_solution.reinit(dof_handler.n_dofs());
    make_constraints();

    DynamicSparsityPattern dsp(dof_handler.n_dofs());
    DoFTools::make_sparsity_pattern(dof_handler, dsp, zero_constraints, false);
    if (prm.linear_solver.solver == "UMFPACK")
      {
        sparsity_pattern.copy_from(dsp);
        umfpack_matrix.reinit(sparsity_pattern);
      }
    else
      trilinos_matrix.reinit(dsp);
    have_factorization = false;
  }

  template <int dim>
  void
  FSIProblem<dim>::make_constraints()
  {
    // Homogeneous constraints for Newton updates: Dirichlet data are put into the state
    // itself by apply_dirichlet(), so every update vanishes on Dirichlet boundaries.
    zero_constraints.clear();
    const FEValuesExtractors::Vector velocity(0), displacement(dim);
    for (const auto &be : prm.bc.velocity)
      VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id,
                                               Functions::ZeroFunction<dim>(2 * dim + 1),
                                               zero_constraints, fe.component_mask(velocity));
    for (const auto &be : prm.bc.displacement)
      VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id,
                                               Functions::ZeroFunction<dim>(2 * dim + 1),
                                               zero_constraints, fe.component_mask(displacement));
    // Inactive cells: their DoFs that no active cell shares are fixed at zero.
    if (!inactive_materials.empty())
      {
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        std::vector<bool>                    in_active(dof_handler.n_dofs(), false);
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (is_active(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (const auto d : dofs)
                in_active[d] = true;
            }
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!is_active(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (const auto d : dofs)
                if (!in_active[d] && !zero_constraints.is_constrained(d))
                  zero_constraints.add_line(d);
            }
      }
    // Rigid solid materials: every velocity and displacement DoF of their cells is zero.
    if (!prm.solid.rigid_material_ids.empty())
      {
        const std::set<types::material_id> rigid(prm.solid.rigid_material_ids.begin(),
                                                 prm.solid.rigid_material_ids.end());
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (rigid.count(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (unsigned int i = 0; i < dofs.size(); ++i)
                if (fe.system_to_component_index(i).first < 2 * dim &&
                    !zero_constraints.is_constrained(dofs[i]))
                  zero_constraints.add_line(dofs[i]);
            }
      }
    zero_constraints.close();
  }

  template <int dim>
  void
  FSIProblem<dim>::apply_dirichlet(Vector<double> &state, const double t) const
  {
    const FEValuesExtractors::Vector velocity(0), displacement(dim);
    std::map<types::global_dof_index, double> values;
    for (const auto &be : prm.bc.velocity)
      {
        auto f = make_parser<dim>(be.components, 2 * dim + 1, 0, prm.bc.constants);
        f->set_time(t);
        VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id, *f, values,
                                                 fe.component_mask(velocity));
      }
    for (const auto &be : prm.bc.displacement)
      {
        auto f = make_parser<dim>(be.components, 2 * dim + 1, dim, prm.bc.constants);
        f->set_time(t);
        VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id, *f, values,
                                                 fe.component_mask(displacement));
      }
    for (const auto &[i, v] : values)
      state[i] = load_factor * v;
    // Rigid materials (and any other homogeneous constraint without boundary data) stay zero.
    for (const auto &line : zero_constraints.get_lines())
      if (values.count(line.index) == 0)
        state[line.index] = 0.;
  }

  template <int dim>
  void
  FSIProblem<dim>::set_time(const double t, const double t_old, const double theta_in)
  {
    time     = t;
    time_old = t_old;
    theta    = theta_in;
    // Body forces at both time levels, set here (serially) so that assembly threads only read.
    for (unsigned int m = 0; m < 2; ++m)
      {
        body_force[m][0]->set_time(t);
        body_force[m][1]->set_time(t_old);
      }
  }

  // ------------------------------------------------------------------ the physics of a cell

  template <int dim>
  template <typename Number>
  void
  FSIProblem<dim>::cell_residual(ScratchData &s, const std::vector<Number> &local,
                                 std::vector<Number> &R, const bool force_mode) const
  {
    const FEValues<dim> &fev       = s.fe_values;
    const unsigned int   n_dofs    = local.size();
    const bool           steady    = prm.time.steady;
    const double         dt        = time - time_old;       // s
    const double         th        = force_mode ? 1. : theta; // implicit weight
    const double         rho_f     = prm.fluid.density;     // kg/m^3
    const double         rho_nu    = rho_f * prm.fluid.kinematic_viscosity; // Pa s
    const double         rho_s     = prm.solid.density;     // kg/m^3
    const double         mu_s      = prm.solid.mu();        // Pa
    const double         lambda_s  = prm.solid.lambda();    // Pa
    const double         alpha_u   = prm.mesh_motion.alpha_u;
    const double         alpha_K   = alpha_u * s.motion_stiffness; // this cell's
    const bool motion_at_lobatto_points = prm.mesh_motion.lobatto_quadrature;
    // The mesh-motion flux alpha_K J^-1 grad u (or alpha_K grad u) [alpha_u].
    const auto mesh_motion_flux = [this](const Tensor<2, dim, Number> &grad_u, const Number &J,
                                         const double alpha) {
      return prm.mesh_motion.jacobian_stiffening ? Tensor<2, dim, Number>(Number(alpha / J) * grad_u) :
                                                   Tensor<2, dim, Number>(alpha * grad_u);
    };
    const bool           transient = !steady;
    const double         u_row_scale = rho_nu / alpha_u; // Pa s / alpha_u

    for (unsigned int i = 0; i < n_dofs; ++i)
      R[i] = Number(0.);

    PointState<dim, Number> st;
    PointState<dim, double> so;
    for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
      {
        evaluate_state(fev, q, s.component, local, st);
        if (transient)
          evaluate_state(fev, q, s.component, s.old_local, so);
        const Point<dim> &X  = fev.quadrature_point(q);
        const double      dx = fev.JxW(q);

        const Tensor<2, dim, Number> F     = deformation_gradient(st.grad_u);
        const Number                 J     = determinant(F);
        PointResidual<dim, Number> r;

        if (s.fluid)
          {
            const Tensor<2, dim, Number> F_inv = invert(F);
            // Momentum: rho J [F^-1 (v - w) . grad] v + (J sigma F^-T) : grad psi, with the
            // viscous part and the convection weighted by theta and the pressure implicit.
            const Tensor<2, dim, Number> grad_v_F_inv = st.grad_v * F_inv;
            const Tensor<1, dim, Number> conv         = Number(rho_f * J) * (grad_v_F_inv * st.v);
            const Tensor<2, dim, Number> P_visc =
              fluid_piola_stress(F, J, F_inv, st.grad_v, st.p, rho_nu, false);
            const Tensor<2, dim, Number> P_pres =
              fluid_piola_stress(F, J, F_inv, st.grad_v, st.p, 0., true);

            Vector<double> f_new(dim);
            body_force[0][0]->vector_value(X, f_new);
            f_new *= load_factor;

            r.M_v = th * conv;
            r.P_v = th * P_visc + P_pres;
            for (unsigned int d = 0; d < dim; ++d)
              r.M_v[d] -= th * rho_f * J * f_new[d];

            if (transient)
              {
                const Tensor<2, dim> F_o     = deformation_gradient(so.grad_u);
                const double         J_o     = determinant(F_o);
                const Tensor<2, dim> F_inv_o = invert(F_o);
                const Tensor<2, dim> gvFi_o  = so.grad_v * F_inv_o;
                const Tensor<1, dim> conv_o  = rho_f * J_o * (gvFi_o * so.v);
                const Tensor<2, dim> P_visc_o =
                  fluid_piola_stress(F_o, J_o, F_inv_o, so.grad_v, so.p, rho_nu, false);
                Vector<double> f_old(dim);
                body_force[0][1]->vector_value(X, f_old);
                f_old *= load_factor;

                // J_theta rho (v - v_old)/dt, and the ALE term -rho J grad v F^-1 w with the
                // mesh velocity w = (u - u_old)/dt, both levels weighted by theta.
                const Number J_theta = th * J + (1. - th) * J_o;
                Tensor<1, dim, Number> w;
                for (unsigned int d = 0; d < dim; ++d)
                  w[d] = (st.u[d] - so.u[d]) / dt;
                const Tensor<1, dim, Number> ale_new = Number(rho_f * J) * (grad_v_F_inv * w);
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    Number ale_old = Number(0.);
                    for (unsigned int j = 0; j < dim; ++j)
                      ale_old += gvFi_o[d][j] * w[j];
                    ale_old *= rho_f * J_o;
                    r.M_v[d] += J_theta * rho_f * (st.v[d] - so.v[d]) / dt - th * ale_new[d] -
                                (1. - th) * ale_old + (1. - th) * conv_o[d] -
                                (1. - th) * rho_f * J_o * f_old[d];
                    for (unsigned int j = 0; j < dim; ++j)
                      r.P_v[d][j] += (1. - th) * P_visc_o[d][j];
                  }
                // The pressure is implicit, but its geometry is theta-weighted like every
                // other term: -p_new (theta J F^-T + (1 - theta) J_old F_old^-T). With the new
                // geometry alone, the pressure force is off by O(dt) wherever the mesh moves
                // non-uniformly, and Crank-Nicolson drops to first order on a moving mesh
                // (test mms_transient, "fluid on a moving mesh").
                const Tensor<2, dim> JF_iT_o = J_o * transpose(F_inv_o);
                for (unsigned int d = 0; d < dim; ++d)
                  for (unsigned int j = 0; j < dim; ++j)
                    r.P_v[d][j] -= (1. - th) * (st.p * JF_iT_o[d][j] + P_pres[d][j]);
              }
            // Incompressibility div(J F^-1 v) = J tr(grad v F^-1) (Piola identity), implicit.
            r.M_p = J * trace(grad_v_F_inv);
            // Harmonic mesh motion with Jacobian stiffening, implicit (here, or below at the
            // Gauss-Lobatto points).
            if (!motion_at_lobatto_points)
              r.P_u = mesh_motion_flux(st.grad_u, J, alpha_K);
          }
        else
          {
            // Solid: rho_s (dv/dt - f_s) psi_v + F Sigma : grad psi_v, and the kinematic
            // relation du/dt - v = 0 tested with psi_u; pressure pinned: p psi_p.
            const Tensor<2, dim, Number> P = svk_piola_stress(F, mu_s, lambda_s);
            Vector<double>               f_new(dim);
            body_force[1][0]->vector_value(X, f_new);
            f_new *= load_factor;
            r.P_v = th * P;
            for (unsigned int d = 0; d < dim; ++d)
              r.M_v[d] = -th * rho_s * f_new[d];
            if (transient)
              {
                const Tensor<2, dim> F_o = deformation_gradient(so.grad_u);
                const Tensor<2, dim> P_o = svk_piola_stress(F_o, mu_s, lambda_s);
                Vector<double>       f_old(dim);
                body_force[1][1]->vector_value(X, f_old);
                f_old *= load_factor;
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    r.M_v[d] += rho_s * (st.v[d] - so.v[d]) / dt - (1. - th) * rho_s * f_old[d];
                    for (unsigned int j = 0; j < dim; ++j)
                      r.P_v[d][j] += (1. - th) * P_o[d][j];
                    r.M_u[d] = (st.u[d] - so.u[d]) / dt - th * st.v[d] - (1. - th) * so.v[d];
                  }
              }
            else
              for (unsigned int d = 0; d < dim; ++d)
                r.M_u[d] = -st.v[d];
            r.M_p = st.p;
          }

        // Manufactured sources (tests), theta-weighted like the other explicit data.
        if (sources.momentum)
          {
            Tensor<1, dim> f = th * sources.momentum(X, time);
            if (transient && th < 1)
              f += (1. - th) * sources.momentum(X, time_old);
            for (unsigned int d = 0; d < dim; ++d)
              r.M_v[d] -= f[d];
          }
        if (sources.mass && s.fluid)
          r.M_p -= sources.mass(X, time);
        if (sources.displacement)
          {
            Tensor<1, dim> g = sources.displacement(X, time, s.fluid);
            for (unsigned int d = 0; d < dim; ++d)
              r.M_u[d] -= g[d];
          }

        // The displacement rows form one equation, (du/dt - v, psi_u)_s + (alpha_u J^-1 grad u,
        // grad psi_u)_f = 0, so scaling all of them by one constant leaves the solution alone.
        // With c = rho_f nu_f / alpha_u the mesh-motion block has the size of the fluid's
        // viscous block instead of alpha_u ~ 1e-8 of it; unscaled, a direct solver's backward
        // error of ~1e-10 turns into errors of the fluid mesh as large as the solid's
        // displacement whenever v = 0 (CSM cases) and Newton stalls.
        r.M_u *= u_row_scale;
        r.P_u *= u_row_scale;

        // Test with every shape function of the cell.
        for (unsigned int i = 0; i < n_dofs; ++i)
          {
            const unsigned int c = s.component[i];
            if (c < dim)
              {
                const Tensor<1, dim> g = fev.shape_grad(i, q);
                Number               val = r.M_v[c] * fev.shape_value(i, q);
                for (unsigned int j = 0; j < dim; ++j)
                  val += r.P_v[c][j] * g[j];
                R[i] += val * dx;
              }
            else if (c < 2 * dim)
              {
                const Tensor<1, dim> g = fev.shape_grad(i, q);
                Number               val = r.M_u[c - dim] * fev.shape_value(i, q);
                for (unsigned int j = 0; j < dim; ++j)
                  val += r.P_u[c - dim][j] * g[j];
                R[i] += val * dx;
              }
            else
              R[i] += r.M_p * fev.shape_value(i, q) * dx;
          }
      }

    // The mesh-motion term at the Gauss-Lobatto points, which include the vertices: J^-1
    // grows without bound where a cell is about to invert first (at a vertex next to a
    // re-entrant corner of the structure, for instance), which Gauss points never see.
    if (s.fluid && motion_at_lobatto_points)
      {
        FEValues<dim> &fg = s.fe_values_motion;
        fg.reinit(s.cell);
        for (unsigned int q = 0; q < fg.n_quadrature_points; ++q)
          {
            const Tensor<2, dim, Number> grad_u = displacement_gradient(fg, q, s.component, local);
            const Tensor<2, dim, Number> P_u =
              Number(u_row_scale) *
              mesh_motion_flux(grad_u, determinant(deformation_gradient(grad_u)), alpha_K);
            for (unsigned int i = 0; i < n_dofs; ++i)
              if (s.component[i] >= dim && s.component[i] < 2 * dim)
                {
                  const Tensor<1, dim> g   = fg.shape_grad(i, q);
                  Number               val = Number(0.);
                  for (unsigned int j = 0; j < dim; ++j)
                    val += P_u[s.component[i] - dim][j] * g[j];
                  R[i] += val * fg.JxW(q);
                }
          }
      }

    // Boundary terms: the do-nothing correction -<rho nu J F^-T grad v^T F^-T N, psi_v> on
    // outflow boundaries of fluid cells, and prescribed tractions (manufactured solutions).
    if (!s.cell->at_boundary())
      return;
    for (const unsigned int f : s.cell->face_indices())
      {
        if (!s.cell->face(f)->at_boundary())
          continue;
        const types::boundary_id b = s.cell->face(f)->boundary_id();
        const bool do_nothing =
          s.fluid && std::find(prm.bc.do_nothing.begin(), prm.bc.do_nothing.end(), b) !=
                       prm.bc.do_nothing.end();
        const bool traction = sources.traction && sources.traction_boundaries.count(b);
        if (!do_nothing && !traction)
          continue;
        s.fe_face_values.reinit(s.cell, f);
        const FEFaceValues<dim> &fv = s.fe_face_values;
        for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
          {
            Tensor<1, dim, Number> h; // force per reference area on psi_v [N/m^2]
            const Tensor<1, dim>  &N = fv.normal_vector(q);
            if (do_nothing)
              {
                evaluate_state(fv, q, s.component, local, st);
                const Tensor<2, dim, Number> F     = deformation_gradient(st.grad_u);
                const Number                 J     = determinant(F);
                const Tensor<2, dim, Number> F_iT  = transpose(invert(F));
                const Tensor<2, dim, Number> T     = Number(rho_nu * J) * (F_iT * transpose(st.grad_v) * F_iT);
                for (unsigned int d = 0; d < dim; ++d)
                  for (unsigned int j = 0; j < dim; ++j)
                    h[d] -= th * T[d][j] * N[j];
                if (transient && th < 1)
                  {
                    evaluate_state(fv, q, s.component, s.old_local, so);
                    const Tensor<2, dim> F_o   = deformation_gradient(so.grad_u);
                    const Tensor<2, dim> F_iT_o = transpose(invert(F_o));
                    const Tensor<2, dim> T_o =
                      rho_nu * determinant(F_o) * (F_iT_o * transpose(so.grad_v) * F_iT_o);
                    for (unsigned int d = 0; d < dim; ++d)
                      h[d] -= (1. - th) * (T_o * N)[d];
                  }
              }
            if (traction)
              {
                Tensor<1, dim> t = th * sources.traction(fv.quadrature_point(q), time, N);
                if (transient && th < 1)
                  t += (1. - th) * sources.traction(fv.quadrature_point(q), time_old, N);
                for (unsigned int d = 0; d < dim; ++d)
                  h[d] -= t[d];
              }
            for (unsigned int i = 0; i < n_dofs; ++i)
              if (s.component[i] < dim)
                R[i] += h[s.component[i]] * fv.shape_value(i, q) * fv.JxW(q);
          }
      }
  }

  // ------------------------------------------------------------------ assembly

  template <int dim>
  void
  FSIProblem<dim>::begin_cell(ScratchData &s,
                              const typename dealii::DoFHandler<dim>::active_cell_iterator &cell,
                              std::vector<types::global_dof_index> &dofs) const
  {
    s.fe_values.reinit(cell);
    s.cell  = cell;
    s.fluid = is_fluid_cell(cell); // rupture branch
    s.motion_stiffness =
      prm.mesh_motion.cell_size_stiffening > 0 ?
        std::pow(smallest_cell_measure / cell->measure(), prm.mesh_motion.cell_size_stiffening) :
        1.;
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i)
      s.old_local[i] = old_solution[dofs[i]];
  }

  template <int dim>
  void
  FSIProblem<dim>::cell_min_J(ScratchData &s, const std::vector<double> &local) const
  {
    FEValues<dim> &fev = s.fe_values_J;
    fev.reinit(s.cell);
    s.min_J = std::numeric_limits<double>::max();
    for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
      {
        // Only the displacement's gradient: this runs in every residual assembly.
        const double J =
          determinant(deformation_gradient(displacement_gradient(fev, q, s.component, local)));
        if (J < s.min_J)
          {
            s.min_J       = J;
            s.min_J_point = fev.quadrature_point(q);
          }
      }
  }

  template <int dim>
  double
  FSIProblem<dim>::assemble_residual(const Vector<double> &state, Vector<double> &residual)
  {
    TimerOutput::Scope timer_scope(timer, "assembly: residual");
    residual.reinit(dof_handler.n_dofs());
    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    double                min_J = std::numeric_limits<double>::max();
    Point<dim>            min_J_point;

    auto worker = [&](const typename DoFHandler<dim>::active_cell_iterator &cell, ScratchData &s,
                      CopyData &c) {
      const unsigned int n = fe.n_dofs_per_cell();
      c.dofs.resize(n);
      begin_cell(s, cell, c.dofs);
      std::vector<double> local(n), R(n);
      for (unsigned int i = 0; i < n; ++i)
        local[i] = state[c.dofs[i]];
      c.vector.reinit(n);
      if (!is_active(cell->material_id()))
        {
          c.min_J = std::numeric_limits<double>::max();
          return;
        }
      cell_residual(s, local, R, false);
      for (unsigned int i = 0; i < n; ++i)
        c.vector[i] = R[i];
      cell_min_J(s, local);
      c.min_J       = s.min_J;
      c.min_J_point = s.min_J_point;
    };
    auto copier = [&](const CopyData &c) {
      zero_constraints.distribute_local_to_global(c.vector, c.dofs, residual);
      if (c.min_J < min_J)
        {
          min_J       = c.min_J;
          min_J_point = c.min_J_point;
        }
    };
    WorkStream::run(dof_handler.begin_active(), dof_handler.end(), worker, copier,
                    ScratchData(mapping, fe, quad, face_quad), CopyData());
    if (!(min_J > 0))
      throw MeshInversion("det F = " + std::to_string(min_J) + " <= 0 at reference point " +
                          format_point(min_J_point) + ": the mesh (or the solid) has inverted");
    return residual.l2_norm();
  }

  template <int dim>
  void
  FSIProblem<dim>::assemble_raw_residual(const Vector<double> &state, Vector<double> &residual)
  {
    residual.reinit(dof_handler.n_dofs());
    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    ScratchData           s(mapping, fe, quad, face_quad);
    const unsigned int    n = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<double>                  local(n), R(n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        begin_cell(s, cell, dofs);
        for (unsigned int i = 0; i < n; ++i)
          local[i] = state[dofs[i]];
        cell_residual(s, local, R, false);
        for (unsigned int i = 0; i < n; ++i)
          residual[dofs[i]] += R[i];
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::assemble_raw_jacobian(const Vector<double> &state, SparseMatrix<double> &matrix,
                                         SparsityPattern &sparsity)
  {
    DynamicSparsityPattern dsp(dof_handler.n_dofs());
    DoFTools::make_sparsity_pattern(dof_handler, dsp);
    sparsity.copy_from(dsp);
    matrix.reinit(sparsity);
    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    ScratchData           s(mapping, fe, quad, face_quad);
    const unsigned int    n = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    FullMatrix<double>                   cell_matrix(n, n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        begin_cell(s, cell, dofs);
        ADHelper ad(n, n);
        ad.register_dof_values(state, dofs);
        const std::vector<ADNumber> &ad_local = ad.get_sensitive_dof_values();
        std::vector<ADNumber>        R(n);
        cell_residual(s, ad_local, R, false);
        ad.register_residual_vector(R);
        ad.compute_linearization(cell_matrix);
        for (unsigned int i = 0; i < n; ++i)
          for (unsigned int j = 0; j < n; ++j)
            matrix.add(dofs[i], dofs[j], cell_matrix(i, j));
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::assemble_jacobian(const Vector<double> &state)
  {
    TimerOutput::Scope timer_scope(timer, "assembly: Jacobian");
    const bool use_umfpack = prm.linear_solver.solver == "UMFPACK";
    if (use_umfpack)
      umfpack_matrix = 0;
    else
      trilinos_matrix = 0;
    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);

    auto worker = [&](const typename DoFHandler<dim>::active_cell_iterator &cell, ScratchData &s,
                      CopyData &c) {
      const unsigned int n = fe.n_dofs_per_cell();
      c.dofs.resize(n);
      begin_cell(s, cell, c.dofs);
      c.matrix.reinit(n, n);
      if (!is_active(cell->material_id()))
        return;
      // Sacado forward-mode AD: the residual of the cell with every local DoF an independent
      // variable; its derivatives are the exact local Jacobian.
      ADHelper ad(n, n);
      ad.register_dof_values(state, c.dofs);
      const std::vector<ADNumber> &ad_local = ad.get_sensitive_dof_values();
      std::vector<ADNumber>        R(n);
      cell_residual(s, ad_local, R, false);
      ad.register_residual_vector(R);
      ad.compute_linearization(c.matrix);
    };
    auto copier = [&](const CopyData &c) {
      if (use_umfpack)
        zero_constraints.distribute_local_to_global(c.matrix, c.dofs, umfpack_matrix);
      else
        zero_constraints.distribute_local_to_global(c.matrix, c.dofs, trilinos_matrix);
    };
    WorkStream::run(dof_handler.begin_active(), dof_handler.end(), worker, copier,
                    ScratchData(mapping, fe, quad, face_quad), CopyData());
    if (!use_umfpack)
      trilinos_matrix.compress(VectorOperation::add);
    jacobian_is_current = true;
    have_factorization  = false;
  }

  // ------------------------------------------------------------------ linear algebra

  template <int dim>
  void
  FSIProblem<dim>::factorize()
  {
    TimerOutput::Scope timer_scope(timer, "linear: factorization");
    if (prm.linear_solver.solver == "UMFPACK")
      umfpack.factorize(umfpack_matrix);
    else
      {
        const std::string name =
          prm.linear_solver.solver == "MUMPS" ? "Amesos_Mumps" : "Amesos_Klu";
        trilinos_direct = std::make_unique<TrilinosWrappers::SolverDirect>(
          direct_control, TrilinosWrappers::SolverDirect::AdditionalData(false, name));
        trilinos_direct->initialize(trilinos_matrix);
      }
    have_factorization = true;
  }

  template <int dim>
  void
  FSIProblem<dim>::solve_linear(const Vector<double> &rhs, Vector<double> &x)
  {
    TimerOutput::Scope timer_scope(timer, "linear: solve");
    const unsigned int n = rhs.size();
    x.reinit(n);
    const bool use_umfpack = prm.linear_solver.solver == "UMFPACK";
    const IndexSet all = complete_index_set(n);
    TrilinosWrappers::MPI::Vector b, y, Ay;
    if (!use_umfpack)
      {
        b.reinit(all, MPI_COMM_WORLD);
        y.reinit(all, MPI_COMM_WORLD);
        Ay.reinit(all, MPI_COMM_WORLD);
      }
    // x = A^-1 r with the factorization at hand.
    auto apply_inverse = [&](const Vector<double> &r, Vector<double> &out) {
      if (use_umfpack)
        umfpack.vmult(out, r);
      else
        {
          for (unsigned int i = 0; i < n; ++i)
            b[i] = r[i];
          b.compress(VectorOperation::insert);
          trilinos_direct->solve(y, b);
          for (unsigned int i = 0; i < n; ++i)
            out[i] = y[i];
        }
    };
    auto apply_matrix = [&](const Vector<double> &in, Vector<double> &out) {
      if (use_umfpack)
        umfpack_matrix.vmult(out, in);
      else
        {
          for (unsigned int i = 0; i < n; ++i)
            y[i] = in[i];
          y.compress(VectorOperation::insert);
          trilinos_matrix.vmult(Ay, y);
          for (unsigned int i = 0; i < n; ++i)
            out[i] = Ay[i];
        }
    };
    apply_inverse(rhs, x);
    // Iterative refinement: the monolithic matrix mixes scales from alpha_u ~ 1e-8 (mesh
    // motion) to E_s ~ 1e6 Pa (solid), where one direct solve alone can lose many digits.
    // With the matrix still current, a few back-substitutions recover them cheaply.
    if (jacobian_is_current)
      {
        Vector<double> r(n), correction(n);
        const double   b_norm = rhs.l2_norm();
        for (unsigned int k = 0; k < 4 && b_norm > 0; ++k)
          {
            apply_matrix(x, r);
            r.sadd(-1., 1., rhs);
            if (getenv("AORTIC_DEBUG"))
              std::cout << "      refinement " << k << ": |b - A x|/|b| = " << r.l2_norm() / b_norm
                        << std::endl;
            if (r.l2_norm() <= 1e-12 * b_norm)
              break;
            apply_inverse(r, correction);
            x += correction;
          }
      }
    zero_constraints.distribute(x);
  }

  // ------------------------------------------------------------------ Newton

  template <int dim>
  NewtonInfo
  FSIProblem<dim>::solve_newton(const std::string &context, const double reference_residual)
  {
    const auto    &np = prm.newton;
    NewtonInfo     info;
    Vector<double> residual, update, trial, trial_residual;
    double         norm = assemble_residual(solution, residual);
    info.initial_residual = norm;
    info.history.push_back(norm);
    auto report = [&](const std::string &why) {
      std::ostringstream msg;
      msg << "Newton failed at " << context << ", iteration " << info.iterations << ": " << why
          << ". Residual history:";
      for (const double r : info.history)
        msg << " " << std::scientific << std::setprecision(3) << r;
      return msg.str();
    };
    if (!std::isfinite(norm))
      throw NewtonFailure(report("the initial residual is not finite"));

    // Relative to this solve's initial residual, or to a larger reference (the full load of a
    // continuation, the largest step residual of a run), so that a small increment is not
    // asked to go below the round-off floor of the whole problem.
    const double tolerance =
      std::max(np.absolute_tolerance, np.relative_tolerance * std::max(norm, reference_residual));
    unsigned int poor_iterations = 0;
    while (norm > tolerance)
      {
        if (info.iterations >= np.max_iterations)
          throw NewtonFailure(report("no convergence in " + std::to_string(np.max_iterations) +
                                     " iterations"));
        ++info.iterations;
        bool fresh = false;
        if (!np.reuse_jacobian || !have_factorization || !jacobian_is_current)
          {
            assemble_jacobian(solution);
            factorize();
            ++info.jacobian_builds;
            fresh = true;
          }
        solve_linear(residual, update);

        // Backtracking line search; a step that inverts the mesh or gives a non-finite
        // residual counts as not decreasing. A step length is accepted when it decreases the
        // residual norm, or else (Newton/Natural monotonicity test) when it passes
        // Deuflhard's natural monotonicity test |J^-1 R(x - s dx)| <= (1 - s/4) |dx| (the
        // simplified Newton correction with the factorization at hand; one more
        // back-substitution per trial). The residual norm alone is a poor merit function for
        // slender elastic bodies: the quadratic remainder of the stiff axial internal forces
        // dwarfs the load (CSM2: |R| = 1.4 at u = 0, ~3e3 at the linear solution, whose uy
        // is within 20 % of the nonlinear one), so only steps of ~1/256 lower |R| and Newton
        // creeps. The Newton-scaled residual measures that remainder in displacements, where
        // it is small. If no step length passes with a fresh Jacobian, take the longest
        // admissible step, i.e. plain Newton, and let the iteration limit and the divergence
        // limit guard it.
        Vector<double> simplified_update;
        const double   update_l2 = update.l2_norm();
        double       step = 1., trial_norm = std::numeric_limits<double>::infinity();
        double       longest_admissible_step = 0.;
        Vector<double> admissible, admissible_residual;
        double         admissible_norm = std::numeric_limits<double>::infinity();
        bool           decreased       = false;
        std::string    inversion; // the last trial's, where it inverted the mesh
        for (unsigned int ls = 0; ls <= np.max_line_search_steps; ++ls)
          {
            trial = solution;
            trial.add(-step, update);
            try
              {
                trial_norm = assemble_residual(trial, trial_residual);
              }
            catch (const MeshInversion &e)
              {
                trial_norm = std::numeric_limits<double>::infinity();
                inversion  = e.what();
              }
            if (std::isfinite(trial_norm) && longest_admissible_step == 0.)
              {
                longest_admissible_step = step;
                admissible              = trial;
                admissible_residual     = trial_residual;
                admissible_norm         = trial_norm;
              }
            if (std::isfinite(trial_norm) && trial_norm < norm)
              {
                decreased = true;
                break;
              }
            if (np.natural_monotonicity && std::isfinite(trial_norm))
              {
                solve_linear(trial_residual, simplified_update);
                if (simplified_update.l2_norm() <= (1. - 0.25 * step) * update_l2)
                  {
                    decreased = true;
                    break;
                  }
              }
            step *= 0.5;
          }
        if (!decreased)
          {
            if (!fresh)
              {
                // The old Jacobian was too stale: rebuild and retry this iteration.
                jacobian_is_current = false;
                info.history.push_back(norm);
                continue;
              }
            if (longest_admissible_step == 0.)
              throw NewtonFailure(report("every line-search step inverts the mesh or gives a "
                                         "non-finite residual" +
                                         (inversion.empty() ? "" : " (" + inversion + ")")),
                                  inversion);
            step = longest_admissible_step;
            trial.swap(admissible);
            trial_residual.swap(admissible_residual);
            trial_norm = admissible_norm;
          }
        // Stagnation: three iterations in a row that needed the plain-Newton fallback or a
        // step below 1/32 mean this Newton solve is lost; stop early so that a caller (load
        // continuation, time-step cut) can react, instead of burning the iteration budget.
        poor_iterations = (!decreased || step < 1. / 32) ? poor_iterations + 1 : 0;
        if (poor_iterations >= 3)
          {
            info.history.push_back(trial_norm);
            throw NewtonFailure(report("stagnation (3 iterations without a step of >= 1/32 "
                                       "that decreases the residual)"));
          }
        const double contraction = trial_norm / norm;
        const double update_size = step * update.linfty_norm();
        solution.swap(trial);
        residual.swap(trial_residual);
        norm = trial_norm;
        info.history.push_back(norm);
        if (prm.output.verbose)
          std::cout << "    Newton " << std::setw(2) << info.iterations << ": |R| = "
                    << std::scientific << std::setprecision(3) << norm << (fresh ? " (J)" : "")
                    << "  |dx|/|x| = " << update_size / std::max(solution.linfty_norm(), 1e-300)
                    << (step < 1 ? "  step " + std::to_string(step) : "") << std::defaultfloat
                    << std::endl;
        if (norm > np.divergence_limit * info.initial_residual)
          throw NewtonFailure(report("the residual diverges"));
        if (contraction > np.reuse_contraction)
          jacobian_is_current = false;
        // Second criterion, independent of the residual's scale: a Newton update that changes
        // no unknown by more than the update tolerance times the largest unknown means the
        // iteration has reached the round-off floor of the residual.
        if (update.linfty_norm() <= np.update_tolerance * std::max(solution.linfty_norm(), 1e-300))
          break;
      }
    info.final_residual = norm;
    return info;
  }

  template <int dim>
  NewtonInfo
  FSIProblem<dim>::solve_steady()
  {
    set_time(prm.time.end_time, prm.time.end_time, 1.);
    old_solution = solution;
    // Newton on the full load first. If it fails (CSM1: a slender bar bending 66 mm under
    // gravity drags the fluid mesh through states where the linear predictor inverts it),
    // continue in a load factor lambda that scales body forces and Dirichlet data, halving
    // the increment after each failure and growing it after each success.
    NewtonInfo     total;
    double         lambda = 0., increment = 1., full_load_residual = 0.;
    Vector<double> converged = solution;
    unsigned int   load_steps = 0;
    while (lambda < 1.)
      {
        const double target = std::min(1., lambda + increment);
        load_factor         = target;
        solution            = converged;
        apply_dirichlet(solution, time);
        jacobian_is_current = false;
        if (target == 1. && lambda == 0.)
          {
            Vector<double> r;
            full_load_residual = assemble_residual(solution, r);
          }
        try
          {
            const NewtonInfo info =
              solve_newton("the steady solve (load factor " + std::to_string(target) + ")",
                           full_load_residual);
            total.iterations += info.iterations;
            total.jacobian_builds += info.jacobian_builds;
            total.final_residual = info.final_residual;
            if (load_steps == 0)
              total.initial_residual = info.initial_residual;
            total.history.insert(total.history.end(), info.history.begin(), info.history.end());
            converged = solution;
            lambda    = target;
            ++load_steps;
            increment = std::min(2. * increment, 1. - lambda);
          }
        catch (const std::exception &e)
          {
            if (increment < 1. / 256)
              {
                solution    = converged;
                load_factor = 1.;
                const std::string msg = std::string(e.what()) +
                                        " (load continuation gave up at load factor " +
                                        std::to_string(lambda) + ")";
                // A solve lost because every step inverted the mesh stops as an inversion.
                if (const auto *n = dynamic_cast<const NewtonFailure *>(&e); n && !n->inversion.empty())
                  throw MeshInversion(msg);
                throw NewtonFailure(msg);
              }
            if (prm.output.verbose)
              std::cout << "  Newton failed at load factor " << target << "; halving the load increment"
                        << std::endl;
            increment *= 0.5;
          }
      }
    load_factor = 1.;
    total.load_steps = load_steps;
    return total;
  }

  template <int dim>
  NewtonInfo
  FSIProblem<dim>::do_time_step(const double t_old, const double t, const double theta_in,
                                const double reference_residual)
  {
    // The state at t_old becomes the old level. The new level starts from the linear
    // extrapolation x_n + (h / h_prev)(x_n - x_{n-1}) of the last two levels, O(h^2) off
    // where the old level alone is O(h) off (FSI3 on level 0 while the bar swings: a quarter
    // fewer Jacobians, 18 % less wall time). Not after t = 0 or a failed step (no previous step),
    // and not after cells converted (their pressure was just initialised, not evolved).
    set_time(t, t_old, theta_in);
    const bool predict = last_step_size > 0. && !converted_since_step;
    if (predict)
      {
        const double ratio = (t - t_old) / last_step_size;
        old_solution.sadd(-ratio, 1. + ratio, solution); // the predictor, for a moment
        old_solution.swap(solution);
      }
    else
      old_solution = solution;
    last_step_size       = 0.; // until this step succeeds
    converted_since_step = false;
    apply_dirichlet(solution, t);
    std::ostringstream context;
    context << "t = " << t << " s (step from " << t_old << " s)";
    NewtonInfo info;
    try
      {
        info = solve_newton(context.str(), reference_residual);
      }
    catch (const MeshInversion &)
      {
        // Only the initial residual can throw this (the line search catches its own): the
        // extrapolation inverted the mesh, so start from the old level instead.
        if (!predict)
          throw;
        solution = old_solution;
        apply_dirichlet(solution, t);
        info = solve_newton(context.str(), reference_residual);
      }
    last_step_size = t - t_old;
    return info;
  }

  // ------------------------------------------------------------------ rupture (branch)

  template <int dim>
  unsigned int
  FSIProblem<dim>::convert_failed_cells(const double t)
  {
    if (!cell_states.has_failure_zones())
      return 0; // a scene without failure zones pays nothing
    TimerOutput::Scope timer_scope(timer, "rupture: conversion");
    const std::vector<unsigned int> converted = cell_states.convert(triangulation, t);
    if (converted.empty())
      return 0;
    initialize_converted_pressure(mapping, dof_handler, cell_states, converted, prm.solid,
                                  solution);
    converted_since_step = true;
    // The converted cells obey other equations now: the Jacobian is no longer current.
    jacobian_is_current = false;
    have_factorization  = false;
    if (prm.output.verbose)
      std::cout << "  rupture: " << converted.size() << " cell(s) converted at t = " << t
                << " s (" << cell_states.n_converted() << " in all)" << std::endl;
    return converted.size();
  }

  // ------------------------------------------------------------------ functionals

  template <int dim>
  Functionals<dim>
  FSIProblem<dim>::compute_functionals(const Vector<double> &state) const
  {
    Functionals<dim> out;
    out.min_J_fluid = out.min_J_solid = std::numeric_limits<double>::max();
    out.p_min                         = std::numeric_limits<double>::max();
    out.p_max                         = -std::numeric_limits<double>::max();

    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    ScratchData           s(mapping, fe, quad, face_quad);
    const unsigned int    n = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<double>                  local(n), R(n);

    // Test function of the force: psi = e_k on the velocity DoFs of the wetted body
    // (force boundaries and solid cells of the force materials), 0 elsewhere.
    std::vector<bool> on_body(dof_handler.n_dofs(), false);
    const std::set<types::boundary_id> force_b(prm.output.force_boundaries.begin(),
                                               prm.output.force_boundaries.end());
    const std::set<types::material_id> force_m(prm.output.force_materials.begin(),
                                               prm.output.force_materials.end());
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        if (force_m.count(cell->material_id()))
          for (unsigned int i = 0; i < n; ++i)
            on_body[dofs[i]] = true;
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && force_b.count(cell->face(f)->boundary_id()))
            for (unsigned int i = 0; i < n; ++i)
              if (fe.has_support_on_face(i, f))
                on_body[dofs[i]] = true;
      }

    auto self = const_cast<FSIProblem<dim> *>(this);
    PointState<dim, double> st;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!is_active(cell->material_id()))
          continue;
        begin_cell(s, cell, dofs);
        for (unsigned int i = 0; i < n; ++i)
          local[i] = state[dofs[i]];
        for (unsigned int q = 0; q < quad.size(); ++q)
          {
            evaluate_state(s.fe_values, q, s.component, local, st);
            if (s.fluid)
              {
                out.p_min = std::min(out.p_min, st.p);
                out.p_max = std::max(out.p_max, st.p);
              }
            out.v_max = std::max(out.v_max, st.v.norm());
          }
        // min J where the assembly checks it, so the table shows what stops a run.
        cell_min_J(s, local);
        double &min_J = s.fluid ? out.min_J_fluid : out.min_J_solid;
        min_J         = std::min(min_J, s.min_J);
        // Force on the body = minus the fluid's momentum residual tested with psi (the
        // discrete residual vanishes for test functions inside the fluid, so this is the
        // boundary integral of the traction, but far more accurate on coarse meshes).
        if (s.fluid && (!force_b.empty() || !force_m.empty()))
          {
            bool touches = false;
            for (unsigned int i = 0; i < n; ++i)
              touches = touches || on_body[dofs[i]];
            if (touches)
              {
                self->cell_residual(s, local, R, true);
                for (unsigned int i = 0; i < n; ++i)
                  if (s.component[i] < dim && on_body[dofs[i]])
                    out.force[s.component[i]] -= R[i];
              }
          }
      }
    if (out.min_J_solid == std::numeric_limits<double>::max())
      out.min_J_solid = std::numeric_limits<double>::quiet_NaN();
    if (out.min_J_fluid == std::numeric_limits<double>::max())
      {
        out.min_J_fluid = std::numeric_limits<double>::quiet_NaN();
        out.p_min = out.p_max = std::numeric_limits<double>::quiet_NaN();
      }

    for (const auto &pp : prm.output.probe_points)
      {
        Point<dim> X;
        for (unsigned int d = 0; d < dim; ++d)
          X[d] = pp[d];
        Vector<double> value(2 * dim + 1);
        VectorTools::point_value(mapping, dof_handler, state, X, value);
        Tensor<1, dim> u;
        for (unsigned int d = 0; d < dim; ++d)
          u[d] = value[dim + d];
        out.probe_displacement.push_back(u);
      }
    return out;
  }

  // ------------------------------------------------------------------ output

  namespace
  {
    // J = det(I + grad u) from the displacement components.
    template <int dim>
    class JacobianPostprocessor : public DataPostprocessorScalar<dim>
    {
    public:
      JacobianPostprocessor()
        : DataPostprocessorScalar<dim>("J", update_gradients)
      {}
      void
      evaluate_vector_field(const DataPostprocessorInputs::Vector<dim> &in,
                            std::vector<Vector<double>> &computed) const override
      {
        for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
          {
            Tensor<2, dim> F;
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                F[i][j] = (i == j) + in.solution_gradients[q][dim + i][j];
            computed[q](0) = determinant(F);
          }
      }
    };
  } // namespace

  template <int dim>
  void
  FSIProblem<dim>::write_snapshot(const Vector<double> &state, const double t,
                                  const std::string &name)
  {
    TimerOutput::Scope timer_scope(timer, "output");
    for (unsigned int i = 0; i < state.size(); ++i)
      if (!std::isfinite(state[i]))
        throw NewtonFailure("refusing to write snapshot '" + name +
                            "': the state holds non-finite values");
    namespace fs = std::filesystem;
    fs::create_directories(prm.output.directory);

    std::vector<std::string> names;
    std::vector<DataComponentInterpretation::DataComponentInterpretation> interp;
    for (unsigned int d = 0; d < dim; ++d)
      {
        names.push_back("velocity");
        interp.push_back(DataComponentInterpretation::component_is_part_of_vector);
      }
    for (unsigned int d = 0; d < dim; ++d)
      {
        names.push_back("displacement");
        interp.push_back(DataComponentInterpretation::component_is_part_of_vector);
      }
    names.push_back("pressure");
    interp.push_back(DataComponentInterpretation::component_is_scalar);

    Vector<float> state_of_cell(triangulation.n_active_cells()), material(triangulation.n_active_cells());
    Vector<float> conversion_time(triangulation.n_active_cells()); // rupture branch
    for (const auto &cell : triangulation.active_cell_iterators())
      {
        // 0 fluid, 1 solid, 2 converted (from the per-cell state), -1 inactive.
        const unsigned int i = cell->active_cell_index();
        state_of_cell[i]     = !is_active(cell->material_id()) ?
                                 -1.f :
                                 static_cast<float>(cell_states.state(i));
        conversion_time[i]   = cell_states.conversion_time(i); // s, -1 never
        material[i]          = cell->material_id();
      }

    JacobianPostprocessor<dim> jac;
    DataOut<dim>               data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(state, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(state, jac);
    data_out.add_data_vector(state_of_cell, "cell_state");
    data_out.add_data_vector(material, "material_id");
    if (cell_states.has_failure_zones()) // rupture branch
      data_out.add_data_vector(conversion_time, "conversion_time");
    DataOutBase::VtkFlags flags;
    flags.time = t;
    data_out.set_flags(flags);
    data_out.build_patches(mapping, fe.degree, DataOut<dim>::curved_inner_cells);

    // Write to a temporary name and rename, so an interrupted run leaves no half file.
    const std::string file = name + ".vtu";
    const fs::path    path = fs::path(prm.output.directory) / file;
    {
      std::ofstream out(path.string() + ".tmp");
      data_out.write_vtu(out);
    }
    fs::rename(path.string() + ".tmp", path);

    pvd_records.emplace_back(t, file);
    const fs::path pvd = fs::path(prm.output.directory) / "solution.pvd";
    {
      std::ofstream out(pvd.string() + ".tmp");
      DataOutBase::write_pvd_record(out, pvd_records);
    }
    fs::rename(pvd.string() + ".tmp", pvd);
  }

  // ------------------------------------------------------------------ the run

  template <int dim>
  void
  FSIProblem<dim>::run()
  {
    namespace fs = std::filesystem;
    fs::create_directories(prm.output.directory);
    const auto wall_start = std::chrono::steady_clock::now();
    auto       wall       = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    };

    // Per-step table: a header naming each column with its unit.
    const fs::path table_path = fs::path(prm.output.directory) / "statistics.txt";
    std::ofstream  table(table_path.string() + ".tmp");
    // The rows below the header as written so far: a checkpoint carries them.
    std::string       table_rows;
    const std::string force_unit = dim == 2 ? "N/m" : "N";
    std::ostringstream header;
    header << "time[s] newton_iterations[1] jacobian_builds[1] residual_l2[-] min_J_fluid[1] "
             "min_J_solid[1] p_min[Pa] p_max[Pa] v_max[m/s]";
    for (unsigned int k = 0; k < prm.output.probe_points.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        header << " probe" << k << "_u" << "xyz"[d] << "[m]";
    if (!prm.output.force_boundaries.empty() || !prm.output.force_materials.empty())
      header << " drag[" << force_unit << "] lift[" << force_unit << "]";
    // rupture branch: time-step cuts always, rupture quantities with failure zones only
    const std::string size_unit = dim == 2 ? "m^2" : "m^3";
    header << " time_step_cuts[1]";
    if (cell_states.has_failure_zones())
      header << " converted_cells[1] false_lumen_area_ref[" << size_unit
            << "] false_lumen_area_cur[" << size_unit << "] min_J_converted[1]";
    header << " wall_time[s]\n";
    table << header.str();
    auto write_row = [&](const double t, const NewtonInfo &info, const Functionals<dim> &f,
                         const double step_wall, const unsigned int cuts = 0) {
      std::ostringstream row;
      row << std::setprecision(10) << t << " " << info.iterations << " " << info.jacobian_builds
            << " " << info.final_residual << " " << f.min_J_fluid << " " << f.min_J_solid << " "
            << f.p_min << " " << f.p_max << " " << f.v_max;
      for (const auto &u : f.probe_displacement)
        for (unsigned int d = 0; d < dim; ++d)
          row << " " << u[d];
      if (!prm.output.force_boundaries.empty() || !prm.output.force_materials.empty())
        row << " " << f.force[0] << " " << f.force[1];
      row << " " << cuts; // rupture branch
      if (cell_states.has_failure_zones())
        {
          const RuptureFunctionals r =
            compute_rupture_functionals(mapping, dof_handler, cell_states, solution);
          row << " " << r.converted_cells << " " << r.area_reference << " " << r.area_current
                << " " << r.min_J_converted;
        }
      row << " " << step_wall << "\n";
      table << row.str();
      table.flush();
      table_rows += row.str();
    };
    auto finish_table = [&] {
      table.close();
      fs::rename(table_path.string() + ".tmp", table_path);
    };

    std::cout << "Mesh: " << triangulation.n_active_cells() << " cells, " << dof_handler.n_dofs()
              << " DoFs (Q" << fe.degree << "^" << dim << " x Q" << fe.degree << "^" << dim
              << " x P" << fe.degree - 1 << "disc)" << std::endl;

    if (prm.time.steady)
      {
        convert_failed_cells(prm.time.end_time); // rupture branch: phi at the steady time
        const double     t0   = wall();
        const NewtonInfo info = solve_steady();
        const auto       f    = compute_functionals(solution);
        write_row(time, info, f, wall() - t0);
        finish_table();
        if (prm.output.write_snapshots)
          write_snapshot(solution, time, "solution-steady");
        std::cout << "Steady solve: " << info.load_steps << " load step(s), " << info.iterations << " Newton iterations, "
                  << info.jacobian_builds << " Jacobians, |R| = " << info.final_residual
                  << std::endl;
        return;
      }

    // Transient: theta scheme from t = 0 with v = u = 0 and the Dirichlet data of t = 0.
    const double dt       = prm.time.time_step;
    const auto   n_steps  = static_cast<unsigned int>(std::ceil(prm.time.end_time / dt - 1e-9));
    solution              = 0;
    apply_dirichlet(solution, 0.);
    convert_failed_cells(0.); // rupture branch: failure zones at the initial state
    old_solution = solution;
    std::vector<bool> written(prm.output.output_times.size(), false);
    auto              maybe_write = [&](const double t, const unsigned int step) {
      if (!prm.output.write_snapshots)
        return;
      for (unsigned int k = 0; k < prm.output.output_times.size(); ++k)
        if (!written[k] && std::abs(prm.output.output_times[k] - t) <= 0.5 * dt + 1e-12)
          {
            written[k] = true;
            write_snapshot(solution, t, "solution-" + Utilities::int_to_string(step, 6));
            break;
          }
    };
    double largest_step_residual = 0.;

    // Checkpoints: everything the loop below carries from one step to the next,
    // at the end of a step, written to a temporary name and renamed. After writing one the
    // Jacobian is rebuilt, as it is after a restart, so that a restarted run takes exactly
    // the steps the uninterrupted one takes.
    const fs::path checkpoint_path = fs::path(prm.output.directory) / "checkpoint.bin";
    auto write_checkpoint = [&](const std::uint64_t step) {
      const fs::path tmp = checkpoint_path.string() + ".tmp";
      {
        std::ofstream out(tmp, std::ios::binary);
        put_checkpoint_header(out, {parameter_fingerprint, step, largest_step_residual,
                                    last_step_size});
        put_vector(out, solution);
        put_vector(out, old_solution);
        cell_states.save(out);
        std::string flags;
        for (const bool w : written)
          flags += w ? '1' : '0';
        put_string(out, flags);
        const std::uint64_t n_records = pvd_records.size();
        out.write(reinterpret_cast<const char *>(&n_records), sizeof n_records);
        for (const auto &[t, file] : pvd_records)
          {
            out.write(reinterpret_cast<const char *>(&t), sizeof t);
            put_string(out, file);
          }
        put_string(out, table_rows);
        if (!out)
          throw std::runtime_error("cannot write " + tmp.string());
      }
      fs::rename(tmp, checkpoint_path);
      jacobian_is_current = false;
    };
    // The step the checkpoint was written after, or 0 when there is none to continue from.
    auto read_checkpoint = [&]() -> unsigned int {
      std::ifstream          in(checkpoint_path, std::ios::binary);
      const CheckpointHeader header      = get_checkpoint_header(in);
      const std::string     &fingerprint = header.fingerprint;
      if (fingerprint != parameter_fingerprint)
        {
          // Name the first entry that differs, so the user sees why.
          std::istringstream a(fingerprint), b(parameter_fingerprint);
          std::string        la, lb;
          while (std::getline(a, la) && std::getline(b, lb) && la == lb)
            ;
          throw std::runtime_error("it was written with other parameters (checkpoint: '" +
                                   Utilities::trim(la) + "', now: '" + Utilities::trim(lb) +
                                   "')");
        }
      const std::uint64_t step = header.step;
      largest_step_residual    = header.largest_step_residual;
      last_step_size           = header.last_step_size;
      converted_since_step = false; // as at the end of every step (the t = 0 conversion is past)
      get_vector(in, solution);
      get_vector(in, old_solution);
      cell_states.load(in);
      const std::string flags = get_string(in);
      if (flags.size() != written.size())
        throw std::runtime_error("it has another list of output times");
      for (unsigned int k = 0; k < flags.size(); ++k)
        written[k] = flags[k] == '1';
      std::uint64_t n_records = 0;
      in.read(reinterpret_cast<char *>(&n_records), sizeof n_records);
      pvd_records.clear();
      for (std::uint64_t k = 0; k < n_records && in; ++k)
        {
          double t = 0;
          in.read(reinterpret_cast<char *>(&t), sizeof t);
          pvd_records.emplace_back(t, get_string(in));
        }
      table_rows = get_string(in);
      if (!in)
        throw std::runtime_error("the checkpoint is truncated");
      return static_cast<unsigned int>(step);
    };

    // Time/Initial state: another run's checkpoint, on this mesh or a coarser one of the same
    // mesh file, with this time step or another. Returns the time it was written at [s].
    auto read_initial_state = [&](const std::string &file) -> double {
      std::ifstream          in(file, std::ios::binary);
      const CheckpointHeader header = get_checkpoint_header(in);
      auto              theirs = fingerprint_entries(header.fingerprint);
      auto              ours   = fingerprint_entries(parameter_fingerprint);
      const std::string step_entry = "Time/Time step", mesh_entry = "Mesh/Global refinements";
      if (theirs.count(step_entry) == 0 || theirs.count(mesh_entry) == 0)
        throw std::runtime_error("it does not say its " + step_entry + " and " + mesh_entry);
      const double       source_dt          = std::stod(theirs.at(step_entry));
      const unsigned int source_refinements = std::stoul(theirs.at(mesh_entry));
      for (const std::string &entry : {step_entry, mesh_entry, std::string("Time/Initial state")})
        {
          theirs.erase(entry);
          ours.erase(entry);
        }
      for (const auto &[entry, value] : ours)
        if (theirs.count(entry) == 0 || theirs.at(entry) != value)
          throw std::runtime_error(
            "it was written with other parameters (checkpoint: '" + entry + " = " +
            (theirs.count(entry) ? theirs.at(entry) : std::string("(none)")) + "', now: '" +
            entry + " = " + value + "')");
      for (const auto &[entry, value] : theirs)
        if (ours.count(entry) == 0)
          throw std::runtime_error("it was written with an entry this run does not have ('" +
                                   entry + " = " + value + "')");
      if (source_refinements > prm.mesh.global_refinements)
        throw std::runtime_error("it is on a finer mesh (" + mesh_entry + " = " +
                                 std::to_string(source_refinements) + ")");

      last_step_size = header.last_step_size;
      if (source_refinements == prm.mesh.global_refinements)
        {
          get_vector(in, solution);
          get_vector(in, old_solution);
          cell_states.load(in);
          // The residual's scale is that of the step (its rows carry 1/dt): with another
          // step, its largest value is found again, as from t = 0.
          largest_step_residual =
            std::abs(source_dt - prm.time.time_step) <= 1e-12 * source_dt ?
              header.largest_step_residual :
              0.;
        }
      else
        {
          if (cell_states.has_failure_zones())
            throw std::runtime_error("with failure zones a run starts only from a checkpoint on "
                                     "its own mesh, and this one has " + mesh_entry + " = " +
                                     std::to_string(source_refinements));
          // The source's mesh and DoFs, rebuilt from the same file; each of its cells is the
          // parent of cells of this mesh, so interpolation represents the same functions,
          // exactly but next to curved boundaries (there the children follow the manifold).
          parameters::All source_prm = prm;
          source_prm.mesh.global_refinements = source_refinements;
          FSIProblem<dim> source(source_prm);
          source.read_mesh();
          source.setup();
          get_vector(in, source.solution);
          get_vector(in, source.old_solution);
          VectorTools::interpolate_to_different_mesh(source.dof_handler, source.solution,
                                                     dof_handler, solution);
          VectorTools::interpolate_to_different_mesh(source.dof_handler, source.old_solution,
                                                     dof_handler, old_solution);
          std::cout << "Initial state: interpolated from " << source.dof_handler.n_dofs()
                    << " to " << dof_handler.n_dofs() << " DoFs" << std::endl;
          // The residual's scale is the mesh's: its largest value is found again, as from t = 0.
          largest_step_residual = 0.;
        }
      converted_since_step = false;
      if (!in)
        throw std::runtime_error("the checkpoint is truncated");
      return static_cast<double>(header.step) * source_dt;
    };

    unsigned int first_step = 1;
    if (restart && !parameter_fingerprint.empty() && fs::exists(checkpoint_path))
      {
        try
          {
            first_step = read_checkpoint() + 1;
            if (n_steps + 1 < first_step)
              {
                std::ostringstream msg;
                msg << "lies before the time of the checkpoint to continue, "
                    << std::setprecision(10) << (first_step - 1) * dt << " s";
                throw ParameterError("Time/End time", msg.str());
              }
            table.close();
            table.open(table_path.string() + ".tmp", std::ios::trunc);
            table << header.str() << table_rows;
            table.flush();
            std::cout << "Restart: continuing from " << checkpoint_path.string() << " after step "
                      << first_step - 1 << " (t = " << (first_step - 1) * dt << " s)"
                      << std::endl;
          }
        catch (const ParameterError &)
          {
            throw;
          }
        catch (const std::exception &e)
          {
            throw ParameterError("Output/Directory", "cannot restart from " +
                                                       checkpoint_path.string() + ": " + e.what());
          }
      }
    else if (!prm.time.initial_state.empty())
      {
        const std::string &file    = prm.time.initial_state;
        double             t_start = 0.;
        try
          {
            if (parameter_fingerprint.empty())
              throw std::runtime_error("this program does not say which parameters it runs");
            t_start = read_initial_state(file);
          }
        catch (const std::exception &e)
          {
            throw ParameterError("Time/Initial state",
                                 "cannot start from " + file + ": " + e.what());
          }
        const double steps = t_start / dt;
        if (std::abs(steps - std::round(steps)) > 1e-6)
          {
            std::ostringstream msg;
            msg << "the initial state's time, " << std::setprecision(10) << t_start
                << " s, is not a whole number of steps of " << dt << " s";
            throw ParameterError("Time/Time step", msg.str());
          }
        first_step = static_cast<unsigned int>(std::llround(steps)) + 1;
        if (n_steps + 1 < first_step)
          {
            std::ostringstream msg;
            msg << "lies before the initial state's time, " << std::setprecision(10) << t_start
                << " s";
            throw ParameterError("Time/End time", msg.str());
          }
        for (unsigned int k = 0; k < written.size(); ++k)
          written[k] = prm.output.output_times[k] <= t_start + 0.5 * dt + 1e-12;
        // The first row is the state the run starts from; its forces' time derivative is
        // that of the source's last step, as in the source's own row.
        const double h = last_step_size > 0. ? last_step_size : dt;
        set_time(t_start, t_start - h, prm.time.theta_for(h));
        write_row(t_start, NewtonInfo(), compute_functionals(solution), 0.);
        std::cout << "Initial state: " << file << " at t = " << t_start << " s" << std::endl;
      }
    else
      {
        if (restart)
          std::cout << "Restart: no checkpoint in " << prm.output.directory
                    << ", starting at t = 0" << std::endl;
        maybe_write(0., 0);
      }
    jacobian_is_current = false;
    for (unsigned int step = first_step; step <= n_steps; ++step)
      {
        const double t_begin = (step - 1) * dt, t_end = step * dt;
        const double t0    = wall();
        // rupture branch: time-step cuts. The step [t_begin, t_end] is done in sub-steps of
        // size h, h = dt first; a Newton failure restores the sub-step's start (state and
        // cell states, so that conversion is evaluated again at the new sub-step's end time)
        // and retries with h * factor, until the floor. The next step is of size dt again.
        NewtonInfo   info;
        unsigned int cuts  = 0;
        double       h     = dt;
        double       t_old = t_begin;
        while (t_old < t_end - 1e-9 * dt)
          {
            const double t = (t_end - (t_old + h) < 1e-9 * dt) ? t_end : t_old + h;
            const Vector<double>  start_state = solution;
            CellStates<dim>       start_cells; // copied only where conversion can change it
            if (cell_states.has_failure_zones())
              start_cells = cell_states;
            try
              {
                if (cell_states.has_failure_zones())
                  convert_failed_cells(t);
                const NewtonInfo sub =
                  do_time_step(t_old, t, prm.time.theta_for(t - t_old), largest_step_residual);
                largest_step_residual = std::max(largest_step_residual, sub.initial_residual);
                info.iterations += sub.iterations;
                info.jacobian_builds += sub.jacobian_builds;
                info.final_residual = sub.final_residual;
                t_old               = t;
              }
            catch (const NewtonFailure &e)
              {
                solution = start_state;
                if (cell_states.has_failure_zones())
                  cell_states = start_cells;
                jacobian_is_current = false;
                const double h_new  = h * prm.time.step_cut_factor;
                if (h_new < prm.time.minimum_time_step)
                  {
                    // The floor is reached: keep the last converged state, give up loudly.
                    finish_table();
                    write_snapshot(solution, t_old, "last_good");
                    std::ostringstream msg;
                    msg << e.what() << " [after " << cuts << " time-step cut(s) in the step to t = "
                        << t_end << " s; a further cut to dt = " << h_new
                        << " s would go below Time/Minimum time step = "
                        << prm.time.minimum_time_step << " s]";
                    // Lost because every line-search step inverted the mesh: an inversion,
                    // which the message locates, not a convergence failure.
                    if (!e.inversion.empty())
                      throw MeshInversion(msg.str());
                    throw NewtonFailure(msg.str());
                  }
                ++cuts;
                h = h_new;
                std::cout << "Time-step cut: Newton failed in the step from t = " << t_old
                          << " s to t = " << t << " s; retrying with dt = " << h << " s"
                          << std::endl;
              }
            catch (const std::exception &)
              {
                // Anything else (mesh inversion): keep the last converged state, give up.
                solution = start_state;
                finish_table();
                write_snapshot(solution, t_old, "last_good");
                throw;
              }
          }
        const auto f = compute_functionals(solution);
        write_row(t_end, info, f, wall() - t0, cuts);
        if (prm.output.verbose)
          std::cout << "  step " << step << " t = " << t_end << " s: " << info.iterations
                    << " Newton iterations" << (cuts ? ", " + std::to_string(cuts) + " cut(s)" : "")
                    << std::endl;
        maybe_write(t_end, step);
        if (!parameter_fingerprint.empty() && prm.output.checkpoint_interval > 0 &&
            step % prm.output.checkpoint_interval == 0)
          write_checkpoint(step);
      }
    finish_table();
  }

  double
  checkpoint_time(const std::string &file)
  {
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw std::runtime_error("cannot read " + file);
    const CheckpointHeader header  = get_checkpoint_header(in);
    const auto             entries = fingerprint_entries(header.fingerprint);
    if (entries.count("Time/Time step") == 0)
      throw std::runtime_error(file + " does not say its Time/Time step");
    return static_cast<double>(header.step) * std::stod(entries.at("Time/Time step"));
  }

  template class FSIProblem<2>;
  template class FSIProblem<3>;
} // namespace aortic
