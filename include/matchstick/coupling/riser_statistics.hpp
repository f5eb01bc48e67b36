// matchstick/coupling/riser_statistics.hpp — what the paper reports (MODEL.md §8): nutation-angle
// distributions by group, and the time from feed to exit by radial region.
//
// Folded nutation angle: θ = acos(|p_z|) ∈ [0°, 90°], p the cylinder axis in the world frame
// (Eq. 23: cos θ = A₃₃; θ and π − θ are the same orientation of a cylinder). Binned in 15° bins
// 0…90°; the last bin includes 90°.
//
// Groups (Table 2, generalised to any riser size):
//  - all: every cylinder in the riser;
//  - up: moving upward, u_z > 0 (the paper's Fig. 7 convention);
//  - A1…A6: heights, six equal bands of the riser height (0–0.5, …, 2.5–3.0 m for 3 m);
//  - R1…R5: radial regions by symmetry over the four walls: δ = distance to the nearest side
//    wall, h = half the narrower width; R5 = δ ∈ [0, h/5) (near wall, 0.45–0.50 m in the
//    paper's coordinate), …, R1 = δ ∈ [4h/5, h] (centre, 0.25–0.30 m);
//  - wall_plane: the experiment's filter (MODEL.md §8): only cylinders whose projection on the
//    nearest side wall is ≥ 90 % of L, i.e. |p·n| ≤ √(1 − 0.9²); binned by the in-plane angle
//    between the projected axis and the vertical, folded to [0°, 90°]. Isotropic rods give 1/6
//    per bin in this view; the plain folded θ of isotropic rods gives 0.034, 0.100, 0.159,
//    0.207, 0.241, 0.259.
//  - front_view: the paper's photographs (issue 14): upward-moving cylinders (u_z > 0) whose
//    projection on the front wall's x–z plane (normal y) is ≥ 90 % of L, |p_y| ≤ √(1 − 0.9²),
//    binned by the in-plane angle between the projected axis and the vertical, folded to
//    [0°, 90°]. Isotropic rods give 1/6 per bin here too (the in-plane angle of rods kept by a
//    band |p_y| ≤ s is uniform), and keep √(1 − 0.81) = 43.6 % of the upward-moving ones.
//  - up_A1…up_A6, up_R1…up_R5: the heights and radial regions of the upward-moving cylinders
//    alone (the paper's Figs. 9 and 10 speak of "cylindrical particles moving upwards").
// Averages over the statistics window pool the counts of every sampled instant, so each group's
// fractions sum to 1 (a group never sampled has no fractions: NaN). Each instant's own counts are
// kept too (series(): the time and the n_groups × n_theta_bins counts), so that the statistical
// error of a fraction can be estimated from samples that are correlated in time (batch means:
// scripts/orientation_study.py).
//
// Bed state (issue 12; a snapshot of the population, bed_state()):
//  - bed height: the 90th percentile of the centroid heights z [m];
//  - on the distributor: the fraction of cylinders whose centroid is within one diameter of the
//    floor (a cylinder lying flat there has z = d/2);
//  - upper half: the fraction with z > Lz/2;
//  - σ(v_z): the standard deviation of the centroid vertical velocity [m/s];
//  - granular temperature Θ = ⅓ ⟨|u0 − ū_c|²⟩ [m²/s²], ū_c the mean velocity of the cylinders in
//    the same gas cell (cells with one cylinder contribute nothing).
//
// Exit times: per particle, the time from its feed to its exit through the top, recorded with the
// radial region it left from; ratio = mean time of a region / mean time of the near-wall region
// R5 (the paper's Fig. 8).
#pragma once

#include <matchstick/core/particles.hpp>
#include <matchstick/core/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace matchstick::coupling {

inline constexpr int n_theta_bins = 6;
inline constexpr double theta_bin_deg = 15.0;
inline constexpr int n_heights = 6;
inline constexpr int n_regions = 5;
/// Projection on the wall at least this fraction of L (the experiment's filter).
inline constexpr double wall_plane_projection = 0.9;

/// Folded nutation angle [deg] of an axis p (unit): acos(|p_z|).
inline double folded_nutation_deg(const Vec3& p) noexcept {
  const double c = std::min(1.0, std::abs(p.z()));
  return std::acos(c) * 180.0 / pi;
}

/// Bin 0…5 of a folded angle in degrees (90° falls in the last bin).
inline int theta_bin(double theta_deg) noexcept {
  const int b = static_cast<int>(std::floor(theta_deg / theta_bin_deg));
  return std::clamp(b, 0, n_theta_bins - 1);
}

/// Cross-section geometry of the riser for the region groups.
struct RiserGeometry {
  double Lx = 0.5, Ly = 0.5, Lz = 3.0;

