// Heading set, spirals, control-set generation and swaths: property tests.
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/core/spiral.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace tseasl {
namespace {

TEST(HeadingSet, DirectionsAreGridVectors) {
  std::set<std::pair<int, int>> seen;
  for (int k = 0; k < kNumHeadings; ++k) {
    const auto v = HeadingSet::vector(k);
    seen.insert({v[0], v[1]});
    EXPECT_NEAR(HeadingSet::angle(k), std::atan2(v[1], v[0]), 1e-12);
    EXPECT_EQ(HeadingSet::nearest(HeadingSet::angle(k) + 0.01), k);
    EXPECT_EQ(HeadingSet::exact(HeadingSet::angle(k)), k);
  }
  EXPECT_EQ(seen.size(), 16U);
  EXPECT_EQ(HeadingSet::vector(1), (std::array<int, 2>{2, 1}));
  EXPECT_EQ(HeadingSet::vector(5), (std::array<int, 2>{-1, 2}));
}

TEST(Spiral, SolvesBoundaryValueProblems) {
  for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
           {3, 1, 0.4636}, {4, 0, 0}, {2, 2, 1.5708}, {5, -2, -0.5}}) {
    const auto sp = solveSpiral(x, y, yaw);
    ASSERT_TRUE(sp.has_value()) << x << "," << y;
    const Pose2 end = sp->pose(sp->sf, 128);
    EXPECT_NEAR(end.x, x, 1e-6);
    EXPECT_NEAR(end.y, y, 1e-6);
    EXPECT_NEAR(normalizeAngle(end.yaw - yaw), 0.0, 1e-6);
    EXPECT_NEAR(sp->curvature(0.0), 0.0, 1e-12);
    EXPECT_NEAR(sp->curvature(sp->sf), 0.0, 1e-9);
  }
}

TEST(Spiral, NewtonConvergesOnRandomTargetsAndTheCurveEndsWhereAsked) {
  // Targets of the kind KEASL's online edges ask for: 0.5 to 6 m ahead, up to 3 m aside, headings
  // within 1.2 rad, starting and ending on curvature. A wrong Jacobian shows as failures here.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ahead(0.5, 6.0), aside(-3.0, 3.0), turn(-1.2, 1.2), bend(-0.3, 0.3);
  int asked = 0, solved = 0;
  for (int n = 0; n < 400; ++n) {
    const double x = ahead(rng), y = aside(rng) * std::min(1.0, x / 3.0), yaw = turn(rng);
    const double k0 = bend(rng), kf = bend(rng);
    ++asked;
    const auto sp = solveSpiral(x, y, yaw, k0, kf);
    if (!sp) continue;
    ++solved;
    const Pose2 end = sp->pose(sp->sf);
    EXPECT_NEAR(end.x, x, 1e-7);
    EXPECT_NEAR(end.y, y, 1e-7);
    EXPECT_NEAR(normalizeAngle(end.yaw - yaw), 0.0, 1e-7);
    EXPECT_NEAR(sp->curvature(0.0), k0, 1e-12);
    EXPECT_NEAR(sp->curvature(sp->sf), kf, 1e-9);
  }
  EXPECT_GE(solved, asked * 95 / 100);
}

TEST(Spiral, TheResidualsJacobianIsItsDerivative) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> knot(-0.4, 0.4), length(0.5, 6.0);
  for (int n = 0; n < 50; ++n) {
    CubicSpiral sp;
    sp.k0 = knot(rng);
    sp.p1 = knot(rng);
    sp.p2 = knot(rng);
    sp.kf = knot(rng);
    sp.sf = length(rng);
    const SpiralResidual at = spiralResidual(sp, 2.0, 1.0, 0.3);
    const Pose2 end = sp.pose(sp.sf);
    EXPECT_NEAR(at.r[0], end.x - 2.0, 1e-12);
    EXPECT_NEAR(at.r[1], end.y - 1.0, 1e-12);
    EXPECT_NEAR(at.r[2], normalizeAngle(end.yaw - 0.3), 1e-12);
    for (int col = 0; col < 3; ++col) {
      // Central differences of the same integration.
      constexpr double kH = 1e-5;
      CubicSpiral up = sp, down = sp;
      double* u = col == 0 ? &up.p1 : (col == 1 ? &up.p2 : &up.sf);
      double* d = col == 0 ? &down.p1 : (col == 1 ? &down.p2 : &down.sf);
      *u += kH;
      *d -= kH;
      const SpiralResidual a = spiralResidual(up, 2.0, 1.0, 0.3);
      const SpiralResidual b = spiralResidual(down, 2.0, 1.0, 0.3);
      for (int row = 0; row < 3; ++row) {
        const auto r = static_cast<std::size_t>(row);
        const double numeric = (row == 2 ? normalizeAngle(a.r[r] - b.r[r]) : a.r[r] - b.r[r]) / (2.0 * kH);
        EXPECT_NEAR(at.jacobian[r][static_cast<std::size_t>(col)], numeric, 1e-6)
            << "row " << row << " col " << col;
      }
    }
  }
}

class ControlSetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ControlSetOptions o;
    o.lattice_spacing = 1.0;
    o.min_turning_radius = 2.0;
    controls_ = new ControlSet(ControlSet::generate(o));
    table_ = new MotionTable(*controls_, RobotModel::warthog(), 0.2);
  }
  static void TearDownTestSuite() {
    delete table_;
    delete controls_;
  }
  static ControlSet* controls_;
  static MotionTable* table_;
};
ControlSet* ControlSetTest::controls_ = nullptr;
MotionTable* ControlSetTest::table_ = nullptr;

TEST_F(ControlSetTest, EveryHeadingHasAStraightMoveAndTurns) {
  for (int k = 0; k < kNumHeadings; ++k) {
    const auto& prims = controls_->forHeading(k);
    ASSERT_GE(prims.size(), 5U) << "heading " << k;
    const auto v = HeadingSet::vector(k);
    bool straight = false;
    bool left = false;
    bool right = false;
    for (const auto& p : prims) {
      EXPECT_EQ(p.start_heading, k);
      straight = straight || (p.dx == v[0] && p.dy == v[1] && p.end_heading == k);
      const int turn = ((p.end_heading - k + 24) % 16) - 8;
      left = left || turn > 0;
      right = right || turn < 0;
    }
    EXPECT_TRUE(straight && left && right) << "heading " << k;
  }
}

TEST_F(ControlSetTest, PrimitivesEndOnLatticeStatesWithinTheCurvatureLimit) {
  for (int k = 0; k < kNumHeadings; ++k) {
    for (const auto& p : controls_->forHeading(k)) {
      const auto samples = p.sample(200, 1.0);  // throws if the end is off the lattice state
      EXPECT_NEAR(samples.front().pose.x, 0.0, 1e-12);
      EXPECT_NEAR(normalizeAngle(samples.front().pose.yaw - HeadingSet::angle(k)), 0.0, 1e-9);
      EXPECT_DOUBLE_EQ(samples.back().pose.x, p.dx * 1.0);
      EXPECT_DOUBLE_EQ(samples.back().pose.y, p.dy * 1.0);
      // The unsnapped penultimate sample is close to the end: the curve really goes there.
      const auto& pen = samples[samples.size() - 2];
      EXPECT_LT(std::hypot(pen.pose.x - p.dx, pen.pose.y - p.dy), p.length / 200 * 1.01);
      for (const auto& s : samples) EXPECT_LE(std::abs(s.kappa), 0.5 + 1e-9);
    }
  }
}

TEST_F(ControlSetTest, SymmetricHeadingsHaveMirroredSets) {
  // Rotation by 90 degrees maps heading k's set onto heading k + 4's.
  for (int k = 0; k < 12; ++k) {
    std::set<std::tuple<int, int, int>> rotated;
    for (const auto& p : controls_->forHeading(k)) rotated.insert({-p.dy, p.dx, (p.end_heading + 4) % 16});
    std::set<std::tuple<int, int, int>> actual;
    for (const auto& p : controls_->forHeading(k + 4)) actual.insert({p.dx, p.dy, p.end_heading});
    EXPECT_EQ(rotated, actual) << "heading " << k;
  }
}

TEST_F(ControlSetTest, NoPrimitiveIsReproducedByTwoShorterOnes) {
  // Spot check of the pruning: the straight double step (2, 0) is not in heading 0's set.
  for (const auto& p : controls_->forHeading(0)) EXPECT_FALSE(p.dx == 2 && p.dy == 0 && p.end_heading == 0);
}

TEST_F(ControlSetTest, SwathsCoverTheFootprintAlongTheMotion) {
  const auto& fp = RobotModel::warthog().footprint;
  for (int k = 0; k < kNumHeadings; ++k) {
    std::set<std::pair<int, int>> start;
    for (const auto& c : table_->startFootprint(k)) start.insert({c.i, c.j});
    for (const auto& m : table_->forHeading(k)) {
      std::set<std::pair<int, int>> swath;
      for (const auto& c : m.swath) swath.insert({c.i, c.j});
      for (const auto& pose : m.poses) {
        for (const auto& c : footprintCells(fp, pose.pose, 0.2)) {
          EXPECT_TRUE(swath.contains({c.i, c.j}) || start.contains({c.i, c.j}))
              << "heading " << k << " cell " << c.i << "," << c.j;
        }
      }
      for (const auto& c : m.swath) EXPECT_FALSE(start.contains({c.i, c.j}));
      EXPECT_EQ(m.end_di, m.dx * 5);
      EXPECT_EQ(m.end_dj, m.dy * 5);
      // Samples are at most half a cell apart.
      for (const auto& s : m.samples) EXPECT_LE(s.ds, 0.1F + 1e-6F);
    }
  }
}

TEST(MotionTable, RejectsASpacingThatIsNotAWholeNumberOfCells) {
  ControlSetOptions o;
  const ControlSet cs = ControlSet::generate(o);
  EXPECT_THROW(MotionTable(cs, RobotModel::warthog(), 0.3), Error);
  EXPECT_EQ(cellsPerLatticeStep(1.0, 0.05), 20);
  EXPECT_EQ(cellsPerLatticeStep(1.0, 0.3), -1);
}

}  // namespace
}  // namespace tseasl
