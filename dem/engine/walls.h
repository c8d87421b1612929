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
// force.z() > 0); the force on the particles is its negative.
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
  Vec3 velocity = Vec3::Zero();    // rigid translation [m/s] (velocity control)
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
  void advance(double dt) {
    point += dt * velocity;
    displacement += dt * velocity;
  }
};

}  // namespace greenbody::dem
