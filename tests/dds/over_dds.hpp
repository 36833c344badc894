#pragma once

// The case study's session with its three robots driven by driver processes over DDS
// (tests/dds): the robots, the lease the process tests use, and the session's options.

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::testing {

inline const std::vector<std::string> kCaseStudyRobots = {"robot_1", "robot_2", "robot_3"};
// The drivers' liveliness lease: longer than the default 500 ms, because these tests share two
// cores with other tests (and CI's builds), and a driver starved of the processor for half a
// second would be taken for dead.
constexpr int kProcessLeaseMs = 2000;

/// A session on the thread pool whose robots are the case study's drivers on `domain`.
inline session::RunOptions over_dds(std::uint32_t domain) {
  session::RunOptions o;
  o.threads = 2;
  dds::CycloneOptions c;
  c.domain = domain;
  c.lease = std::chrono::milliseconds(kProcessLeaseMs);
  std::map<std::string, std::vector<std::string>> names;
  for (const auto& r : kCaseStudyRobots)
    names[r] = dds::joint_names(*case_study().robot_models.at(r));
  auto link = dds::make_session_link(c, kCaseStudyRobots, names);
  EXPECT_TRUE(link) << (link ? "" : link.error().message);
  if (link) o.drivers = *link;
  o.remote_robots = {kCaseStudyRobots.begin(), kCaseStudyRobots.end()};
  o.driver_wait = std::chrono::seconds(60);
  return o;
}

}  // namespace mrs::testing
