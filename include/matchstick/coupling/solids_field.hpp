// matchstick/coupling/solids_field.hpp — SolidsField: the solid fraction at the particle scale,
// on a deposition grid finer than the gas grid (a two-grid formulation: Deb & Tafti 2013, Powder
// Technol. 246:232), with the particle normal stress of MP-PIC on it (forces/particle_stress.hpp)
// and the packing correction that applies the stress to the cylinders. Not in the paper
// (MODEL.md §9): the paper's void fraction is the 100 mm gas-cell average, in which a packed
// 16 mm layer of cylinders reads φg = 0.92 where the particles really sit at φg ≈ 0.5.
//
// ---- The fine grid ------------------------------------------------------------------------------
// The gas grid's box with every cell cut into r_x × r_y × r_z cells (default 4 × 4 × 25: the
// paper's 100 mm cells become 25 × 25 × 4 mm, about one cylinder length across and one diameter
// high, so a bed a few diameters deep is resolved in height). Every fine cell lies in one gas
// cell. Each element (volume V_i, velocity v_i, centre x_i) is deposited with the cloud-in-cell
// weights of deposition.hpp on the fine grid:
//   V_c = Σ_i w_ic V_i,  (V u)_c = Σ_i w_ic V_i v_i,  φs,c = V_c / ΔV_f.
// Conservative restriction to the gas cells for Eqs. (1)–(3): V_s(gas cell) = Σ V_c over its fine
// cells, so the solid volume on the gas grid equals the particles' volume exactly (to round-off).
// Only the cells touched since the last clear() are visited (a list), so a step costs what the
// elements cost, not what the fine grid's size costs (with a kernel, also its diffusion over the
// whole layers the deposit reaches).
// deposit_cylinders() deposits a whole population with OpenMP: the element records (fine-grid
// weights, volume, velocity) are computed over the cylinders in parallel, then each worker owns a
// band of whole fine-cell layers (balanced by the records' first layers) and adds, in record
// order, only into its own cells. Every cell's sums are therefore bitwise those of one worker,
// whatever the thread count, and the restriction to the gas cells sums the fine cells in index
// order. SolidsMoments::volume deposits V alone (what the drag's voidage and Eq. 1 read: the
// Riser's deposition for a gas step); ::full also ū and τ_p (what the correction reads: the
// Riser's deposition at each step's start).
//
// ---- The kernel ---------------------------------------------------------------------------------
// CIC on cells of size h_a spreads an element with the hat kernel of variance h_a²/6 per axis,
// so with the bare CIC the field's smoothing, and with it the particle stress and the sampled
// voidage, change with the refinement. Measured at 2.5 m/s: the collision rate per cylinder went
// 38 → 34 → 25 1/s for fine cells 50, 25 and 12.5 mm across, and the granular temperature fell
// 3× from 25 to 12.5 mm; with the stress off neither moved. set_kernel(σ) fixes the kernel
// instead: where h_a²/6 < σ_a² the deposit is diffused along axis a over the pseudo-time T_a with
// 2 T_a = σ_a² − h_a²/6 (diffusion-based coarse graining: Sun & Xiao 2015, Int. J. Multiphase
// Flow 77:142; the heat kernel of variance 2T convolved with the hat adds their variances), so the
// deposit's variance is σ_a² on any grid at least that fine (averaged over an element's place in
// its cell, and away from the walls, whose no-flux reflection narrows it). τ_p is a function of
// the deposit, so its noise is what the kernel fixes. What an element reads back (φs, ∇τ, ū at its
// centre) is the adjoint CIC of the field, which adds the hat's h_a²/6 again: a 12.5 mm grid's
// sampled field is still about 20 % narrower across than the 25 mm grid's (measured: the bed's
// collision rate then differs by 5 %, against 25 % with the bare CIC).
// Explicitly: n_a = ⌈(σ_a² − h_a²/6)/h_a²⌉ steps of φ_c += λ_a (φ_c+1 − 2 φ_c + φ_c−1), λ_a =
// (σ_a² − h_a²/6)/(2 n_a h_a²) ≤ ½ (positive, stable), no flux through the walls, so the volume is
// conserved (to round-off) and stays ≥ 0; σ_a ≤ 8 h_a (at most 64 steps). V and, for
// SolidsMoments::full, Σ w V v are diffused (ū stays their ratio); τ_p is then taken from the
// diffused φs. Layers (x, y) and columns (z) are independent, so threads over them give the same
// sums for any count. σ_a = 0, or σ_a² ≤ h_a²/6, leaves axis a the bare CIC (the default of this
// class; the Riser's default is the CIC of the paper's 25 × 25 × 4 mm fine cells, so that case is
// unchanged: RiserConfig::solids_kernel). The serial deposit() does not diffuse.
//
// ---- At a point (an element centre)
// --------------------------------------------------------------- The same weights interpolate
// (their adjoint): φs(x) = Σ w_c φs,c, the local mean particle velocity ū(x) = Σ w_c (V u)_c / Σ
// w_c V_c, and the gradients of the trilinear interpolants ∇φs(x), ∇τ(x) (the derivative of the
// weights; zero across an axis within half a fine cell of a wall, where the weights do not step).
//
// ---- The packing correction (Snider 2001, J. Comput. Phys. 170:523; O'Rourke & Snider 2010,
//      Chem. Eng. Sci. 65:6014; the explicit packing scheme as MP-PIC codes apply it) ---------
// Per cylinder, from its elements: the stress force F_τ = Σ_i −V_i ∇τ(x_i)/φs(x_i) (φs floored
// at phi_s_floor) and its torque M_τ = Σ_i r_i × F_τ,i; the volume-mean ū and ∇φs. With
// u_rel = u0 − u_ref, the correction is applied only when the cylinder moves towards denser
// packing, u_rel·∇φs > 0:
//   Δu_raw = Δt F_τ / m,   Δu_a = minmod(Δu_raw,a, −(1 + e) u_rel,a)   (per component a)
// (minmod(a, b) = the one of smaller magnitude when a and b have the same sign, else 0), so the
// stress at most reverses the velocity relative to u_ref with restitution e. The reference is
// the local mean particle velocity ū (OpenFOAM's "relative" limiter) or the walls' frame, u_ref
// = 0 ("absolute"), whichever allows the larger change: with ū alone a bed settling onto the
// distributor is never stopped, because its mean falls with it, and the whole bed sinks into
// one overlapping layer (tested: φs reaches 2 without the walls' frame). The
// velocity gets Δu, the position Δu Δt (the correction acts within the step; the Riser deposits
// the field once per step, at the step's start, and its drag reads that field at the corrected
// positions, a fraction of a fine cell away: an O(Δt) splitting), and the angular
// momentum s Δt M_τ with s = |Δu|/|Δu_raw| ≤ 1 (the same limiting), its angular velocity change
// capped so that the ends move no faster than |Δu| relative to the centroid.
//
// ---- The reaction (not in the sources) -------------------------------------------------------
// The limited correction alone does not conserve momentum: a cylinder moving into denser packing
// is stopped, and nothing pushes back on the packing. The stress −∇τ summed over a region is the
// stress on its boundary, but the limiter applies it only to the cylinders moving into the
// packing, mostly the ones falling into a denser layer below them, so inside a fluidized bed the
// corrections add up to an upward force that no wall exerts. Measured: 800 cylinders at 3 m/s in
// a 0.1 × 0.1 m riser on 50 mm gas cells, fluidized (expanded 2×, near Richardson–Zaki), were
// carried 30–43 % by the corrections and 57–70 % by the gas; on the paper's grid at 3 m/s, about
// 9 %. With the reaction (PackingReaction given), each corrected cylinder's momentum change
// m Δu goes back, with the opposite sign, to the packing it was stopped by: the cylinders one fine
// cell on in the direction it was moving. Along the axis a of Δu's largest component, element i
// deposits −ρ V_i Δu into the fine cell one on from its nearest cell c_i (the largest of its CIC
// weights) along a, against the sign of Δu_a (the way it moved relative to the packing):
// R_c' += −ρ V_i Δu, c' = c_i ∓ e_a (the whole vector, as a contact's force goes to the one it
// touches; the nearest cell rather than its eight CIC cells moved: the mean target is the same,
// one cell on, and the serial deposit an eighth of the work), and every cylinder k receives
//   Δu_k' = (1/m_k) Σ_i Σ_c w_ic V_i R_c / V_c      (V_c = Σ w V of the same records, bare CIC)
// so Σ_k m_k Δu_k' = −Σ m Δu exactly (to round-off): the correction becomes a contact force
// between a cylinder and the ones it presses on, as the stress it limits is. A target cell that
// holds no cylinder gives its share to the element's own cell instead; a target beyond a side wall
// or the distributor is the wall's (it bears that part), one beyond the top (the outlet, no wall)
// the element's own cell's, and a wall takes the component normal to it where the corrected
// cylinder lies within one fine cell of it (the top is the outlet). The one-
// cell step is what makes a poured bed stand: with the share given to the cells the corrected
// cylinder itself samples (tried first), a landing cylinder's momentum went mostly to its own
// layer, which kept pressing on the layer below, and the stress torque on cylinders spanning a
// dense layer over a looser one stood them up on end: the pour stood at φs 0.430 with 42 % of the
// cylinders tilted more than 20°, against 0.464 and 6 % with the step (5000 RT 8 cylinders, gas
// off, 1.5 s; 0.449 and 5 % without the reaction). A cylinder can still get back a share of its
// own reaction (where it reaches into the target cells), so a correction stops it a little less.
// The reaction's angular momentum is not handed back (the shares change the centroid velocities
// only). The reaction's deposit runs serially in storage order and the shares in parallel over
// cylinders, each writing itself: the result does not depend on the thread count. The Riser's
// key `packing-reaction`: on in the sound model, off in the paper's (which has no stress).
//
// Units SI. Allocation only in the constructor, and in the touched lists until they have held
// the most cells a deposit reached (with a kernel: its runs of layers); none per step
// after that.
#pragma once

