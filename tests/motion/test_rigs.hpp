// The rigs the vehicle-motion tests share.
#pragma once

#include "rave/rig.hpp"

namespace rave::motion::test {

// A front, a left and a rear-right radar, mounted as on a nuScenes car (planar, z = 0).
inline Rig three_radars() {
  return parse_rig(R"(
[[radar]]
name = "front"
folder = "f"
x = 3.4
y = 0
z = 0
yaw = 0
[[radar]]
name = "left"
folder = "l"
x = 2.4
y = 0.8
z = 0
yaw = 1.54
[[radar]]
name = "rear_right"
folder = "r"
x = -0.56
y = -0.62
z = 0
yaw = -3.07
)",
                   "rig.toml");
}

}  // namespace rave::motion::test
