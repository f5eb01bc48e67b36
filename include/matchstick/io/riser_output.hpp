// matchstick/io/riser_output.hpp — the files a riser run leaves in its output directory
// (issue 6, "Outputs"; documented column by column in the README):
//
//   summary.json       model, choices, parameters (the case keys that case_keys.hpp lists there,
//                      values in effect), times, restarted, interrupted (a run stopped by
//                      SIGINT/SIGTERM, io/run.hpp), step counts, particles in the riser and
//                      exited (simulated, and the real cylinders: × parcel-weight),
//                      collisions (particle, wall), statistics samples (and the
//                      instants of stats-at sampled), mean folded nutation angle [deg],
//                      pressure drop [Pa], solids hold-up, the bed (a snapshot at the
//                      end, and z90 and the pressure drop averaged over the statistics
//                      instants), state hash
//   orientation.csv    group,theta_lo_deg,theta_hi_deg,fraction,samples (15° bins of the folded
//                      nutation angle; groups all, up, A1–A6, R1–R5, wall_plane, front_view,
//                      up_A1–up_A6, up_R1–up_R5)
//   orientation_series.csv  time_s,group,theta_lo_deg,theta_hi_deg,count (every sampled
//                      instant's raw counts: the statistical error of correlated samples)
//   exit_time.csv      region,count,mean_time_s,ratio,std_time_s (ratio to R5, the near-wall
//                      region; Fig. 8; std_time_s the sample standard deviation of the times)
//   gas_profiles.csv   line,x,y,z,ux,uy,uz,k,epsilon,p,phi_g (as the duct_flow example, plus φg)
//   particles/*.vtp    points at the centroids; point data axis, velocity, angular_velocity,
//                      nutation_deg, length, diameter, id, glyph_scale = (L, d, d)
//   gas/*.vtr          cell data velocity, p, k, epsilon, phi_g, nut
//   particles.pvd, gas.pvd   the time series
// Empty cells of a CSV (an undefined value, e.g. the fractions of a group never sampled) are
// written as "nan" so that every row parses as numbers.
#pragma once

#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/riser.hpp>
#include <matchstick/coupling/riser_statistics.hpp>
#include <matchstick/io/atomic_file.hpp>
#include <matchstick/io/json_writer.hpp>
#include <matchstick/io/vtk_xml.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace matchstick::io {

inline std::string csv_number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string("nan"); // shortest round-trip
}

inline std::string orientation_csv(const coupling::OrientationStatistics& st) {
  std::string s = "group,theta_lo_deg,theta_hi_deg,fraction,samples\n";
  for (int g = 0; g < coupling::OrientationStatistics::n_groups; ++g) {
    std::uint64_t samples = 0; // the group's cylinder-instants in the window
    for (int b = 0; b < coupling::n_theta_bins; ++b) samples += st.count(g, b);
    for (int b = 0; b < coupling::n_theta_bins; ++b)
      s += fmt::format("{},{},{},{},{}\n", coupling::OrientationStatistics::group_name(g),
                       b * coupling::theta_bin_deg, (b + 1) * coupling::theta_bin_deg,
                       csv_number(st.fraction(g, b)), samples);
  }
  return s;
}

/// The counts of every sampled instant: time_s,group,theta_lo_deg,theta_hi_deg,count (raw
/// counts, the groups in orientation.csv's order; summed over the instants they give
/// orientation.csv's fractions × samples).
inline std::string orientation_series_csv(const coupling::OrientationStatistics& st) {
  using OS = coupling::OrientationStatistics;
  std::string s = "time_s,group,theta_lo_deg,theta_hi_deg,count\n";
  const auto& times = st.series_times();
  for (std::size_t k = 0; k < times.size(); ++k)
    for (int g = 0; g < OS::n_groups; ++g) {
      const std::string name = OS::group_name(g);
      for (int b = 0; b < coupling::n_theta_bins; ++b)
        s +=
            fmt::format("{},{},{},{},{}\n", csv_number(times[k]), name, b * coupling::theta_bin_deg,
                        (b + 1) * coupling::theta_bin_deg, st.series_count(k, g, b));
    }
  return s;
}