#include <matchstick/body/gauss_legendre_cylinder.hpp>
#include <matchstick/core/grid.hpp>
#include <matchstick/core/particles.hpp>
#include <matchstick/core/types.hpp>
#include <matchstick/coupling/deposition.hpp>
#include <matchstick/detail/omp.hpp>
#include <matchstick/forces/particle_stress.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace matchstick::coupling {

/// The fine grid of a gas grid refined r_a times along each axis.
inline StructuredGrid refined_grid(const StructuredGrid& g, const std::array<int, 3>& r) {
  for (int a = 0; a < 3; ++a)
    if (r[static_cast<std::size_t>(a)] < 1)
      throw InputError("solids field: refinement " +
                       std::to_string(r[static_cast<std::size_t>(a)]) + " along axis " +
                       std::to_string(a) + " must be at least 1");
  const Vec3 L = g.spacing().cwiseProduct(Vec3(g.nx(), g.ny(), g.nz()));
  return StructuredGrid(g.nx() * r[0], g.ny() * r[1], g.nz() * r[2], L.x(), L.y(), L.z());
}

/// What a point of the solids field gives: solid fraction, its gradient, the stress gradient
/// and the local mean particle velocity.
struct SolidsSample {
  double phi_s = 0.0;           ///< solid fraction [-]
  Vec3 grad_phi = Vec3::Zero(); ///< ∇φs [1/m]
  Vec3 grad_tau = Vec3::Zero(); ///< ∇τ_p [Pa/m]
  Vec3 u_mean = Vec3::Zero();   ///< ū, volume-weighted mean particle velocity [m/s]
  double weight_volume = 0.0;   ///< Σ w_c V_c [m³] (ū's denominator; 0: no particles near)
};

/// What the packing correction reads at an element: SolidsSample's numerators (φs is the one
/// division).
struct PackingSample {
  double phi_s = 0.0;           ///< solid fraction [-]
  Vec3 grad_V = Vec3::Zero();   ///< ∇(Σ w_c V_c) = ΔV_f ∇φs [m²]
  Vec3 grad_tau = Vec3::Zero(); ///< ∇τ_p [Pa/m]
  Vec3 Vu = Vec3::Zero();       ///< Σ w_c (V u)_c [m⁴/s] (ū's numerator)
  double weight_volume = 0.0;   ///< Σ w_c V_c [m³] (ū's denominator)
};

/// What one element gives the solids field: its fine-grid weights, volume and velocity (64 B).
struct SolidsRecord {
  CompactCellWeights cw; ///< CIC weights on the fine grid
  double V = 0.0;        ///< element volume [m³] (times the parcel weight W)
  Vec3 v = Vec3::Zero(); ///< element velocity, Eq. (22) [m/s] (unused for volume only)
};

/// Which moments a deposition sums: the volume alone, or the volume, Σ w V v and the stress.
enum class SolidsMoments : std::uint8_t { volume, full };

class SolidsField {
public:
  SolidsField() = default;
  SolidsField(const StructuredGrid& gas_grid, const std::array<int, 3>& refinement)
      : gas_(gas_grid), fine_(refined_grid(gas_grid, refinement)), r_(refinement) {
    const std::size_t n = fine_.cells();
    if (n > std::size_t{1} << 31)
      throw InputError("solids field: " + std::to_string(n) +
                       " fine cells (more than 2^31); use a smaller refinement");
    V_.assign(n, 0.0);
    mom_.assign(n, Moments{});
    touched_flag_.assign(n, 0);
    touched_.resize(static_cast<std::size_t>(std::max(1, matchstick::detail::max_threads())));
    phi_part_.assign(touched_.size(), 0.0);
    layer_held_.assign(static_cast<std::size_t>(fine_.nz()), 0);
    runs_.reserve(static_cast<std::size_t>(fine_.nz()));
    layers_.reserve(static_cast<std::size_t>(fine_.nz()));
    run_layers_.reserve(static_cast<std::size_t>(fine_.nz()));
    for (auto& t : touched_) t.reserve(std::min<std::size_t>(n, 1u << 14));
    layer_count_.assign(touched_.size() * static_cast<std::size_t>(fine_.nz()), 0);
    layer_first_.assign(layer_count_.size(), 0);
    layer_last_.assign(layer_count_.size(), 0);
    dV_ = fine_.cell_volume();
    for (int a = 0; a < 3; ++a) inv_h_[static_cast<std::size_t>(a)] = 1.0 / fine_.spacing()[a];
  }

  const StructuredGrid& grid() const noexcept { return fine_; }
  const std::array<int, 3>& refinement() const noexcept { return r_; }

