// Robots drawn from their URDF visuals (tests/data/web/visual_cell): what the model reads of a
// URDF's <visual>s, what the welcome tells a page of them, and which files of the scenario's
// folder a page may fetch (`mrs serve`'s /files/).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mrs/config/scenario.hpp"
#include "mrs/session/protocol.hpp"
#include "test_data.hpp"

namespace mrs::session {
namespace {

const config::Scenario& visual_cell() {
  static const auto s = [] {
    auto r = config::load_scenario(mrs::testing::test_data() + "/web/visual_cell/visual_cell.yaml");
    EXPECT_TRUE(r) << r.error().to_string();
    return r ? std::move(*r) : config::Scenario{};
  }();
  return s;
}

TEST(UrdfVisualsTest, TheModelReadsEachLinksVisualsAsTheUrdfGivesThem) {
  const auto& model = *visual_cell().robot_models.at("robot_1");
  using Shape = sim::RobotModel::Visual::Shape;
  const auto& v = model.visuals();
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v[0].link, "base_link");
  EXPECT_EQ(v[0].segment, -1);
  EXPECT_EQ(v[0].shape, Shape::kCylinder);
  EXPECT_TRUE(v[0].size.isApprox(Eigen::Vector3d(0.1, 0.1, 0.4)));
  EXPECT_TRUE(v[0].origin.translation().isApprox(Eigen::Vector3d(0, 0, 0.2)));
  ASSERT_TRUE(v[0].rgba);
  EXPECT_NEAR(v[0].rgba->x(), 0.3, 1e-6);  // urdfdom keeps colours as floats
  EXPECT_EQ(v[1].shape, Shape::kBox);
  EXPECT_EQ(v[1].segment, 0);  // link_1: the end frame of the chain's first segment
  EXPECT_TRUE(v[1].size.isApprox(Eigen::Vector3d(0.2, 0.14, 0.12)));
  // link_3's cylinder is turned a quarter about y: its axis along the link's x.
  EXPECT_TRUE((v[3].origin.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  // link_3 has a second visual, a COLLADA mesh.
  EXPECT_EQ(v[4].link, "link_3");
  EXPECT_EQ(v[4].shape, Shape::kMesh);
  EXPECT_EQ(v[4].mesh, "meshes/elbow.dae");
  EXPECT_EQ(v[5].shape, Shape::kSphere);
  EXPECT_DOUBLE_EQ(v[5].size.x(), 0.055);
  EXPECT_EQ(v[7].shape, Shape::kMesh);
  EXPECT_EQ(v[7].mesh, "meshes/wrist.stl");
  EXPECT_TRUE(v[7].scale.isApprox(Eigen::Vector3d::Constant(0.8)));
  const auto names = model.segment_names();
  EXPECT_EQ(names.at(static_cast<std::size_t>(v[7].segment)), "link_6");
  // The shipped URDFs draw nothing: the page draws their capsules.
  EXPECT_TRUE(visual_cell().robot_models.at("robot_2")->visuals().empty());
}

TEST(UrdfVisualsTest, TheWelcomeSaysWhereAPageFetchesAMeshAndOnlyUnderTheScenariosFolder) {
  const auto& s = visual_cell();
  const auto j = scene_message(s, sim::ReadCell::Reply{}, 0, "welcome");
  const auto& visuals = j.at("robots").at(0).at("visuals");
  ASSERT_EQ(visuals.size(), 8u);
  EXPECT_EQ(visuals.at(0).at("shape"), "cylinder");
  EXPECT_DOUBLE_EQ(visuals.at(0).at("length_m").get<double>(), 0.4);
  EXPECT_EQ(visuals.at(1).at("size_m"), nlohmann::json({0.2, 0.14, 0.12}));
  EXPECT_EQ(visuals.at(4).at("url"), "files/meshes/elbow.dae");
  EXPECT_EQ(visuals.at(7).at("url"), "files/meshes/wrist.stl");
  // ../outside.stl exists, beside the scenario's folder: no address for it.
  EXPECT_TRUE(visuals.at(6).at("url").is_null()) << visuals.at(6).dump();
  EXPECT_TRUE(j.at("robots").at(1).at("visuals").empty());

  EXPECT_TRUE(scenario_file(s, "meshes/wrist.stl"));
  for (const char* bad : {"../outside.stl", "meshes/../../outside.stl", "visual_cell.yaml",
                          "visual_arm.urdf", "/etc/passwd", "meshes/none.stl", "meshes//wrist.stl",
                          "./meshes/wrist.stl", "meshes/wrist.stl%00", "", "meshes"}) {
    EXPECT_FALSE(scenario_file(s, bad)) << bad;
  }
  EXPECT_FALSE(mesh_url(s, "visual_arm.urdf", "package://arm/meshes/wrist.stl"));
  EXPECT_EQ(mesh_url(s, "visual_arm.urdf", "meshes/wrist.stl"),
            std::optional<std::string>("files/meshes/wrist.stl"));
}

}  // namespace
}  // namespace mrs::session
