# Benchmark programs, built by the release preset into build/bin/. See bench/README.md.

find_path(MRS_CAF_INCLUDE caf/all.hpp REQUIRED)
find_library(MRS_CAF_CORE caf_core REQUIRED)

add_executable(bench_actors bench_actors.cpp)
target_include_directories(bench_actors SYSTEM PRIVATE ${MRS_CAF_INCLUDE})
target_link_libraries(bench_actors PRIVATE mrs::actors Boost::headers CLI11::CLI11 spdlog::spdlog
  ${MRS_CAF_CORE} mrs::build_flags)

add_executable(bench_deduction bench_deduction.cpp)
target_link_libraries(bench_deduction PRIVATE mrs::deduction mrs::actors CLI11::CLI11
  spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_deduction PRIVATE
  MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRS_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE mrs::sim mrs::actors PkgConfig::ODE CLI11::CLI11
  spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_sim PRIVATE
  MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRS_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE mrs::config mrs::planner mrs::sim CLI11::CLI11
  spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_planner PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_e2e bench_e2e.cpp)
target_link_libraries(bench_e2e PRIVATE mrs::session CLI11::CLI11 spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_e2e PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_serve bench_serve.cpp)
target_include_directories(bench_serve PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_serve PRIVATE mrs::serve mrs::session mrs::config Boost::boost
  Threads::Threads CLI11::CLI11 spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_serve PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_dds bench_dds.cpp)
target_include_directories(bench_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_dds PRIVATE mrs::session mrs::dds mrs::dds_cyclone mrs::dds_types
  mrs::config CLI11::CLI11 spdlog::spdlog mrs::build_flags)
target_compile_definitions(bench_dds PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRS_CLI="$<TARGET_FILE:mrs>")
add_dependencies(bench_dds mrs)
# The fake ros2_control robot of the tests (tests/dds/fake_ros2_control.cpp), for the
# command-to-motion figure through ros2_control; built here too when the tests are not.
if(NOT TARGET mrs_fake_ros2_control)
  add_executable(mrs_fake_ros2_control ${PROJECT_SOURCE_DIR}/tests/dds/fake_ros2_control.cpp)
  target_link_libraries(mrs_fake_ros2_control PRIVATE mrs::dds_types mrs::build_flags)
endif()
target_compile_definitions(bench_dds PRIVATE MRS_FAKE_ROS2_CONTROL="$<TARGET_FILE:mrs_fake_ros2_control>")
add_dependencies(bench_dds mrs_fake_ros2_control)