  /// The kernel's standard deviation σ_a [m] per axis (header, "The kernel"): the diffusion steps
  /// n_a and their λ_a. 0 along an axis, or σ_a² ≤ h_a²/6: the bare CIC there.
  void set_kernel(const std::array<double, 3>& sigma) {
    std::array<int, 3> steps{0, 0, 0};
    std::array<double, 3> lambda{0.0, 0.0, 0.0};
    for (std::size_t a = 0; a < 3; ++a) { // all three checked before any is taken
      const double h = fine_.spacing()[static_cast<int>(a)];
      if (!(sigma[a] >= 0.0) || !std::isfinite(sigma[a]) || sigma[a] > max_kernel_cells * h)
        throw InputError("solids field: kernel sigma " + std::to_string(sigma[a]) +
                         " m along axis " + std::to_string(a) + " must be in [0, " +
                         std::to_string(max_kernel_cells * h) + "] m (at most " +
                         std::to_string(static_cast<int>(max_kernel_cells)) + " fine cells of " +
                         std::to_string(h) + " m)");
      const double var = sigma[a] * sigma[a] - h * h / 6.0;
      // (a σ meant as the CIC's own, h/√6, leaves a round-off remainder: no steps for it)
      if (var <= 1e-9 * h * h) continue;
      steps[a] = static_cast<int>(std::ceil(var / (h * h)));
      lambda[a] = var / (2.0 * steps[a] * h * h);
    }
    sigma_ = sigma, steps_ = steps, lambda_ = lambda;
    // the deposit before its diffusion, for the packing reaction's shares (bare_volume)
    if (smoothing())
      V_bare_.assign(fine_.cells(), 0.0);
    else
      V_bare_.clear();
  }
  /// The widest kernel, in fine cells per axis (σ ≤ 8 h: at most 64 diffusion steps).
  static constexpr double max_kernel_cells = 8.0;
  const std::array<double, 3>& kernel() const noexcept { return sigma_; }
  /// Diffusion steps per axis of the kernel (0: the bare CIC along that axis).
  const std::array<int, 3>& kernel_steps() const noexcept { return steps_; }
  bool smoothing() const noexcept { return steps_[0] + steps_[1] + steps_[2] > 0; }

  /// Forget every deposit (only the touched cells are visited).
  void clear() noexcept {
    for (auto& list : touched_) clear_list(list, mom_dirty_);
    mom_dirty_ = false;
  }

  /// Deposits one element: volume V [m³] moving at v [m/s], centred at x. Serial (the order of
  /// the deposits is the order of the sums: results do not depend on the thread count).
  void deposit(const Vec3& x, double V, const Vec3& v) {
    const CellWeights cw = cic_weights(fine_, x);
    for (int m = 0; m < 8; ++m) {
      const auto c = static_cast<std::uint32_t>(cw.cell[static_cast<std::size_t>(m)]);
      const double wV = cw.w[static_cast<std::size_t>(m)] * V;
      Moments& k = mom_[c];
      mom_dirty_ = true;
      if (!touched_flag_[c]) {
        touched_flag_[c] = 1;
        touched_[0].push_back(c); // capacity grows to the touched count once, then stays
      }
      V_[c] += wV;
      k.Vu[0] += wV * v.x();
      k.Vu[1] += wV * v.y();
      k.Vu[2] += wV * v.z();
    }
  }

  /// The records' workspace for deposit_records (kept: no allocation once the population's size
  /// has been seen). Record n·N + i is element i of cylinder n.
  std::vector<SolidsRecord>& records() noexcept { return rec_; }
  const std::vector<SolidsRecord>& records() const noexcept { return rec_; }

  /// clear(), then every record of records()[0, count) deposited by up to max_threads() workers
  /// (see the header), then finish(stress) (τ only for SolidsMoments::full). Returns the largest
  /// φs,c. With more than one worker the whole of it is one parallel region: each member clears
  /// its share of the last deposit's cell lists (disjoint), counts its share of the records by
  /// first layer (and notes each layer's first and last record), one member cuts the bands from
  /// the counts (exact integers: the same bands for any team), and each member deposits, then
  /// finishes, its own bands' cells, scanning only the run of records that can reach them.
  template <ParticleStressModel Stress>
  double deposit_records(std::size_t count, SolidsMoments moments, const Stress& stress) {
    const std::size_t nz = static_cast<std::size_t>(fine_.nz());
    const std::size_t nxy =
        static_cast<std::size_t>(fine_.nx()) * static_cast<std::size_t>(fine_.ny());
    const std::size_t T =
        std::min({touched_.size(), static_cast<std::size_t>(matchstick::detail::max_threads()),
                  std::max<std::size_t>(1, count / min_records_per_thread)});
    const std::size_t nb = std::min(T, max_bands);
    const bool full = moments == SolidsMoments::full;
    if (nb <= 1) { // (0: a default-constructed field, no worker lists)
      if (touched_.empty()) return 0.0;
      clear();
      if (full) mom_dirty_ = true;
      deposit_band(0, count, 0, nz, full, touched_[0]);
      if (smoothing()) return full ? smooth(true, stress) : smooth(false, NoParticleStress{});
      if (full) return finish(stress);
      return finish(NoParticleStress{});
    }
    const bool smooth_after = smoothing();
    // the bands: cumulative count of records by first layer, cut at multiples of count/nb
    std::array<std::size_t, max_bands + 1> band{};
    std::array<double, max_bands> phi_part{};
    const bool dirty = mom_dirty_;
    MATCHSTICK_OMP(omp parallel num_threads(static_cast<int>(nb))) {
      // a smaller team than asked (nesting, a thread limit): each member takes every nt-th share
      const auto tid = static_cast<std::size_t>(matchstick::detail::thread_num());
      const auto nt = static_cast<std::size_t>(matchstick::detail::num_threads());
      for (std::size_t w = tid; w < touched_.size(); w += nt) clear_list(touched_[w], dirty);
      std::size_t* row = layer_count_.data() + tid * nz;
      std::size_t* first = layer_first_.data() + tid * nz;
      std::size_t* last = layer_last_.data() + tid * nz;
      std::fill(row, row + nz, std::size_t{0});
      std::fill(first, first + nz, count);
      std::fill(last, last + nz, std::size_t{0});
      for (std::size_t r = count * tid / nt; r < count * (tid + 1) / nt; ++r) {
        const std::size_t k = rec_[r].cw.base / nxy;
        ++row[k];
        first[k] = std::min(first[k], r);
        last[k] = r + 1;
      }
      MATCHSTICK_OMP(omp barrier)
      MATCHSTICK_OMP(omp single) {
        band[0] = 0;
        for (std::size_t b = 1; b <= nb; ++b) band[b] = nz;
        std::size_t cum = 0, b = 1;
        for (std::size_t k = 0; k < nz && b < nb; ++k) {
          for (std::size_t t = 0; t < nt; ++t) cum += layer_count_[t * nz + k];
          while (b < nb && cum * nb >= b * count) band[b++] = k + 1;
        }
      } // (the single's barrier: every member sees the bands, and every list cleared)
      double mine = 0.0;
      for (std::size_t w = tid; w < nb; w += nt)
        if (band[w] < band[w + 1]) {
          // only the records that can reach the band: first layer in [band[w] − 1, band[w + 1])
          // (the storage is sorted by the centroids' fine cells, so they are nearly one run)
          std::size_t r0 = count, r1 = 0;
          for (std::size_t k = band[w] > 0 ? band[w] - 1 : 0; k < band[w + 1]; ++k)
            for (std::size_t t = 0; t < nt; ++t) {
              r0 = std::min(r0, layer_first_[t * nz + k]);
              r1 = std::max(r1, layer_last_[t * nz + k]);
            }
          if (r0 < r1) deposit_band(r0, r1, band[w], band[w + 1], full, touched_[w]);
          if (smooth_after) continue; // τ after the diffusion, below
          mine = std::max(mine, full ? finish_list(touched_[w], stress)
                                     : finish_list(touched_[w], NoParticleStress{}));
        }
      phi_part[tid] = mine;
    }
    mom_dirty_ = full;
    if (smooth_after) return full ? smooth(true, stress) : smooth(false, NoParticleStress{});
    phi_max_ = *std::max_element(phi_part.begin(), phi_part.end());
    return phi_max_;
  }