/// What a sweep's regime map lists of one case (sweep_regime.csv; io/run.hpp).
struct CaseResult {
  coupling::OrientationStatistics orientation;
  double pressure_drop_Pa = 0.0;  ///< the gas pressure drop, mean over the statistics instants
  double bed_weight_Pa = 0.0;     ///< the inventory's weight per cross-section area
  double bed_height_m = 0.0;      ///< z90 (90th percentile of the centroid heights), mean over them
  double packed_height_m = 0.0;   ///< W N V_p/(A φ_cp)
  double solids_holdup = 0.0;     ///< real solid volume / riser volume
  double exits_per_s = 0.0;       ///< real cylinders out through the top per simulated second
  double mean_nutation_deg = 0.0; ///< mean folded θ over the statistics window
};

template <class Model> CaseResult case_result(const coupling::Riser<Model>& r) {
  CaseResult c;
  const auto& cfg = r.config();
  c.orientation = r.orientation();
  c.pressure_drop_Pa = r.gas_solver() ? r.mean_pressure_drop() : 0.0;
  double m = 0.0;
  for (const auto& mp : r.particles().mass) m += mp.m;
  c.bed_weight_Pa = cfg.parcel_weight * m * g_standard / (cfg.riser[0] * cfg.riser[1]);
  c.bed_height_m = r.mean_bed_height();
  c.packed_height_m = r.packed_bed_height();
  c.solids_holdup = r.solids_holdup();
  c.exits_per_s =
      r.time() > 0 ? cfg.parcel_weight * static_cast<double>(r.counters().exited) / r.time() : 0.0;
  c.mean_nutation_deg = r.orientation().mean_theta_deg();
  return c;
}

inline std::string sweep_regime_header() {
  return "value,pressure_drop_Pa,bed_weight_Pa,bed_height_m,packed_height_m,solids_holdup,"
         "exits_per_s,mean_nutation_deg\n";
}
inline std::string sweep_regime_row(const std::string& value, const CaseResult& c) {
  return fmt::format("{},{},{},{},{},{},{},{}\n", value, csv_number(c.pressure_drop_Pa),
                     csv_number(c.bed_weight_Pa), csv_number(c.bed_height_m),
                     csv_number(c.packed_height_m), csv_number(c.solids_holdup),
                     csv_number(c.exits_per_s), csv_number(c.mean_nutation_deg));
}

inline std::string exit_time_csv(const coupling::ExitTimeStatistics& ex) {
  std::string s = "region,count,mean_time_s,ratio,std_time_s\n";
  for (int r = 0; r < coupling::n_regions; ++r)
    s += fmt::format("R{},{},{},{},{}\n", r + 1, ex.count(r), csv_number(ex.mean(r)),
                     csv_number(ex.ratio(r)), csv_number(ex.std_dev(r)));
  s += fmt::format("all,{},{},{},{}\n", ex.total(), csv_number(ex.mean_all()),
                   csv_number(ex.mean_all() / ex.mean(coupling::n_regions - 1)),
                   csv_number(ex.std_dev_all()));
  return s;
}

/// The duct-flow example's lines (centreline along z; z0.5, z1.5, z2.5 along x at mid y),
/// scaled to the riser, plus φg.
inline std::string gas_profiles_csv(const KEpsilonGrid& gas) {
  const StructuredGrid& g = gas.grid();
  const Vec3 L = g.extent(), h = g.spacing();
  std::string s = "line,x,y,z,ux,uy,uz,k,epsilon,p,phi_g\n";
  auto row = [&](const char* line, const Vec3& x) {
    const GasSample q = gas.sample(x);
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", line, csv_number(x.x()),
                     csv_number(x.y()), csv_number(x.z()), csv_number(q.u.x()), csv_number(q.u.y()),
                     csv_number(q.u.z()), csv_number(q.k), csv_number(q.eps), csv_number(q.p),
                     csv_number(q.phi_g));
  };
  for (int k = 0; k < g.nz(); ++k)
    row("centreline", Vec3(0.5 * L.x(), 0.5 * L.y(), (k + 0.5) * h.z()));
  for (double zf : {1.0 / 6.0, 0.5, 5.0 / 6.0}) { // 0.5, 1.5, 2.5 m of the 3 m riser
    const double z = zf * L.z();
    const std::string name = fmt::format("z{:g}", z);
    for (int i = 0; i < g.nx(); ++i) row(name.c_str(), Vec3((i + 0.5) * h.x(), 0.5 * L.y(), z));
  }
  return s;
}

