// LIBERO's goal predicates on our world (docs/formats.md): On(a, b) between objects, and On a site.
#pragma once

#include <Eigen/Core>
#include <string>

#include "sim_bullet/kitchen/world.h"

namespace g2p::tasks {

// z_b ≤ z_a, a and b in contact, ‖xy_a − xy_b‖ < 3 cm (object frames: bottom centres).
bool OnObject(const kitchen::KitchenWorld& w, int a, int b);
// a's origin inside the site's box (top face `half_xy`, from 0.5 cm below to 10 cm above the
// surface at `top`) and a in contact with the fixture the site is on.
bool OnSite(const kitchen::KitchenWorld& w, int a, const Eigen::Vector3d& top, const Eigen::Vector2d& half_xy,
            const std::string& fixture);

}  // namespace g2p::tasks