  /// The stress τ_p(φs,c) on every touched cell (untouched cells have φs = 0, τ = 0). Returns
  /// the largest φs,c.
  template <ParticleStressModel Stress> double finish(const Stress& stress) noexcept {
    double phi_max = 0.0;
    for (const auto& list : touched_) phi_max = std::max(phi_max, finish_list(list, stress));
    if constexpr (Stress::active) mom_dirty_ = true;
    phi_max_ = phi_max;
    return phi_max;
  }
  double max_phi_s() const noexcept { return phi_max_; }

  /// φs at a point (cheap: the drag needs only this).
  double phi_s(const Vec3& x) const noexcept {
    const CellWeights cw = cic_weights(fine_, x);
    double V = 0.0;
    for (int m = 0; m < 8; ++m)
      V += cw.w[static_cast<std::size_t>(m)] * V_[cw.cell[static_cast<std::size_t>(m)]];
    return V / dV_;
  }

  /// φs at the point whose fine-grid CIC weights are cw (a deposition record's).
  double phi_s(const CompactCellWeights& cw) const noexcept {
    const Stencil st = stencil(cw);
    const std::size_t sx = st.sx, sy = st.sy, sz = st.sz;
    const double(&wx)[2] = st.wx, (&wy)[2] = st.wy, (&wz)[2] = st.wz;
    double V = 0.0;
    for (std::size_t c = 0; c < 2; ++c)
      for (std::size_t b = 0; b < 2; ++b) {
        const std::size_t row = cw.base + b * sy + c * sz;
        V += wy[b] * wz[c] * (wx[0] * V_[row] + wx[1] * V_[row + sx]);
      }
    return V / dV_;
  }

  /// Whether τ_p is 0 on all eight cells of the weights cw: then ∇τ_p is 0 there too (the
  /// packing correction skips a cylinder whose elements all see this).
  bool stress_free(const CompactCellWeights& cw) const noexcept {
    const Stencil st = stencil(cw);
    for (std::size_t q = 0; q < 4; ++q) {
      const std::size_t c0 = cw.base + (q & 1u) * st.sy + (q >> 1) * st.sz;
      if (mom_[c0].tau != 0.0 || mom_[c0 + st.sx].tau != 0.0) return false;
    }
    return true;
  }

  /// Everything at a point (the packing correction).
  SolidsSample sample(const Vec3& x) const noexcept {
    return sample(compact_cic_weights(fine_, x));
  }

  /// Everything at the point whose fine-grid CIC weights are cw: packing_sample() with ū's
  /// division and ∇φs's 1/ΔV_f (one interpolant: the correction reads packing_sample directly).
  SolidsSample sample(const CompactCellWeights& cw) const noexcept {
    const PackingSample p = packing_sample(cw);
    SolidsSample out;
    out.phi_s = p.phi_s;
    out.grad_phi = p.grad_V / dV_;
    out.grad_tau = p.grad_tau;
    out.weight_volume = p.weight_volume;
    if (p.weight_volume > 0.0) out.u_mean = p.Vu / p.weight_volume;
    return out;
  }

  /// What the packing correction reads at the point whose fine-grid CIC weights are cw: the
  /// trilinear φs, ∇V, ∇τ and the numerator and denominator of ū. Along an axis that does not
  /// step (within half a fine cell of a wall) both cells are the wall's, so the gradient there
  /// is exactly 0.
  PackingSample packing_sample(const CompactCellWeights& cw) const noexcept {
    const Stencil st = stencil(cw);
    const std::size_t sx = st.sx, sy = st.sy, sz = st.sz;
    const double(&wx)[2] = st.wx, (&wy)[2] = st.wy, (&wz)[2] = st.wz;
    // the cells' pairs along x (rows q = b + 2c: cells (0, b, c) and (1, b, c)); the weights of
    // the pairs along each axis are the other two axes' products, as in sample()
    const double wyz[4] = {wy[0] * wz[0], wy[1] * wz[0], wy[0] * wz[1], wy[1] * wz[1]};
    double V = 0.0, gVx = 0.0, gTx = 0.0;
    double rowV[4], rowT[4]; // x-interpolated values of each row
    double Vu[3] = {0.0, 0.0, 0.0};
    for (std::size_t q = 0; q < 4; ++q) {
      const std::size_t c0 = cw.base + (q & 1u) * sy + (q >> 1) * sz, c1 = c0 + sx;
      const Moments& k0 = mom_[c0];
      const Moments& k1 = mom_[c1];
      const double V0 = V_[c0], V1 = V_[c1];
      rowV[q] = wx[0] * V0 + wx[1] * V1;
      rowT[q] = wx[0] * k0.tau + wx[1] * k1.tau;
      gVx += wyz[q] * (V1 - V0);
      gTx += wyz[q] * (k1.tau - k0.tau);
      V += wyz[q] * rowV[q];
      for (std::size_t a = 0; a < 3; ++a) Vu[a] += wyz[q] * (wx[0] * k0.Vu[a] + wx[1] * k1.Vu[a]);
    }
    // along y: rows (b = 1) − (b = 0) weighted by wz; along z: (c = 1) − (c = 0) weighted by wy
    const double gVy = wz[0] * (rowV[1] - rowV[0]) + wz[1] * (rowV[3] - rowV[2]);
    const double gTy = wz[0] * (rowT[1] - rowT[0]) + wz[1] * (rowT[3] - rowT[2]);
    const double gVz = wy[0] * (rowV[2] - rowV[0]) + wy[1] * (rowV[3] - rowV[1]);
    const double gTz = wy[0] * (rowT[2] - rowT[0]) + wy[1] * (rowT[3] - rowT[1]);
    PackingSample out;
    out.phi_s = V / dV_;
    out.weight_volume = V;
    out.grad_V = Vec3(gVx * inv_h_[0], gVy * inv_h_[1], gVz * inv_h_[2]);
    out.grad_tau = Vec3(gTx * inv_h_[0], gTy * inv_h_[1], gTz * inv_h_[2]);
    out.Vu = Vec3(Vu[0], Vu[1], Vu[2]);
    return out;
  }

  /// Conservative restriction: the solid volume of every gas cell (Σ of its fine cells) into
  /// V_s (resized to the gas grid's cells).
  /// Summed in fine-cell index order (the same for any number of deposition workers).
  void restrict_volume(std::vector<double>& V_s) const {
    V_s.assign(gas_.cells(), 0.0);
    const std::size_t n = V_.size();
    for (std::size_t c = 0; c < n; ++c) {
      if (!touched_flag_[c]) continue;
      const CellIndex f = fine_.cell(c);
      V_s[gas_.index(f.i / r_[0], f.j / r_[1], f.k / r_[2])] += V_[c];
    }
  }
  /// Solid volume of fine cell c [m³] and its volume-weighted velocity sum [m⁴/s].
  double cell_volume_of_solid(std::size_t c) const noexcept { return V_[c]; }
  /// Σ w V_i of fine cell c with the records' own CIC weights, before the kernel's diffusion
  /// (the field's volume itself without a kernel) [m³]: the normaliser of the packing reaction's
  /// shares, which hand a cell's momentum to the records that deposited into it.
  double bare_volume(std::size_t c) const noexcept { return V_bare_.empty() ? V_[c] : V_bare_[c]; }
  double tau(std::size_t c) const noexcept { return mom_[c].tau; }
  std::size_t touched() const noexcept {
    std::size_t n = 0;
    for (const auto& list : touched_) n += list.size();
    return n;
  }