  /// Distance to the nearest side wall [m].
  double wall_distance(const Vec3& x) const noexcept {
    return std::max(0.0, std::min({x.x(), Lx - x.x(), x.y(), Ly - x.y()}));
  }
  /// Outward normal index of the nearest side wall: 0 = x walls, 1 = y walls.
  int nearest_wall_axis(const Vec3& x) const noexcept {
    return std::min(x.x(), Lx - x.x()) <= std::min(x.y(), Ly - x.y()) ? 0 : 1;
  }
  /// Radial region 0…4 = R1 (centre) … R5 (near wall).
  int region(const Vec3& x) const noexcept {
    const double h = 0.5 * std::min(Lx, Ly);
    const int from_wall = static_cast<int>(std::floor(wall_distance(x) / (h / n_regions)));
    return n_regions - 1 - std::clamp(from_wall, 0, n_regions - 1);
  }
  /// Height band 0…5 = A1 … A6.
  int height(const Vec3& x) const noexcept {
    const int b = static_cast<int>(std::floor(x.z() / (Lz / n_heights)));
    return std::clamp(b, 0, n_heights - 1);
  }
};

/// The in-plane angle [deg] of axis p seen on the wall with normal along `axis`, or a negative
/// value when the projection is shorter than wall_plane_projection L.
inline double wall_plane_angle_deg(const Vec3& p, int axis) noexcept {
  const double pn = p[axis];
  const double s2 = 1.0 - pn * pn; // squared projected length / L²
  if (s2 < wall_plane_projection * wall_plane_projection) return -1.0;
  const double c = std::min(1.0, std::abs(p.z()) / std::sqrt(s2));
  return std::acos(c) * 180.0 / pi;
}

/// A snapshot of the bed (header).
struct BedState {
  double height_m = 0.0;             ///< 90th percentile of z
  double on_distributor = 0.0;       ///< fraction with z < d
  double upper_half = 0.0;           ///< fraction with z > Lz/2
  double sigma_vz = 0.0;             ///< std of u_z [m/s]
  double granular_temperature = 0.0; ///< ⅓ ⟨|u − ū_cell|²⟩ [m²/s²]
  double mean_z = 0.0;               ///< mean centroid height [m]
};

/// The 90th percentile of the centroid heights of P (BedState::height_m), with `z` as the
/// workspace (it grows to P.size() once; no allocation after that).
inline double bed_height_z90(const CylinderParticles& P, std::vector<double>& z) {
  const std::size_t N = P.size();
  if (N == 0) return 0.0;
  z.resize(N);
  for (std::size_t n = 0; n < N; ++n) z[n] = P.x_w[n].z();
  const std::size_t k =
      std::min(N - 1, static_cast<std::size_t>(std::floor(0.9 * static_cast<double>(N))));
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(k), z.end());
  return z[k];
}

/// The bed state of P on the grid `cells` (its cells group the cylinders for ū_c).
template <class Grid> BedState bed_state(const CylinderParticles& P, const Grid& cells, double Lz) {
  BedState b;
  const std::size_t N = P.size();
  if (N == 0) return b;
  std::vector<double> z(N);
  double su = 0.0, su2 = 0.0, sz = 0.0;
  std::size_t on = 0, up = 0;
  for (std::size_t n = 0; n < N; ++n) {
    z[n] = P.x_w[n].z();
    sz += z[n];
    su += P.u_w[n].z();
    su2 += P.u_w[n].z() * P.u_w[n].z();
    on += z[n] < P.d[n];
    up += z[n] > 0.5 * Lz;
  }
  const double Nd = static_cast<double>(N);
  b.mean_z = sz / Nd;
  b.on_distributor = static_cast<double>(on) / Nd;
  b.upper_half = static_cast<double>(up) / Nd;
  b.sigma_vz = std::sqrt(std::max(0.0, su2 / Nd - (su / Nd) * (su / Nd)));
  b.height_m = bed_height_z90(P, z); // (z is not read after this)
  // granular temperature about the cell means
  std::vector<Vec3> sum(cells.cells(), Vec3::Zero());
  std::vector<std::size_t> count(cells.cells(), 0);
  std::vector<std::size_t> cell(N);
  for (std::size_t n = 0; n < N; ++n) {
    cell[n] = cells.cell_index_of(P.x_w[n]);
    sum[cell[n]] += P.u_w[n];
    ++count[cell[n]];
  }
  double e = 0.0;
  std::size_t m = 0;
  for (std::size_t n = 0; n < N; ++n) {
    const std::size_t c = cell[n];
    if (count[c] < 2) continue;
    const double cn = static_cast<double>(count[c]);
    // unbiased: the cell mean includes the cylinder itself (× c/(c − 1))
    e += (P.u_w[n] - sum[c] / cn).squaredNorm() * cn / (cn - 1.0);
    ++m;
  }
  b.granular_temperature = m > 0 ? e / (3.0 * static_cast<double>(m)) : 0.0;
  return b;
}

