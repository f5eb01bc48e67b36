// matchstick/matchstick.hpp — umbrella header: every header of the library outside io/, i.e.
// every core component, the parts they are split into, the coupled riser and the internals they
// share. Needs only Eigen and the standard library. The writers in matchstick/io/ (VTK, JSON,
// CSV) are not included here: they need fmt (link matchstick::io). Include component headers
// directly to keep compile times down.
#pragma once

// vocabulary
#include <matchstick/core/grid.hpp>
#include <matchstick/core/particles.hpp>
#include <matchstick/core/random.hpp>
#include <matchstick/core/types.hpp>

// the rigid cylinder (Eqs. 19–26)
#include <matchstick/body/euler_rigid_body.hpp>
#include <matchstick/body/gauss_legendre_cylinder.hpp>

// gas–particle forces and turbulence coupling (Eqs. 4–18)
#include <matchstick/forces/crossing_trajectory_time_scale.hpp>
#include <matchstick/forces/drag_correlation.hpp>
#include <matchstick/forces/drag_law.hpp>
#include <matchstick/forces/drag_laws.hpp>
#include <matchstick/forces/holzer_sommerfeld_shape.hpp>
#include <matchstick/forces/momentum_exchange.hpp>
#include <matchstick/forces/particle_stress.hpp>
#include <matchstick/forces/pitching_input.hpp>
#include <matchstick/forces/pitching_torque.hpp>
#include <matchstick/forces/settling_cylinder.hpp>
#include <matchstick/forces/turbulent_dispersion.hpp>
#include <matchstick/forces/zastawny_form.hpp>
#include <matchstick/forces/zastawny_lift.hpp>
#include <matchstick/forces/zastawny_pitching_torque.hpp>

// collisions (Eqs. 27–51)
#include <matchstick/collisions/capsule_contact.hpp>
#include <matchstick/collisions/collision_contact.hpp>
#include <matchstick/collisions/cross_section.hpp>
#include <matchstick/collisions/nanbu_collider.hpp>
#include <matchstick/collisions/smith_impulse.hpp>
#include <matchstick/collisions/stronge_impulse.hpp>
#include <matchstick/collisions/wall_collision.hpp>

// the gas phase (Eqs. 1–3): the facade and its parts
#include <matchstick/gas/finite_volume.hpp>
#include <matchstick/gas/gas_solver.hpp>
#include <matchstick/gas/k_epsilon.hpp>
#include <matchstick/gas/k_epsilon_grid.hpp>
#include <matchstick/gas/linear_system.hpp>
#include <matchstick/gas/simplec.hpp>

// the coupled riser (Section 2.2.4)
#include <matchstick/coupling/case_keys.hpp>
#include <matchstick/coupling/checkpoint.hpp>
#include <matchstick/coupling/deposition.hpp>
#include <matchstick/coupling/feed.hpp>
#include <matchstick/coupling/models.hpp>
#include <matchstick/coupling/particle_pass.hpp>
#include <matchstick/coupling/phases.hpp>
#include <matchstick/coupling/riser.hpp>
#include <matchstick/coupling/riser_checkpoint.hpp>
#include <matchstick/coupling/riser_config.hpp>
#include <matchstick/coupling/riser_statistics.hpp>
#include <matchstick/coupling/slab_decomposition.hpp>
#include <matchstick/coupling/solids_field.hpp>

// internals shared by the components (namespace detail)
#include <matchstick/detail/bicgstab.hpp>
#include <matchstick/detail/key_set.hpp>
#include <matchstick/detail/omp.hpp>