  /// Records per deposition worker below which fewer workers are used, and the most workers.
  static constexpr std::size_t min_records_per_thread = 8192;
  static constexpr std::size_t max_bands = 64;

private:
  /// The eight cells of a record's weights as strides from its first cell (0 along an axis that
  /// does not step) and the one-axis weights (x fastest: cell a + 2b + 4c is base + a sx + b sy +
  /// c sz).
  struct Stencil {
    std::size_t sx, sy, sz;
    double wx[2], wy[2], wz[2];
  };
  Stencil stencil(const CompactCellWeights& cw) const noexcept {
    const std::size_t nx = static_cast<std::size_t>(fine_.nx());
    return {(cw.steps & 1u) ? std::size_t{1} : 0,
            (cw.steps & 2u) ? nx : 0,
            (cw.steps & 4u) ? nx * static_cast<std::size_t>(fine_.ny()) : 0,
            {1.0 - cw.f[0], cw.f[0]},
            {1.0 - cw.f[1], cw.f[1]},
            {1.0 - cw.f[2], cw.f[2]}};
  }
  /// The kernel's diffusion (header) of V, and of Σ w V v when `full`, over the runs of whole
  /// layers that the deposit can reach: the layers holding a deposit, each widened by n_z on both
  /// sides (a layer farther from every deposit stays 0, so nothing flows out of a run and each
  /// run diffuses on its own). Then, per layer, every cell the diffusion reached is listed as
  /// touched (in the list of the thread that finds it: the lists only say which cells to visit)
  /// and τ_p of every listed cell is taken (finish()). Returns the largest φs,c.
  template <ParticleStressModel Stress> double smooth(bool full, const Stress& stress) {
    const std::size_t nx = static_cast<std::size_t>(fine_.nx());
    const std::size_t ny = static_cast<std::size_t>(fine_.ny());
    const std::size_t nz = static_cast<std::size_t>(fine_.nz());
    const std::size_t nxy = nx * ny;
    std::vector<std::uint8_t>& held = layer_held_;
    std::fill(held.begin(), held.end(), std::uint8_t{0});
    for (const auto& list : touched_)
      for (const std::uint32_t c : list) held[c / nxy] = 1;
    const auto nzs = static_cast<std::size_t>(steps_[2]);
    runs_.clear();
    for (std::size_t k = 0; k < nz; ++k) {
      if (!held[k]) continue;
      const std::size_t a = k > nzs ? k - nzs : 0, b = std::min(nz, k + 1 + nzs);
      if (!runs_.empty() && a <= runs_.back().second)
        runs_.back().second = b;
      else
        runs_.emplace_back(a, b);
    }
    phi_max_ = 0.0;
    if (runs_.empty()) return 0.0; // nothing deposited
    if (!V_bare_.empty()) // the deposit before the diffusion: the held layers hold all of it
      for (std::size_t k = 0; k < nz; ++k)
        if (held[k])
          std::copy_n(V_.begin() + static_cast<std::ptrdiff_t>(k * nxy), nxy,
                      V_bare_.begin() + static_cast<std::ptrdiff_t>(k * nxy));
    // the held layers, then (below) the runs' layers, as lists: the threads share them evenly
    layers_.clear();
    for (std::size_t k = 0; k < nz; ++k)
      if (held[k]) layers_.push_back(k);
    run_layers_.clear();
    for (const auto& [k0, k1] : runs_)
      for (std::size_t k = k0; k < k1; ++k) run_layers_.push_back(k);
    const int nf = full ? 4 : 1; // V, then Vu x, y, z
    const auto at = [this](int f, std::size_t c) -> double& {
      return f == 0 ? V_[c] : mom_[c].Vu[static_cast<std::size_t>(f - 1)];
    };
    // one explicit step along a line of n cells from `first`, stride `stride`, no wall flux
    const auto line_step = [&](int f, std::size_t first, std::size_t stride, std::size_t n,
                               double lambda) {
      double prev = at(f, first); // the old value of the cell before (the wall: itself)
      for (std::size_t m = 0; m < n; ++m) {
        double& v = at(f, first + m * stride);
        const double old = v;
        const double next = m + 1 < n ? at(f, first + (m + 1) * stride) : old;
        v = old + lambda * ((next - old) - (old - prev));
        prev = old;
      }
    };
    constexpr std::size_t chunk = 64; // columns per z-pass work item
    const long nheld = static_cast<long>(layers_.size()),
               nrun = static_cast<long>(run_layers_.size());
    std::exception_ptr failure;
    const long nchunks = static_cast<long>((nxy + chunk - 1) / chunk);
    std::vector<double>& part = phi_part_;
    std::fill(part.begin(), part.end(), 0.0);
    matchstick::detail::parallel_region([&] {
      // x then y within each layer (only the layers holding a deposit hold anything yet)
      MATCHSTICK_OMP(omp for schedule(static))
      for (long l = 0; l < nheld; ++l) {
        const std::size_t lk = layers_[static_cast<std::size_t>(l)];
        const std::size_t base = lk * nxy;
        for (int f = 0; f < nf; ++f) {
          for (int s = 0; s < steps_[0]; ++s)
            for (std::size_t j = 0; j < ny; ++j) line_step(f, base + j * nx, 1, nx, lambda_[0]);
          for (int s = 0; s < steps_[1]; ++s)
            for (std::size_t i = 0; i < nx; ++i) line_step(f, base + i, nx, ny, lambda_[1]);
        }
      }
      // z along the columns of each run, a chunk of neighbouring columns at a time, layer by
      // layer (each column's cells in the same order as alone)
      if (steps_[2] > 0) {
        MATCHSTICK_OMP(omp for schedule(static))
        for (long ch = 0; ch < nchunks; ++ch) {
          const std::size_t c0 = static_cast<std::size_t>(ch) * chunk;
          const std::size_t m = std::min(chunk, nxy - c0);
          double prev[chunk];
          for (const auto& [k0, k1] : runs_)
            for (int f = 0; f < nf; ++f)
              for (int s = 0; s < steps_[2]; ++s) {
                // the run's lower edge: the wall (no flux) or a cell that stays 0 below it
                for (std::size_t i = 0; i < m; ++i) prev[i] = k0 == 0 ? at(f, c0 + i) : 0.0;
                for (std::size_t k = k0; k < k1; ++k)
                  for (std::size_t i = 0; i < m; ++i) {
                    const std::size_t c = k * nxy + c0 + i;
                    double& v = at(f, c);
                    const double old = v;
                    const double next = k + 1 < k1 ? at(f, c + nxy) : (k1 == nz ? old : 0.0);
                    v = old + lambda_[2] * ((next - old) - (old - prev[i]));
                    prev[i] = old;
                  }
              }
        }
      }
      // the reached cells join the lists (clear() and the restriction visit them), and τ_p
      const auto tid = static_cast<std::size_t>(matchstick::detail::thread_num());
      const auto nt = static_cast<std::size_t>(matchstick::detail::num_threads());
      const bool own_list = nt <= touched_.size(); // (else one member lists them all, below)
      double mine = 0.0;
      const auto visit = [&](std::size_t k, std::vector<std::uint32_t>& list) {
        for (std::size_t c = k * nxy; c < (k + 1) * nxy; ++c) {
          if (!touched_flag_[c]) {
            if (V_[c] == 0.0 &&
                !(full && (mom_[c].Vu[0] != 0.0 || mom_[c].Vu[1] != 0.0 || mom_[c].Vu[2] != 0.0)))
              continue;
            touched_flag_[c] = 1;
            list.push_back(static_cast<std::uint32_t>(c));
          }
          const double phi = V_[c] / dV_;
          mine = std::max(mine, phi);
          if constexpr (Stress::active) mom_[c].tau = stress.tau(phi);
        }
      };
      // (a push_back that throws is carried out of the region and rethrown after it)
      const auto visit_caught = [&](std::size_t k, std::vector<std::uint32_t>& list) {
        try {
          visit(k, list);
        } catch (...) {
          MATCHSTICK_OMP(omp critical)
          if (!failure) failure = std::current_exception();
        }
      };
      if (own_list) {
        MATCHSTICK_OMP(omp for schedule(static))
        for (long l = 0; l < nrun; ++l)
          visit_caught(run_layers_[static_cast<std::size_t>(l)], touched_[tid]);
        part[tid] = mine;
      } else {
        MATCHSTICK_OMP(omp single)
        for (const std::size_t k : run_layers_) visit_caught(k, touched_[0]);
        MATCHSTICK_OMP(omp critical)
        part[0] = std::max(part[0], mine);
      }
    });
    if (failure) std::rethrow_exception(failure);
    if constexpr (Stress::active) mom_dirty_ = true;
    phi_max_ = *std::max_element(part.begin(), part.end());
    return phi_max_;
  }

