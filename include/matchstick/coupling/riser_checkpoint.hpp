// matchstick/coupling/riser_checkpoint.hpp — RiserCheckpoint<Riser>: the checkpoint and the
// state hash of the coupled riser (riser.hpp), a base class that Riser<Model> derives from, so
// that checkpoint_bytes(), write_checkpoint(), restore(), state_hash() and case_fingerprint() are
// Riser's own members while the state's layout is written down once, here.
//
// Checkpoints: particles, counters, accumulators, statistics, and the gas solver's whole state
// (KEpsilonGrid::save_state(), a fixed size per cell whatever the run's length); restore() loads
// it and checks that it reproduces the saved gas field. state_hash() covers the same state with
// the observable gas fields (v, k, ε, p') instead of the solver's internals, streamed through the
// hash (no copy of the state is built).
// Layout (the byte format of checkpoint.hpp: fixed order, doubles as their raw bytes): the magic
// word "MATCHST6" (MATCHST1, with the gas replay history, MATCHST2, without the adhesive-impulse
// counter, MATCHST3, without the per-instant orientation counts, MATCHST4, whose gas field the
// particles see was computed in another rounding, and MATCHST5, without the bed's sums over the
// statistics instants, are refused), the case fingerprint (the case keys
// of case_keys.hpp; a restart of another case is refused), then write_state(): the particles, then
// visit_fields(): the feed times, the counters (the adhesive impulses included), [the packing
// corrections, with the particle stress on], [u'_seen and every cell's k, τ_t,sg, with the
// dispersion on], the coupling accumulators, the gas field the particles see (u_g, φg per cell),
// the momentum received by the gas and by the elements, the orientation statistics (pooled and per
// instant), the pressure drop and bed height summed over the statistics instants, and the
// exit-time statistics, [the gas solver, with the gas on]. The state hash is
// FNV-1a over the same bytes, without the magic word and the fingerprint. A checkpoint written and
// restored continues bit for bit as the uninterrupted run (tested).
#pragma once

#include <matchstick/core/types.hpp>
#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/checkpoint.hpp>
#include <matchstick/forces/turbulent_dispersion.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace matchstick::coupling {

