#include "latnav/perception/CameraConfig.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;
using core::kPi;

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / "latnav_camera_config_test";
  fs::create_directories(d / "images");
  return d;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

const char* kCamera = R"(# a test camera
width: 160
height: 120
fx: 80.0
fy: 82.5
cx: 79.5
cy: 59.5
k1: -0.1
p2: 0.001
max_range_m: 12
mounting: {x: 0.2, y: 0.0, z: 1.1, pitch: 0.35}
)";

Eigen::Matrix3d rot(const CameraPose& p) {
  return (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

//! The error of a camera file with this text, "" when it loads.
std::string cameraError(const std::string& text) {
  auto c = loadCameraConfig(write("bad_camera.yaml", text));
  return c ? "" : c.error().message;
}

TEST(CameraConfig, LoadsEveryKey) {
  auto c = loadCameraConfig(write("camera.yaml", kCamera));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->intrinsics.width, 160);
  EXPECT_EQ(c->intrinsics.height, 120);
  EXPECT_DOUBLE_EQ(c->intrinsics.fx, 80.0);
  EXPECT_DOUBLE_EQ(c->intrinsics.fy, 82.5);
  EXPECT_DOUBLE_EQ(c->intrinsics.cx, 79.5);
  EXPECT_DOUBLE_EQ(c->intrinsics.cy, 59.5);
  EXPECT_DOUBLE_EQ(c->intrinsics.k1, -0.1);
  EXPECT_DOUBLE_EQ(c->intrinsics.k2, 0.0);
  EXPECT_DOUBLE_EQ(c->intrinsics.p2, 0.001);
  ASSERT_TRUE(c->maxRange_m);
  EXPECT_DOUBLE_EQ(*c->maxRange_m, 12.0);
  ASSERT_TRUE(c->mounting);
  EXPECT_DOUBLE_EQ(c->mounting->x, 0.2);
  EXPECT_DOUBLE_EQ(c->mounting->z, 1.1);
  EXPECT_DOUBLE_EQ(c->mounting->pitch, 0.35);
  EXPECT_DOUBLE_EQ(c->mounting->roll, 0.0);

  auto bare = parseCameraConfig("{width: 4, height: 3, fx: 2, fy: 2, cx: 1.5, cy: 1}", "bare.yaml");
  ASSERT_TRUE(bare) << bare.error().message;
  EXPECT_FALSE(bare->maxRange_m);
  EXPECT_FALSE(bare->mounting);
  EXPECT_FALSE(bare->intrinsics.hasDistortion());
}

TEST(CameraConfig, FormattedCamerasAndKeyframeListsParseBackToTheSameValues) {
  CameraConfig camera;
  camera.intrinsics = {160, 120, 90.125, 91.0, 79.5, 59.5};
  camera.intrinsics.k1 = -0.1;
  camera.intrinsics.p2 = 1.0 / 3.0;
  camera.maxRange_m = 15.0;
  camera.mounting = CameraPose{0.2, 0.0, 1.2, 0.0, 0.35, 0.0};
  const std::string text = formatCameraConfig(camera, "by a test");
  EXPECT_EQ(text.rfind("# by a test\nwidth: 160\nheight: 120\nfx: 90.125\n", 0), 0u) << text;
  auto back = parseCameraConfig(text, "formatted.yaml");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->intrinsics.width, 160);
  EXPECT_EQ(back->intrinsics.fx, 90.125);
  EXPECT_EQ(back->intrinsics.k1, -0.1);
  EXPECT_EQ(back->intrinsics.p2, 1.0 / 3.0);  // 17 digits: exact
  EXPECT_EQ(back->maxRange_m, 15.0);
  ASSERT_TRUE(back->mounting);
  EXPECT_EQ(back->mounting->pitch, 0.35);
  EXPECT_EQ(back->mounting->z, 1.2);
  // Without distortion, range and mounting those keys are left out.
  CameraConfig plain;
  plain.intrinsics = {4, 3, 2.0, 2.0, 1.5, 1.0};
  const std::string plainText = formatCameraConfig(plain);
  EXPECT_EQ(plainText, "width: 4\nheight: 3\nfx: 2\nfy: 2\ncx: 1.5\ncy: 1\n");

  std::ofstream(dir() / "images" / "f0.png") << "x";
  std::ofstream(dir() / "images" / "f1.png") << "x";
  KeyframeList list;
  list.description = "two \"frames\"";
  KeyframeEntry a;
  a.image = "images/f0.png";
  a.pose = {1.0 / 3.0, -2.5, 1.2, 0.0, 0.35, 3.0};
  a.timestamp_s = 0.125;
  KeyframeEntry b;
  b.image = "images/f1.png";
  b.pose = {4.0, 5.0, 1.1, 0.01, 0.3, -1.0};
  list.keyframes = {a, b};
  const std::string listText = formatKeyframeList(list, "by a test");
  auto listBack = parseKeyframeList(listText, "kf.yaml", dir().string(), back.value());
  ASSERT_TRUE(listBack) << listBack.error().message << "\n" << listText;
  EXPECT_EQ(listBack->description, "two \"frames\"");
  ASSERT_EQ(listBack->keyframes.size(), 2u);
  EXPECT_EQ(listBack->keyframes[0].image, (dir() / "images/f0.png").string());
  EXPECT_EQ(listBack->keyframes[0].pose.x, 1.0 / 3.0);
  EXPECT_EQ(listBack->keyframes[0].pose.yaw, 3.0);
  EXPECT_EQ(listBack->keyframes[0].timestamp_s, 0.125);
  EXPECT_EQ(listBack->keyframes[1].pose.roll, 0.01);
  EXPECT_FALSE(listBack->keyframes[1].timestamp_s);
}

