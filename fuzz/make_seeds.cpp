// Writes the client_message harness's seed corpus (fuzz/corpus/client_message): one serialized
// ClientMessage of each kind a robot sends, on the harness's 8 m x 8 m map.
//   tseasl_fuzz_make_seeds fuzz/corpus/client_message
#include "tseasl/api/convert.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/v1/planning.pb.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

using namespace tseasl;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus dir>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const auto save = [&](const std::string& name, const v1::ClientMessage& m) {
    std::ofstream(dir / name, std::ios::binary) << m.SerializeAsString();
  };
  ForestOptions o;
  o.width_m = 4.0;
  o.height_m = 4.0;
  o.resolution = 0.2;
  o.tree_cover = 0.05;
  CostMap map = generateForest(o);
  std::vector<float> z(map.cells().size(), 12.0F);
  z[3] = std::numeric_limits<float>::quiet_NaN();
  map.setElevation(z);
  v1::ClientMessage m;
  m.set_sequence(1);
  m.mutable_hello()->set_robot_id("robot-1");
  m.mutable_hello()->mutable_motions()->set_reverse(true);
  save("hello", m);
  // A resume record along the fuzzer's 8 m map, from its start to its goal (goal id 0).
  auto* resume = m.mutable_hello()->mutable_resume();
  for (int k = 0; k <= 10; ++k) {
    auto* p = resume->mutable_trajectory()->add_points();
    p->set_x(1.5 + 0.5 * k);
    p->set_y(4.0);
    p->set_s(0.5 * k);
    p->set_t(0.5 * k);
    p->set_v(1.0);
  }
  resume->set_last_cycle(9);
  save("hello_resume", m);
  m.Clear();
  api::toMessage(map, *m.mutable_map());
  save("map", m);
  m.Clear();
  auto* patch = m.mutable_patch();
  patch->set_x(2);
  patch->set_y(3);
  patch->set_width(2);
  patch->set_height(2);
  patch->set_cells(std::string("\x00\x10\xfe\xff", 4));
  for (int k = 0; k < 4; ++k) patch->add_elevation(11.0F + 0.1F * static_cast<float>(k));
  save("patch", m);
  const v1::MapPatch patch_copy = *patch;  // m.Clear() frees the one m holds
  m.Clear();
  api::toMessage(RobotState{{2.0, 4.0, 0.3}, 0.5}, *m.mutable_state());
  save("state", m);
  m.Clear();
  api::toMessage(Pose2{6.0, 4.0, -1.0}, *m.mutable_goal()->mutable_pose());
  m.mutable_goal()->set_goal_id(7);
  save("goal", m);
  m.Clear();
  auto* cycle = m.mutable_cycle();
  cycle->set_deadline_ms(100.0);
  cycle->set_max_expansions(200);
  api::toMessage(RobotState{{1.6, 4.1, 0.0}, 0.2}, *cycle->mutable_state());
  *cycle->mutable_patch() = patch_copy;
  save("cycle", m);
  return 0;
}
