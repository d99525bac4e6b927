# libFuzzer harnesses (LATNAV_FUZZ, clang only; scripts/fuzz.sh runs them, docs/fuzzing.md).
# Each harness feeds its input to one real reader of latnav. The libraries are instrumented with
# -fsanitize=fuzzer-no-link,address,undefined through latnav_warnings (top-level CMakeLists.txt);
# the harnesses add libFuzzer's main. `cmake --build <dir> --target latnav_fuzzers` builds only
# them and the libraries they link.
add_custom_target(latnav_fuzzers)

# latnav_fuzzer(<name> <source> <libraries...>): executable fuzz_<name>.
function(latnav_fuzzer name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} latnav_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(latnav_fuzzers fuzz_${name})
endfunction()

latnav_fuzzer(mprim MprimFuzzer.cpp latnav::primitives)
latnav_fuzzer(nav2_lattice Nav2LatticeFuzzer.cpp latnav::primitives)
latnav_fuzzer(urdf UrdfFuzzer.cpp latnav::primitives)
latnav_fuzzer(vehicle_limits VehicleLimitsFuzzer.cpp latnav::primitives)
latnav_fuzzer(sbpl_environment SbplEnvironmentFuzzer.cpp latnav::lattice)
latnav_fuzzer(carmen_log CarmenLogFuzzer.cpp latnav::io)
latnav_fuzzer(scan_csv ScanCsvFuzzer.cpp latnav::io)
latnav_fuzzer(pcd PcdFuzzer.cpp latnav::io)
latnav_fuzzer(ros_map RosMapFuzzer.cpp latnav::io)
latnav_fuzzer(feature_set FeatureSetFuzzer.cpp latnav::perception)
latnav_fuzzer(camera CameraConfigFuzzer.cpp latnav::perception)
latnav_fuzzer(keyframes KeyframesFuzzer.cpp latnav::perception)
latnav_fuzzer(classes ClassesFuzzer.cpp latnav::perception)
latnav_fuzzer(intel IntelFuzzer.cpp latnav::perception)
latnav_fuzzer(layer_stack LayerStackFuzzer.cpp latnav::io)
latnav_fuzzer(trajectory_csv TrajectoryCsvFuzzer.cpp latnav::core)
latnav_fuzzer(behaviour BehaviourFuzzer.cpp latnav::learn)
latnav_fuzzer(demonstration DemonstrationFuzzer.cpp latnav::learn)
latnav_fuzzer(profile ProfileFuzzer.cpp latnav::navstack)
latnav_fuzzer(event_stream EventStreamFuzzer.cpp latnav::experiments)
