// matchstick/coupling/phases.hpp — the named phases of the coupled step (Cai et al. 2016,
// Section 2.2.4; MODEL.md §7), each a free function a test or a benchmark can call on ten
// particles. In the paper's order:
//
//   interpolate_gas   gas velocity and void fraction at every element centre (trilinear between
//                     cell centres, deposition.hpp), element velocities v_i = u0 + ω × r_i (Eq. 22)
//   element_forces    drag on every element, F_i = Su_i + Sp_i (u_g,i − v_i) (Eqs. 4–8), summed
//                     to the wrench about the centroid (Eqs. 20–21), plus the optional pitching
//                     torque (MODEL.md §2)
//   advance_bodies    RK4 of Eqs. (24)–(26) with the wrench held over the step
//   (collisions: walls and particle pairs — riser.hpp, with the issue-4 collider)
//   deposit_exchange  each element's −F_i Δt, Sp_i Δt, Sp_i v_i Δt into the cells (conserving,
//                     deposition.hpp) — every particle step; threads own cells (cell mod T), so
//                     the sums are bitwise those of one thread
//   deposit_volume    each element's V_i — at the end of a gas step (Eq. 1)
//   gas_sources       φg, f_sg, I_k, I_ε per cell (Eqs. 1, 2, 17, 18) from the accumulators
//   (advance the gas: KEpsilonGrid::advance, every N particle steps)
//
// The printed paper's element force, F_i = K V_i (v_g − v_i) without the 1/φs of MODEL.md §2, is
// the adapter ElementForceForm<Law>{law, printed = true} below (the law's force times φs).
//
// Units SI; workspaces are allocated once per population size (no allocation per step).
#pragma once

#include <matchstick/coupling/deposition.hpp>
#include <matchstick/drag_correlation.hpp>
#include <matchstick/euler_rigid_body.hpp>
#include <matchstick/gauss_legendre_cylinder.hpp>
#include <matchstick/grid.hpp>
#include <matchstick/particles.hpp>
#include <matchstick/pitching_torque.hpp>
#include <matchstick/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

// OpenMP loops over particles when compiled with OpenMP; plain loops (and no unknown-pragma
// warnings) otherwise. Each iteration touches one particle only, and the deposition's workers
// own disjoint cells, so results do not depend on the thread count.
#if !defined(MATCHSTICK_OMP)
#if defined(_OPENMP)
#define MATCHSTICK_OMP(x) _Pragma(#x)
#else
#define MATCHSTICK_OMP(x)
#endif
#endif

namespace matchstick::coupling {

inline constexpr int n_elements = 10; ///< Gauss–Legendre elements per cylinder (Table 2)
using Cylinder = GaussLegendreCylinder<n_elements>;

/// Element-force form as a value: the sound F_i = K V_i w_i/φs or the printed one (× φs).
template <DragLaw Law> struct ElementForceForm {
  using Params = typename Law::Params;
  static constexpr DragScope scope = Law::scope;
  Law law{};
  bool printed = false;
  /// The form applied to a law's force: as it is (sound), or × φs (printed).
  static DragForce form(const DragForce& f, double phi_g, bool printed) noexcept {
    if (!printed) return f;
    const double phi_s = std::clamp(1.0 - phi_g, 0.0, 1.0);
    return {phi_s * f.Su, phi_s * f.Sp};
  }
  DragForce segment_force(const DragSegment& seg, const Vec3& w, double phi_g,
                          const Gas& gas) const noexcept {
    return form(law.segment_force(seg, w, phi_g, gas), phi_g, printed);
  }
  double drag_coefficient(const DragSegment& seg, const Vec3& w, const Gas& gas) const noexcept {
    return law.drag_coefficient(seg, w, gas);
  }
  double reference_area(const DragSegment& seg, const Vec3& w) const noexcept {
    return law.reference_area(seg, w);
  }

  /// The form around a law bound to one cylinder (see bind_cylinder below).
  template <class BoundLaw> struct Bound {
    BoundLaw law{};
    bool printed = false;
    DragForce segment_force(const DragSegment& seg, const Vec3& w, double phi_g,
                            const Gas& gas) const noexcept {
      return form(law.segment_force(seg, w, phi_g, gas), phi_g, printed);
    }
  };
  /// Forwards the law's optional bind_cylinder (drag_correlation.hpp), so that cylinder_drag()
  /// does the law's shape-only work once per cylinder (HolzerSommerfeldDrag: once per shape and
  /// thread); bitwise the unbound form's forces.
  auto bind_cylinder(double d, double L) const noexcept requires requires(const Law& l, double x) {
    l.bind_cylinder(x, x);
  }
  {
    using BoundLaw = decltype(law.bind_cylinder(d, L));
    return Bound<BoundLaw>{law.bind_cylinder(d, L), printed};
  }
};

/// Per-element and per-particle scratch of the coupled step (Pinocchio's "Data").
struct CouplingWorkspace {
  std::vector<Vec3> x_el;                ///< element centres, world [m]
  std::vector<Vec3> v_el;                ///< element velocities (Eq. 22) [m/s]
  std::vector<Vec3> u_g_el;              ///< gas velocity at the element [m/s]
  std::vector<double> phi_g_el;          ///< void fraction at the element
  std::vector<DragForce> drag_el;        ///< Su_i, Sp_i
  std::vector<CompactCellWeights> cw_el; ///< CIC weights of x_el (interpolation = deposition)
  std::vector<Wrench> wrench;            ///< per particle, world, about the centroid

