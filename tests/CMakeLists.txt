find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module; tests/<module>/ThingTest.cpp mirrors the code.
# A module's tests link that module (and what it depends on) only; CLI marks the ones that run the
# built `latnav` tool (LATNAV_BIN): app_tests, and the ROS bag tests' extraction commands.
function(latnav_test name)
  cmake_parse_arguments(ARG "CLI" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main latnav_warnings)
  target_compile_definitions(${name} PRIVATE LATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_CLI)
    add_dependencies(${name} latnav)
    target_compile_definitions(${name} PRIVATE LATNAV_BIN_DEFAULT="$<TARGET_FILE:latnav>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LATNAV_BIN=$<TARGET_FILE:latnav>")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

latnav_test(core_tests
  SOURCES
    core/GridTest.cpp
    core/PolygonTest.cpp
    core/TrajectoryTest.cpp
    core/AtomicFileTest.cpp
    core/MetricsTest.cpp
    core/GpsTest.cpp
    core/JsonNestingTest.cpp
    core/PathTrackerTest.cpp
    core/ProgressTest.cpp
    core/StopConditionTest.cpp
    core/YamlParamsTest.cpp
    core/RadixHeapTest.cpp
    core/ParseNumberTest.cpp
    core/FormatTest.cpp
  DEPS latnav::core)

latnav_test(primitives_tests
  SOURCES
    primitives/HeadingSetTest.cpp
    primitives/MprimFormatTest.cpp
    primitives/Nav2LatticeFormatTest.cpp
    primitives/PrimitiveGeneratorTest.cpp
    primitives/FeasibilityTest.cpp
    primitives/VehicleTest.cpp
    primitives/CollisionCheckerTest.cpp
  DEPS latnav::primitives)

latnav_test(lattice_tests
  SOURCES
    lattice/FootprintCellsTest.cpp
    lattice/PlannerOptimalityTest.cpp
    lattice/SbplCompatibilityTest.cpp
    lattice/HeuristicTest.cpp
    lattice/SweptCellsFclTest.cpp
    lattice/ActionValidityTest.cpp
  DEPS latnav::lattice)

# File formats: ROS maps, scan logs (CARMEN, CSV), PCD clouds (and their log-odds returns), layer stacks.
latnav_test(io_tests
  SOURCES
    io/RosMapTest.cpp
    io/ScanLogTest.cpp
    io/PcdFileTest.cpp
    io/LayerStackTest.cpp
    io/ImageHeaderTest.cpp
  DEPS latnav::io opencv_core opencv_imgcodecs ZLIB::ZLIB)

# The layers and the layered cost map: log-odds, inflation, the Nav2 export, the layer conformance suite.
latnav_test(costlayers_tests
  SOURCES
    costlayers/LogOddsLayerTest.cpp
    costlayers/InflationLayerTest.cpp
    costlayers/LayeredCostMapTest.cpp
    costlayers/Nav2CostmapTest.cpp
    costlayers/LayerConformanceTest.cpp
  DEPS latnav::costlayers opencv_core opencv_imgcodecs)

# Perception and features: label images, ground projection (RUGD label images through LATNAV_DATA),
# feature sets and stacks, the feature assembly, intel, live features, map building.
latnav_test(perception_tests
  SOURCES
    perception/LabelImageTest.cpp
    perception/GroundProjectionTest.cpp
    perception/CameraConfigTest.cpp
    perception/FeatureSourcesTest.cpp
    perception/FeatureAssemblyTest.cpp
    perception/FeatureStackTest.cpp
    perception/AnnotationsTest.cpp
    perception/IntelTest.cpp
    perception/LiveFeaturesTest.cpp
    perception/MapBuildTest.cpp
  DEPS latnav::perception opencv_core opencv_imgcodecs opencv_imgproc opencv_calib3d ZLIB::ZLIB)