/// The checkpoint and state hash of Derived = Riser<Model> (CRTP; Riser befriends it, the state is
/// Riser's private members).
template <class Derived> class RiserCheckpoint {
public:
  /// Everything the continuation of the run depends on, as bytes.
  std::string checkpoint_bytes() const {
    ByteWriter w;
    w.put(magic); // "MATCHST6"
    w.put(case_fingerprint());
    write_state(w, /*for_hash=*/false);
    return w.bytes();
  }
  /// The same bytes streamed to `out` (64 KB at a time: no copy of the state is built).
  void write_checkpoint(std::ostream& out) const {
    ByteWriter w(out);
    w.put(magic); // "MATCHST6"
    w.put(case_fingerprint());
    write_state(w, /*for_hash=*/false);
    w.flush();
  }
  /// Restores a checkpoint written by a run of the same case (the fingerprint must match).
  void restore(const std::string& bytes) {
    ByteReader r(bytes);
    std::uint64_t m = 0;
    r.get(m);
    if (m == 0x4d41544348535431ull || m == 0x4d41544348535432ull || m == 0x4d41544348535433ull ||
        m == 0x4d41544348535434ull || m == 0x4d41544348535435ull)
      throw InputError("restart: the checkpoint is of an older format (MATCHST1: the gas replay "
                       "history; MATCHST2: without the adhesive-impulse counter and the "
                       "front_view group; MATCHST3: without the per-instant orientation counts, "
                       "the up_A/up_R groups and the exit times' squares; MATCHST4: written by "
                       "a build whose arithmetic rounds differently, so its gas state no longer "
                       "gives its gas field; MATCHST5: without the bed's sums over the "
                       "statistics instants); rerun the case to write a new one");
    if (m != magic) throw InputError("restart: not a matchstick checkpoint");
    std::string fp;
    r.get(fp);
    if (fp != case_fingerprint())
      throw InputError("restart: the checkpoint was written for a different case:\n  " + fp +
                       "\nthis run:\n  " + case_fingerprint());
    read_state(r);
    if (!r.done()) throw InputError("restart: trailing bytes in the checkpoint");
  }
  /// FNV-1a hash of the whole state (particles, gas, statistics, counters).
  std::uint64_t state_hash() const {
    ByteWriter w(ByteWriter::hash_only);
    write_state(w, /*for_hash=*/true);
    return w.hash();
  }
  /// The case keys a checkpoint must agree on, not the run-control ones (case_keys.hpp).
  std::string case_fingerprint() const { return coupling::case_fingerprint(self().cfg_); }

protected:
  RiserCheckpoint() = default; // only as the base of Riser

  /// "MATCHST6" (1: with the gas replay history; 2: without the adhesive-impulse counter and
  /// the front_view orientation group; 3: without the per-instant orientation counts and the
  /// exit times' sums of squares; 4: another rounding of the gas field; 5: without the bed's
  /// sums over the statistics instants).
  static constexpr std::uint64_t magic = 0x4d41544348535436ull; // "MATCHST6"

private:
  const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }
  Derived& self() noexcept { return static_cast<Derived&>(*this); }

  /// The state's fields in their fixed order, after the particles and before the gas solver,
  /// handed to f one at a time: R is const Derived (writing, hashing) or Derived (reading).
  template <class R, class F> static void visit_fields(R& riser, F&& f) {
    f(riser.feed_time_);
    f(riser.counters_.step);
    f(riser.counters_.gas_steps);
    f(riser.counters_.feed_counter);
    f(riser.counters_.fed);
    f(riser.counters_.exited);
    f(riser.counters_.particle_collisions);
    f(riser.counters_.wall_collisions);
    f(riser.counters_.collision_subcycles);
    f(riser.counters_.phi_g_clamped);
    f(riser.counters_.escapes);
    f(riser.counters_.adhesive_impulses);
    if (riser.cfg_.packing_on()) f(riser.counters_.packing_corrections);
    if (riser.cfg_.dispersion_on()) {
      f(riser.u_seen_);
      for (auto& st : riser.seen_cells_) {
        f(st.k);
        f(st.T);
      }
    }
    f(riser.acc_.impulse_w);
    f(riser.acc_.K_dt);
    f(riser.acc_.Kv_dt);
    f(riser.acc_.V_s);
    f(riser.acc_.time);
    f(riser.u_g_cells_);
    f(riser.phi_g_cells_);
    f(riser.gas_momentum_);
    f(riser.element_momentum_);
    for (auto& g : riser.orientation_.raw_counts()) f(g);
    f(riser.orientation_.raw_theta_sum());
    f(riser.orientation_.raw_instants());
    f(riser.orientation_.raw_series_times());
    f(riser.orientation_.raw_series_counts());
    f(riser.bed_dp_sum_);
    f(riser.bed_height_sum_);
    f(riser.exit_.raw_count());
    f(riser.exit_.raw_sum());
    f(riser.exit_.raw_sum_sq());
  }
  template <class T> struct is_std_array : std::false_type {};
  template <class T, std::size_t N> struct is_std_array<std::array<T, N>> : std::true_type {};

  void write_state(ByteWriter& w, bool for_hash) const {
    const Derived& riser = self();
    write_particles(w, riser.P_);
    visit_fields(riser, [&w](const auto& x) {
      if constexpr (is_std_array<std::decay_t<decltype(x)>>::value)
        w.put_array(x);
      else
        w.put(x);
    });
    if (riser.gas_solver_) {
      if (for_hash) {
        // the observable gas fields, as one array (count, then u_x, u_y, u_z, k, ε, p')
        const auto n = static_cast<std::uint64_t>(riser.gas_solver_->p().size());
        w.put(std::uint64_t{6} * n);
        const auto put_all = [&w](const Eigen::VectorXd& v) {
          for (Eigen::Index c = 0; c < v.size(); ++c) w.put(v[c]);
        };
        for (int a = 0; a < 3; ++a) put_all(riser.gas_solver_->velocity_component(a));
        put_all(riser.gas_solver_->k());
        put_all(riser.gas_solver_->epsilon());
        put_all(riser.gas_solver_->p());
      } else {
        w.put(riser.gas_solver_->save_state());
      }
    }
  }

  void read_state(ByteReader& r) {
    Derived& riser = self();
    read_particles(r, riser.P_);
    visit_fields(riser, [&r](auto& x) {
      if constexpr (is_std_array<std::decay_t<decltype(x)>>::value)
        r.get_array(x);
      else
        r.get(x);
    });
    if (riser.gas_solver_) {
      std::vector<double> gs;
      r.get(gs);
      riser.gas_solver_->load_state(gs);
      const std::vector<Vec3> u_saved = riser.u_g_cells_;
      riser.copy_gas_fields();
      for (std::size_t c = 0; c < riser.grid_.cells(); ++c)
        if (riser.u_g_cells_[c] != u_saved[c])
          throw InputError("restart: the checkpoint's gas state does not give its gas field");
    }
    if (riser.feed_time_.size() != riser.P_.size()) throw InputError("restart: corrupt checkpoint");
    if (!riser.orientation_.series_consistent())
      throw InputError("restart: corrupt checkpoint (the orientation series does not add up to "
                       "its pooled counts)");
    riser.orientation_.reserve_series(riser.series_instants());
    if (!riser.cfg_.dispersion_on()) riser.u_seen_.assign(riser.P_.size(), Vec3::Zero());
    if (riser.u_seen_.size() != riser.P_.size()) throw InputError("restart: corrupt checkpoint");
    riser.deposit_solids();
  }
};

} // namespace matchstick::coupling
