// matchstick/coupling/deposition.hpp — exchange between the Lagrangian elements and the Eulerian
// cells (MODEL.md §7): the weights with which an element's volume and force are shared among
// cells, and the per-cell accumulators of the coupling (Eqs. 1, 2, 4, 17–18).
//
// Weights: cloud-in-cell (trilinear about the cell centres). Along each axis an element at
// s = x/h − ½ gives (1 − f) to cell ⌊s⌋ and f to cell ⌊s⌋ + 1, f = s − ⌊s⌋; within half a cell of
// a wall the whole weight stays in the wall cell. The eight weights are products of the three
// pairs and sum to 1 (to round-off), so the deposited volume equals the particles' volume and
// the deposited force equals the elements' force. The same weights interpolate a cell field to
// the element (its adjoint), which is what trilinear interpolation between cell centres is.
// CompactCellWeights holds the same weights in 32 bytes (three fractions, the first cell, the
// axes that step) for the workspace that carries them from the interpolation to the deposition.
// Threads: CellRange (contiguous cells) lets several workers deposit at once without a race and
// without changing a bit of the sums (each worker adds into its own cells, in element order).
// ElementExchange is what one element gives the deposition of a particle step (the coupled
// step's one exchange record); deposit_exchange adds records into the cells of one range, and
// deposit_elements, the engine, hands cell ranges balanced by element count to its workers.
//
// Accumulated over the particle steps of one gas step (Δt_gas = N Δt):
//   impulse_w[c]  = Σ_steps Σ_i w_ic F_i Δt      momentum the elements received [N s]
//   K_dt[c]       = Σ_steps Σ_i w_ic k_i Δt      k_i = |F_i|/|u_rel,i| [kg/s] (drag coefficient)
//   Kv_dt[c]      = Σ_steps Σ_i w_ic k_i v_i Δt  (drag-weighted particle velocity)
// and from the positions at the end: V_s[c] = Σ_i w_ic V_i [m³].
// The sources handed to the gas are then (ΔV the cell volume):
//   φg = 1 − V_s/ΔV                               Eq. (1)
//   f_sg = −impulse_w / (Δt_gas ΔV)               [N/m³], Eq. (2)'s source, Eq. (4)
//   K_sg = K_dt / (Δt_gas ΔV),  v̄_s = Kv_dt/K_dt  [kg/(m³ s)], [m/s]  (for Eqs. 17–18)
// so that over the gas step the gas receives exactly minus the momentum the elements received
// (Newton's third law, MODEL.md §2), whatever the ratio of particle to gas steps.
#pragma once

#include <matchstick/core/grid.hpp>
#include <matchstick/core/types.hpp>
#include <matchstick/detail/omp.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace matchstick::coupling {

/// The eight cells (with repetition at walls) and weights of a point.
struct CellWeights {
  std::array<std::size_t, 8> cell{};
  std::array<double, 8> w{};
};

namespace detail {
/// The two cells and the second's weight along one axis of n cells of size 1/inv_h.
inline void axis_pair(double x, double inv_h, int n, int& i0, int& i1, double& w1) noexcept {
  const double s = x * inv_h - 0.5;
  if (!(s > 0.0) || n == 1) { // also NaN
    i0 = i1 = 0;
    w1 = 0.0;
    return;
  }
  if (s >= static_cast<double>(n - 1)) {
    i0 = i1 = n - 1;
    w1 = 0.0;
    return;
  }
  // 0 < s < n − 1 here, so truncation is ⌊s⌋ (and exactly std::floor(s) as a double); without
  // SSE4.1 std::floor is a sequence of a dozen instructions, and this is the hot path.
  i0 = static_cast<int>(s);
  i1 = i0 + 1;
  w1 = s - static_cast<double>(i0);
}
} // namespace detail

/// Cloud-in-cell weights of x on the grid; Σ w = 1.
inline CellWeights cic_weights(const StructuredGrid& g, const Vec3& x) noexcept {
  int ix[2], iy[2], iz[2];
  double fx, fy, fz;
  const Vec3& r = g.inverse_spacing();
  detail::axis_pair(x.x(), r.x(), g.nx(), ix[0], ix[1], fx);
  detail::axis_pair(x.y(), r.y(), g.ny(), iy[0], iy[1], fy);
  detail::axis_pair(x.z(), r.z(), g.nz(), iz[0], iz[1], fz);
  const double wx[2] = {1.0 - fx, fx}, wy[2] = {1.0 - fy, fy}, wz[2] = {1.0 - fz, fz};
  CellWeights cw;
  int m = 0;
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a, ++m) {
        cw.cell[m] = g.index(ix[a], iy[b], iz[c]);
        cw.w[m] = wx[a] * wy[b] * wz[c];
      }
  return cw;
}

