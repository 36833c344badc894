#pragma once

#include <cstdlib>
#include <string>

namespace mrs::testing {

/// The shared validation data (MCC nets, PNML dialects, URDFs): `$MRS_SHARED_DATA` if set, else
/// `../shared/data` next to the source tree (as on the developers' machines and in CI).
inline std::string shared_data() {
  if (const char* env = std::getenv("MRS_SHARED_DATA"); env && *env) return env;
  return MRS_SHARED_DATA;
}

}  // namespace mrs::testing