class OrientationStatistics {
public:
  // group indices
  static constexpr int all = 0, up = 1, A1 = 2, R1 = A1 + n_heights, wall_plane = R1 + n_regions,
                       front_view = wall_plane + 1, up_A1 = front_view + 1,
                       up_R1 = up_A1 + n_heights;
  static constexpr int n_groups = up_R1 + n_regions;

  static std::string group_name(int g) {
    // prefix, letter and 1-based index (built with += : GCC 12 warns falsely on
    // "A" + std::to_string(...))
    const auto band = [](std::string s, char letter, int index) {
      s += letter;
      s += static_cast<char>('0' + index);
      return s;
    };
    if (g == all) return "all";
    if (g == up) return "up";
    if (g >= A1 && g < R1) return band("", 'A', g - A1 + 1);
    if (g >= R1 && g < wall_plane) return band("", 'R', g - R1 + 1);
    if (g == wall_plane) return "wall_plane";
    if (g == front_view) return "front_view";
    if (g >= up_A1 && g < up_R1) return band("up_", 'A', g - up_A1 + 1);
    return band("up_", 'R', g - up_R1 + 1);
  }

  /// Adds one cylinder at one instant.
  void add(const Vec3& x, const Vec3& u, const Vec3& p, const RiserGeometry& geo) noexcept {
    const int b = theta_bin(folded_nutation_deg(p));
    ++counts_[all][b];
    if (u.z() > 0.0) ++counts_[up][b];
    ++counts_[A1 + geo.height(x)][b];
    ++counts_[R1 + geo.region(x)][b];
    const double a = wall_plane_angle_deg(p, geo.nearest_wall_axis(x));
    if (a >= 0.0) ++counts_[wall_plane][theta_bin(a)];
    if (u.z() > 0.0) {
      const double f = wall_plane_angle_deg(p, 1); // the front wall: normal y, plane x–z
      if (f >= 0.0) ++counts_[front_view][theta_bin(f)];
      ++counts_[up_A1 + geo.height(x)][b];
      ++counts_[up_R1 + geo.region(x)][b];
    }
    theta_sum_deg_ += folded_nutation_deg(p);
  }

  /// Adds every cylinder of a population (one sampled instant, at time t [s]), and appends the
  /// instant's own counts to the series (no allocation while the series fits reserve_series()).
  void sample(const CylinderParticles& P, const RiserGeometry& geo, double t = 0.0) {
    const auto before = counts_;
    for (std::size_t n = 0; n < P.size(); ++n) add(P.x_w[n], P.u_w[n], P.axis(n), geo);
    ++instants_;
    series_time_.push_back(t);
    for (int g = 0; g < n_groups; ++g)
      for (int b = 0; b < n_theta_bins; ++b) series_counts_.push_back(counts_[g][b] - before[g][b]);
  }
  /// Room for this many instants in the series.
  void reserve_series(std::size_t instants) {
    series_time_.reserve(instants);
    series_counts_.reserve(instants * static_cast<std::size_t>(n_groups * n_theta_bins));
  }
  /// The sampled instants' times [s], in order.
  const std::vector<double>& series_times() const noexcept { return series_time_; }
  /// The count of group g, bin b at the k-th sampled instant.
  std::uint64_t series_count(std::size_t k, int g, int b) const noexcept {
    return series_counts_[k * static_cast<std::size_t>(n_groups * n_theta_bins) +
                          static_cast<std::size_t>(g * n_theta_bins + b)];
  }

  std::uint64_t count(int g, int b) const noexcept { return counts_[g][b]; }
  std::uint64_t total(int g) const noexcept {
    std::uint64_t s = 0;
    for (auto c : counts_[g]) s += c;
    return s;
  }
  double fraction(int g, int b) const noexcept {
    const auto t = total(g);
    return t ? static_cast<double>(counts_[g][b]) / static_cast<double>(t)
             : std::numeric_limits<double>::quiet_NaN();
  }
  /// Mean folded nutation angle over every sample [deg].
  double mean_theta_deg() const noexcept {
    const auto t = total(all);
    return t ? theta_sum_deg_ / static_cast<double>(t) : std::numeric_limits<double>::quiet_NaN();
  }
  std::uint64_t instants() const noexcept { return instants_; }