  /// The cells of one list back to 0 (and their moments when `moments`), the list emptied.
  void clear_list(std::vector<std::uint32_t>& list, bool moments) noexcept {
    for (const std::uint32_t c : list) {
      V_[c] = 0.0;
      if (!V_bare_.empty()) V_bare_[c] = 0.0;
      if (moments) mom_[c] = Moments{};
      touched_flag_[c] = 0;
    }
    list.clear();
  }
  /// τ_p(φs,c) on the cells of one list; their largest φs,c.
  template <ParticleStressModel Stress>
  double finish_list(const std::vector<std::uint32_t>& list, const Stress& stress) noexcept {
    (void)stress; // unused for a model without stress (τ stays the 0 of clear())
    double phi_max = 0.0;
    for (const std::uint32_t c : list) {
      const double phi = V_[c] / dV_;
      phi_max = std::max(phi_max, phi);
      if constexpr (Stress::active) mom_[c].tau = stress.tau(phi);
    }
    return phi_max;
  }
  /// Records [r0, r1) into the cells of fine layers [k0, k1) only, in record order.
  void deposit_band(std::size_t r0, std::size_t r1, std::size_t k0, std::size_t k1, bool full,
                    std::vector<std::uint32_t>& touched) noexcept {
    const std::size_t nx = static_cast<std::size_t>(fine_.nx());
    const std::size_t nxy = nx * static_cast<std::size_t>(fine_.ny());
    const std::size_t lo = k0 * nxy, hi = k1 * nxy;
    for (std::size_t r = r0; r < r1; ++r) {
      const SolidsRecord& rec = rec_[r];
      const std::size_t base = rec.cw.base;
      const std::size_t sz = (rec.cw.steps & 4u) ? nxy : 0;
      const bool lower = base >= lo && base < hi, upper = base + sz >= lo && base + sz < hi;
      if (!lower && !upper) continue;
      const CellWeights cw = expand(fine_, rec.cw);
      for (int m = 0; m < 8; ++m) {
        if (!(m < 4 ? lower : upper)) continue; // m ≥ 4: the layer above (or the same, weight 0)
        const auto c = static_cast<std::uint32_t>(cw.cell[static_cast<std::size_t>(m)]);
        const double wV = cw.w[static_cast<std::size_t>(m)] * rec.V;
        if (!touched_flag_[c]) {
          touched_flag_[c] = 1;
          touched.push_back(c);
        }
        V_[c] += wV;
        if (full) {
          Moments& k = mom_[c];
          k.Vu[0] += wV * rec.v.x();
          k.Vu[1] += wV * rec.v.y();
          k.Vu[2] += wV * rec.v.z();
        }
      }
    }
  }

  // the volume apart from the rest: the drag's voidage and the volume deposits touch 8 B a cell
  struct Moments {
    std::array<double, 3> Vu{0, 0, 0}; ///< Σ w V_i v_i [m⁴/s]
    double tau = 0.0;                  ///< τ_p(φs) [Pa]
  };
  StructuredGrid gas_{1, 1, 1, 1.0, 1.0, 1.0};
  StructuredGrid fine_{1, 1, 1, 1.0, 1.0, 1.0};
  std::array<int, 3> r_{1, 1, 1};
  double dV_ = 1.0;
  std::array<double, 3> inv_h_{1.0, 1.0, 1.0}; ///< 1/h of the fine cells
  double phi_max_ = 0.0;
  std::array<double, 3> sigma_{0.0, 0.0, 0.0};  ///< the kernel's σ per axis [m] (0: bare CIC)
  std::array<int, 3> steps_{0, 0, 0};           ///< its diffusion steps per axis
  std::array<double, 3> lambda_{0.0, 0.0, 0.0}; ///< and their λ
  bool mom_dirty_ = false;                      ///< mom_ holds something clear() must reset
  std::vector<double> V_;                       ///< Σ w V_i per fine cell [m³]
  std::vector<double> V_bare_; ///< V_ before the kernel's diffusion (only with a kernel)
  std::vector<Moments> mom_;   ///< Σ w V_i v_i and τ_p per fine cell
  std::vector<std::uint8_t> touched_flag_;
  std::vector<std::vector<std::uint32_t>> touched_; ///< per deposition worker
  std::vector<std::size_t> layer_count_; ///< records per fine layer, a row per worker (the bands)
  std::vector<std::size_t> layer_first_, layer_last_; ///< and their first and one-past-last record
  std::vector<double> phi_part_;                      ///< smooth()'s largest φs per worker
  std::vector<std::uint8_t> layer_held_;              ///< smooth(): the layers holding a deposit
  std::vector<std::pair<std::size_t, std::size_t>> runs_; ///< smooth(): their runs of layers
  std::vector<std::size_t> layers_;                       ///< smooth(): the held layers
  std::vector<std::size_t> run_layers_;                   ///< smooth(): the runs' layers
  std::vector<SolidsRecord> rec_;
};

/// The elements of cylinders [0, P.size()) deposited on the field (records computed over the
/// cylinders in parallel, then SolidsField::deposit_records), each element's volume times
/// `weight`, the real cylinders a simulated one stands for (a parcel's W; 1: bitwise the plain
/// volumes). Returns the largest φs,c.
template <int N, ParticleStressModel Stress>
double deposit_cylinders(SolidsField& field, const CylinderParticles& P, SolidsMoments moments,
                         const Stress& stress, double weight = 1.0) {
  std::vector<SolidsRecord>& rec = field.records();
  const std::size_t count = P.size() * static_cast<std::size_t>(N);
  if (rec.size() < count) rec.resize(count); // grows with the population only
  const bool full = moments == SolidsMoments::full;
  const StructuredGrid& g = field.grid();
  const long ln = static_cast<long>(P.size());
  matchstick::detail::parallel_region([&] {
    std::optional<GaussLegendreCylinder<N>> cyl;
    MATCHSTICK_OMP(omp for schedule(static))
    for (long l = 0; l < ln; ++l) {
      const auto n = static_cast<std::size_t>(l);
      if (!cyl || cyl->d() != P.d[n] || cyl->L() != P.L[n]) cyl.emplace(P.d[n], P.L[n]);
      const Vec3 p = P.axis(n);
      const Vec3 omega_w = full ? P.omega_w(n) : Vec3::Zero();
      for (int i = 0; i < N; ++i) {
        SolidsRecord& r = rec[n * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)];
        r.cw = compact_cic_weights(g, P.x_w[n] + cyl->a(i) * p);
        r.V = weight * cyl->V(i);
        r.v = full ? cyl->element_velocity(i, P.u_w[n], omega_w, p) : Vec3::Zero(); // Eq. (22)
      }
    }
  });
  return field.deposit_records(count, moments, stress);
}

/// minmod(a, b): the argument of smaller magnitude when both have the same sign, else 0.
inline double minmod(double a, double b) noexcept {
  if (a * b <= 0.0) return 0.0;
  return std::fabs(a) < std::fabs(b) ? a : b;
}