/// particles/*.vtp: the cylinders as points at their centroids, streamed array by array (no copy
/// of the particle arrays). Write with write_file_atomically(path, [&](std::ostream& o) {
/// write_particles_vtp(o, P); }).
inline void write_particles_vtp(std::ostream& out, const CylinderParticles& P) {
  write_vtp(
      out, P.size(),
      [&P](VtkArrayWriter& w) {
        auto vec3 = [](const Vec3& v, double* o) {
          for (int a = 0; a < 3; ++a) o[a] = v[a];
        };
        w.floats("axis", 3, [&](std::size_t n, double* o) { vec3(P.axis(n), o); });
        w.floats("velocity", 3, [&](std::size_t n, double* o) { vec3(P.u_w[n], o); });
        w.floats("angular_velocity", 3, [&](std::size_t n, double* o) { vec3(P.omega_w(n), o); });
        w.floats("nutation_deg", 1,
                 [&](std::size_t n, double* o) { *o = coupling::folded_nutation_deg(P.axis(n)); });
        w.floats("length", 1, [&](std::size_t n, double* o) { *o = P.L[n]; });
        w.floats("diameter", 1, [&](std::size_t n, double* o) { *o = P.d[n]; });
        w.ints("id", 1, [&](std::size_t n, std::int64_t* o) { *o = std::int64_t(P.id[n]); });
        w.floats("glyph_scale", 3, [&](std::size_t n, double* o) {
          o[0] = P.L[n];
          o[1] = o[2] = P.d[n];
        });
      },
      [&P](std::size_t n, double* o) {
        for (int a = 0; a < 3; ++a) o[a] = P.x_w[n][a];
      });
}

/// gas/*.vtr: the gas cells (velocity, p, k, epsilon, phi_g, nut = mu_t / rho), streamed.
inline void write_gas_vtr(std::ostream& out, const KEpsilonGrid& gas) {
  const StructuredGrid& g = gas.grid();
  std::vector<double> x, y, z; // the node coordinates (n + 1 per axis; small)
  for (int i = 0; i <= g.nx(); ++i) x.push_back(i * g.spacing().x());
  for (int j = 0; j <= g.ny(); ++j) y.push_back(j * g.spacing().y());
  for (int k = 0; k <= g.nz(); ++k) z.push_back(k * g.spacing().z());
  const double rho = gas.gas().rho;
  write_vtr(out, x, y, z, [&](VtkArrayWriter& w) {
    w.floats("velocity", 3, [&](std::size_t c, double* o) {
      const Vec3 u = gas.cell(c).u;
      for (int a = 0; a < 3; ++a) o[a] = u[a];
    });
    w.floats("p", 1, [&](std::size_t c, double* o) { *o = gas.cell(c).p; });
    w.floats("k", 1, [&](std::size_t c, double* o) { *o = gas.cell(c).k; });
    w.floats("epsilon", 1, [&](std::size_t c, double* o) { *o = gas.cell(c).eps; });
    w.floats("phi_g", 1, [&](std::size_t c, double* o) { *o = gas.cell(c).phi_g; });
    w.floats("nut", 1, [&](std::size_t c, double* o) { *o = gas.cell(c).mu_t / rho; });
  });
}

/// One key's value in effect under its summary name (case_keys.hpp).
inline void put_key(JsonWriter& j, const coupling::CaseKey& k, const coupling::RiserConfig& c) {
  const std::string name = coupling::json_name(k);
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::array<long, 3>> ||
                      std::is_same_v<T, std::array<double, 3>> ||
                      std::is_same_v<T, std::vector<double>>) {
          j.begin_array(name);
          for (auto x : v) j.value("", x);
          j.end_array();
        } else {
          j.value(name, v);
        }
      },
      k.value(c));
}