# The MaxEnt IOC learner: demonstrations, soft value iteration, gradient, training.
latnav_test(learn_tests
  SOURCES
    learn/MaxEntIocTest.cpp
    learn/LatticeMaxEntTest.cpp
    learn/DemonstrationTest.cpp
    learn/BehaviourTest.cpp
    learn/RewardLayerTest.cpp
    learn/OnlineTest.cpp
    learn/TrainBudgetTest.cpp
  DEPS latnav::learn nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen)

# Baselines: grid A* / Dijkstra (movingai scenarios through LATNAV_DATA) and the OMPL planners
# (iteration-capped, seeded runs; about a minute in all).
latnav_test(baselines_tests
  SOURCES
    baselines/GridPlannerTest.cpp
    baselines/OmplPlannerTest.cpp
  DEPS latnav::baselines)

latnav_test(navstack_tests
  SOURCES
    navstack/ProfileTest.cpp
    navstack/NavigatorTest.cpp
    navstack/PlannerConformanceTest.cpp
  DEPS latnav::navstack opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)

# The simulator: worlds, sensors, the demonstrator and the executor.
latnav_test(sim_tests
  SOURCES
    sim/WorldTest.cpp
    sim/WorldGenTest.cpp
    sim/SensorsTest.cpp
    sim/DriveTest.cpp
    sim/DemonstratorTest.cpp
  DEPS latnav::sim)

# The experiments: custom experiments, the paper suite's seeds, the on-line scenario, sweeps.
latnav_test(experiments_tests
  SOURCES
    experiments/ExperimentTest.cpp
    experiments/PaperSuiteSeedsTest.cpp
    experiments/OnlineTest.cpp
    experiments/SweepTest.cpp
  DEPS latnav::experiments)

# The command line end to end (app/): every command run as a user runs it, through the built tool
# (LATNAV_BIN), its output and files checked, the files read back through the modules.
latnav_test(app_tests CLI
  SOURCES
    app/CliTest.cpp
    app/ProfileCliTest.cpp
    app/SourcesCliTest.cpp
    app/VehicleCliTest.cpp
    app/BaselineCliTest.cpp
    app/BenchCliTest.cpp
    app/GpsCliTest.cpp
    app/CostmapCliTest.cpp
    app/MapBuildCliTest.cpp
    app/FeaturesCliTest.cpp
    app/TrainCliTest.cpp
    app/TrainBudgetCliTest.cpp
    app/KillCliTest.cpp
    app/SimCliTest.cpp
  DEPS latnav::experiments opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen)

# ROS 1 bags (latnav::rosbag, LATNAV_WITH_ROSBAG): bags written with Debian's rosbag writer and read
# back; `latnav demos extract` and `latnav bag scans` through LATNAV_BIN.
if(TARGET latnav_rosbag)
  latnav_test(rosbag_tests CLI
    SOURCES
      io/RosBagTest.cpp
    DEPS latnav::rosbag ${LATNAV_ROS1_LIBRARIES})
  target_include_directories(rosbag_tests SYSTEM PRIVATE ${LATNAV_ROS1_INCLUDE_DIRS})
  target_include_directories(rosbag_tests PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
endif()

# Experiment sweeps through a one-node Slurm cluster the test starts on this machine (issue 21):
# the Slurm backend's merged numbers equal the local backend's; a killed array task leaves no
# finished result. Skips (77) where Slurm cannot be started. Not under the sanitizers (the cells
# run the reduced suite).
if(NOT LATNAV_SANITIZE AND NOT LATNAV_TSAN)
  add_test(NAME slurm_sweep COMMAND bash ${PROJECT_SOURCE_DIR}/tests/experiments/slurm_sweep_test.sh $<TARGET_FILE:latnav>)
  set_tests_properties(slurm_sweep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

# The documents run as written (issue 18): every bash/sh block of README.md and docs/guide.md,
# the guide's tutorial end to end, in a scratch folder with this build's latnav on the PATH.
# Blocks marked `sh skip-test` (set-up, long runs) are left out. Not under the sanitizers: the
# tutorial's training and experiment would take too long there.
if(NOT LATNAV_SANITIZE AND NOT LATNAV_TSAN)
  add_test(NAME docs_commands COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-docs.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(docs_commands PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