/// The same weights in 32 bytes instead of 128 (the coupling keeps one per element between the
/// interpolation and the deposition: 50 000 elements in the paper's case, 10⁶ at N = 100 000):
/// the three fractions, the first cell and which axes step to a second cell (an axis within
/// half a cell of a wall, or of a single cell, does not). expand() rebuilds exactly the
/// CellWeights of cic_weights (the same products in the same order, the same cell indices).
/// Cell indices must fit in 32 bits (RiserConfig allows at most 1000³ cells).
struct CompactCellWeights {
  std::array<double, 3> f{}; ///< fx, fy, fz: the weight of the second cell along each axis
  std::uint32_t base = 0;    ///< index of the first cell (i0, j0, k0)
  std::uint8_t steps = 0;    ///< bit a set: the second cell along axis a is i0 + 1, else i0
};

inline CompactCellWeights compact_cic_weights(const StructuredGrid& g, const Vec3& x) noexcept {
  int i0[3], i1[3];
  CompactCellWeights c;
  for (int a = 0; a < 3; ++a) {
    detail::axis_pair(x[a], g.inverse_spacing()[a], g.n(a), i0[a], i1[a],
                      c.f[static_cast<std::size_t>(a)]);
    if (i1[a] != i0[a]) c.steps = static_cast<std::uint8_t>(c.steps | (1u << a));
  }
  c.base = static_cast<std::uint32_t>(g.index(i0[0], i0[1], i0[2]));
  return c;
}

inline CellWeights expand(const StructuredGrid& g, const CompactCellWeights& c) noexcept {
  const double wx[2] = {1.0 - c.f[0], c.f[0]}, wy[2] = {1.0 - c.f[1], c.f[1]},
               wz[2] = {1.0 - c.f[2], c.f[2]};
  const std::size_t nx = static_cast<std::size_t>(g.nx()),
                    nxy = nx * static_cast<std::size_t>(g.ny());
  const std::size_t sx = (c.steps & 1u) ? 1 : 0, sy = (c.steps & 2u) ? nx : 0,
                    sz = (c.steps & 4u) ? nxy : 0;
  CellWeights cw;
  int m = 0;
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t j = 0; j < 2; ++j)
      for (std::size_t i = 0; i < 2; ++i, ++m) {
        cw.cell[static_cast<std::size_t>(m)] = c.base + i * sx + j * sy + k * sz;
        cw.w[static_cast<std::size_t>(m)] = wx[i] * wy[j] * wz[k];
      }
  return cw;
}

/// Cells [lo, hi) of one deposition worker (deposit_elements below balances the ranges by the
/// number of elements): every cell has one worker, which adds its contributions in element
/// order, so the sums are bitwise those of one worker.
struct CellRange {
  std::size_t lo = 0, hi = 0;
  bool operator()(std::size_t c) const noexcept { return c >= lo && c < hi; }
};

/// Trilinear interpolation of a cell-centred vector field at x (the adjoint of the deposition).
inline Vec3 interpolate(const StructuredGrid& g, const std::vector<Vec3>& field,
                        const Vec3& x) noexcept {
  const CellWeights cw = cic_weights(g, x);
  Vec3 v = Vec3::Zero();
  for (int m = 0; m < 8; ++m) v += cw.w[m] * field[cw.cell[m]];
  return v;
}
inline double interpolate(const StructuredGrid& g, const std::vector<double>& field,
                          const Vec3& x) noexcept {
  const CellWeights cw = cic_weights(g, x);
  double v = 0.0;
  for (int m = 0; m < 8; ++m) v += cw.w[m] * field[cw.cell[m]];
  return v;
}

