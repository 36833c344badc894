# One INTERFACE target carries the project's warnings and sanitizer flags; every MRS target links
# it privately, so nothing leaks to consumers and no global compile options are set.
add_library(mrs_build_flags INTERFACE)
add_library(mrs::build_flags ALIAS mrs_build_flags)

target_compile_options(mrs_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wimplicit-fallthrough -Wcast-qual -Wmissing-declarations
  # Designated initializers that leave members at their defaults are the idiom for options.
  -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(mrs_build_flags INTERFACE
  # GCC 12 at -O2/-O3 reports false "may be used uninitialized" inside std::variant holding a
  # std::string (our Result and Reply types); the sanitizer builds check the real thing.
  -Wno-maybe-uninitialized
  # GCC 12 at -O3 also reports false -Wrestrict overlaps in std::string concatenation (GCC bug
  # 105329).
  -Wno-restrict)
endif()
if(MRS_WERROR)
  target_compile_options(mrs_build_flags INTERFACE -Werror)
endif()

if(MRS_SANITIZE)
  string(REPLACE ";" "," _mrs_san "${MRS_SANITIZE}")
  target_compile_options(mrs_build_flags INTERFACE -fsanitize=${_mrs_san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(mrs_build_flags INTERFACE -fsanitize=${_mrs_san})
  # Line tables and function names only by default (-g1; the last -g on the command line wins):
  # what a sanitizer's report and a backtrace print, for a quarter less compile time than -g on
  # the Asio, Beast and Eigen headers (planner/src/solver.cpp under ASan: 57 s with -g, 43 s with
  # -g1). -DMRS_SANITIZE_DEBUG_INFO=-g gives a debugger the variables again.
  set(MRS_SANITIZE_DEBUG_INFO "-g1" CACHE STRING "Debug information of the sanitizer builds")
  target_compile_options(mrs_build_flags INTERFACE ${MRS_SANITIZE_DEBUG_INFO})
  if("address" IN_LIST MRS_SANITIZE)
    # Under ASan, Eigen stops trusting glibc's 16-byte malloc alignment and over-allocates by
    # hand, while liborocos-kdl (built without ASan) frees Eigen blocks with plain free():
    # "bad-free" inside KDL's IK solver. glibc's malloc is 16-byte aligned on x86-64, which is
    # all Eigen needs without AVX, so keep Eigen on malloc as the library does.
    target_compile_definitions(mrs_build_flags INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
    # -O1, as the ASan documentation advises: Eigen and ODE at -O0 made whole-scenario tests
    # 15x slower than release; at -O1 the reports keep their line numbers.
    target_compile_options(mrs_build_flags INTERFACE -O1)
    # Executables not position-independent: a PIE of the test suite's size spends most of its
    # start in the dynamic loader's relocations (mrs_tests: 0.73 s a start as a PIE, 0.35 s
    # without), and ctest starts one process per test. Only here: the release build stays PIE.
    target_link_options(mrs_build_flags INTERFACE -no-pie)
  endif()
  if("thread" IN_LIST MRS_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's TSan warns about Asio's atomic_thread_fence; it is not a bug in our code.
    target_compile_options(mrs_build_flags INTERFACE -Wno-tsan)
  endif()
endif()
