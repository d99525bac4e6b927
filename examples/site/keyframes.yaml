# Keyframes of the example site (written by scripts/make_example_site.py).
description: ten robot poses on the road, looking along it and to both sides, and one camera pose given directly
keyframes:
  - image: images/kf0.png
    robot: {x: 1.0, y: 10.0, yaw: 0.0}
    timestamp: 0.0
  - image: images/kf1.png
    robot: {x: 6.0, y: 10.0, yaw: 0.0}
    timestamp: 2.0
  - image: images/kf2.png
    robot: {x: 11.0, y: 10.0, yaw: 0.0}
    timestamp: 4.0
  - image: images/kf3.png
    robot: {x: 19.0, y: 10.0, yaw: 3.141592653589793}
    timestamp: 6.0
  - image: images/kf4.png
    robot: {x: 3.0, y: 10.0, yaw: 1.5707963267948966}
    timestamp: 8.0
  - image: images/kf5.png
    robot: {x: 3.0, y: 10.0, yaw: -1.5707963267948966}
    timestamp: 10.0
  - image: images/kf6.png
    robot: {x: 9.0, y: 10.0, yaw: 1.5707963267948966}
    timestamp: 12.0
  - image: images/kf7.png
    robot: {x: 9.0, y: 10.0, yaw: -1.5707963267948966}
    timestamp: 14.0
  - image: images/kf8.png
    robot: {x: 15.0, y: 10.0, yaw: 1.5707963267948966}
    timestamp: 16.0
  - image: images/kf9.png
    robot: {x: 15.0, y: 10.0, yaw: -1.5707963267948966}
    timestamp: 18.0
  - image: images/kf10.png
    camera: {x: 15.0, y: 9.0, z: 1.4, roll: 0.0, pitch: 0.5, yaw: 3.141592653589793}
    timestamp: 20.0