/// Per-cell accumulators of one gas step, and the sources derived from them.
struct CouplingAccumulator {
  std::vector<Vec3> impulse_w; ///< Σ w F_i Δt [N s]
  std::vector<double> K_dt;    ///< Σ w k_i Δt [kg]
  std::vector<Vec3> Kv_dt;     ///< Σ w k_i v_i Δt [kg m/s]
  std::vector<double> V_s;     ///< Σ w V_i at the last deposition [m³]
  double time = 0.0;           ///< Σ Δt accumulated [s]

  void resize(std::size_t cells) {
    impulse_w.assign(cells, Vec3::Zero());
    K_dt.assign(cells, 0.0);
    Kv_dt.assign(cells, Vec3::Zero());
    V_s.assign(cells, 0.0);
    time = 0.0;
  }
  void clear_exchange() noexcept {
    std::fill(impulse_w.begin(), impulse_w.end(), Vec3::Zero());
    std::fill(K_dt.begin(), K_dt.end(), 0.0);
    std::fill(Kv_dt.begin(), Kv_dt.end(), Vec3::Zero());
    time = 0.0;
  }
  void clear_volume() noexcept { std::fill(V_s.begin(), V_s.end(), 0.0); }

  /// One element's force F_i (on the element) over Δt, with its drag coefficient k_i and
  /// velocity v_i.
  void deposit_force(const CellWeights& cw, const Vec3& F_i, double k_i, const Vec3& v_i,
                     double dt) noexcept {
    deposit_force(cw, F_i, k_i, v_i, dt, [](std::size_t) { return true; });
  }
  /// The same, into the cells `owns` (CellRange, or any c ↦ bool) only.
  template <class Owns>
  void deposit_force(const CellWeights& cw, const Vec3& F_i, double k_i, const Vec3& v_i, double dt,
                     const Owns& owns) noexcept {
    for (int m = 0; m < 8; ++m) {
      if (!owns(cw.cell[m])) continue;
      const double wdt = cw.w[m] * dt;
      impulse_w[cw.cell[m]] += wdt * F_i;
      K_dt[cw.cell[m]] += wdt * k_i;
      Kv_dt[cw.cell[m]] += (wdt * k_i) * v_i;
    }
  }
  void deposit_volume(const CellWeights& cw, double V_i) noexcept {
    for (int m = 0; m < 8; ++m) V_s[cw.cell[m]] += cw.w[m] * V_i;
  }

  /// Eq. (1): φg = 1 − V_s/ΔV, clamped to at least phi_g_min (a cell cannot hold more solid than
  /// a packed bed; the clamp is reported by the caller).
  double phi_g(std::size_t c, double dV, double phi_g_min = 0.0) const noexcept {
    return std::max(phi_g_min, 1.0 - V_s[c] / dV);
  }
  /// Source in the gas momentum equation [N/m³]: minus the elements' impulse per Δt_gas ΔV.
  Vec3 f_sg(std::size_t c, double dt_gas, double dV) const noexcept {
    return -impulse_w[c] / (dt_gas * dV);
  }
  /// Cell momentum-exchange coefficient K_sg [kg/(m³ s)].
  double K_sg(std::size_t c, double dt_gas, double dV) const noexcept {
    return K_dt[c] / (dt_gas * dV);
  }
  /// Drag-weighted mean particle velocity in the cell [m/s] (zero in an empty cell).
  Vec3 v_s(std::size_t c) const noexcept {
    return K_dt[c] > 0.0 ? Vec3(Kv_dt[c] / K_dt[c]) : Vec3::Zero();
  }
};

/// The total drag momentum the elements received during the accumulated steps [N s].
inline Vec3 total_element_impulse(const CouplingAccumulator& acc) noexcept {
  Vec3 s = Vec3::Zero();
  for (const auto& v : acc.impulse_w) s += v;
  return s;
}

/// What one element gives the deposition of a particle step (88 B): the coupled step's exchange
/// record, written by element_forces (phases.hpp) and read by deposit_exchange.
struct ElementExchange {
  CompactCellWeights cw; ///< CIC weights at the element centre (interpolation = deposition)
  Vec3 F = Vec3::Zero(); ///< drag on the element, Su + Sp (u_g − v), + its share of the lift [N]
  double Sp = 0.0;       ///< implicit drag coefficient k_i [kg/s]
  Vec3 v = Vec3::Zero(); ///< element velocity (Eq. 22) [m/s]
};

