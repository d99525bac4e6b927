# The example site's camera (written by scripts/make_example_site.py): a pinhole
# without distortion, 1.2 m up, 0.2 m ahead of the robot's base, pitched 0.45 rad down.
width: 256
height: 192
fx: 144.0
fy: 144.0
cx: 127.5
cy: 95.5
max_range_m: 7.0
mounting: {x: 0.2, y: 0.0, z: 1.2, roll: 0.0, pitch: 0.45, yaw: 0.0}
