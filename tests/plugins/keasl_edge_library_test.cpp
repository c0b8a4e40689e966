// KEASL's edge library and edge timing, compiled from the plugin's sources: the lower bound the
// search prunes with never exceeds the cost it charges, forwards, in reverse and turning in place.
#include "edge_library.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tseasl::keasl {
namespace {

/// The Warthog's library with reverse and turns in place, at 0.2 m, and what it is built from.
struct SkidSteerLibrary {
  ControlSet controls = [] {
    ControlSetOptions options;
    options.reverse = true;
    options.turn_in_place = true;
    return ControlSet::generate(options);
  }();
  RobotModel robot = RobotModel::warthog();
  AdaptationSet adaptations{{-2, 0, 2}, {0}};
  EdgeLibrary library{controls, adaptations, robot, 0.2};
};

TEST(KeaslEdgeLibrary, MinCostBoundsTheCostFromAnyEntrySpeedOnAnyTerrainForEveryDirection) {
  const SkidSteerLibrary skid;
  const ControlSet& controls = skid.controls;
  const RobotModel& robot = skid.robot;
  const AdaptationSet& adaptations = skid.adaptations;
  const EdgeLibrary& library = skid.library;
  std::mt19937 rng(9);
  CostMap brush = test::emptyMap(80, 80, 0.2);
  for (int j = 0; j < brush.height(); ++j) {
    for (int i = 0; i < brush.width(); ++i) brush.set(i, j, static_cast<std::uint8_t>(rng() % 253));
  }
  const LatticeMapData free_ground(std::make_shared<const CostMap>(test::emptyMap(80, 80, 0.2)), robot,
                                   UnknownCellPolicy{});
  const LatticeMapData rough(std::make_shared<const CostMap>(brush), robot, UnknownCellPolicy{});
  TimingScratch scratch;
  int timed = 0;
  for (const LatticeMapData* data : {&free_ground, &rough}) {
    const CostMap& map = data->map();
    const std::uint8_t* centre = map.cells().data() + map.index(40, 40);
    for (int k = 0; k < kNumHeadings; ++k) {
      for (std::size_t p = 0; p < controls.forHeading(k).size(); ++p) {
        for (int a = 0; a < adaptations.size(); ++a) {
          for (int b = 0; b < adaptations.size(); ++b) {
            const AdaptedEdge& e = library.edge(k, p, a, b);
            if (!e.feasible) continue;
            EXPECT_GT(e.min_cost, 0.0F);
            if (e.motion.direction == Direction::kTurnInPlace) {
              // The search charges a turn its duration (it is never timed as a drive).
              EXPECT_LE(e.min_cost, e.motion.turn_duration);
              EXPECT_EQ(e.motion.swath.empty(), false) << "a turn sweeps cells its start pose does not cover";
              continue;
            }
            // Entry speeds up to the direction's limit (backwards, reverse.max_speed).
            const float limit = static_cast<float>(
                e.motion.direction == Direction::kReverse ? robot.reverse.max_speed : robot.max_speed);
            for (const float fraction : {0.0F, 0.15F, 0.5F, 0.7F, 0.95F, 1.0F}) {
              const float v_in = fraction * limit;
              const Timing t =
                  timeMotion(e.motion, centre, map.width(), *data, v_in, static_cast<float>(robot.max_accel),
                             static_cast<float>(robot.max_decel), scratch);
              ASSERT_TRUE(std::isfinite(t.duration));
              // What the search charges: reverse time weighted by its factor.
              const double cost = static_cast<double>(e.motion.cost_factor) * t.duration;
              EXPECT_LE(static_cast<double>(e.min_cost), cost)
                  << "heading " << k << " primitive " << p << " adaptations " << a << "->" << b << " v_in "
                  << v_in;
              ++timed;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(timed, 10000);
}

TEST(KeaslEdgeLibrary, MinCostIsTightForAStraightEdgeAtFullSpeed) {
  const ControlSet controls = ControlSet::generate({});
  const RobotModel robot = RobotModel::warthog();
  const AdaptationSet adaptations({-2, 0, 2}, {0});
  const EdgeLibrary library(controls, adaptations, robot, 0.2);
  const LatticeMapData data(std::make_shared<const CostMap>(test::emptyMap(80, 80, 0.2)), robot,
                            UnknownCellPolicy{});
  const auto& prims = controls.forHeading(0);
  TimingScratch scratch;
  int straight = 0;
  for (std::size_t p = 0; p < prims.size(); ++p) {
    if (prims[p].end_heading != 0 || prims[p].dy != 0) continue;
    const AdaptedEdge& e = library.edge(0, p, adaptations.zero(), adaptations.zero());
    const Timing t =
        timeMotion(e.motion, data.map().cells().data() + data.map().index(40, 40), data.map().width(), data,
                   static_cast<float>(robot.max_speed), static_cast<float>(robot.max_accel),
                   static_cast<float>(robot.max_decel), scratch);
    EXPECT_NEAR(static_cast<double>(e.min_cost), t.duration, 1e-3 * t.duration);
    EXPECT_NEAR(t.duration, e.motion.length / robot.max_speed, 1e-4);
    ++straight;
  }
  EXPECT_GE(straight, 1);
}

TEST(KeaslEdgeLibrary, TheContactStencilsGiveTheAttitudeOfTheCoreAndGentleGroundIsExactlyFlat) {
  const SkidSteerLibrary skid;
  const ControlSet& controls = skid.controls;
  const RobotModel& robot = skid.robot;
  const AdaptationSet& adaptations = skid.adaptations;
  const EdgeLibrary& library = skid.library;
  // Rolling ground: gentle in the west, steep in the east.
  CostMap map = test::emptyMap(200, 100, 0.2);
  std::vector<float> z(map.cells().size());
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const Vec2 c = map.cellCenter(i, j);
      const double amplitude = c.x() < 20.0 ? 0.15 : 1.2;
      z[map.index(i, j)] =
          static_cast<float>(300.0 + amplitude * std::sin(c.x() / 2.3) * std::cos(c.y() / 1.7));
    }
  }
  map.setElevation(std::move(z));
  const TerrainView view(map, robot, true);
  const CollisionChecker truth(std::make_shared<const CostMap>(map), robot, UnknownCellPolicy{}, true);
  int gentle = 0, steep = 0;
  for (const int ci : {40, 150}) {
    const int cj = 50;
    const Vec2 origin = map.cellCenter(ci, cj);
    for (int k = 0; k < kNumHeadings; ++k) {
      for (std::size_t p = 0; p < controls.forHeading(k).size(); ++p) {
        const AdaptedEdge& e = library.edge(k, p, adaptations.zero(), adaptations.zero());
        if (!e.feasible) continue;
        ASSERT_EQ(e.contacts.poses.size() + 1, e.motion.poses.size());
        const bool is_gentle = view.gentle(e.contacts, ci, cj);
        (is_gentle ? gentle : steep) += 1;
        for (std::size_t q = 0; q < e.contacts.poses.size(); ++q) {
          const Pose2& rel = e.motion.poses[q + 1].pose;
          const Pose2 pose{origin.x() + rel.x, origin.y() + rel.y, rel.yaw};
          const double use = truth.attitudeUseAt(pose);
          const auto limits = view.at(e.contacts.poses[q], ci, cj, view.inside(e.contacts, ci, cj), false);
          // The stencil's answer is the core's (up to float rounding of the fractions).
          EXPECT_EQ(limits.feasible, use <= TerrainView::kUseMargin) << use;
          if (limits.feasible && use > robot.terrain.speed_knee) {
            EXPECT_NEAR(limits.cap, speedCapForAttitudeUse(use, robot), 1e-3);
          }
          if (is_gentle) {
            EXPECT_LE(use, robot.terrain.speed_knee);
            EXPECT_EQ(limits.cap, static_cast<float>(robot.max_speed));
            EXPECT_EQ(limits.accel, static_cast<float>(robot.max_accel));
            EXPECT_EQ(limits.decel, static_cast<float>(robot.max_decel));
          }
        }
      }
    }
  }
  EXPECT_GT(gentle, 20);
  EXPECT_GT(steep, 20);
}

TEST(KeaslEdgeLibrary, GivingUpStopsOnlyEdgesThatWouldHaveComeOutLonger) {
  const SkidSteerLibrary skid;
  const RobotModel& robot = skid.robot;
  const AdaptationSet& adaptations = skid.adaptations;
  // Brush of random costs on rolling ground, gentle in the west and steep in the east.
  std::mt19937 rng(4);
  CostMap map = test::emptyMap(200, 100, 0.2);
  std::vector<float> z(map.cells().size());
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      map.set(i, j, static_cast<std::uint8_t>(rng() % 200));
      const Vec2 c = map.cellCenter(i, j);
      const double amplitude = c.x() < 20.0 ? 0.15 : 1.2;
      z[map.index(i, j)] =
          static_cast<float>(300.0 + amplitude * std::sin(c.x() / 2.3) * std::cos(c.y() / 1.7));
    }
  }
  map.setElevation(std::move(z));
  const LatticeMapData data(std::make_shared<const CostMap>(map), robot, UnknownCellPolicy{});
  const TerrainView view(map, robot, true);
  TimingScratch scratch;
  int compared = 0, gave_up = 0;
  for (const int ci : {40, 150}) {
    const int cj = 50;
    const std::uint8_t* cells = map.cells().data() + map.index(ci, cj);
    for (int k = 0; k < kNumHeadings; ++k) {
      for (std::size_t p = 0; p < skid.controls.forHeading(k).size(); ++p) {
        for (int a = 0; a < adaptations.size(); ++a) {
          for (int b = 0; b < adaptations.size(); ++b) {
            const AdaptedEdge& e = skid.library.edge(k, p, a, b);
            if (!e.feasible || e.motion.direction == Direction::kTurnInPlace) continue;
            const EdgeGround ground{&view, &e.contacts, ci, cj};
            for (const float v_in : {0.0F, 0.6F, 1.2F, 2.5F}) {
              const auto time = [&](const GiveUp* give_up) {
                return timeMotion(e.motion, cells, map.width(), data, v_in,
                                  static_cast<float>(robot.max_accel), static_cast<float>(robot.max_decel),
                                  scratch, &ground, give_up);
              };
              const Timing full = time(nullptr);
              ASSERT_FALSE(full.gave_up);
              const double reference = std::isfinite(full.duration) ? full.duration : e.motion.length;
              for (const double fraction : {0.0, 0.3, 0.6, 0.9, 0.99, 1.0, 1.01, 2.0}) {
                const GiveUp give_up{e.rest_time.data(), fraction * reference};
                const Timing t = time(&give_up);
                if (t.gave_up) {
                  ++gave_up;
                  EXPECT_FALSE(std::isfinite(t.duration));
                  // It would have lasted at least what it gave up at.
                  EXPECT_GE(full.duration, give_up.above) << "heading " << k << " primitive " << p;
                } else {
                  // Otherwise exactly the timing without it.
                  EXPECT_EQ(t.duration, full.duration);
                  EXPECT_EQ(t.v_end, full.v_end);
                }
                ++compared;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 10000);
  // Most edges asked to give up well below their duration do.
  EXPECT_GT(gave_up, compared / 4);
}

}  // namespace
}  // namespace tseasl::keasl
