// matchstick/coupling/particle_order.hpp — the cylinders re-sorted by the cell they sit in, so
// that the phases that walk them in storage order (the interpolation and the deposition on the
// gas grid, the particle-scale solids field, the pairing of the collisions) stream through the
// cell arrays instead of jumping across them. Not physics: a storage order.
//
// The key of cylinder n is (c(x_n), id_n): c the index of the cell of its centroid on a grid
// (the solids field's fine grid, whose index runs x fastest, then y, then z: the cylinders come
// out in horizontal slabs), id its stable identity. Keys are unique, so the order is a pure
// function of the positions and identities: the same for any thread count, and the same after a
// restart (the arrays are checkpointed in storage order). Every per-cylinder array the caller
// keeps beside CylinderParticles must be permuted with it (permute()).
//
// Cost: a sort of N 16-byte keys and one gather per array, O(N log N); no allocation once the
// population's size has been seen (the workspace keeps its capacity).
#pragma once

#include <matchstick/core/grid.hpp>
#include <matchstick/core/particles.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace matchstick::coupling {

/// The permutation of one re-sorting and the scratch to apply it.
class ParticleOrder {
public:
  /// Computes the order of P on grid g: after it, new position k holds old cylinder
  /// order()[k]. Returns whether it differs from the identity (nothing to permute otherwise).
  bool compute(const CylinderParticles& P, const StructuredGrid& g) {
    const std::size_t n = P.size();
    keys_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      keys_[i] = Key{sort_key(g, P.x_w[i], P.id[i]), static_cast<std::uint32_t>(i)};
    std::sort(keys_.begin(), keys_.end(), [](const Key& a, const Key& b) { return a.key < b.key; });
    order_.resize(n);
    bool moved = false;
    for (std::size_t k = 0; k < n; ++k) {
      order_[k] = keys_[k].index;
      moved = moved || order_[k] != k;
    }
    return moved;
  }

  /// The order a cylinder at x with identity id takes: cell << 32 | id (the decomposition's
  /// storage key, slab_decomposition.hpp, is the same).
  static std::uint64_t sort_key(const StructuredGrid& g, const Vec3& x, std::uint32_t id) noexcept {
    return (static_cast<std::uint64_t>(g.cell_index_of(x)) << 32) | id;
  }

  /// New position k ← old order()[k].
  const std::vector<std::uint32_t>& order() const noexcept { return order_; }

  /// Gathers one per-cylinder array into the new order.
  template <class T, class A> void permute(std::vector<T, A>& v) {
    auto& tmp = scratch<T, A>();
    tmp.assign(v.begin(), v.end());
    for (std::size_t k = 0; k < order_.size(); ++k) v[k] = tmp[order_[k]];
  }

  /// Every array of the population.
  void permute(CylinderParticles& P) {
    permute(P.x_w);
    permute(P.u_w);
    permute(P.q_wb);
    permute(P.omega_b);
    permute(P.d);
    permute(P.L);
    permute(P.mass);
    permute(P.id);
  }

private:
  struct Key {
    std::uint64_t key;   ///< cell << 32 | id
    std::uint32_t index; ///< storage index before the sort
  };
  template <class T, class A> std::vector<T, A>& scratch() {
    static thread_local std::vector<T, A> tmp; // one per element type, capacity kept
    return tmp;
  }
  std::vector<Key> keys_;
  std::vector<std::uint32_t> order_;
};

} // namespace matchstick::coupling
