# Explicit source lists, one module per top-level folder. Dependencies point one way (each module
# links only modules above it in this file; README "Layout" describes the same graph):
#   core <- primitives <- lattice
#   core <- io (file formats) <- costlayers (layers, layered map) <- perception (labels, features)
#   {perception, lattice} <- learn;  lattice <- baselines;  {learn, baselines} <- navstack
#   {perception, primitives} <- sim (worlds, sensors, demonstrator, executor)
#   {sim, navstack} <- experiments <- app (the latnav CLI, top-level CMakeLists.txt)
#   perception <- rosbag (io/CMakeLists.txt: the optional ROS 1 bag reader, headers in io/)

latnav_module(core
  SOURCES
    core/src/AtomicFile.cpp
    core/src/Log.cpp
    core/src/Polygon.cpp
    core/src/Trajectory.cpp
    core/src/Metrics.cpp
    core/src/Gps.cpp
    core/src/JsonNesting.cpp
    core/src/PathTracker.cpp
    core/src/PlanResult.cpp
    core/src/Progress.cpp
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp
  PRIVATE_DEPS GeographicLib::GeographicLib)

latnav_module(primitives
  SOURCES
    primitives/src/HeadingSet.cpp
    primitives/src/MotionPrimitiveSet.cpp
    primitives/src/MprimFormat.cpp
    primitives/src/Nav2LatticeFormat.cpp
    primitives/src/PrimitiveGenerator.cpp
    primitives/src/Feasibility.cpp
    primitives/src/Vehicle.cpp
    primitives/src/UrdfModel.cpp
    primitives/src/CollisionChecker.cpp
  PUBLIC_DEPS latnav::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${OMPL_LIBRARIES} ${urdfdom_LIBRARIES} tinyxml2::tinyxml2 fcl)
target_include_directories(latnav_primitives SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})

latnav_module(lattice
  SOURCES
    lattice/src/FootprintCells.cpp
    lattice/src/LatticeEnvironment.cpp
    lattice/src/Heuristic.cpp
    lattice/src/LatticePlanner.cpp
    lattice/src/SbplEnvironment.cpp
    lattice/src/PlanIO.cpp
  PUBLIC_DEPS latnav::primitives)

# File formats: ROS map_server maps (and the Nav2 cost codes they may hold), scan logs (CARMEN,
# CSV), PCD point clouds, layer stacks. No layers, no features: the modules above read with these.
latnav_module(io
  SOURCES
    io/src/RosMap.cpp
    io/src/ImageHeader.cpp
    io/src/Nav2Codes.cpp
    io/src/ScanLog.cpp
    io/src/PcdFile.cpp
    io/src/LayerStack.cpp
  PUBLIC_DEPS latnav::core
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc
  EXCLUDE_HEADERS RosBag.hpp)
# CARMEN logs are read gzip-compressed as they are published.
find_package(ZLIB REQUIRED)
target_link_libraries(latnav_io PRIVATE ZLIB::ZLIB)

# The cost layers (static, inflation, unknown, log-odds), the layered cost map, the layer registry,
# the Nav2 costmap export.
latnav_module(costlayers
  SOURCES
    costlayers/src/Nav2Costmap.cpp
    costlayers/src/CostLayer.cpp
    costlayers/src/LayeredCostMap.cpp
    costlayers/src/StaticLayer.cpp
    costlayers/src/InflationLayer.cpp
    costlayers/src/UnknownLayer.cpp
    costlayers/src/LayerRegistry.cpp
    costlayers/src/LogOddsLayer.cpp
  PUBLIC_DEPS latnav::io
  PRIVATE_DEPS yaml-cpp)
# The layer combination selects per cell between results it computes for every cell; with trapping
# math GCC may not compute a sum it then discards, and leaves the loop scalar. Results are the
# same (latnav never reads floating-point exception flags).
set_source_files_properties(costlayers/src/CostLayer.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

# Perception and feature maps: label images, ground projection, camera configs, feature sources,
# feature stacks and their pictures (Annotations), intel, live features, map building from scans.
latnav_module(perception
  SOURCES
    perception/src/MapBuild.cpp
    perception/src/LabelImage.cpp
    perception/src/GroundProjection.cpp
    perception/src/FeatureStack.cpp
    perception/src/Annotations.cpp
    perception/src/Intel.cpp
    perception/src/CameraConfig.cpp
    perception/src/FeatureSources.cpp
    perception/src/LiveFeatures.cpp
    perception/src/FeatureAssembly.cpp
  PUBLIC_DEPS latnav::costlayers
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc)

# Baselines the lattice planner is compared against: grid A* / Dijkstra and OMPL planners.
# OMPL headers stay private to baselines/src.
latnav_module(baselines
  SOURCES
    baselines/src/GridPlanner.cpp
    baselines/src/MovingAi.cpp
    baselines/src/OmplPlanner.cpp
  PUBLIC_DEPS latnav::lattice
  PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(latnav_baselines SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})

latnav_module(learn
  SOURCES
    learn/src/Demonstration.cpp
    learn/src/MaxEntSolver.cpp
    learn/src/MaxEntTraining.cpp
    learn/src/TrainLoop.cpp
    learn/src/LatticeMaxEnt.cpp
    learn/src/HeadingFeatures.cpp
    learn/src/VectorExp.cpp
    learn/src/Behaviour.cpp
    learn/src/SiteFeatures.cpp
    learn/src/RewardLayer.cpp
    learn/src/RewardMaps.cpp
    learn/src/DemonstrationStore.cpp
    learn/src/OnlineTrainer.cpp
  PUBLIC_DEPS latnav::perception latnav::lattice
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc ZLIB::ZLIB)

# What runs on a robot: profiles and stacks, the Navigator, its path tracker (core/PathTracker.hpp).
latnav_module(navstack
  SOURCES
    navstack/src/Profile.cpp
    navstack/src/Navigator.cpp
    navstack/src/PlannerRegistry.cpp
  PUBLIC_DEPS latnav::learn latnav::baselines
  PRIVATE_DEPS yaml-cpp)

# The simulator: worlds, sensors, the demonstrator, the executor. No planner stack (experiments/).
latnav_module(sim
  SOURCES
    sim/src/World.cpp
    sim/src/WorldGen.cpp
    sim/src/WorldIO.cpp
    sim/src/Sensors.cpp
    sim/src/Drive.cpp
    sim/src/Demonstrator.cpp
  PUBLIC_DEPS latnav::perception latnav::primitives
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc)

# The experiments: the paper suite, custom experiments and comparisons, the on-line scenario,
# sweeps, and the simulated site robot (a navstack::Navigator per profile driving a sim vehicle).
latnav_module(experiments
  SOURCES
    experiments/src/SiteRobot.cpp
    experiments/src/Experiment.cpp
    experiments/src/PaperSuite.cpp
    experiments/src/Sweep.cpp
    experiments/src/Online.cpp
  PUBLIC_DEPS latnav::sim latnav::navstack
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)

# The latnav command-line tool (top-level CMakeLists.txt), with the pictures, the demo and the
# planner bench that only it uses.
set(LATNAV_APP_SOURCES
  app/main.cpp
  app/ProfileCommands.cpp
  app/PlanCommands.cpp
  app/PrimitiveCommands.cpp
  app/MapCommands.cpp
  app/LearnCommands.cpp
  app/SimCommands.cpp
  app/SweepCommands.cpp
  app/BagCommands.cpp
  app/CostmapCommands.cpp
  app/PlanImage.cpp
  app/Bench.cpp
  app/Demo.cpp
  app/VehicleImage.cpp)
