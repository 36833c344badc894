include(GoogleTest)

# Deterministic tests: every module's logic, and actors on the deterministic runtime.
add_executable(mrs_tests
  core/plan_vocabulary_test.cpp
  core/result_test.cpp
  core/strong_id_test.cpp
  actors/deterministic_runtime_test.cpp
  actors/protocol_seeds_test.cpp
  actors/supervision_test.cpp
  actors/mailbox_test.cpp
  actors/block_queue_test.cpp
  actors/trace_test.cpp
  deduction/deadlock_test.cpp
  deduction/deduction_actors_test.cpp
  deduction/marking_set_test.cpp
  deduction/reachability_test.cpp
  deduction/pnml_test.cpp
  deduction/task_net_test.cpp
  sim/robot_model_test.cpp
  sim/inverse_kinematics_test.cpp
  sim/arm_check_test.cpp
  sim/capsule_rotation_test.cpp
  sim/determinism_test.cpp
  sim/execution_test.cpp
  sim/schedule_test.cpp
  sim/workcell_test.cpp
  planner/case_study_test.cpp
  planner/pattern_test.cpp
  planner/planner_actors_test.cpp
  planner/search_test.cpp
  planner/plan_validation_test.cpp
  planner/arms_order_test.cpp
  planner/strategies_test.cpp
  dds/wire_test.cpp
  dds/remote_session_test.cpp
  dds/driver_test.cpp
  dds/ros2_control_controller_test.cpp
  session/policy_test.cpp
  session/session_test.cpp
  session/dry_run_test.cpp
  session/under_hands_test.cpp
  session/protocol_test.cpp
  session/session_threads_test.cpp
  session/golden_report_test.cpp
  session/operator_page_test.cpp
  session/urdf_visuals_test.cpp
  integration/release_path_test.cpp
  bench/bench_arithmetic_test.cpp
  app/run_test.cpp
  app/scenario_test.cpp
  app/fault_test.cpp
  app/generated_test.cpp
  app/dot_render_test.cpp
  app/command_line_test.cpp
  app/operator_jsonl_test.cpp
  fuzz_regression_test.cpp
  fuzz/fuzz_targets.cpp
  docs/check_links_test.cpp)
