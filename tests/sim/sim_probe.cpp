// Prints the determinism scene's result, for the two-process test.
#include <cstdio>
#include <string>

#include "determinism_scene.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: mrs_sim_probe TEST_DATA SEED\n");
    return 2;
  }
  std::fputs(mrs::sim::testing::run_determinism_scene(argv[1], std::stoull(argv[2])).c_str(),
             stdout);
  return 0;
}
