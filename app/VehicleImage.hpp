#pragma once
//! A picture of a vehicle, top view in its base frame: the footprint (filled), the wheels, the
//! base frame's axes at the origin (x red, y green), sensor mounts (lidar blue, camera purple,
//! with their heading) and a 0.1 m grid. Written as PNG through OpenCV.
//!
//!   auto v = primitives::loadVehicle("husky.urdf").value();
//!   core::Status s = writeVehicleImage("husky.png", v);
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::app {

//! `side_px`: the longer side of the picture.
core::Status writeVehicleImage(const std::string& path, const primitives::Vehicle& vehicle, int side_px = 600);

}  // namespace latnav::app