  void resize(std::size_t particles) {
    const std::size_t ne = particles * n_elements;
    x_el.resize(ne);
    v_el.resize(ne);
    u_g_el.resize(ne);
    phi_g_el.resize(ne);
    drag_el.resize(ne);
    cw_el.resize(ne);
    wrench.resize(particles);
  }
  Vec3 element_force(std::size_t e) const noexcept { return drag_el[e].force(u_g_el[e] - v_el[e]); }
};

/// The element geometry of particle n, cached while the size stays the same.
class ElementGeometry {
public:
  const Cylinder& of(const CylinderParticles& P, std::size_t n) {
    if (!cyl_ || P.d[n] != cyl_->d() || P.L[n] != cyl_->L()) cyl_.emplace(P.d[n], P.L[n]);
    return *cyl_;
  }

private:
  std::optional<Cylinder> cyl_;
};

/// Phase 1 for one particle n: its elements' centres x, velocities v (Eq. 22), CIC weights cw,
/// and the gas velocity u_g and void fraction phi interpolated there (n_elements values each,
/// written at the pointers). The phases and particle_pass.hpp share it.
inline void interpolate_particle(const StructuredGrid& grid, const std::vector<Vec3>& u_g_cells,
                                 const std::vector<double>& phi_g_cells, const CylinderParticles& P,
                                 std::size_t n, const Cylinder& cyl, Vec3* x, Vec3* v,
                                 CompactCellWeights* cw_el, Vec3* u_g, double* phi_g) noexcept {
  const Vec3 p = P.axis(n);
  const Vec3 omega_w = P.omega_w(n);
  for (int i = 0; i < n_elements; ++i) {
    x[i] = P.x_w[n] + cyl.a(i) * p;
    v[i] = cyl.element_velocity(i, P.u_w[n], omega_w, p); // Eq. (22)
    cw_el[i] = compact_cic_weights(grid, x[i]);
    const CellWeights cw = expand(grid, cw_el[i]);
    Vec3 u = Vec3::Zero();
    double phi = 0.0;
    for (int m = 0; m < 8; ++m) {
      u += cw.w[m] * u_g_cells[cw.cell[m]];
      phi += cw.w[m] * phi_g_cells[cw.cell[m]];
    }
    u_g[i] = u;
    phi_g[i] = phi;
  }
}

/// Phase 1: element centres and velocities, gas velocity and void fraction at the elements.
inline void interpolate_gas(const StructuredGrid& grid, const std::vector<Vec3>& u_g_cells,
                            const std::vector<double>& phi_g_cells, const CylinderParticles& P,
                            CouplingWorkspace& ws) {
  ws.resize(P.size());
  const long np = static_cast<long>(P.size());
  MATCHSTICK_OMP(omp parallel) {
    ElementGeometry geo; // one per thread
MATCHSTICK_OMP(omp for schedule(static))
for (long ln = 0; ln < np; ++ln) {
  const auto n = static_cast<std::size_t>(ln);
  const std::size_t e0 = n * n_elements;
  interpolate_particle(grid, u_g_cells, phi_g_cells, P, n, geo.of(P, n), &ws.x_el[e0], &ws.v_el[e0],
                       &ws.cw_el[e0], &ws.u_g_el[e0], &ws.phi_g_el[e0]);
}
  }
}

/// Phase 2: drag on every element and the wrench on every particle (Eqs. 4–8, 20–21).
/// `extra(n, p_w, w_c, F_drag)` returns an additional Wrench (w_c the volume-weighted centroid
/// slip, F_drag the cylinder's drag): the pitching-torque policy (PitchingExtra), or nothing.
struct NoExtraWrench {
  Wrench operator()(std::size_t, const Vec3&, const Vec3&, const Vec3&) const noexcept {
    return {};
  }
};

/// The pitching torque (pitching_torque.hpp) as an extra wrench: a pure couple.
template <PitchingTorqueModel T> struct PitchingExtra {
  T model{};
  const CylinderParticles* P = nullptr;
  Gas gas{};
  Wrench operator()(std::size_t n, const Vec3& p, const Vec3& w_c, const Vec3& F) const noexcept {
    PitchingInput in;
    in.d = P->d[n];
    in.L = P->L[n];
    in.p = p;
    in.w = w_c;
    in.F = F;
    in.gas = gas;
    // models with shape-only work bind to the cylinder (Munk: k2 − k1 once per shape and thread)
    if constexpr (requires { model.bind_cylinder(in.d, in.L); })
      return {Vec3::Zero(), model.bind_cylinder(in.d, in.L).torque(in)};
    else
      return {Vec3::Zero(), model.torque(in)};
  }
};

/// Phase 2 for one particle n: the drag on its elements (out, n_elements values) from their
/// velocities v, gas velocities u_g and void fractions phi_g, and the particle's wrench about the
/// centroid plus extra(n, p, w_c, F). The phases and particle_pass.hpp share it.
template <DragLaw Law, class Extra>
Wrench particle_wrench(const Law& law, const Gas& gas, const CylinderParticles& P, std::size_t n,
                       const Cylinder& cyl, const Vec3* v, const Vec3* u_g, const double* phi_g,
                       DragForce* out, const Extra& extra) noexcept {
  CylinderElements ce;
  ce.d = P.d[n];
  ce.L = P.L[n];
  ce.p = P.axis(n);
  ce.rho_s = P.mass[n].m / (0.25 * pi * P.d[n] * P.d[n] * P.L[n]);
  ce.a = std::span<const double>(cyl.offsets());
  ce.V = std::span<const double>(cyl.volumes());
  ce.l = std::span<const double>(cyl.lengths());
  Wrench W = cylinder_drag(
      law, ce, std::span<const Vec3>(v, n_elements), std::span<const Vec3>(u_g, n_elements),
      std::span<const double>(phi_g, n_elements), gas, std::span<DragForce>(out, n_elements));
  // the slip at the centroid (volume weighted) for the extra wrench
  Vec3 w_c = Vec3::Zero();
  double V = 0.0;
  for (int i = 0; i < n_elements; ++i) {
    w_c += cyl.V(i) * (u_g[i] - v[i]);
    V += cyl.V(i);
  }
  W += extra(n, ce.p, Vec3(w_c / V), Vec3(W.F));
  return W;
}

template <DragLaw Law, class Extra = NoExtraWrench>
void element_forces(const Law& law, const Gas& gas, const CylinderParticles& P,
                    CouplingWorkspace& ws, const Extra& extra = {}) {
  const long np = static_cast<long>(P.size());
  MATCHSTICK_OMP(omp parallel) {
    ElementGeometry geo; // one per thread
MATCHSTICK_OMP(omp for schedule(static))
for (long ln = 0; ln < np; ++ln) {
  const auto n = static_cast<std::size_t>(ln);
  const std::size_t e0 = n * n_elements;
  ws.wrench[n] = particle_wrench(law, gas, P, n, geo.of(P, n), &ws.v_el[e0], &ws.u_g_el[e0],
                                 &ws.phi_g_el[e0], &ws.drag_el[e0], extra);
}
  }
}

/// Phase 3 for one particle n: Eqs. (24)–(26), RK4 with the wrench W held over Δt.
inline void advance_particle(CylinderParticles& P, std::size_t n, const Wrench& W, double dt,
                             const Vec3& g) noexcept {
  RigidBodyState s{P.x_w[n], P.u_w[n], P.q_wb[n], P.omega_b[n]};
  EulerRigidBody<>::step(s, P.mass[n], dt, W, g);
  P.x_w[n] = s.x_w;
  P.u_w[n] = s.u_w;
  P.q_wb[n] = s.q_wb;
  P.omega_b[n] = s.omega_b;
}

/// Phase 3: Eqs. (24)–(26), RK4 with the wrench held over Δt.
inline void advance_bodies(CylinderParticles& P, const std::vector<Wrench>& wrench, double dt,
                           const Vec3& g = gravity()) {
  const long np = static_cast<long>(P.size());
MATCHSTICK_OMP(omp parallel for schedule(static))
for (long ln = 0; ln < np; ++ln) {
  const auto n = static_cast<std::size_t>(ln);
  advance_particle(P, n, wrench[n], dt, g);
}
}

/// Elements per deposition worker below which fewer workers are used (a parallel region costs
/// more than it saves on small populations; the sums do not depend on the count).
inline constexpr std::size_t min_elements_per_deposit_thread = 8192;

/// Phase 5a: the exchange of one particle step. With T OpenMP threads every thread walks all
/// elements in order and adds into the cells it owns (CellOwner: cell mod T), so each cell sums
/// its contributions in element order: the result is bitwise that of one thread, for any T.
/// The weights are those interpolate_gas computed at the same positions.
inline void deposit_exchange(CouplingAccumulator& acc, const StructuredGrid& grid,
                             const CouplingWorkspace& ws, std::size_t particles, double dt) {
  const std::size_t ne = particles * n_elements;
#if defined(_OPENMP)
  const int T = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(omp_get_max_threads()),
                            std::max<std::size_t>(1, ne / min_elements_per_deposit_thread)));