/// Each record's −F Δt, k Δt, k v Δt into its cells that lie in `cells`, in record order (the
/// momentum the elements received is impulse_w; the gas gets minus it, Eq. 2). The time Δt is
/// not added to acc.time: the step that accumulates does that once. With parcels of W real
/// cylinders each (RiserConfig::parcel_weight) the caller passes W Δt for dt: every record then
/// stands for W elements (W = 1 leaves the sums bitwise as they are).
inline void deposit_exchange(CouplingAccumulator& acc, const StructuredGrid& grid,
                             std::span<const ElementExchange> ex, double dt,
                             CellRange cells) noexcept {
  if (cells.lo == 0 && cells.hi >= grid.cells()) { // all cells: no ownership test
    for (const ElementExchange& x : ex) acc.deposit_force(expand(grid, x.cw), x.F, x.Sp, x.v, dt);
    return;
  }
  // the largest index step from an element's first cell to its last (x, y and z neighbours):
  // records whose eight cells all lie outside the range are skipped on the first cell alone
  const std::size_t reach =
      1 + static_cast<std::size_t>(grid.nx()) +
      static_cast<std::size_t>(grid.nx()) * static_cast<std::size_t>(grid.ny());
  for (const ElementExchange& x : ex) {
    if (x.cw.base >= cells.hi || x.cw.base + reach < cells.lo) continue;
    acc.deposit_force(expand(grid, x.cw), x.F, x.Sp, x.v, dt, cells);
  }
}

/// Elements per deposition worker below which fewer workers are used (a parallel region costs
/// more than it saves on small populations; the sums do not depend on the count).
inline constexpr std::size_t min_elements_per_deposit_thread = 8192;

/// The deposition engine: deposit_exchange of every record, by up to `max_workers` OpenMP threads
/// (default 1, see below). With T workers each owns a contiguous range of cells holding about 1/T
/// of the records' first cells (a dense bed in a few cells still splits) and walks the records in
/// order, skipping those whose eight cells lie outside its range: every cell sums its
/// contributions in record order, bitwise the sums of one worker for any T.
/// Why one worker by default: the deposition streams its records through memory and scatters
/// into three cell arrays; on the 2-core development machine it is bound by memory, not
/// arithmetic, and two workers were no faster with the cylinders spread over the riser (852
/// against 887 µs per deposition of 50000 elements) and 2.4× slower with the bed on the
/// distributor (2180 against 900 µs: most elements reach into one worker's cells, and the workers
/// write the same few hot cache lines). The result does not depend on the choice.
/// No allocation after the first call of a size (the balancing arrays are kept per thread).
inline void deposit_elements(CouplingAccumulator& acc, const StructuredGrid& grid,
                             std::span<const ElementExchange> ex, double dt,
                             std::size_t max_workers = 1) {
  const std::size_t ne = ex.size(), cells = grid.cells();
  const std::size_t T = std::min({static_cast<std::size_t>(matchstick::detail::max_threads()),
                                  std::max<std::size_t>(1, max_workers),
                                  std::max<std::size_t>(1, ne / min_elements_per_deposit_thread)});
  if (T == 1) {
    deposit_exchange(acc, grid, ex, dt, CellRange{0, cells});
    return;
  }
  // the ranges: cumulative count of records by first cell, cut at multiples of ne/T
  static thread_local std::vector<std::size_t> count, bounds;
  count.assign(cells, 0);
  for (const ElementExchange& x : ex) ++count[x.cw.base];
  bounds.assign(T + 1, cells);
  bounds[0] = 0;
  std::size_t cum = 0, t = 1;
  for (std::size_t c = 0; c < cells && t < T; ++c) {
    cum += count[c];
    while (t < T && cum * T >= t * ne) bounds[t++] = c + 1;
  }
  const std::size_t* b = bounds.data();
  MATCHSTICK_OMP(omp parallel num_threads(static_cast<int>(T))) {
    // the team may be smaller than T (nested in another parallel region, OMP_DYNAMIC, a thread
    // limit): each member takes every nt-th range, so every range is still done, by one thread
    const auto tid = static_cast<std::size_t>(matchstick::detail::thread_num());
    const auto nt = static_cast<std::size_t>(matchstick::detail::num_threads());
    for (std::size_t w = tid; w < T; w += nt)
      if (b[w] < b[w + 1]) deposit_exchange(acc, grid, ex, dt, CellRange{b[w], b[w + 1]});
  }
}

} // namespace matchstick::coupling
