# Limits of examples/vehicles/skid_steer_rover.urdf (latnav vehicle limits YAML).
drive: skid_steer
max_speed_mps: 1.0
reverse_allowed: true
turn_in_place_allowed: true
sensors:
  - name: lidar
    type: lidar
    frame: lidar_mount
    pose: {z: 0.05}            # the scan plane, above the mount's base
  - name: front_camera
    type: camera
    frame: front_camera_optical
