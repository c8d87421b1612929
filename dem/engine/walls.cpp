#include "dem/engine/walls.h"

#include <stdexcept>

namespace greenbody::dem {

Wall Wall::plane(std::string name, const Vec3& point, const Vec3& inward_normal, double friction) {
  if (!(inward_normal.norm() > 0)) throw std::invalid_argument("wall '" + name + "': the normal must not be zero");
  Wall w;
  w.name = std::move(name);
  w.shape = Shape::plane;
  w.point = point;
  w.normal = inward_normal.normalized();
  w.friction = friction;
  return w;
}

Wall Wall::die(std::string name, const Vec3& axis_point, double radius, double friction) {
  if (!(radius > 0)) throw std::invalid_argument("die '" + name + "': the radius must be positive");
  Wall w;
  w.name = std::move(name);
  w.shape = Shape::cylinder_inside;
  w.point = axis_point;
  w.radius = radius;
  w.friction = friction;
  return w;
}

void Wall::set_force_control(double target, double gain, double max_speed) {
  if (shape != Shape::plane) throw std::invalid_argument("wall '" + name + "': force control needs a flat wall");
  if (!(gain > 0) || !(max_speed > 0))
    throw std::invalid_argument("wall '" + name + "': the servo needs a positive gain and speed limit");
  control = Control::force;
  target_force = target;
  servo_gain = gain;
  servo_max_speed = max_speed;
}

}  // namespace greenbody::dem