/// summary.json of a run: the model, its choices and the parameters as the case-key table lists
/// them (values in effect; not stats-every and stats-from beside stats-at, which does not use
/// them), then the results.
template <class RiserT>
std::string summary_json(const RiserT& r, double wall_time_s, bool restarted,
                         bool interrupted = false) {
  const coupling::RiserConfig& c = r.config();
  const auto& n = r.counters();
  JsonWriter j;
  const auto listed = [&](coupling::InSummary where) {
    for (const coupling::CaseKey& k : coupling::case_keys)
      if (k.summary == where && coupling::key_in_use(k, c)) put_key(j, k, c);
  };
  j.begin_object();
  listed(coupling::InSummary::top);
  j.begin_object("choices");
  listed(coupling::InSummary::choices);
  j.value("element_force",
          c.solid_fraction_factor() ? "K V (v_g - v)/phi_s" : "K V (v_g - v) (printed)");
  j.end_object();
  j.begin_object("parameters");
  listed(coupling::InSummary::parameters);
  j.value("length_m", c.length());
  j.value("elements", coupling::n_elements);
  j.end_object();
  j.value("simulated_time_s", r.time());
  j.value("wall_time_s", wall_time_s);
  j.value("wall_seconds_per_simulated_second", r.time() > 0 ? wall_time_s / r.time() : 0.0);
  j.value("restarted", restarted);
  j.value("interrupted", interrupted);
  j.value("particle_steps", n.step);
  j.value("gas_steps", n.gas_steps);
  j.value("particles_in_riser", static_cast<std::uint64_t>(r.particles().size()));
  j.value("particles_fed", n.fed);
  j.value("particles_exited", n.exited);
  // the real cylinders they stand for (× parcel-weight W; the same numbers when W = 1)
  j.value("real_cylinders_in_riser", r.real_cylinders());
  j.value("real_cylinders_exited", c.parcel_weight * static_cast<double>(n.exited));
  j.begin_object("collisions");
  j.value("particle", n.particle_collisions);
  j.value("wall", n.wall_collisions);
  j.value("adhesive_impulses", n.adhesive_impulses);
  j.value("cells_subcycled", n.collision_subcycles);
  j.end_object();
  j.value("statistics_samples", r.orientation().instants());
  j.begin_array("statistics_instants_s"); // stats-at's instants sampled; empty when periodic
  for (double t : r.statistics_instants()) j.value("", t);
  j.end_array();
  j.value("mean_folded_nutation_deg", r.orientation().mean_theta_deg());
  j.value("pressure_drop_Pa", r.gas_solver() ? r.gas_solver()->pressure_drop() : 0.0);
  if (r.gas_solver() && !r.gas_solver()->inlet_factors().empty()) {
    // the inlet's column velocities over U (the jet's, or the distributor's at the end)
    const auto& f = r.gas_solver()->inlet_factors();
    j.begin_object("inlet_velocity_factor");
    j.value("min", *std::min_element(f.begin(), f.end()));
    j.value("max", *std::max_element(f.begin(), f.end()));
    j.end_object();
  }
  j.value("solids_holdup", r.solids_holdup());
  j.value("phi_g_clamped_cell_updates", n.phi_g_clamped);
  j.value("wall_escapes", n.escapes);
  j.begin_object("momentum_exchange_Ns");
  const Vec3 g = r.gas_momentum_received(), e = r.element_momentum_received();
  j.value("gas_z", g.z());
  j.value("elements_z", e.z());
  j.value("implicit_drag_lag_z", g.z() + e.z()); // 0 with the explicit drag
  j.end_object();
  {
    const coupling::BedState b = coupling::bed_state(r.particles(), r.grid(), c.riser[2]);
    j.begin_object("bed");
    j.value("height_m", b.height_m);
    j.value("height_definition", "90th percentile of the centroid heights");
    j.value("packed_height_m", r.packed_bed_height());
    j.value("mean_z_m", b.mean_z);
    j.value("on_distributor_fraction", b.on_distributor);
    j.value("upper_half_fraction", b.upper_half);
    j.value("sigma_vz_m_s", b.sigma_vz);
    j.value("granular_temperature_m2_s2", b.granular_temperature);
    j.value("max_phi_s", r.max_phi_s());
    j.value("packing_corrections", n.packing_corrections);
    // over the statistics instants (statistics_samples of them; null before the first)
    j.value("mean_height_m", r.mean_bed_height());
    j.value("mean_pressure_drop_Pa", r.mean_pressure_drop());
    j.end_object();
  }
  j.value("state_hash", fmt::format("{:016x}", r.state_hash()));
  j.end_object();
  return j.str();
}

} // namespace matchstick::io
