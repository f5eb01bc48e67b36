// matchstick/core/grid.hpp — the structured Cartesian box grid shared by the gas solver, the
// collision pairing (candidates are grouped per fluid cell, Eq. 27) and the deposition of
// particle sources (Eqs. 1–4).
//
// Box [0, Lx] × [0, Ly] × [0, Lz] (z up, the riser axis), nx × ny × nz equal cells of size
// dx × dy × dz. Cell (i, j, k) has centre ((i + ½)dx, (j + ½)dy, (k + ½)dz) and linear index
// i + nx (j + ny k). The paper: 0.5 × 0.5 × 3 m with 100 mm cells (5 × 5 × 30), Table 1.
#pragma once

#include <matchstick/core/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace matchstick {

struct CellIndex {
  int i = 0, j = 0, k = 0;
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

class StructuredGrid {
public:
  StructuredGrid() : StructuredGrid(5, 5, 30, 0.5, 0.5, 3.0) {}

  /// Throws InputError naming the field for a count < 1 or a non-positive size.
  StructuredGrid(int nx, int ny, int nz, double Lx, double Ly, double Lz)
      : n_{nx, ny, nz}, L_(Lx, Ly, Lz) {
    require_range("grid.nx", nx, 1, 1e6);
    require_range("grid.ny", ny, 1, 1e6);
    require_range("grid.nz", nz, 1, 1e6);
    require_positive("grid.Lx", Lx, "m");
    require_positive("grid.Ly", Ly, "m");
    require_positive("grid.Lz", Lz, "m");
    h_ = Vec3(Lx / nx, Ly / ny, Lz / nz);
    inv_h_ = h_.cwiseInverse();
  }

  int nx() const noexcept { return n_[0]; }
  int ny() const noexcept { return n_[1]; }
  int nz() const noexcept { return n_[2]; }
  int n(int axis) const noexcept { return n_[static_cast<std::size_t>(axis)]; }
  std::size_t cells() const noexcept {
    return static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]) *
           static_cast<std::size_t>(n_[2]);
  }
  const Vec3& extent() const noexcept { return L_; }  ///< (Lx, Ly, Lz) [m]
  const Vec3& spacing() const noexcept { return h_; } ///< (dx, dy, dz) [m]
  /// (1/dx, 1/dy, 1/dz) [1/m]: the interpolation weights multiply by it (no division per point).
  const Vec3& inverse_spacing() const noexcept { return inv_h_; }
  double cell_volume() const noexcept { return h_.x() * h_.y() * h_.z(); }

  std::size_t index(int i, int j, int k) const noexcept {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n_[0]) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(k));
  }
  std::size_t index(const CellIndex& c) const noexcept { return index(c.i, c.j, c.k); }
  CellIndex cell(std::size_t idx) const noexcept {
    const auto nx_ = static_cast<std::size_t>(n_[0]), ny_ = static_cast<std::size_t>(n_[1]);
    return {static_cast<int>(idx % nx_), static_cast<int>((idx / nx_) % ny_),
            static_cast<int>(idx / (nx_ * ny_))};
  }
  Vec3 centre(int i, int j, int k) const noexcept {
    return Vec3((i + 0.5) * h_.x(), (j + 0.5) * h_.y(), (k + 0.5) * h_.z());
  }
  Vec3 centre(const CellIndex& c) const noexcept { return centre(c.i, c.j, c.k); }

  bool contains(const Vec3& x) const noexcept {
    return x.x() >= 0 && x.y() >= 0 && x.z() >= 0 && x.x() <= L_.x() && x.y() <= L_.y() &&
           x.z() <= L_.z();
  }

  /// The cell holding x; points outside the box are clamped to the nearest cell.
  CellIndex cell_of(const Vec3& x) const noexcept {
    CellIndex c;
    c.i = clamp_index(x.x() / h_.x(), n_[0]);
    c.j = clamp_index(x.y() / h_.y(), n_[1]);
    c.k = clamp_index(x.z() / h_.z(), n_[2]);
    return c;
  }
  std::size_t cell_index_of(const Vec3& x) const noexcept { return index(cell_of(x)); }

private:
  static int clamp_index(double s, int n) noexcept {
    if (!(s > 0)) return 0; // also NaN
    const double f = std::floor(s);
    return f >= n ? n - 1 : static_cast<int>(f);
  }

  std::array<int, 3> n_;
  Vec3 L_;
  Vec3 h_;
  Vec3 inv_h_;
};

} // namespace matchstick
