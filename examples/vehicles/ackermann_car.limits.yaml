# Limits of examples/vehicles/ackermann_car.urdf (latnav vehicle limits YAML).
# The minimum turning radius follows from the URDF: wheelbase / tan(steering limit) = 0.65 / tan(0.7).
drive: ackermann
max_speed_mps: 2.0
reverse_allowed: true