/// Counters of the packing correction.
struct PackingStats {
  std::uint64_t corrected = 0; ///< cylinders whose velocity the stress changed
};

/// The packing correction's reaction (header, "The reaction"): the workspace of the momentum the
/// corrected cylinders hand to the cylinders they press on. Per fine cell only a 4-byte slot
/// (the reactions themselves are held for the cells that receive one: a few thousand, against
/// millions of fine cells at N = 10⁵). Sized on first use (the population and the fine grid),
/// then no allocation but the reaction list's growth to the most cells one step reached.
struct PackingReaction {
  std::vector<Vec3> du;             ///< per cylinder: the change whose reaction is shared [m/s]
  std::vector<std::uint32_t> slot;  ///< per fine cell: 0, or 1 + its place in `cells` and `R`
  std::vector<std::uint32_t> cells; ///< the cells holding a reaction, in the order first reached
  std::vector<Vec3> R; ///< their reaction momentum [kg m/s], then per V_c (only the first
                       ///< cells.size() are this step's)
  void size(std::size_t cylinders, std::size_t fine_cells) {
    if (du.size() < cylinders) du.resize(cylinders);
    if (slot.size() != fine_cells) {
      slot.assign(fine_cells, 0);
      cells.clear();
    }
  }
};

/// The nearest of a record's CIC cells (the one whose weight is largest along every axis) on a
/// grid nx cells wide with nxy cells a layer.
inline std::size_t nearest_cell(const CompactCellWeights& cw, std::size_t nx,
                                std::size_t nxy) noexcept {
  std::size_t c = cw.base;
  if ((cw.steps & 1u) && cw.f[0] > 0.5) c += 1;
  if ((cw.steps & 2u) && cw.f[1] > 0.5) c += nx;
  if ((cw.steps & 4u) && cw.f[2] > 0.5) c += nxy;
  return c;
}

/// Whether cylinder n (diameter d, length L, axis p) lies within `gap` of the wall at the low
/// (side < 0) or high end of axis a of the box [0, extent_a]: its half-extent along a is
/// ½ L |p_a| + ½ d √(1 − p_a²).
inline bool touches_wall(const Vec3& x, const Vec3& p, double d, double L, int a, int side,
                         double extent, double gap) noexcept {
  const double pa = std::fabs(p[a]);
  const double half = 0.5 * L * pa + 0.5 * d * std::sqrt(std::max(0.0, 1.0 - pa * pa));
  return side < 0 ? x[a] - half < gap : x[a] + half > extent - gap;
}

/// The reaction's second half (header, "The reaction"), after the corrections of [n0, n1)
/// stored their shared changes in r.du: each corrected element deposits −m_i Δu into the fine
/// cell one on from its nearest cell along the axis of Δu's largest component, against its sign
/// (serially, in storage order: the same sums for any thread count), and every cylinder
/// receives Σ_i Σ_c w_ic V_i R_c / V_c (V_c the cell's bare volume, the same records' sum), as a
/// velocity and a displacement within the step. The shares sum to
/// the reactions to round-off when [n0, n1) covers every record of the deposit (V_c sums them
/// all; the Riser passes its whole population): a sub-range gets only its share.
template <int N>
void share_packing_reaction(CylinderParticles& P, std::size_t n0, std::size_t n1,
                            const SolidsField& field, PackingReaction& r, double dt) {
  const std::vector<SolidsRecord>& rec = field.records();
  const StructuredGrid& fg = field.grid();
  const std::size_t nx = static_cast<std::size_t>(fg.nx()), ny = static_cast<std::size_t>(fg.ny());
  const std::size_t nxy = nx * ny, stride[3] = {1, nx, nxy};
  for (std::size_t n = n0; n < n1; ++n) {
    const Vec3& du = r.du[n];
    if (du.x() == 0.0 && du.y() == 0.0 && du.z() == 0.0) continue;
    const double rho = P.mass[n].m / (0.25 * pi * P.d[n] * P.d[n] * P.L[n]);
    // the obstacle: one fine cell on along the axis of the largest change, the way the cylinder
    // was moving (against Δu_a there); the whole reaction goes to it, as a contact's force goes
    // to the one it touches
    const int a = std::fabs(du.x()) >= std::fabs(du.y())
                      ? (std::fabs(du.x()) >= std::fabs(du.z()) ? 0 : 2)
                      : (std::fabs(du.y()) >= std::fabs(du.z()) ? 1 : 2);
    const long dir = du[a] > 0.0 ? -1 : 1;
    for (int i = 0; i < N; ++i) {
      const SolidsRecord& e = rec[n * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)];
      const std::size_t c0 = nearest_cell(e.cw, nx, nxy); // its own cell (it holds V_i: V_c > 0)
      const long ia = static_cast<long>(a == 0   ? c0 % nx
                                        : a == 1 ? (c0 / nx) % ny
                                                 : c0 / nxy) +
                      dir;                              // the cell on, along a
      if (ia < 0 || (ia >= fg.n(a) && a < 2)) continue; // beyond a wall: the wall takes it
      std::size_t c = c0; // (beyond the top, the outlet: the element's own cell)
      if (ia < fg.n(a)) {
        c = dir > 0 ? c0 + stride[a] : c0 - stride[a];
        if (!(field.bare_volume(c) > 0.0)) c = c0; // nothing there: the element's own cell
      }
      std::uint32_t& k = r.slot[c];
      if (k == 0) {
        r.cells.push_back(static_cast<std::uint32_t>(c));
        if (r.R.size() < r.cells.size()) r.R.push_back(Vec3::Zero());
        r.R[r.cells.size() - 1] = Vec3::Zero();
        k = static_cast<std::uint32_t>(r.cells.size());
      }
      r.R[k - 1] += (-rho * e.V) * du; // the element's reaction [kg m/s] (V includes W)
    }
  }
  if (r.cells.empty()) return;
  // each flagged cell's reaction per unit of its volume, R_c / V_c (what the shares read)
  for (std::size_t k = 0; k < r.cells.size(); ++k) r.R[k] /= field.bare_volume(r.cells[k]);
  const long ln0 = static_cast<long>(n0), ln1 = static_cast<long>(n1);
  const auto share = [&](long ln) {
    const auto n = static_cast<std::size_t>(ln);
    Vec3 J = Vec3::Zero();
    double V_n = 0.0;
    for (int i = 0; i < N; ++i) {
      const SolidsRecord& e = rec[n * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)];
      V_n += e.V;
      const CellWeights cw = expand(fg, e.cw);
      for (int m = 0; m < 8; ++m) {
        const auto c = cw.cell[static_cast<std::size_t>(m)];
        const double w = cw.w[static_cast<std::size_t>(m)];
        const std::uint32_t k = r.slot[c];
        if (k == 0 || w == 0.0) continue;
        J += (w * e.V) * r.R[k - 1];
      }
    }
    if (J.x() == 0.0 && J.y() == 0.0 && J.z() == 0.0) return;
    // the cylinder's mass as its records see it (times the parcel weight, as V)
    const double m = P.mass[n].m * V_n / (0.25 * pi * P.d[n] * P.d[n] * P.L[n]);
    const Vec3 dv = J / m;
    P.u_w[n] += dv;
    P.x_w[n] += dt * dv;
  };
  matchstick::detail::parallel_region([&] {
    // dynamic, as the correction: the receivers are the bed's cylinders, contiguous in the
    // cell-sorted storage (one thread: a plain loop, no work share to allocate)
    if (matchstick::detail::num_threads() > 1) {
      MATCHSTICK_OMP(omp for schedule(dynamic, 64))
      for (long ln = ln0; ln < ln1; ++ln) share(ln);
    } else {
      for (long ln = ln0; ln < ln1; ++ln) share(ln);
    }
  });
  for (const std::uint32_t c : r.cells) r.slot[c] = 0;
  r.cells.clear();
}