target_include_directories(mrs_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The explorer's set of markings is internal to mrs_deduction: its test reads it from there.
set_source_files_properties(deduction/marking_set_test.cpp PROPERTIES
  INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/deduction/src)
# So is the closed-form rotation of an arm's capsules to mrs_sim: sim/src is searched last, for
# the whole target, so that its test stays in a unity file (a source with include folders of
# its own is compiled alone: 20 s of ASan for one small test).
target_include_directories(mrs_tests AFTER PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
target_link_libraries(mrs_tests PRIVATE mrs::actors mrs::deduction mrs::sim mrs::planner mrs::config mrs::session mrs::dds mrs::dds_types mrs_cli spdlog::spdlog GTest::gtest_main
  nlohmann_json::nlohmann_json mrs::build_flags)
# Tests read the project's own inputs from tests/data and run the command line.
set(MRS_TEST_DEFINITIONS
  MRS_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRS_CLI="$<TARGET_FILE:mrs>")
target_compile_definitions(mrs_tests PRIVATE ${MRS_TEST_DEFINITIONS})
add_dependencies(mrs_tests mrs mrs_sim_probe)

# Runs the determinism scene in a process of its own (tests/sim/determinism_test.cpp).
add_executable(mrs_sim_probe sim/sim_probe.cpp)
target_include_directories(mrs_sim_probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_sim_probe PRIVATE mrs::sim mrs::actors spdlog::spdlog mrs::build_flags)
target_compile_definitions(mrs_tests PRIVATE MRS_SIM_PROBE="$<TARGET_FILE:mrs_sim_probe>")
gtest_discover_tests(mrs_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# Tests of the outside corpus (Model Checking Contest nets, PNML dialects found in the wild,
# industrial URDFs), which a user's clone may not have: `$MRS_SHARED_DATA`, else ../shared/data
# next to the source tree. Without it they skip, saying where they looked; with
# MRS_REQUIRE_CORPUS=1 (as CI runs) they fail instead.
add_executable(mrs_corpus_tests
  corpus/mcc_test.cpp
  corpus/mcc_deadlock_test.cpp
  corpus/pnml_dialects_test.cpp
  corpus/industrial_urdf_test.cpp
  corpus/industrial_case_study_test.cpp)
target_include_directories(mrs_corpus_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_corpus_tests PRIVATE mrs::deduction mrs::sim mrs::config mrs::session spdlog::spdlog
  GTest::gtest_main nlohmann_json::nlohmann_json mrs::build_flags)
target_compile_definitions(mrs_corpus_tests PRIVATE ${MRS_TEST_DEFINITIONS})
add_dependencies(mrs_corpus_tests mrs)
gtest_discover_tests(mrs_corpus_tests PROPERTIES LABELS "corpus" DISCOVERY_TIMEOUT 60)

# Tests on real threads: the thread-pool runtime, stress. These also run under TSan.
add_executable(mrs_concurrency_tests
  actors/thread_pool_runtime_test.cpp
  actors/stress_test.cpp
  deduction/pipeline_stress_test.cpp
  deduction/parallel_reachability_test.cpp)
target_include_directories(mrs_concurrency_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_concurrency_tests PRIVATE mrs::actors mrs::deduction spdlog::spdlog
  GTest::gtest_main mrs::build_flags)
target_compile_definitions(mrs_concurrency_tests PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mrs_concurrency_tests PROPERTIES LABELS "concurrency" DISCOVERY_TIMEOUT 60)

# Every relative link in the docs and every project path a file names exists; the checker itself
# is tested in docs/check_links_test.cpp (the tree passes, the fixture tests/data/links fails).
add_executable(mrs_check_links docs/check_links.cpp)
target_link_libraries(mrs_check_links PRIVATE mrs::build_flags)
target_compile_definitions(mrs_tests PRIVATE MRS_CHECK_LINKS="$<TARGET_FILE:mrs_check_links>")
add_dependencies(mrs_tests mrs_check_links)

# The server of `mrs serve` with WebSocket clients on loopback (tests/serve).
add_executable(mrs_serve_tests serve/server_test.cpp)
target_include_directories(mrs_serve_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_serve_tests PRIVATE mrs::serve mrs::session mrs::config Boost::boost
  Threads::Threads spdlog::spdlog GTest::gtest_main nlohmann_json::nlohmann_json mrs::build_flags)
target_compile_definitions(mrs_serve_tests PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Not beside a browser test: with the fifty-client test running next to them, a browser test
# now and then timed out on two cores under ASan (a drag not taken in 30 s); alone they pass.
gtest_discover_tests(mrs_serve_tests PROPERTIES LABELS "serve" RESOURCE_LOCK browser
  DISCOVERY_TIMEOUT 60)

# The page in Debian's Chromium, driven by playwright-core (tests/web): `mrs serve` as a user
# runs it, real mouse events, screenshots into build/<preset>/web-screens. They skip (77) when
# Chromium or the npm packages are missing, unless MRS_REQUIRE_BROWSER=1 (make test).
find_program(MRS_NODE node)
if(MRS_NODE)
  foreach(t casestudy robot_unavailable approval near_miss watcher vr_failure snap snap_second_cell
      nudge scene_view screenshots replay rotate task_state snap_composite urdf_visuals)
    add_test(NAME browser_${t}
      COMMAND ${MRS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/${t}.mjs
              --mrs $<TARGET_FILE:mrs> --out ${CMAKE_BINARY_DIR}/web-screens)
    # COST: started first (without a record of earlier runs, ctest starts tests in the order
    # they are declared). They run one at a time, about 200-260 s in all: first, that chain
    # runs beside the other tests on the other core; last, as declared, it ran with that core
    # idle (the debug tests took 412 s, and 368 s with the chain first).
    set_tests_properties(browser_${t} PROPERTIES LABELS "browser" SKIP_RETURN_CODE 77
      TIMEOUT 300 RESOURCE_LOCK browser COST 1000)
  endforeach()
else()
  message(WARNING "node not found: the browser tests (tests/web) are not run; scripts/install-web installs it")
endif()

# Robots driven by `mrs robot` processes over Cyclone DDS, on loopback only (tests/dds).
add_executable(mrs_dds_tests dds/processes_test.cpp dds/lossy_network_test.cpp
  dds/ros2_control_test.cpp dds/ros2_control_wire_test.cpp)
target_include_directories(mrs_dds_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_dds_tests PRIVATE mrs::session mrs::dds mrs::dds_cyclone mrs::dds_types mrs::config
  spdlog::spdlog GTest::gtest_main nlohmann_json::nlohmann_json mrs::build_flags)
target_compile_definitions(mrs_dds_tests PRIVATE ${MRS_TEST_DEFINITIONS}
  MRS_FAKE_ROS2_CONTROL="$<TARGET_FILE:mrs_fake_ros2_control>")
add_dependencies(mrs_dds_tests mrs mrs_fake_ros2_control)
# A fake ros2_control robot (joint_trajectory_controller and joint_state_broadcaster as
# documented) for the ros2_control tests: nothing of MRS in it but the ROS 2 message types.
add_executable(mrs_fake_ros2_control dds/fake_ros2_control.cpp)
target_link_libraries(mrs_fake_ros2_control PRIVATE mrs::dds_types mrs::build_flags)
gtest_discover_tests(mrs_dds_tests PROPERTIES LABELS "dds" DISCOVERY_TIMEOUT 60)

# The cell for ROS 2 tools (tests/ros2, docs/ros2.md): the messages' bytes decoded by hand, and
# bags of sessions read with sqlite3's own API.
find_package(SQLite3 REQUIRED)
add_executable(mrs_ros2_tests ros2/wire_test.cpp ros2/bag_test.cpp ros2/dds_test.cpp
  ros2/command_line_test.cpp)
target_include_directories(mrs_ros2_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/dds/ros2/src)
target_link_libraries(mrs_ros2_tests PRIVATE mrs::ros2 mrs::ros2_bag mrs::dds_types mrs::session mrs_cli
  SQLite::SQLite3 yaml-cpp spdlog::spdlog GTest::gtest_main nlohmann_json::nlohmann_json
  mrs::build_flags)
target_compile_definitions(mrs_ros2_tests PRIVATE ${MRS_TEST_DEFINITIONS})
add_dependencies(mrs_ros2_tests mrs)
gtest_discover_tests(mrs_ros2_tests PROPERTIES LABELS "ros2" DISCOVERY_TIMEOUT 60)
