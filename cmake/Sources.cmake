# Explicit source lists, one module per top-level folder. Dependencies point one way:
# core <- primitives <- lattice; core <- costlayers; {lattice, costlayers} <- baselines;
# everything <- navstack.

latnav_module(core
  SOURCES
    core/src/AtomicFile.cpp
    core/src/Log.cpp
    core/src/Polygon.cpp
    core/src/Trajectory.cpp
    core/src/Metrics.cpp
    core/src/Gps.cpp
    core/src/JsonNesting.cpp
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

latnav_module(costlayers
  SOURCES
    costlayers/src/RosMap.cpp
    costlayers/src/Nav2Costmap.cpp
    costlayers/src/CostLayer.cpp
    costlayers/src/LayeredCostMap.cpp
    costlayers/src/StaticLayer.cpp
    costlayers/src/InflationLayer.cpp
    costlayers/src/UnknownLayer.cpp
    costlayers/src/LayerRegistry.cpp
    costlayers/src/ScanLog.cpp
    costlayers/src/PcdFile.cpp
    costlayers/src/LogOddsLayer.cpp
    costlayers/src/MapBuild.cpp
    costlayers/src/LayerStack.cpp
    costlayers/src/LabelImage.cpp
    costlayers/src/GroundProjection.cpp
    costlayers/src/FeatureStack.cpp
    costlayers/src/Annotations.cpp
    costlayers/src/Intel.cpp
    costlayers/src/CameraConfig.cpp
    costlayers/src/FeatureSources.cpp
    costlayers/src/LiveFeatures.cpp
  PUBLIC_DEPS latnav::core
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc)
# CARMEN logs are read gzip-compressed as they are published.
find_package(ZLIB REQUIRED)
target_link_libraries(latnav_costlayers PRIVATE ZLIB::ZLIB)
# The layer combination selects per cell between results it computes for every cell; with trapping
# math GCC may not compute a sum it then discards, and leaves the loop scalar. Results are the
# same (latnav never reads floating-point exception flags).
set_source_files_properties(costlayers/src/CostLayer.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

# Baselines the lattice planner is compared against: grid A* / Dijkstra and OMPL planners.
# OMPL headers stay private to baselines/src.
latnav_module(baselines
  SOURCES
    baselines/src/GridPlanner.cpp
    baselines/src/MovingAi.cpp
    baselines/src/OmplPlanner.cpp
  PUBLIC_DEPS latnav::lattice latnav::costlayers
  PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(latnav_baselines SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})

latnav_module(learn
  SOURCES
    learn/src/Demonstration.cpp
    learn/src/MaxEntIoc.cpp
    learn/src/LatticeMaxEnt.cpp
    learn/src/HeadingFeatures.cpp
    learn/src/VectorExp.cpp
    learn/src/Behaviour.cpp
    learn/src/SiteFeatures.cpp
    learn/src/RewardLayer.cpp
    learn/src/RewardMaps.cpp
    learn/src/DemonstrationStore.cpp
    learn/src/OnlineTrainer.cpp
  PUBLIC_DEPS latnav::costlayers latnav::lattice
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc ZLIB::ZLIB)

latnav_module(navstack
  SOURCES
    navstack/src/PlanImage.cpp
    navstack/src/Bench.cpp
    navstack/src/Demo.cpp
    navstack/src/Profile.cpp
    navstack/src/VehicleImage.cpp
    navstack/src/PathTracker.cpp
    navstack/src/Navigator.cpp
  PUBLIC_DEPS latnav::lattice latnav::costlayers latnav::learn latnav::baselines
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)

# The simulator: worlds, sensors, the demonstrator, the executor, and the paper's experiments.
latnav_module(sim
  SOURCES
    sim/src/World.cpp
    sim/src/WorldGen.cpp
    sim/src/WorldIO.cpp
    sim/src/Sensors.cpp
    sim/src/Drive.cpp
    sim/src/Demonstrator.cpp
    sim/src/SiteRobot.cpp
    sim/src/Experiment.cpp
    sim/src/PaperSuite.cpp
    sim/src/Sweep.cpp
    sim/src/Online.cpp
  PUBLIC_DEPS latnav::navstack
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)

set(LATNAV_APP_SOURCES
  navstack/app/main.cpp
  navstack/app/LearnCommands.cpp
  navstack/app/SimCommands.cpp
  navstack/app/SweepCommands.cpp
  navstack/app/BagCommands.cpp
  navstack/app/CostmapCommands.cpp)