/// The packing correction (header) for cylinders [n0, n1): velocity, position and angular
/// velocity. `restitution` is the e of the limiter. The field must have been deposited from P as
/// it is by deposit_cylinders<N>(field, P, SolidsMoments::full, stress): the elements' samples
/// use the deposition's records (their fine-grid weights), not recomputed positions. Cylinders
/// with a non-zero `uncounted[n]` (a decomposition's ghost copies, slab_decomposition.hpp) are
/// corrected but left out of the count.
/// With `reaction` (not null), the corrections' reaction is shared (header, "The reaction"):
/// momentum is conserved but for what the walls take (the side walls and the floor of the
/// field's box; its top is the outlet). Without it, the earlier scheme: the reaction goes
/// nowhere.
template <int N, ParticleStressModel Stress>
PackingStats apply_packing_correction(CylinderParticles& P, std::size_t n0, std::size_t n1,
                                      const SolidsField& field, const Stress& stress, double dt,
                                      double restitution, double phi_s_floor = 1e-3,
                                      const std::uint8_t* uncounted = nullptr,
                                      PackingReaction* reaction = nullptr) {
  PackingStats st;
  if constexpr (!Stress::active) {
    (void)P, (void)n0, (void)n1, (void)field, (void)stress, (void)dt, (void)restitution,
        (void)phi_s_floor, (void)uncounted, (void)reaction;
    return st;
  } else {
    // each cylinder reads the field and writes only itself: threads over cylinders, the result
    // the same for any count (the counter is a sum of integers)
    const std::vector<SolidsRecord>& rec = field.records();
    if (rec.size() < n1 * static_cast<std::size_t>(N))
      throw std::invalid_argument("apply_packing_correction: the field holds " +
                                  std::to_string(rec.size()) + " element records, fewer than " +
                                  std::to_string(n1 * static_cast<std::size_t>(N)) +
                                  "; deposit the cylinders with deposit_cylinders first");
    const long ln0 = static_cast<long>(n0), ln1 = static_cast<long>(n1);
    std::uint64_t corrected = 0;
    const StructuredGrid& fg = field.grid();
    const Vec3 h_f = fg.spacing();
    const Vec3 box(h_f.x() * fg.nx(), h_f.y() * fg.ny(), h_f.z() * fg.nz());
    if (reaction) reaction->size(n1, fg.cells());
    Vec3* react = reaction ? reaction->du.data() : nullptr;
    matchstick::detail::parallel_region([&] {
      std::optional<GaussLegendreCylinder<N>> cyl;
      std::uint64_t mine = 0; // this thread's count (an integer sum: order-free)
      const auto correct = [&](long ln) {
        const auto n = static_cast<std::size_t>(ln);
        if (react) react[n] = Vec3::Zero();
        if (!cyl || cyl->d() != P.d[n] || cyl->L() != P.L[n]) cyl.emplace(P.d[n], P.L[n]);
        // no stress on any of its elements' cells (a loose region, with a cut-off stress): no force
        // and no correction (exactly what the samples would give: ∇τ = 0, so Δu_raw = 0)
        bool stressed = false;
        for (int i = 0; i < N && !stressed; ++i)
          stressed = !field.stress_free(
              rec[n * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)].cw);
        if (!stressed) return;
        const Vec3 p = P.axis(n);
        Vec3 F = Vec3::Zero(), M = Vec3::Zero(), gphi = Vec3::Zero(), Vu = Vec3::Zero();
        double Vw = 0.0;
        for (int i = 0; i < N; ++i) {
          const Vec3 r = cyl->a(i) * p;
          const PackingSample s = field.packing_sample(
              rec[n * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)].cw);
          const double Vi = cyl->V(i);
          const Vec3 Fi = (-Vi / std::max(s.phi_s, phi_s_floor)) * s.grad_tau;
          F += Fi;
          M += r.cross(Fi);
          gphi += Vi * s.grad_V; // ΔV_f ∇φs: only the sign of u_rel·∇φs is read
          Vu += s.Vu;
          Vw += s.weight_volume;
        }
        if (!(Vw > 0.0)) return;
        const Vec3 du_raw = dt * F / P.mass[n].m;
        const double raw = du_raw.norm();
        if (!(raw > 0.0)) return;
        // the limited change relative to a reference velocity u_ref: zero unless the cylinder moves
        // towards denser packing relative to it, and at most −(1 + e) (u − u_ref) per component
        const auto limited = [&](const Vec3& u_ref) {
          const Vec3 u_rel = P.u_w[n] - u_ref;
          Vec3 du = Vec3::Zero();
          if (u_rel.dot(gphi) > 0.0)
            for (int a = 0; a < 3; ++a) du[a] = minmod(du_raw[a], -(1.0 + restitution) * u_rel[a]);
          return du;
        };
        // relative to the local mean motion, or to the walls' frame when the packing moves with the
        // cylinder (a bed settling onto the distributor: there the mean falls with it); the larger
        const Vec3 du_mean = limited(Vu / Vw), du_wall = limited(Vec3::Zero());
        const Vec3 du = du_mean.squaredNorm() >= du_wall.squaredNorm() ? du_mean : du_wall;
        if (du.squaredNorm() == 0.0) return;
        const double s = du.norm() / raw;
        P.u_w[n] += du;
        P.x_w[n] += dt * du;
        if (react) { // the reaction's share: all of it but what a wall it touches takes
          Vec3 r = du;
          for (int a = 0; a < 3; ++a) {
            const int side = du[a] > 0.0 ? -1 : 1; // pushed away from the wall on this side
            const bool wall = a < 2 || side < 0;   // (the top is the outlet)
            if (wall && touches_wall(P.x_w[n], p, P.d[n], P.L[n], a, side, box[a], h_f[a]))
              r[a] = 0.0;
          }
          react[n] = r;
        }
        // angular momentum s Δt M (world) → body-frame angular velocity change J⁻¹ Aᵀ ΔL, capped so
        // that the ends' speed changes by no more than the centroid's (|Δω| L/2 ≤ |Δu|): a cylinder
        // across a packed and a loose cell gets opposite element forces of 1/ε size whose torque
        // the translational limiting does not bound
        const Vec3 dL_b = P.q_wb[n].conjugate() * (s * dt * M);
        Vec3 domega_b = dL_b.cwiseQuotient(P.mass[n].J_b);
        const double end_speed = 0.5 * P.L[n] * domega_b.norm(), du_norm = du.norm();
        if (end_speed > du_norm) domega_b *= du_norm / end_speed;
        P.omega_b[n] += domega_b;
        if (!uncounted || !uncounted[n]) ++mine;
      };
      // dynamic: in the cell-sorted storage the stressed cylinders (the bed's) are contiguous,
      // so static halves would give one thread the work and the other the skips (one thread:
      // a plain loop, since libgomp allocates a work share for an orphaned dynamic loop)
      if (matchstick::detail::num_threads() > 1) {
        MATCHSTICK_OMP(omp for schedule(dynamic, 64))
        for (long ln = ln0; ln < ln1; ++ln) correct(ln);
      } else {
        for (long ln = ln0; ln < ln1; ++ln) correct(ln);
      }
      MATCHSTICK_OMP(omp atomic)
      corrected += mine;
    });
    st.corrected = corrected;
    if (reaction) share_packing_reaction<N>(P, n0, n1, field, *reaction, dt);
    return st;
  }
}

} // namespace matchstick::coupling
