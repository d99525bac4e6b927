# Another vehicle's code using an installed latnav: find_package + link latnav::lattice.
cmake_minimum_required(VERSION 3.20)
project(embed_latnav LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(latnav 0.1 REQUIRED)
add_executable(embed_latnav main.cpp)
target_link_libraries(embed_latnav PRIVATE latnav::lattice)
# A robot's control loop: sensor input, a goal, velocity commands at 10 Hz (latnav::navstack).
add_executable(embed_navigator navigator.cpp)
target_link_libraries(embed_navigator PRIVATE latnav::navstack)
