# libFuzzer targets of every loader of outside input (clang only: the `fuzz` preset). The whole
# project is built with -fsanitize=fuzzer-no-link plus ASan and UBSan (MRS_SANITIZE); each
# target links libFuzzer's main. scripts/fuzz runs them (`make fuzz`, and a smoke run in `make test`).
set(MRS_FUZZ_TARGETS scenario task_net pattern pnml urdf command_line operator)
# The loaders they run are compiled once (fuzz_targets.cpp), not once per target.
add_library(mrs_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(mrs_fuzz_targets PUBLIC mrs::config mrs::session_protocol mrs_cli
  PRIVATE mrs::build_flags)
target_compile_definitions(mrs_fuzz_targets PRIVATE MRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_custom_target(mrs_fuzzers)
foreach(t IN LISTS MRS_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE mrs_fuzz_targets mrs::build_flags)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(mrs_fuzzers fuzz_${t})
endforeach()
