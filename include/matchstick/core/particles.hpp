// matchstick/core/particles.hpp — the population of rigid cylinders, stored structure-of-arrays.
//
// Hot data (read or written every step) first, cold data (geometry, bookkeeping) after. Every
// array has size(). Orientation is the unit quaternion q_wb (body → world, MODEL.md §5); the
// cylinder axis in the world frame is p = q_wb * ẑ (the third column of A, Eq. 23). Angular
// velocity is kept in the body frame, ω* (omega_b), as Eq. (26) integrates it.
//
// Mass and body inertia of a solid cylinder of diameter d, length L, density ρs
// (MODEL.md §5):  m = ρs π d² L / 4,  J1 = J2 = m (3 r² + L²) / 12,  J3 = m r² / 2,  r = d/2.
#pragma once

#include <matchstick/core/types.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace matchstick {

/// Mass and diagonal principal inertia (body frame ξ, η, ζ; ζ = cylinder axis).
struct MassProperties {
  double m = 0.0;          ///< mass [kg]
  Vec3 J_b = Vec3::Zero(); ///< (J1, J2, J3) [kg m²]
};

/// Solid cylinder, MODEL.md §5. Throws InputError for non-positive inputs.
inline MassProperties cylinder_mass_properties(double rho_s, double d, double L) {
  require_positive("particle density rho_s", rho_s, "kg/m^3");
  require_positive("particle diameter d", d, "m");
  require_positive("particle length L", L, "m");
  const double r = 0.5 * d;
  const double m = rho_s * pi * r * r * L;
  const double J1 = m * (3.0 * r * r + L * L) / 12.0;
  return {m, Vec3(J1, J1, 0.5 * m * r * r)};
}

/// The cylinders, structure of arrays.
struct CylinderParticles {
  // hot
  std::vector<Vec3> x_w;     ///< centroid position, world [m]
  std::vector<Vec3> u_w;     ///< centroid velocity, world [m/s]
  std::vector<Quat> q_wb;    ///< orientation, body → world (unit)
  std::vector<Vec3> omega_b; ///< angular velocity, body frame [rad/s]
  // cold
  std::vector<double> d;            ///< diameter [m]
  std::vector<double> L;            ///< length [m]
  std::vector<MassProperties> mass; ///< m, J_b
  std::vector<std::uint32_t> id;    ///< stable identity (survives re-sorting and re-feeding)

  std::size_t size() const noexcept { return x_w.size(); }

  void reserve(std::size_t n) {
    x_w.reserve(n);
    u_w.reserve(n);
    q_wb.reserve(n);
    omega_b.reserve(n);
    d.reserve(n);
    L.reserve(n);
    mass.reserve(n);
    id.reserve(n);
  }

  /// Appends one cylinder; returns its index.
  std::size_t add(const Vec3& x, const Vec3& u, const Quat& q, const Vec3& omega_body,
                  double diameter, double length, double rho_s, std::uint32_t ident) {
    x_w.push_back(x);
    u_w.push_back(u);
    q_wb.push_back(q.normalized());
    omega_b.push_back(omega_body);
    d.push_back(diameter);
    L.push_back(length);
    mass.push_back(cylinder_mass_properties(rho_s, diameter, length));
    id.push_back(ident);
    return size() - 1;
  }

  /// Axis p in the world frame (third column of A, Eq. 23).
  Vec3 axis(std::size_t n) const noexcept {
    // the rotation matrix's third column, R e_z for the unit quaternion (w, x, y, z): what
    // q * e_z gives, in a third of the arithmetic (the phases ask for it about ten times a step)
    const Quat& q = q_wb[n];
    return Vec3(2.0 * (q.x() * q.z() + q.w() * q.y()), 2.0 * (q.y() * q.z() - q.w() * q.x()),
                1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y()));
  }
  /// Angular velocity in the world frame, ω = A ω*.
  Vec3 omega_w(std::size_t n) const noexcept { return q_wb[n] * omega_b[n]; }
};

} // namespace matchstick