TEST(CameraConfig, BadCameraFilesNameFileLineKeyExpectedAndActual) {
  const std::string file = (dir() / "bad_camera.yaml").string();
  // Missing key.
  std::string e = cameraError("width: 160\nheight: 120\nfx: 80\ncx: 79.5\ncy: 59.5\nfy_typo: 80\n");
  EXPECT_NE(e.find(file), std::string::npos) << e;
  EXPECT_NE(e.find("missing key 'fy'"), std::string::npos) << e;
  EXPECT_NE(e.find("focal length"), std::string::npos) << e;
  // Unknown key, with its line.
  e = cameraError("width: 160\nheight: 120\nfx: 80\nfy: 80\ncx: 79.5\ncy: 59.5\nk4: 0.1\n");
  EXPECT_NE(e.find(file + ":7: k4: unknown key 'k4'"), std::string::npos) << e;
  // NaN.
  e = cameraError("width: 160\nheight: 120\nfx: .nan\nfy: 80\ncx: 79.5\ncy: 59.5\n");
  EXPECT_NE(e.find(file + ":3: fx: expected a focal length in pixels in (0, 1e6], got '.nan'"), std::string::npos)
      << e;
  e = cameraError("width: 160\nheight: 120\nfx: 80\nfy: 80\ncx: 79.5\ncy: 59.5\nk2: .inf\n");
  EXPECT_NE(e.find(":7: k2: expected a finite distortion coefficient, got '.inf'"), std::string::npos) << e;
  // Negative focal length.
  e = cameraError("width: 160\nheight: 120\nfx: 80\nfy: -80\ncx: 79.5\ncy: 59.5\n");
  EXPECT_NE(e.find(file + ":4: fy: expected a focal length in pixels in (0, 1e6], got '-80'"), std::string::npos)
      << e;
  // Not a number, a zero size, a bad range, a bad mounting.
  e = cameraError("width: wide\nheight: 120\nfx: 80\nfy: 80\ncx: 79.5\ncy: 59.5\n");
  EXPECT_NE(e.find(":1: width: expected an image width in pixels >= 1, got 'wide'"), std::string::npos) << e;
  e = cameraError("width: 0\nheight: 120\nfx: 80\nfy: 80\ncx: 79.5\ncy: 59.5\n");
  EXPECT_NE(e.find(":1: width: expected an image width in pixels >= 1, got '0'"), std::string::npos) << e;
  e = cameraError("width: 16\nheight: 12\nfx: 8\nfy: 8\ncx: 7.5\ncy: 5.5\nmax_range_m: 0\n");
  EXPECT_NE(e.find(":7: max_range_m: expected a range in metres, finite and > 0, got '0'"), std::string::npos) << e;
  e = cameraError("width: 16\nheight: 12\nfx: 8\nfy: 8\ncx: 7.5\ncy: 5.5\nmounting: {x: 0, y: 0}\n");
  EXPECT_NE(e.find(":7: mounting: missing key 'z'"), std::string::npos) << e;
  e = cameraError("width: 16\nheight: 12\nfx: 8\nfy: 8\ncx: 7.5\ncy: 5.5\nmounting: {x: 0, y: 0, z: 1, tilt: 3}\n");
  EXPECT_NE(e.find("mounting.tilt: unknown key 'tilt'"), std::string::npos) << e;
  // Repeated keys, malformed YAML, no file.
  e = cameraError("width: 16\nheight: 12\nfx: 8\nfy: 8\ncx: 7.5\ncy: 5.5\nfx: 9\n");
  EXPECT_NE(e.find(":7: fx: key 'fx' appears twice"), std::string::npos) << e;
  e = cameraError("width: [16\n");
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
  auto none = loadCameraConfig((dir() / "no_such_camera.yaml").string());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no_such_camera.yaml: cannot open"), std::string::npos);
}

