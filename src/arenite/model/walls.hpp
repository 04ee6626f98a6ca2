// model/walls.hpp — rigid boundaries: planes (platens, box sides, indenters) and a
// cylinder with a servo-controllable radius.
//
// Promise: a wall's motion is either prescribed (velocity) or servo-controlled to a target
// compressive force (plane) or pressure (cylinder); after each step `force_on_wall`
// holds the total force the grains exert on it (and `contacts` how many touch it).
// Compression positive: `normal_force()` of a plane is the compressive force along its
// inward normal; `pressure()` of a cylinder is the radial stress on its inner face.
#pragma once

#include <cstddef>
#include <string>

#include "arenite/math/vec.hpp"

namespace arenite::model {

struct ServoControl {
  bool enabled = false;
  double target = 0.0;  ///< plane: compressive force, N; cylinder: pressure, Pa
  double gain = 0.0;    ///< m/s per N (plane) or per Pa·m² (cylinder); <= 0: automatic
  double max_speed_m_s = 0.1;
  double relaxation = 0.3;  ///< automatic gain = relaxation / (Σ k_contacts · dt)
};

struct PlaneWall {
  std::string name;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();   ///< unit, pointing into the specimen
  Vec3 velocity = Vec3::Zero();  ///< prescribed velocity (when not servo-controlled)
  double friction_coefficient = 0.0;
  ServoControl servo;  ///< moves along `normal` to hold servo.target
  // outputs, refreshed every step
  Vec3 force_on_wall = Vec3::Zero();
  std::size_t contacts = 0;
  double contact_stiffness_sum = 0.0;  ///< Σ kn of touching grains, N/m
  Vec3 displacement = Vec3::Zero();    ///< since creation
  double normal_force() const { return -force_on_wall.dot(normal); }
};

struct CylinderWall {
  std::string name = "cylinder";
  Vec3 axis_point = Vec3::Zero();  ///< a point on the axis
  Vec3 axis = Vec3::UnitZ();       ///< unit
  double radius_m = 0.0;
  double height_m = 0.0;             ///< for pressure = radial force / (2πR·height)
  double radial_velocity_m_s = 0.0;  ///< prescribed dR/dt (negative = closing)
  double friction_coefficient = 0.0;
  ServoControl servo;  ///< target pressure, Pa
  // outputs
  double radial_force_n = 0.0;  ///< total outward radial force from the grains
  std::size_t contacts = 0;
  double contact_stiffness_sum = 0.0;
  double pressure() const {
    const double area = 2.0 * 3.14159265358979323846 * radius_m * height_m;
    return area > 0 ? radial_force_n / area : 0.0;
  }
};

}  // namespace arenite::model
