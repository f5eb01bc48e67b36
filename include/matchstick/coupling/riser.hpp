// matchstick/coupling/riser.hpp — Riser<Model>: the coupled CFD-DEM simulation of the paper's
// circulating fluidized bed riser (Cai et al. 2016, Section 2.2.4; MODEL.md §7).
//
// The loop (MODEL.md §7), step() below, each phase a function of phases.hpp:
//   (i)   the gas alone to a steady state (φg = 1, no sources);
//   (ii)  N particle steps of Δt (default 10 × 1 ms), each: interpolate gas → element forces →
//         advance bodies (one blocked pass, particle_pass.hpp) → wall and particle collisions
//         and deposit the exchange (side by side with two or more threads: the scheduling is
//         collide_and_deposit, beside step) → exits/feed;
//   (iii) deposit φg (and the accumulated f_sg, K_sg, v̄_s) on the grid, form I_k, I_ε
//         (deposit_volume, gas_sources);
//   (iv)  advance the gas by N Δt with these sources; (v) repeat (ii).
// Momentum exchange over the gas step, two schemes (RiserConfig::implicit_drag; phases.hpp
// gas_sources). Explicit (the paper's model): the gas receives exactly −(the momentum the
// elements received from drag during the N particle steps), conserved to round-off
// (deposition.hpp); it is unstable where a packed bed fills a gas cell, whose relaxation time
// φg ρg / K_sg (≈ 0.4 ms) is far below Δt_gas. Semi-implicit (sound): the cells' K_sg is passed
// to the gas solver as the implicit coefficient, linearised about the cell's velocity at the
// step's start; the gas then receives the elements' impulse up to a lag K_sg (v⁰ − v) ΔV Δt_gas
// that vanishes in a steady state (gas_momentum_received() counts what it received).
//
// Parcels (RiserConfig::parcel_weight W, 1 by default): each simulated cylinder stands for W real
// ones (the MP-PIC parcel; Andrews & O'Rourke 1996, Int. J. Multiphase Flow 22:379). W multiplies
// every deposit — the volume of Eq. (1), the solids field of the particle-scale voidage and the
// particle stress, the exchange of Eq. (2) and the K_sg of Eqs. (17)–(18) — and the number
// density of the pairing, n = W N/ΔV (Eq. 27); a parcel moves as one real cylinder, so its drag,
// wall collisions and dispersion are those of one. The hold-up, the packed height and the exits
// of the outputs count real cylinders (× W). W = 1 is bitwise the unweighted model.
// Particles are fed at the base (feed.hpp) and leave through the open top (centroid above Lz);
// in circulating mode each one that leaves is re-fed at once (inventory N). Feed-to-exit times are
// recorded by the radial region of the exit point (riser_statistics.hpp). Statistics are sampled
// every stats_interval() from stats_start() to the end, or, with stats_at, at the steps
// stats_step() of its instants: a function of the step count and the configuration alone, so a
// run continued from a checkpoint samples the instants after it, each once, as the uninterrupted
// run does (the samples before it are in the checkpoint's statistics).
//
// Model choices: Model::Drag and Model::Impulse are types (chosen once, at compile time or by a
// std::variant over whole simulations in the driver); the element-force form, the pairing cross
// section, the initial orientation law, the pitching torque, the shape lift and the gas seen near
// the side walls (near_wall.hpp) are values resolved once from RiserConfig. Randomness: Philox
// streams keyed by (seed, purpose, step, cell or feed counter), so results depend neither on the
// thread count nor on loop order; reductions are serial. Gas off (RiserConfig::gas_phase_on =
// false): no drag, no gas solve (settled-bed sanity case). The gas velocity seen by the particles
// is reconstructed from the solver's face mass fluxes (copy_gas_fields), φg handed to the gas is
// floored at phi_g_min = 0.4 (counted). Checkpoints and the state hash (checkpoint_bytes(),
// write_checkpoint(), restore(), state_hash()) are riser_checkpoint.hpp's: Riser derives them from
// RiserCheckpoint, which holds the layout of the saved state. How this departs from the paper:
// the semi-implicit exchange of the sound model (above); the rest of the departures live in the
// components
// (MODEL.md; models.hpp lists the two bundles).
#pragma once

#include <matchstick/collisions/collision_contact.hpp>
#include <matchstick/collisions/nanbu_collider.hpp>
#include <matchstick/collisions/smith_impulse.hpp>
#include <matchstick/collisions/wall_collision.hpp>
#include <matchstick/core/particles.hpp>
#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/deposition.hpp>
#include <matchstick/coupling/feed.hpp>
#include <matchstick/coupling/models.hpp>
#include <matchstick/coupling/particle_order.hpp>
#include <matchstick/coupling/particle_pass.hpp>
#include <matchstick/coupling/phases.hpp>
#include <matchstick/coupling/riser_checkpoint.hpp>
#include <matchstick/coupling/riser_statistics.hpp>
#include <matchstick/coupling/slab_decomposition.hpp>
#include <matchstick/coupling/solids_field.hpp>
#include <matchstick/detail/omp.hpp>
#include <matchstick/forces/turbulent_dispersion.hpp>
#include <matchstick/gas/k_epsilon_grid.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <variant>
#include <vector>