TEST(CameraConfig, ComposesTheRobotPoseWithTheMounting) {
  const CameraPose mount{0.2, -0.1, 1.1, 0.0, 0.35, 0.0};
  // Planar robot: the mounting rotates with the yaw.
  const CameraPose c = composePose({5.0, 7.0, 0.0, 0.0, 0.0, kPi / 2}, mount);
  EXPECT_NEAR(c.x, 5.1, 1e-12);
  EXPECT_NEAR(c.y, 7.2, 1e-12);
  EXPECT_NEAR(c.z, 1.1, 1e-12);
  EXPECT_NEAR(c.roll, 0.0, 1e-12);
  EXPECT_NEAR(c.pitch, 0.35, 1e-12);
  EXPECT_NEAR(c.yaw, kPi / 2, 1e-12);
  // A tilted robot and a rolled, yawed mounting: the composed angles give the product rotation.
  const CameraPose robot{1.0, 2.0, 0.3, 0.1, -0.2, 2.5};
  const CameraPose m2{0.3, 0.1, 0.9, 0.05, 0.4, -0.3};
  const CameraPose d = composePose(robot, m2);
  const Eigen::Matrix3d expected = rot(robot) * rot(m2);
  EXPECT_LT((rot(d) - expected).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Vector3d t = Eigen::Vector3d(1.0, 2.0, 0.3) + rot(robot) * Eigen::Vector3d(0.3, 0.1, 0.9);
  EXPECT_NEAR(d.x, t.x(), 1e-12);
  EXPECT_NEAR(d.y, t.y(), 1e-12);
  EXPECT_NEAR(d.z, t.z(), 1e-12);
}

TEST(CameraConfig, AnglesThatLookLikeDegreesAreRefusedNamingTheKey) {
  const std::string file = (dir() / "bad_camera.yaml").string();
  const std::string intrinsics = "width: 16\nheight: 12\nfx: 8\nfy: 8\ncx: 7.5\ncy: 5.5\n";
  std::string e = cameraError(intrinsics + "mounting: {x: 0, y: 0, z: 1, pitch: 30}\n");
  EXPECT_NE(e.find(file + ":7: mounting.pitch: expected an angle in radians within +-2 pi (6.283), got 30: it looks "
                          "like degrees (30 deg = 0.5236 rad)"),
            std::string::npos)
      << e;
  e = cameraError(intrinsics + "mounting: {x: 0, y: 0, z: 1, roll: -90}\n");
  EXPECT_NE(e.find(":7: mounting.roll: expected an angle in radians within +-2 pi (6.283), got -90"),
            std::string::npos)
      << e;
  e = cameraError(intrinsics + "mounting: {x: 0, y: 0, z: 1, yaw: 45}\n");  // a mounting's yaw is never unwrapped
  EXPECT_NE(e.find(":7: mounting.yaw: expected an angle in radians within +-2 pi (6.283), got 45"), std::string::npos)
      << e;
  // Up to a full turn, in radians, is fine.
  EXPECT_EQ(cameraError(intrinsics + "mounting: {x: 0, y: 0, z: 1, roll: -3.14, pitch: 1.5707963, yaw: 6.283}\n"), "");
}

TEST(KeyframeList, DegreesAreRefusedForRollAndPitchAndWarnedAboutForYaw) {
  std::ofstream(dir() / "images" / "a.png") << "x";
  const CameraConfig camera = loadCameraConfig(write("camera.yaml", kCamera)).value();
  const std::string file = (dir() / "deg_keyframes.yaml").string();
  auto k = loadKeyframeList(
      write("deg_keyframes.yaml",
            "keyframes:\n  - image: images/a.png\n    camera: {x: 2, y: 10, z: 1.2, roll: 0, pitch: 20, yaw: 0}\n"),
      camera);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().message.find(file + ":3: keyframes[0].camera.pitch: expected an angle in radians within +-2 pi "
                                          "(6.283), got 20: it looks like degrees (20 deg = 0.3491 rad)"),
            std::string::npos)
      << k.error().message;
  // A yaw beyond a full turn may be an unwrapped heading: loaded, with one warning for all.
  k = loadKeyframeList(write("deg_keyframes.yaml", "keyframes:\n  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: 90}\n"
                                                   "  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: 180}\n"
                                                   "  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: 1.5}\n"),
                       camera);
  ASSERT_TRUE(k) << k.error().message;
  ASSERT_EQ(k->warnings.size(), 1u);
  EXPECT_EQ(k->warnings[0], file + ":3: keyframes[0].robot.yaw: 90 rad is more than a full turn (|yaw| > 2 pi = "
                                   "6.283): expected radians; fine for an unwrapped heading, but if it is in degrees, "
                                   "90 deg = 1.571 rad (and 1 more yaws beyond a full turn)");
  k = loadKeyframeList(write("deg_keyframes.yaml", "keyframes:\n  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: -3}\n"),
                       camera);
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_TRUE(k->warnings.empty());
}