  // Raw access for checkpoints.
  std::array<std::array<std::uint64_t, n_theta_bins>, n_groups>& raw_counts() noexcept {
    return counts_;
  }
  const std::array<std::array<std::uint64_t, n_theta_bins>, n_groups>& raw_counts() const noexcept {
    return counts_;
  }
  double& raw_theta_sum() noexcept { return theta_sum_deg_; }
  double raw_theta_sum() const noexcept { return theta_sum_deg_; }
  std::uint64_t& raw_instants() noexcept { return instants_; }
  std::uint64_t raw_instants() const noexcept { return instants_; }
  std::vector<double>& raw_series_times() noexcept { return series_time_; }
  const std::vector<double>& raw_series_times() const noexcept { return series_time_; }
  std::vector<std::uint64_t>& raw_series_counts() noexcept { return series_counts_; }
  const std::vector<std::uint64_t>& raw_series_counts() const noexcept { return series_counts_; }
  /// Whether the series agrees with the pooled counts (a restored checkpoint's check).
  bool series_consistent() const noexcept {
    const std::size_t per = static_cast<std::size_t>(n_groups * n_theta_bins);
    if (series_time_.size() != instants_ || series_counts_.size() != instants_ * per) return false;
    for (int g = 0; g < n_groups; ++g)
      for (int b = 0; b < n_theta_bins; ++b) {
        std::uint64_t s = 0;
        for (std::size_t k = 0; k < series_time_.size(); ++k) s += series_count(k, g, b);
        if (s != counts_[g][b]) return false;
      }
    return true;
  }

private:
  std::array<std::array<std::uint64_t, n_theta_bins>, n_groups> counts_{};
  double theta_sum_deg_ = 0.0;
  std::uint64_t instants_ = 0;
  std::vector<double> series_time_;          ///< the sampled instants [s]
  std::vector<std::uint64_t> series_counts_; ///< per instant: n_groups × n_theta_bins counts
};

/// Feed-to-exit times by radial region.
class ExitTimeStatistics {
public:
  void record(int region, double time_s) noexcept {
    ++count_[static_cast<std::size_t>(region)];
    sum_[static_cast<std::size_t>(region)] += time_s;
    sum_sq_[static_cast<std::size_t>(region)] += time_s * time_s;
  }
  std::uint64_t count(int r) const noexcept { return count_[static_cast<std::size_t>(r)]; }
  std::uint64_t total() const noexcept {
    std::uint64_t s = 0;
    for (auto c : count_) s += c;
    return s;
  }
  double mean(int r) const noexcept {
    const auto c = count(r);
    return c ? sum_[static_cast<std::size_t>(r)] / static_cast<double>(c)
             : std::numeric_limits<double>::quiet_NaN();
  }
  double mean_all() const noexcept {
    double s = 0;
    for (auto v : sum_) s += v;
    const auto t = total();
    return t ? s / static_cast<double>(t) : std::numeric_limits<double>::quiet_NaN();
  }
  /// Sample standard deviation of region r's times [s] (NaN below two exits).
  double std_dev(int r) const noexcept {
    const auto k = static_cast<std::size_t>(r);
    return sample_std_dev(count_[k], sum_[k], sum_sq_[k]);
  }
  /// The same over every region [s].
  double std_dev_all() const noexcept {
    double s = 0, q = 0;
    for (std::size_t r = 0; r < count_.size(); ++r) s += sum_[r], q += sum_sq_[r];
    return sample_std_dev(total(), s, q);
  }
  /// Mean of region r over the mean of the near-wall region R5 (Fig. 8).
  double ratio(int r) const noexcept { return mean(r) / mean(n_regions - 1); }

  std::array<std::uint64_t, n_regions>& raw_count() noexcept { return count_; }
  const std::array<std::uint64_t, n_regions>& raw_count() const noexcept { return count_; }
  std::array<double, n_regions>& raw_sum() noexcept { return sum_; }
  const std::array<double, n_regions>& raw_sum() const noexcept { return sum_; }
  std::array<double, n_regions>& raw_sum_sq() noexcept { return sum_sq_; }
  const std::array<double, n_regions>& raw_sum_sq() const noexcept { return sum_sq_; }

private:
  /// √((Σt² − n t̄²)/(n − 1)) from a count, Σt and Σt² (NaN below two).
  static double sample_std_dev(std::uint64_t count, double sum, double sum_sq) noexcept {
    if (count < 2) return std::numeric_limits<double>::quiet_NaN();
    const double n = static_cast<double>(count), m = sum / n;
    return std::sqrt(std::max((sum_sq - n * m * m) / (n - 1.0), 0.0));
  }
  std::array<std::uint64_t, n_regions> count_{};
  std::array<double, n_regions> sum_{};
  std::array<double, n_regions> sum_sq_{}; ///< Σ t² per region [s²]
};

} // namespace matchstick::coupling