namespace matchstick::coupling {

/// Wall-clock seconds per named phase.
struct PhaseTimes {
  static constexpr int count = 9;
  static constexpr std::array<const char*, count> names{
      "interpolate gas", "element forces", "advance bodies", "collisions", "deposit",
      "feed and exit",   "packing",        "gas solve",      "statistics",
  };
  std::array<double, count> seconds{};
  enum : int { interpolate, forces, advance, collide, deposit, feed, packing, gas_solve, stats };
};

class ScopedTimer {
public:
  ScopedTimer(PhaseTimes& t, int which) : t_(t), w_(which), s_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    t_.seconds[static_cast<std::size_t>(w_)] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - s_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

private:
  PhaseTimes& t_;
  int w_;
  std::chrono::steady_clock::time_point s_;
};

/// Counters of a run.
struct RiserCounters {
  std::int64_t step = 0;          ///< particle steps done
  std::int64_t gas_steps = 0;     ///< gas steps done
  std::uint64_t feed_counter = 0; ///< feeds so far (keys the feed streams)
  std::uint64_t fed = 0;          ///< cylinders fed (initial + re-fed)
  std::uint64_t exited = 0;       ///< cylinders that left through the top (simulated: × W real)
  std::uint64_t particle_collisions = 0;
  std::uint64_t wall_collisions = 0;
  std::uint64_t adhesive_impulses = 0;   ///< impulses with P·n < 0 (SmithImpulse), pairs + walls
  std::uint64_t collision_subcycles = 0; ///< cells whose P_i ≥ 1 forced sub-cycling
  std::uint64_t phi_g_clamped = 0;       ///< cell updates where φg was held at phi_g_min
  std::uint64_t escapes = 0;             ///< centroids found outside a side wall or the bottom
  std::uint64_t packing_corrections = 0; ///< cylinder-steps the particle stress acted on
};

/// The ghost depth D of slab_decomposition.hpp [m]: how far beyond a slab's boundary the
/// neighbours' cylinders must be present for every cell of the slab to receive, and every ghost
/// that reaches it to compute, exactly what one process does:
///   h_z/2 + L/2   a ghost's element reaches a slab cell's exchange through the gas CIC,
///   + L + R       the fine field that ghost reads is complete (R: the fine deposit's and the
///                 read-back's reach in z, 3 h_f + σ_z²/h_f with the kernel's diffusion),
///   + h_z/2 + L/2 the ghost's own displacement within the step before its records (the
///                 packing correction's Δu Δt): 66 mm at the paper's grid, Δu of 66 m/s in 1 ms,
///   + L + 3 h_f   with the packing reaction: the share a ghost receives comes from the
///                 corrections of the cylinders whose elements reach one fine cell short of
///                 its fine cells (the reaction goes one cell on, to the packing pressed on).
/// 0.221 m for the paper's case, whose sound model has the reaction (slabs of at least 3 layers:
/// at most 10 ranks on its 30 layers of 0.1 m); 0.177 m without it (at most 15 ranks).
inline double ghost_depth(const RiserConfig& c) noexcept {
  double R = 0.0, share = 0.0;
  if (c.solids_field_on()) {
    const double hf = c.fine_spacing(2), s = c.deposit_kernel()[2];
    R = 3.0 * hf + s * s / hf;
    if (c.packing_on() && c.packing_reaction_on()) share = c.length() + 3.0 * hf;
  }
  const double hz = c.riser[2] / static_cast<double>(c.grid[2]);
  return hz + 2.0 * c.length() + R + share;
}

/// What a run of `c` on `ranks` ranks needs (Riser::decompose; io::run_riser checks every case
/// of a sweep before any work): circulating mode (the open top's swap-removal reorders the
/// cylinders across slabs), on more than one rank the rod cross-section (the paper's element
/// pairs of one cylinder collide in the cells of every slab they reach, in one process's cell
/// order), at most one rank per gas layer, and slabs at least ghost_depth(c) deep. Throws
/// InputError naming the key, the value and what would do.
inline void validate_decomposition(const RiserConfig& c, int ranks) {
  if (!c.circulating)
    throw InputError("parallel run: circulating = false is not supported with a decomposition "
                     "(the exits' swap-removal reorders the cylinders across the slabs)");
  if (ranks > 1 && c.cross_section_choice() != CrossSectionKind::rod)
    throw InputError("parallel run: cross-section = element-pair (the paper's) is not supported "
                     "on more than one rank: a cylinder's elements collide in the cells of every "
                     "slab they reach, in the serial cell order; use cross-section = rod");
  const long nz = c.grid[2];
  if (ranks > nz)
    throw InputError("parallel run: " + std::to_string(ranks) + " ranks for grid z = " +
                     std::to_string(nz) + " gas-cell layers; at most one rank per layer");
  const double hz = c.riser[2] / static_cast<double>(nz), D = ghost_depth(c);
  const double thinnest = static_cast<double>(nz / ranks) * hz;
  if (ranks > 1 && thinnest < D)
    throw InputError("parallel run: " + std::to_string(ranks) + " ranks give slabs of " +
                     std::to_string(nz / ranks) + " gas layers (" + std::to_string(thinnest) +
                     " m), thinner than the ghost depth " + std::to_string(D) + " m (h_z + 2 L" +
                     (c.solids_field_on() ? " + the fine field's reach" : "") +
                     (c.solids_field_on() && c.packing_on() && c.packing_reaction_on()
                          ? " + the packing reaction's"
                          : "") +
                     "); use at most " +
                     std::to_string(std::max<long>(1, static_cast<long>(nz / std::ceil(D / hz)))) +
                     " ranks or finer gas layers");
}

template <class Model> class Riser : public RiserCheckpoint<Riser<Model>> {
  friend class RiserCheckpoint<Riser<Model>>; // the checkpoint reads and writes the state

public:
  using Drag = typename Model::Drag;
  using Impulse = typename Model::Impulse;

  explicit Riser(const RiserConfig& cfg)
      : cfg_(cfg), grid_(static_cast<int>(cfg.grid[0]), static_cast<int>(cfg.grid[1]),
                         static_cast<int>(cfg.grid[2]), cfg.riser[0], cfg.riser[1], cfg.riser[2]),
        geo_{cfg.riser[0], cfg.riser[1], cfg.riser[2]} {
    validate(cfg_);
    drag_.printed = !cfg_.solid_fraction_factor();
    drag_.pressure_force = cfg_.pressure_force_on();
    if constexpr (requires { drag_.law.params.exchange; }) {
      if (!cfg_.paper_model()) { // the sound Eq. (5): Gidaspow's Wen–Yu, Ergun on d_sv
        drag_.law.params.exchange.reynolds = WenYuReynolds::gidaspow;
        drag_.law.params.exchange.ergun = ErgunDiameter::surface_volume;
      }
    }
    stress_.params.P_s = cfg_.packing_pressure;
    stress_.params.beta = cfg_.packing_exponent;
    stress_.params.phi_cp = cfg_.packing_limit_value();
    stress_.params.phi_cut = cfg_.packing_cutoff * cfg_.packing_limit_value();
    if (cfg_.solids_field_on()) {
      solids_ = SolidsField(grid_, {static_cast<int>(cfg_.deposition_refinement[0]),
                                    static_cast<int>(cfg_.deposition_refinement[1]),
                                    static_cast<int>(cfg_.deposition_refinement[2])});
      static_assert(SolidsField::max_kernel_cells == max_solids_kernel_cells,
                    "the config's kernel limit is the field's");
      solids_.set_kernel(cfg_.deposit_kernel()); // a parcel's widened W^⅓ (riser_config.hpp)
    }
    seen_cells_.assign(grid_.cells(), SeenTurbulence{});
    impulse_ = make_impulse();
    feed_.Lx = cfg_.riser[0];
    feed_.Ly = cfg_.riser[1];
    feed_.h_feed = cfg_.feed_layer;
    feed_.d = cfg_.diameter;
    feed_.L = cfg_.length();
    feed_.rho_s = cfg_.density;
    feed_.orientation = cfg_.orientation_choice();
    if (cfg_.gas_phase_on) {
      KEpsilonGrid::Params gp;
      gp.inlet.U = cfg_.inlet_velocity;
      gp.inlet.intensity = cfg_.turbulence_intensity;
      gp.inlet.mixing_length = 0.07 * hydraulic_diameter();
      gp.inlet.jet_area = cfg_.inlet_jet_area;
      gp.inlet.jet_excess = cfg_.inlet_jet_excess;
      gp.inlet.distributor_loss = cfg_.distributor_loss_value();
      gp.pressure_on_mixture = cfg_.pressure_force_on(); // model B with the pressure force
      gas_solver_.emplace(grid_, Gas{}, gp);
    }
    if (cfg_.cross_section_choice() == CrossSectionKind::rod) {
      typename NanbuCollider<Impulse, RodCrossSection>::Params cp;
      cp.threads = static_cast<int>(cfg_.threads);
      cp.W = cfg_.parcel_weight; // the real number density W N/ΔV
      collider_.template emplace<0>(impulse_, RodCrossSection{}, cp);
    } else {
      typename NanbuCollider<Impulse, ElementPairCrossSection>::Params cp;
      cp.threads = static_cast<int>(cfg_.threads);
      cp.W = cfg_.parcel_weight;
      collider_.template emplace<1>(impulse_, ElementPairCrossSection{n_elements}, cp);
    }
    {
      typename WallCollider<Impulse>::Params wp;
      wp.n_elements = n_elements;
      // the paper takes the element as the collision point (Section 2.2.2)
      wp.contact =
          cfg_.paper_model() ? ContactPoint::element_centre : ContactPoint::element_surface;
      walls_ = WallCollider<Impulse>(impulse_, wp);
    }
    u_g_cells_.assign(grid_.cells(), Vec3::Zero());
    u_sup_cells_.assign(grid_.cells(), Vec3::Zero());
    phi_g_cells_.assign(grid_.cells(), 1.0);
    acc_.resize(grid_.cells());
    for (double t : cfg_.stats_at) stats_steps_.push_back(cfg_.stats_step(t)); // increasing
    orientation_.reserve_series(series_instants());
  }

  /// Room for the per-instant orientation series: every instant up to the end time, at most one
  /// per step (so that the sampling allocates nothing per step; reserved again after a restore),
  /// and at most max_reserved_instants (0.8 KB each; a longer series grows as it is sampled).
  std::size_t series_instants() const noexcept {
    if (!stats_steps_.empty()) return stats_steps_.size();
    const std::int64_t steps = steps_for(cfg_.end_time) - steps_for(cfg_.stats_start());
    const std::int64_t n = std::max<std::int64_t>(0, steps) / stats_every_steps() + 2;
    return static_cast<std::size_t>(std::min<std::int64_t>(n, max_reserved_instants));
  }
  static constexpr std::int64_t max_reserved_instants = 1 << 16;

  /// (i) the gas alone, then the initial feed of N cylinders at the base.
  void initialise() {
    if (gas_solver_) {
      ScopedTimer t(times_, PhaseTimes::gas_solve);
      gas_solver_->clear_sources();
      gas_solver_->solve_steady();
      copy_gas_fields();
      // the seen turbulence of the steady gas (no exchange yet: the sources stay zero)
      gas_sources(acc_, grid_, CellRange{0, grid_.cells()}, 0.0, cfg_.density, Gas{}, *gas_solver_,
                  gas_momentum_, std::span<SeenTurbulence>(seen_cells_));
    }
    if (!cfg_.no_particles) {
      P_.reserve(static_cast<std::size_t>(cfg_.particles));
      for (long n = 0; n < cfg_.particles; ++n) {
        feed_new(P_, feed_, cfg_.seed, counters_.feed_counter++, static_cast<std::uint32_t>(n));
        feed_time_.push_back(0.0);
        u_seen_.push_back(Vec3::Zero());
        ++counters_.fed;
      }
    }
    if (dec_) own_after_whole_population();
    ex_.reserve(P_.size() * n_elements); // the records of every step from here on
    deposit_solids();
  }

  /// One particle step (Section 2.2.4 (ii)), and the gas step ((iii)–(iv)) every gas_every.
  /// With a decomposition (decompose()), every rank calls it: its own cylinders and the ghost
  /// copies of its neighbours' go through the per-cylinder phases, the ghosts are dropped and the
  /// cylinders the advance took out of the slab migrate before the collisions (a cell's pairs
  /// are then all on its owner), and the re-fed ones after the exits (slab_decomposition.hpp).
  void step() {
    const double dt = cfg_.dt;
    if (dec_ && !ghosts_in_) timed(PhaseTimes::feed, [&] { add_ghosts(); });
    timed(PhaseTimes::packing, [&] { pack(dt); }); // solids field at x_n, particle stress
    if (gas_solver_ && cfg_.dispersion_on())
      timed(PhaseTimes::interpolate, [&] { advance_seen_turbulence(); }); // u'_seen (OU)
    move_particles(dt); // interpolate gas → element forces → advance bodies
    if (dec_) {         // a cell's pairs are all on its owner: the ones moved out go first
      drop_ghosts();    // (their exchange records stay in ex_)
      timed(PhaseTimes::feed, [&] { dec_->migrate(arrays()); });
    }
    collide_and_deposit(dt); // collide (pairs, walls) ∥ deposit exchange
    ++counters_.step;
    timed(PhaseTimes::feed, [&] {
      exits_and_feed();
      if (dec_) after_exits();
    });
    if (counters_.step % cfg_.gas_every == 0) // storage by cell, before the field is deposited
      timed(PhaseTimes::feed, [&] { sort_by_cell(); });
    if (dec_ && rebalance_due()) timed(PhaseTimes::feed, [&] { rebalance(); });
    if (gas_solver_ && counters_.step % cfg_.gas_every == 0) {
      timed(PhaseTimes::deposit, [&] { deposit_sources(); }); // deposit volume, gas sources
      timed(PhaseTimes::gas_solve, [&] { advance_gas(); });
    }
    if (stats_due()) timed(PhaseTimes::stats, [&] { sample_statistics(); });
  }

  // ---- processes (slab_decomposition.hpp) ---------------------------------------------------
  /// Divides the run among the ranks of `d`: every rank builds the same Riser, then calls this
  /// before initialise(), or after restore() (a checkpoint of any rank count: every rank reads
  /// the whole state and keeps its own). Circulating mode only (the open top's swap-removal
  /// reorders the storage across slabs), and on more than one rank the rod cross-section only
  /// (per cylinder: a cell's pairs are its owner's). Throws InputError when a slab is thinner
  /// than the ghost depth.
  void decompose(SlabDecomposition& d) {
    validate_decomposition(cfg_, d.ranks());
    d.setup(grid_, ghost_depth());
    dec_ = &d;
    if (P_.size() > 0) own_after_whole_population();
    counters_base_ = counters_;
  }
  const SlabDecomposition* decomposition() const noexcept { return dec_; }
  /// The ghost depth of slab_decomposition.hpp (ghost_depth(RiserConfig)) [m].
  double ghost_depth() const noexcept { return coupling::ghost_depth(cfg_); }
  /// The cylinders this rank owns (all of them without a decomposition).
  std::size_t own_cylinders() const noexcept {
    if (!dec_) return P_.size();
    std::size_t n = 0;
    for (auto g : ghost_) n += g == 0;
    return n;
  }
  /// Collective with a decomposition (every rank calls it): on the root, f(*this) with the whole
  /// state as one process holds it (every cylinder in the serial storage order, the counters
  /// summed, the exit times of the top slab's rank), then the rank's own state back; f is not
  /// called on the other ranks. Without one, f(*this).
  template <class F> void with_global_state(F&& f) {
    if (!dec_) {
      f(static_cast<const Riser&>(*this));
      return;
    }
    Communicator& comm = dec_->communicator();
    share_accumulators();
    std::vector<CylinderRecord> all = dec_->gather(arrays());
    // the counters each rank adds to (pairs, walls, packing): the base plus every rank's part
    std::uint64_t part[6] = {counters_.particle_collisions - counters_base_.particle_collisions,
                             counters_.wall_collisions - counters_base_.wall_collisions,
                             counters_.adhesive_impulses - counters_base_.adhesive_impulses,
                             counters_.collision_subcycles - counters_base_.collision_subcycles,
                             counters_.escapes - counters_base_.escapes,
                             counters_.packing_corrections - counters_base_.packing_corrections};
    comm.sum(part, 6);
    ExitTimeStatistics exits = exit_; // the top slab's rank records every exit
    comm.broadcast(&exits, sizeof exits, dec_->top_rank());
    // a fine cell's sum on a rank that is not its owner lacks the cylinders of the other slabs
    // (their contributions are ≥ 0), so the largest over the ranks is the owners' largest
    const double phi_max = comm.max(solids_.max_phi_s());
    if (!dec_->is_root()) return;
    CylinderParticles P_own = std::move(P_);
    std::vector<double> ft_own = std::move(feed_time_);
    std::vector<Vec3> us_own = std::move(u_seen_);
    std::vector<std::uint64_t> key_own = std::move(key_);
    std::vector<std::uint8_t> ghost_own = std::move(ghost_);
    const RiserCounters c_own = counters_;
    const ExitTimeStatistics e_own = exit_;
    P_ = CylinderParticles{};
    feed_time_.clear();
    u_seen_.clear();
    key_.clear();
    ghost_.clear();
    ParticleArrays g = arrays();
    for (const auto& rec : all) append_cylinder(g, rec, 0);
    counters_.particle_collisions = counters_base_.particle_collisions + part[0];
    counters_.wall_collisions = counters_base_.wall_collisions + part[1];
    counters_.adhesive_impulses = counters_base_.adhesive_impulses + part[2];
    counters_.collision_subcycles = counters_base_.collision_subcycles + part[3];
    counters_.escapes = counters_base_.escapes + part[4];
    counters_.packing_corrections = counters_base_.packing_corrections + part[5];
    exit_ = exits;
    max_phi_s_ = phi_max;
    const bool current = solids_current_;
    const auto own_back = [&] {
      P_ = std::move(P_own);
      feed_time_ = std::move(ft_own);
      u_seen_ = std::move(us_own);
      key_ = std::move(key_own);
      ghost_ = std::move(ghost_own);
      counters_ = c_own;
      exit_ = e_own;
      solids_current_ = current;
      max_phi_s_.reset();
    };
    try {
      f(static_cast<const Riser&>(*this));
    } catch (...) {
      own_back();
      throw;
    }
    own_back();
  }
  /// state_hash() of the whole state, on every rank (collective with a decomposition).
  std::uint64_t global_state_hash() {
    std::uint64_t h = 0;
    with_global_state([&](const Riser& r) { h = r.state_hash(); });
    if (dec_) dec_->communicator().broadcast(&h, sizeof h, 0);
    return h;
  }

  double time() const noexcept { return static_cast<double>(counters_.step) * cfg_.dt; }
  std::int64_t steps_for(double t) const noexcept {
    return static_cast<std::int64_t>(std::llround(t / cfg_.dt));
  }
  std::int64_t stats_every_steps() const noexcept {
    return std::max<std::int64_t>(1, steps_for(cfg_.stats_interval()));
  }
  /// Whether the step just done is sampled: one of stats_at's steps, or else on the periodic
  /// schedule from stats_start().
  bool stats_due() const noexcept {
    if (!stats_steps_.empty())
      return std::binary_search(stats_steps_.begin(), stats_steps_.end(), counters_.step);
    return counters_.step % stats_every_steps() == 0 &&
           time() >= cfg_.stats_start() - 0.5 * cfg_.dt;
  }
  /// The instants of stats_at sampled so far (their steps done; empty when periodic) [s].
  std::vector<double> statistics_instants() const {
    std::vector<double> out;
    for (std::size_t i = 0; i < stats_steps_.size(); ++i)
      if (stats_steps_[i] <= counters_.step) out.push_back(cfg_.stats_at[i]);
    return out;
  }

  // ---- access ------------------------------------------------------------------------------
  const RiserConfig& config() const noexcept { return cfg_; }
  const StructuredGrid& grid() const noexcept { return grid_; }
  const RiserGeometry& geometry() const noexcept { return geo_; }
  const CylinderParticles& particles() const noexcept { return P_; }
  /// (A change to the particles between steps is seen: the next step deposits the field anew.)
  CylinderParticles& particles() noexcept {
    solids_current_ = false;
    return P_;
  }
  const std::vector<double>& feed_times() const noexcept { return feed_time_; }
  const std::optional<KEpsilonGrid>& gas_solver() const noexcept { return gas_solver_; }
  const OrientationStatistics& orientation() const noexcept { return orientation_; }
  const ExitTimeStatistics& exit_times() const noexcept { return exit_; }
  /// The gas pressure drop [Pa] and the bed height z90 [m] averaged over the statistics
  /// instants sampled so far (as many as orientation().instants(); NaN before the first): what a
  /// regime map plots, where one instant of a breathing bed scatters by ±20 %.
  double mean_pressure_drop() const noexcept { return over_instants(bed_dp_sum_); }
  double mean_bed_height() const noexcept { return over_instants(bed_height_sum_); }
  const RiserCounters& counters() const noexcept { return counters_; }
  const PhaseTimes& times() const noexcept { return times_; }
  const CouplingAccumulator& accumulator() const noexcept { return acc_; }
  /// Each element's exchange record of the last particle step (particle_pass.hpp).
  const std::vector<ElementExchange>& exchange() const noexcept { return ex_; }
  const std::vector<double>& phi_g_cells() const noexcept { return phi_g_cells_; }
  const std::vector<Vec3>& u_g_cells() const noexcept { return u_g_cells_; }
  /// Gas momentum received from the particles over the run [N s], of the real cylinders (× W
  /// with parcels): −Σ element drag impulse with the explicit drag; with the semi-implicit drag
  /// that plus the lag Σ K_sg (v⁰ − v) ΔV Δt_gas, v the solved velocity (exact to the gas
  /// solver's tolerance).
  const Vec3& gas_momentum_received() const noexcept { return gas_momentum_; }
  const Vec3& element_momentum_received() const noexcept { return element_momentum_; }

  /// The real cylinders in the riser: W × the simulated ones.
  double real_cylinders() const noexcept {
    return cfg_.parcel_weight * static_cast<double>(P_.size());
  }
  /// The real solid volume in the riser, W Σ V_p [m³].
  double solid_volume() const noexcept {
    double V = 0;
    for (std::size_t n = 0; n < P_.size(); ++n) V += 0.25 * pi * P_.d[n] * P_.d[n] * P_.L[n];
    return cfg_.parcel_weight * V;
  }
  /// Solids hold-up: real solid volume in the riser / riser volume.
  double solids_holdup() const noexcept {
    return solid_volume() / (cfg_.riser[0] * cfg_.riser[1] * cfg_.riser[2]);
  }
  /// The height W N V_p/(A φ_cp) of the inventory packed at close packing [m].
  double packed_bed_height() const noexcept {
    return solid_volume() / (cfg_.riser[0] * cfg_.riser[1] * cfg_.packing_limit_value());
  }
  /// The particle-scale solids field (fine deposition grid; empty when off; with a
  /// decomposition this rank's, exact in its slab).
  const SolidsField& solids() const noexcept { return solids_; }
  /// The largest fine-cell solid fraction (over every rank inside with_global_state()).
  double max_phi_s() const noexcept { return max_phi_s_ ? *max_phi_s_ : solids_.max_phi_s(); }
  double hydraulic_diameter() const noexcept {
    return 2.0 * cfg_.riser[0] * cfg_.riser[1] / (cfg_.riser[0] + cfg_.riser[1]);
  }

private:
  Impulse make_impulse() const {
    if constexpr (requires { Impulse::Params::mu; }) // CoulombImpulse, StrongeImpulse
      return Impulse(typename Impulse::Params{cfg_.restitution, cfg_.friction});
    else
      return Impulse(typename Impulse::Params{cfg_.restitution});
  }

  /// The gas velocity the particles see, per cell: reconstructed from the face mass fluxes,
  /// u_a = ½ (F_{+a} − F_{−a}) / (ρg φg A_a) (F outward, A_a the face area), i.e. the mean of the
  /// two face velocities that satisfy continuity. The collocated solver's cell-centre velocity
  /// agrees with it where the particle force is concentrated (body-force-weighted pressure,
  /// k_epsilon_grid.hpp; before that fix it was 3.96 m/s in the bottom cells of the bed at
  /// 5 m/s, the fluxes 5.44), but not across a step in φg, which no cell-centred scheme resolves:
  /// at the bed's φg = 0.92 layer it is 5.29 m/s where continuity requires U/φg = 5.43 m/s. The
  /// face fluxes are the conservative field, so they are what the particles see.
  void copy_gas_fields() {
    const Vec3 h = grid_.spacing();
    const double A[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};
    const KEpsilonGrid& gas = *gas_solver_;
    const double rho = gas.gas().rho;
    for (std::size_t c = 0; c < grid_.cells(); ++c) {
      const double phi = gas.phi_g()[static_cast<Eigen::Index>(c)];
      Vec3 u, u_sup;
      for (int a = 0; a < 3; ++a) {
        u_sup[a] =
            0.5 * (gas.face_mass_flux(c, 2 * a + 1) - gas.face_mass_flux(c, 2 * a)) / (rho * A[a]);
        u[a] = u_sup[a] / phi;
      }
      u_g_cells_[c] = u;
      u_sup_cells_[c] = u_sup;
      phi_g_cells_[c] = phi;
    }
  }

  template <class F> void timed(int phase, F&& f) {
    ScopedTimer t(times_, phase);
    f();
  }

  /// (ii) interpolate gas → element forces → advance bodies, block by block (particle_pass.hpp);
  /// with the gas off, the bodies under gravity alone.
  void move_particles(double dt) {
    SeenGas seen;
    if (cfg_.particle_voidage_on()) {
      seen.solids = &solids_;
      seen.solids_records = true; // pack() deposited the field from P_ at this step's start
      seen.u_sup_cells = &u_sup_cells_;
    }
    if (gas_solver_ && cfg_.near_wall_choice() == NearWallKind::log_law)
      // the wall function's profile between a side wall and the wall cell's centre
      // (near_wall.hpp), on the gas solver's current k (that of the field u_g_cells_ holds)
      seen.near_wall = {&gas_solver_->k(), gas_solver_->gas(), gas_solver_->params().model};
    if (cfg_.dispersion_on()) seen.u_seen = &u_seen_;
    const PassTimes pt =
        !gas_solver_     ? free_fall_pass(P_, dt)
        : cfg_.lift_on() ? particle_pass(grid_, u_g_cells_, phi_g_cells_, drag_, Gas{}, P_, dt, ex_,
                                         PitchingExtra<ZastawnyPitchingTorque, ZastawnyLift>{
                                             {{cfg_.pitching_torque_scale_value()}},
                                             &P_,
                                             Gas{},
                                             {{cfg_.lift_scale_value()}}},
                                         gravity(), seen)
        : cfg_.pitching_torque_on()
            ? particle_pass(grid_, u_g_cells_, phi_g_cells_, drag_, Gas{}, P_, dt, ex_,
                            PitchingExtra<ZastawnyPitchingTorque>{
                                {{cfg_.pitching_torque_scale_value()}}, &P_, Gas{}},
                            gravity(), seen)
            : particle_pass(grid_, u_g_cells_, phi_g_cells_, drag_, Gas{}, P_, dt, ex_,
                            NoExtraWrench{}, gravity(), seen);
    times_.seconds[PhaseTimes::interpolate] += pt.seconds[PassTimes::interpolate];
    times_.seconds[PhaseTimes::forces] += pt.seconds[PassTimes::forces];
    times_.seconds[PhaseTimes::advance] += pt.seconds[PassTimes::advance];
  }

  /// The scheduling of step()'s collisions and deposition. They touch disjoint data (the
  /// particles, colliders and counters; the pass's records and the accumulators), so with two
  /// or more threads they run side by side (detail::side_by_side: two OpenMP sections, an
  /// exception carried out and rethrown), each result what it would be in sequence (their
  /// phase times then overlap). The exchange accumulates over the gas step: Δt_gas += Δt.
  void collide_and_deposit(double dt) {
    // (ex_, not P_: with a decomposition a rank that owns no cylinder still deposits the records
    // of its ghosts into its boundary cells)
    const bool coupled = gas_solver_.has_value() && !ex_.empty();
    matchstick::detail::side_by_side(
        coupled && matchstick::detail::max_threads() > 1,
        [&] { timed(PhaseTimes::collide, [&] { collide(); }); },
        [&] {
          // a parcel's record stands for W elements: W Δt (deposit_exchange)
          if (coupled)
            timed(PhaseTimes::deposit,
                  [&] { deposit_elements(acc_, grid_, ex_, cfg_.parcel_weight * dt); });
        });
    if (gas_solver_) acc_.time += dt;
  }

  /// The solids field at the current positions (solids_field.hpp): the volume (what the drag's
  /// voidage and Eq. 1 read), or with `full` also ū and the stress (what the packing reads).
  void deposit_solids(SolidsMoments moments = SolidsMoments::volume) {
    solids_current_ = moments == SolidsMoments::full;
    if (!cfg_.solids_field_on()) return;
    if (cfg_.packing_on())
      deposit_cylinders<n_elements>(solids_, P_, moments, stress_, cfg_.parcel_weight);
    else
      deposit_cylinders<n_elements>(solids_, P_, SolidsMoments::volume, NoParticleStress{},
                                    cfg_.parcel_weight);
  }

  /// At the start of a step: the solids field at the step's positions x_n (one deposition per
  /// step), and the particle stress's packing correction from it (MP-PIC; solids_field.hpp),
  /// which reads the deposition's element records. The step's drag then reads the same field at
  /// the corrected positions (moved by Δu Δt ≤ (1 + e)|u − u_ref| Δt, a fraction of a fine cell):
  /// an O(Δt) splitting, where a second deposition cost a fifth of the step. The field is rebuilt
  /// from the positions at every step's start, so a restart needs nothing more than they.
  void pack(double dt) {
    if (!solids_current_) deposit_solids(SolidsMoments::full);
    solids_current_ = false; // the correction moves the cylinders
    if (!cfg_.packing_on()) return;
    counters_.packing_corrections +=
        apply_packing_correction<n_elements>(P_, 0, P_.size(), solids_, stress_, dt,
                                             cfg_.restitution, 1e-3, dec_ ? ghost_.data() : nullptr,
                                             cfg_.packing_reaction_on() ? &reaction_ : nullptr)
            .corrected;
  }

  /// The cylinders and their per-cylinder arrays re-sorted by the cell of their centroid on the
  /// finest grid in use (particle_order.hpp): a storage order, for the memory access of every
  /// phase; it changes sums only in their round-off order.
  void sort_by_cell() {
    const StructuredGrid& g = cfg_.solids_field_on() ? solids_.grid() : grid_;
    if (order_.compute(P_, g)) {
      order_.permute(P_);
      order_.permute(feed_time_);
      order_.permute(u_seen_);
    }
    if (dec_) // the new storage order as every cylinder's key (its sort key)
      for (std::size_t n = 0; n < P_.size(); ++n)
        key_[n] = ParticleOrder::sort_key(g, P_.x_w[n], P_.id[n]);
  }

  ParticleArrays arrays() noexcept { return {P_, feed_time_, u_seen_, key_, ghost_}; }
  /// Every rank built the whole population (initial feed, restore): keys in its storage order,
  /// then each keeps its own.
  void own_after_whole_population() {
    key_.resize(P_.size());
    for (std::size_t n = 0; n < P_.size(); ++n) key_[n] = n;
    ghost_.assign(P_.size(), 0);
    dec_->keep_own(arrays());
    ghosts_in_ = false;
    solids_current_ = false;
    if (cfg_.rebalance_every > 0) dec_->rebalance(arrays()); // the slabs cut to the population
  }
  /// Every rebalance_every-th gas step, after the re-sorting and before the gas step's deposit.
  bool rebalance_due() const noexcept {
    return cfg_.rebalance_every > 0 &&
           counters_.step % (cfg_.gas_every * cfg_.rebalance_every) == 0;
  }
  /// The slabs re-cut to the load (slab_decomposition.hpp, "Load balance"); the ghosts are out
  /// (dropped before the collisions). When they move, the exchange's cell sums are first copied
  /// from their owners to every rank, so a layer's new owner holds its whole sum.
  void rebalance() {
    const std::vector<int> next = dec_->plan_slabs(arrays());
    if (next.empty()) return;
    share_accumulators();
    dec_->apply_slabs(next, arrays());
    solids_current_ = false;
  }
  void add_ghosts() {
    dec_->add_ghosts(arrays());
    ghosts_in_ = true;
    solids_current_ = false;
  }
  void drop_ghosts() {
    SlabDecomposition::drop_ghosts(arrays());
    ghosts_in_ = false;
  }
  /// The feed counter and the exits are the top slab's (every exit passes through it); then the
  /// re-fed cylinders go to the ranks of the base.
  void after_exits() {
    std::uint64_t c[3] = {counters_.feed_counter, counters_.fed, counters_.exited};
    dec_->communicator().broadcast(c, sizeof c, dec_->top_rank());
    counters_.feed_counter = c[0];
    counters_.fed = c[1];
    counters_.exited = c[2];
    dec_->migrate(arrays());
  }
  /// The owners' cell sums of the exchange and the volume to every rank.
  void share_accumulators() {
    dec_->share_cells(acc_.impulse_w);
    dec_->share_cells(acc_.K_dt);
    dec_->share_cells(acc_.Kv_dt);
    dec_->share_cells(acc_.V_s);
  }
  /// The orientation statistics and the bed's pressure drop and z90 of the step's state (on the
  /// root alone with a decomposition: every cylinder there, in the serial order).
  void sample_statistics() {
    if (!dec_) {
      orientation_.sample(P_, geo_, time());
      sample_bed(P_);
      return;
    }
    const std::vector<CylinderRecord> all = dec_->gather(arrays());
    if (!dec_->is_root()) return;
    CylinderParticles Q;
    std::vector<double> ft;
    std::vector<Vec3> us;
    std::vector<std::uint64_t> k;
    std::vector<std::uint8_t> gh;
    ParticleArrays a{Q, ft, us, k, gh};
    for (const auto& rec : all) append_cylinder(a, rec, 0);
    orientation_.sample(Q, geo_, time());
    sample_bed(Q);
  }
  /// The pressure drop and the bed height (z90) of a sampled instant, summed (on the root alone
  /// with a decomposition, as the orientation statistics; the gas is every rank's).
  void sample_bed(const CylinderParticles& P) {
    bed_dp_sum_ += gas_solver_ ? gas_solver_->pressure_drop() : 0.0;
    bed_height_sum_ += bed_height_z90(P, bed_z_);
  }

  /// u'_seen of every cylinder one step on (exact OU, forces/turbulent_dispersion.hpp) with the
  /// k and τ_t,sg of its gas cell, keyed by (seed, step, id).
  void advance_seen_turbulence() {
    const auto step32 = static_cast<std::uint32_t>(counters_.step);
    const long np = static_cast<long>(P_.size());
    // each cylinder its own keyed stream: threads over cylinders, the same for any count
    matchstick::detail::parallel_region([&] {
      MATCHSTICK_OMP(omp for schedule(static))
      for (long ln = 0; ln < np; ++ln) {
        const auto n = static_cast<std::size_t>(ln);
        const SeenTurbulence& st = seen_cells_[grid_.cell_index_of(P_.x_w[n])];
        u_seen_[n] = dispersion_.advance(u_seen_[n], st, cfg_.dt,
                                         DispersionKey{cfg_.seed, step32, P_.id[n]});
      }
    });
  }

  /// (iii): φg, f_sg, I_k, I_ε per cell from the accumulators (Eqs. 1, 2, 17, 18); φg from the
  /// particle-scale field when it is on (summed over the fine cells: conservative). The field is
  /// deposited with all its moments: nothing moves the cylinders before the next step's pack(),
  /// which then takes this deposit as its own (the same positions in the same storage order, so
  /// the same sums) instead of depositing again.
  void deposit_sources() {
    if (dec_ && !ghosts_in_) add_ghosts();
    if (cfg_.solids_field_on()) {
      deposit_solids(SolidsMoments::full); // the volume at the gas step's positions (Eq. 1)
      solids_.restrict_volume(acc_.V_s);
    } else {
      acc_.clear_volume();
      deposit_volume(acc_, grid_, P_, all_particles(P_), cfg_.parcel_weight);
    }
    if (dec_) share_accumulators(); // every cell's sums from its owner
    counters_.phi_g_clamped += gas_sources(
        acc_, grid_, CellRange{0, grid_.cells()}, acc_.time, cfg_.density, Gas{}, *gas_solver_,
        gas_momentum_, std::span<SeenTurbulence>(seen_cells_), cfg_.implicit_drag_on());
    element_momentum_ += total_element_impulse(acc_);
  }

  /// (iv): the gas over the accumulated time Δt_gas (gas_every Δt), then the field the particles
  /// see; the exchange starts again.
  void advance_gas() {
    gas_solver_->advance(acc_.time > 0 ? acc_.time : cfg_.gas_dt());
    if (cfg_.implicit_drag_on()) // the semi-implicit drag's part with the new velocity
      gas_momentum_ -=
          implicit_drag_momentum(*gas_solver_, grid_, CellRange{0, grid_.cells()}, acc_.time);
    copy_gas_fields();
    acc_.clear_exchange();
    ++counters_.gas_steps;
  }

  /// Particle pairs (modified Nanbu, Eqs. 27–28) in the cells, then the walls.
  void collide() {
    if (P_.size() == 0) return;
    const auto step32 = static_cast<std::uint32_t>(counters_.step);
    std::visit(
        [&](auto& collider) {
          const CollisionStats st = collider.collide(P_, grid_, cfg_.dt, cfg_.seed, step32);
          counters_.particle_collisions += st.collisions;
          counters_.adhesive_impulses += st.adhesive;
          counters_.collision_subcycles += st.cells_subcycled;
        },
        collider_);
    collide_walls();
  }

  /// The four side walls and the distributor (Section 2.2.3), infinite wall mass.
  void collide_walls() {
    const WallStats st = walls_.collide(P_, grid_);
    counters_.wall_collisions += st.collisions;
    counters_.adhesive_impulses += st.adhesive;
  }

  void exits_and_feed() {
    const double t = time();
    const double Lx = cfg_.riser[0], Ly = cfg_.riser[1];
    for (std::size_t n = 0; n < P_.size();) {
      Vec3& x = P_.x_w[n];
      // a centroid outside a side wall or below the bottom: put it back on the wall, moving
      // inward (counted; the wall collisions should prevent it).
      for (int a = 0; a < 2; ++a) {
        const double hi = a == 0 ? Lx : Ly;
        if (x[a] < 0.0 || x[a] > hi) {
          x[a] = std::clamp(x[a], 0.0, hi);
          P_.u_w[n][a] = x[a] == 0.0 ? std::abs(P_.u_w[n][a]) : -std::abs(P_.u_w[n][a]);
          ++counters_.escapes;
        }
      }
      if (x.z() < 0.0) {
        x.z() = 0.0;
        P_.u_w[n].z() = std::abs(P_.u_w[n].z());
        ++counters_.escapes;
      }
      if (x.z() > cfg_.riser[2]) {
        exit_.record(geo_.region(x), t - feed_time_[n]);
        ++counters_.exited;
        if (cfg_.circulating) {
          refeed(P_, n, feed_, cfg_.seed, counters_.feed_counter++);
          feed_time_[n] = t;
          u_seen_[n] = Vec3::Zero();
          ++counters_.fed;
          ++n;
        } else {
          remove_swap(P_, n);
          feed_time_[n] = feed_time_.back();
          feed_time_.pop_back();
          u_seen_[n] = u_seen_.back();
          u_seen_.pop_back();
        }
        continue;
      }
      ++n;
    }
  }

  RiserConfig cfg_;
  StructuredGrid grid_;
  RiserGeometry geo_;
  ElementForceForm<Drag> drag_{};
  Impulse impulse_{};
  std::variant<NanbuCollider<Impulse, RodCrossSection>,
               NanbuCollider<Impulse, ElementPairCrossSection>>
      collider_;
  WallCollider<Impulse> walls_{};
  FeedParams feed_{};
  std::optional<KEpsilonGrid> gas_solver_;
  CylinderParticles P_;
  std::vector<double> feed_time_;
  std::vector<ElementExchange> ex_; // per element, from the particle pass to the deposition
  CouplingAccumulator acc_;
  std::vector<Vec3> u_g_cells_;
  std::vector<Vec3> u_sup_cells_; ///< φg u_g of every cell: the face fluxes' superficial velocity
  std::vector<double> phi_g_cells_;
  SolidsField solids_;                     ///< particle-scale solid fraction (issue 12)
  HarrisCrightonStress stress_;            ///< its particle stress
  OrnsteinUhlenbeckDispersion dispersion_; ///< the gas fluctuation seen
  std::vector<SeenTurbulence> seen_cells_; ///< per gas cell: k, τ_t,sg
  std::vector<Vec3> u_seen_;               ///< per cylinder: u'_seen [m/s]
  ParticleOrder order_;                    ///< the re-sorting by cell (its workspace)
  SlabDecomposition* dec_ = nullptr;       ///< the processes' slabs (none: one process)
  std::vector<std::uint64_t> key_;         ///< with dec_: each cylinder's serial storage order
  std::vector<std::uint8_t> ghost_;        ///< with dec_: 1 for a neighbour's ghost copy
  bool ghosts_in_ = false;                 ///< the ghosts are in P_ (until the collisions)
  RiserCounters counters_base_;            ///< the counters when decompose() was called
  std::optional<double> max_phi_s_;        ///< every rank's largest φs (in with_global_state)
  bool solids_current_ = false; ///< solids_ holds the full deposit of P_ as it stands (pack())
  PackingReaction reaction_;    // the packing correction's workspace (no state between steps)
  Vec3 gas_momentum_ = Vec3::Zero();
  Vec3 element_momentum_ = Vec3::Zero();
  std::vector<std::int64_t> stats_steps_; ///< the steps of stats_at's instants (empty: periodic)
  OrientationStatistics orientation_;
  double bed_dp_sum_ = 0.0;     // Σ Δp over the statistics instants [Pa]
  double bed_height_sum_ = 0.0; // Σ z90 over them [m]
  std::vector<double> bed_z_;   // sample_bed's workspace (no state)
  double over_instants(double sum) const noexcept {
    const auto n = orientation_.instants();
    return n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
  }
  ExitTimeStatistics exit_;
  RiserCounters counters_;
  PhaseTimes times_;
};

} // namespace matchstick::coupling
