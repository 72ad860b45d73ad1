// Helpers for the kitchen tests.
#pragma once

#include <string>

#include "sim_bullet/kitchen/objects.h"

namespace g2p::testing {

// An object of a kind, upright at p.
inline kitchen::ObjectSpec At(const std::string& kind, const Eigen::Vector3f& p) {
  kitchen::ObjectSpec s;
  s.kind = kind;
  s.pose = Eigen::Isometry3f(Eigen::Translation3f(p));
  return s;
}

}  // namespace g2p::testing