#endif
  MATCHSTICK_OMP(omp parallel num_threads(T)) {
    CellOwner owns;
#if defined(_OPENMP)
    owns.t = static_cast<std::size_t>(omp_get_thread_num());
    owns.T = static_cast<std::size_t>(omp_get_num_threads());
#endif
    for (std::size_t e = 0; e < ne; ++e) {
      const CellWeights cw = expand(grid, ws.cw_el[e]);
      if (owns.T > 1) { // skip the elements with no cell of this worker before any arithmetic
        bool any = false;
        for (int m = 0; m < 8; ++m) any = any || owns(cw.cell[m]);
        if (!any) continue;
      }
      acc.deposit_force(cw, ws.element_force(e), ws.drag_el[e].Sp, ws.v_el[e], dt, owns);
    }
  }
  acc.time += dt;
}

/// Phase 5b: element volumes at the current positions (Eq. 1). Serial: it runs once per gas
/// step, and computing the weights (which every worker would repeat) is most of its cost.
inline void deposit_volume(CouplingAccumulator& acc, const StructuredGrid& grid,
                           const CylinderParticles& P) {
  acc.clear_volume();
  ElementGeometry geo;
  for (std::size_t n = 0; n < P.size(); ++n) {
    const Cylinder& cyl = geo.of(P, n);
    const Vec3 p = P.axis(n);
    for (int i = 0; i < n_elements; ++i)
      acc.deposit_volume(cic_weights(grid, P.x_w[n] + cyl.a(i) * p), cyl.V(i));
  }
}

/// The total drag momentum the elements received during the accumulated steps [N s].
inline Vec3 total_element_impulse(const CouplingAccumulator& acc) noexcept {
  Vec3 s = Vec3::Zero();
  for (const auto& v : acc.impulse_w) s += v;
  return s;
}

} // namespace matchstick::coupling
