// Eigen aliases used across the layers (docs/design.md, "Data").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace regolith {
using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Array3X = Eigen::Array3Xd;  // structure-of-arrays positions, velocities: one column per particle
using ArrayX = Eigen::ArrayXd;
using Index = Eigen::Index;
}  // namespace regolith