TEST(KeyframeList, LoadsCameraAndRobotPosesWithImagesRelativeToTheList) {
  std::ofstream(dir() / "images" / "a.png") << "x";
  std::ofstream(dir() / "images" / "b.png") << "x";
  auto camera = loadCameraConfig(write("camera.yaml", kCamera)).value();
  const std::string list = write("keyframes.yaml", R"(description: two views
keyframes:
  - image: images/a.png
    camera: {x: 2, y: 10, z: 1.2, roll: 0, pitch: 0.3, yaw: 0.5}
  - image: images/b.png
    robot: {x: 6, y: 10, yaw: 1.5707963267948966}
    timestamp: 12.5
)");
  auto k = loadKeyframeList(list, camera);
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_EQ(k->description, "two views");
  ASSERT_EQ(k->keyframes.size(), 2u);
  EXPECT_EQ(fs::path(k->keyframes[0].image), dir() / "images" / "a.png");
  EXPECT_DOUBLE_EQ(k->keyframes[0].pose.z, 1.2);
  EXPECT_DOUBLE_EQ(k->keyframes[0].pose.yaw, 0.5);
  EXPECT_FALSE(k->keyframes[0].timestamp_s);
  EXPECT_EQ(k->keyframes[0].line, 3);
  const CameraPose& b = k->keyframes[1].pose;  // mounting x 0.2 forward of a robot facing +y
  EXPECT_NEAR(b.x, 6.0, 1e-12);
  EXPECT_NEAR(b.y, 10.2, 1e-12);
  EXPECT_NEAR(b.z, 1.1, 1e-12);
  EXPECT_NEAR(b.pitch, 0.35, 1e-12);
  EXPECT_NEAR(b.yaw, kPi / 2, 1e-12);
  ASSERT_TRUE(k->keyframes[1].timestamp_s);
  EXPECT_DOUBLE_EQ(*k->keyframes[1].timestamp_s, 12.5);
  EXPECT_EQ(k->keyframes[1].where, list + ":5: keyframes[1]");
}

