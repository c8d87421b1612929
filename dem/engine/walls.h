#pragma once
// Rigid walls: flat planes (bottom wall, punches, platens) and the inside of a
// cylindrical die. A wall is the partner R2 -> inf of the contact law
// (ContactPair::wall), with its own friction.
//
// Geometry convention: for a particle centre x the wall reports the distance
// d from x to its surface and the unit normal n pointing from the wall into
// the granular domain (from body 2 = wall to body 1 = particle, as in
// ContactKinematics). The approach is h = R - d. A concave die is treated as
// flat locally (R* = R, the R2 -> inf limit of DESIGN.md); the error in R* is
// R / R_die, about 1 % for a die of 100 granule radii.
//
// Force convention: Wall::force is the total force the particles exert ON the
// wall in the last force evaluation (a punch pressing down on a packing sees
// force.z() > 0); the force on the particles is its negative. The load a flat
// wall carries is compressive_force() = -force . normal (> 0 when the
// granules push the wall out of the domain); displacement is the wall's
// translation since the start, and pressing_displacement() = displacement .
// normal its travel into the domain (> 0 pressing).
//
// Control: a wall moves at its set velocity (velocity control) or, under
// force control (flat walls), a servo sets its velocity each step from the
// force error of the last evaluation, v = clamp(gain (F_target - F_c),
// -v_max, v_max) along +normal (into the domain when it carries too little),
// as PFC's servo-controlled walls and LIGGGHTS's `fix mesh/surface/stress/servo`
// do. The servo sees the force of the previous step only, so it is explicit and
// deterministic; it is stable when gain k_contact dt << 1 (k_contact the
// stiffness of the packing against the wall), and v_max bounds how fast the
// wall may chase the target.
#include <algorithm>
#include <cmath>
#include <string>

#include "dem/law/contact.h"

namespace greenbody::dem {

struct Wall {
  enum class Shape { plane, cylinder_inside };

  std::string name;
  Shape shape = Shape::plane;
  Vec3 point = Vec3::Zero();       // plane: a point of it; cylinder: a point of the axis
  Vec3 normal = Vec3::UnitZ();     // plane: unit normal into the domain; cylinder: unused (axis is z)
  double radius = 0;               // cylinder radius [m]
  Vec3 velocity = Vec3::Zero();    // rigid translation [m/s] (set, or by the servo under force control)
  enum class Control { velocity, force };
  Control control = Control::velocity;
  double target_force = 0;         // force control: the compressive load to carry [N]
  double servo_gain = 0;           // force control: [m/(s N)]
  double servo_max_speed = 0;      // force control: |v| <= this [m/s]
  double friction = 0;             // Coulomb coefficient of particle-wall contacts
  bool bonding = false;            // may particles bond to this wall

  // Recorded by the engine.
  Vec3 displacement = Vec3::Zero();  // translation since the start [m]
  Vec3 force = Vec3::Zero();         // force of the particles on the wall [N]

  static Wall plane(std::string name, const Vec3& point, const Vec3& inward_normal, double friction);
  // The die: particles inside a cylinder of axis (axis_point, +z) and the given radius.
  static Wall die(std::string name, const Vec3& axis_point, double radius, double friction);

  struct Proximity {
    double distance;  // d: centre to surface [m] (negative: the centre is behind the surface)
    Vec3 normal;      // from the wall to the particle
  };
  Proximity proximity(const Vec3& x) const {
    if (shape == Shape::plane) return {(x - point).dot(normal), normal};
    // Inside a die of axis z: d = R_die - rho, n = -e_rho.
    const double dx = x.x() - point.x(), dy = x.y() - point.y();
    const double rho = std::sqrt(dx * dx + dy * dy);
    if (rho == 0) return {radius, Vec3::UnitX()};  // on the axis: every direction is as far
    return {radius - rho, Vec3(-dx / rho, -dy / rho, 0.0)};
  }
  double compressive_force() const { return -force.dot(normal); }
  double pressing_displacement() const { return displacement.dot(normal); }
  // Force control (flat walls; the engine calls it before each move).
  void set_force_control(double target, double gain, double max_speed);
  void servo() {
    if (control != Control::force) return;
    const double speed = std::clamp(servo_gain * (target_force - compressive_force()), -servo_max_speed,
                                    servo_max_speed);
    velocity = speed * normal;
  }
  void advance(double dt) {
    point += dt * velocity;
    displacement += dt * velocity;
  }
};

}  // namespace greenbody::dem