TEST(KeyframeList, BadListsNameFileLineKeyExpectedAndActual) {
  std::ofstream(dir() / "images" / "a.png") << "x";
  const CameraConfig camera = loadCameraConfig(write("camera.yaml", kCamera)).value();
  CameraConfig unmounted = camera;
  unmounted.mounting.reset();
  const std::string file = (dir() / "bad_keyframes.yaml").string();
  const auto error = [&](const std::string& text, const CameraConfig& cam) {
    auto k = loadKeyframeList(write("bad_keyframes.yaml", text), cam);
    return k ? std::string() : k.error().message;
  };
  const std::string good = "    camera: {x: 2, y: 10, z: 1.2, roll: 0, pitch: 0.3, yaw: 0}\n";
  // Image file missing.
  std::string e = error("keyframes:\n  - image: images/a.png\n" + good + "  - image: images/missing.png\n" + good, camera);
  EXPECT_NE(e.find(file + ":4: keyframes[1].image: expected an existing label image file, got '"), std::string::npos)
      << e;
  EXPECT_NE(e.find("missing.png' (no such file)"), std::string::npos) << e;
  // Missing keys.
  e = error("keyframes:\n  - camera: {x: 2, y: 10, z: 1.2, roll: 0, pitch: 0.3, yaw: 0}\n", camera);
  EXPECT_NE(e.find(file + ":2: keyframes[0]: missing key 'image'"), std::string::npos) << e;
  e = error("keyframes:\n  - image: images/a.png\n    camera: {x: 2, y: 10, z: 1.2, roll: 0, yaw: 0}\n", camera);
  EXPECT_NE(e.find(file + ":3: keyframes[0].camera: missing key 'pitch'"), std::string::npos) << e;
  e = error("keyframes:\n  - image: images/a.png\n", camera);
  EXPECT_NE(e.find(file + ":2: keyframes[0]: missing key 'camera' or 'robot'"), std::string::npos) << e;
  e = error("description: nothing\n", camera);
  EXPECT_NE(e.find(file + ": missing key 'keyframes'"), std::string::npos) << e;
  e = error("keyframes: []\n", camera);
  EXPECT_NE(e.find(file + ":1: keyframes: expected a non-empty list"), std::string::npos) << e;
  // Unknown keys.
  e = error("keyframes:\n  - image: images/a.png\n" + good + "    exposure: 3\n", camera);
  EXPECT_NE(e.find(file + ":4: keyframes[0].exposure: unknown key 'exposure'"), std::string::npos) << e;
  e = error("keyframs:\n  - image: images/a.png\n" + good, camera);
  EXPECT_NE(e.find(file + ":1: keyframs: unknown key 'keyframs'"), std::string::npos) << e;
  // NaN and other bad values.
  e = error("keyframes:\n  - image: images/a.png\n    camera: {x: .nan, y: 10, z: 1.2, roll: 0, pitch: 0.3, yaw: 0}\n",
            camera);
  EXPECT_NE(e.find(file + ":3: keyframes[0].camera.x: expected a coordinate in metres within +-1e7, got '.nan'"),
            std::string::npos)
      << e;
  e = error("keyframes:\n  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: north}\n", camera);
  EXPECT_NE(e.find(file + ":3: keyframes[0].robot.yaw: expected a finite angle in radians, got 'north'"),
            std::string::npos)
      << e;
  e = error("keyframes:\n  - image: images/a.png\n" + good + "    timestamp: .nan\n", camera);
  EXPECT_NE(e.find(":4: keyframes[0].timestamp: expected a finite time in seconds, got '.nan'"), std::string::npos) << e;
  // Both poses; a robot pose without a mounting.
  e = error("keyframes:\n  - image: images/a.png\n" + good + "    robot: {x: 1, y: 2, yaw: 0}\n", camera);
  EXPECT_NE(e.find(":4: keyframes[0].robot: give camera or robot, not both"), std::string::npos) << e;
  e = error("keyframes:\n  - image: images/a.png\n    robot: {x: 1, y: 2, yaw: 0}\n", unmounted);
  EXPECT_NE(e.find(":3: keyframes[0].robot: a robot pose needs the camera's mounting"), std::string::npos) << e;
  EXPECT_NE(e.find("camera.yaml has no 'mounting'"), std::string::npos) << e;
  // Not a list entry mapping.
  e = error("keyframes:\n  - images/a.png\n", camera);
  EXPECT_NE(e.find(":2: keyframes[0]: expected {image, camera | robot, timestamp}, got 'images/a.png'"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace latnav::perception
