#include "edge_library.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/core/spiral.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tseasl::keasl {

AdaptationSet::AdaptationSet(const std::vector<int>& lateral_cells,
                             const std::vector<int>& longitudinal_cells) {
  for (const int lon : longitudinal_cells) {
    for (const int lat : lateral_cells) {
      if (lat == 0 && lon == 0) zero_ = static_cast<int>(lateral_.size());
      lateral_.push_back(lat);
      longitudinal_.push_back(lon);
    }
  }
  for (int k = 0; k < kNumHeadings; ++k) {
    const double th = HeadingSet::angle(k);
    const CellIndex fwd{static_cast<int>(std::lround(std::cos(th))),
                        static_cast<int>(std::lround(std::sin(th)))};
    const CellIndex left{static_cast<int>(std::lround(-std::sin(th))),
                         static_cast<int>(std::lround(std::cos(th)))};
    for (std::size_t a = 0; a < lateral_.size(); ++a) {
      offsets_[static_cast<std::size_t>(k)].push_back(
          {lateral_[a] * left.i + longitudinal_[a] * fwd.i, lateral_[a] * left.j + longitudinal_[a] * fwd.j});
    }
  }
}

std::vector<Primitive::Sample> connect(const Pose2& start_pose, const Pose2& end_pose, double max_curvature,
                                       double resolution, double* length, bool reverse) {
  if (reverse) {
    // Backwards the robot travels opposite to its heading: the same curve along the way it goes.
    const double pi = std::numbers::pi;
    auto out = connect({start_pose.x, start_pose.y, normalizeAngle(start_pose.yaw + pi)},
                       {end_pose.x, end_pose.y, normalizeAngle(end_pose.yaw + pi)}, max_curvature, resolution,
                       length, false);
    for (auto& p : out) p.pose.yaw = normalizeAngle(p.pose.yaw + pi);
    if (!out.empty()) out.back().pose.yaw = normalizeAngle(end_pose.yaw);
    return out;
  }
  const Pose2& start = start_pose;
  const Pose2& end = end_pose;
  const double c = std::cos(start.yaw);
  const double s = std::sin(start.yaw);
  const double ex = end.x - start.x;
  const double ey = end.y - start.y;
  const double lx = c * ex + s * ey;
  const double ly = -s * ex + c * ey;
  const double dist = std::hypot(lx, ly);
  const auto spiral = solveSpiral(lx, ly, normalizeAngle(end.yaw - start.yaw));
  if (!spiral || spiral->sf > 1.5 * dist + 1e-9) return {};
  for (int k = 0; k <= 64; ++k) {
    if (std::abs(spiral->curvature(spiral->sf * k / 64.0)) > max_curvature + 1e-9) return {};
  }
  const int count = std::max(1, static_cast<int>(std::ceil(spiral->sf / (resolution * 0.5))));
  std::vector<Primitive::Sample> out;
  out.reserve(static_cast<std::size_t>(count) + 1);
  for (const auto& sp : spiral->sample(count)) {
    out.push_back({{start.x + c * sp.pose.x - s * sp.pose.y, start.y + s * sp.pose.x + c * sp.pose.y,
                    normalizeAngle(start.yaw + sp.pose.yaw)},
                   sp.kappa,
                   sp.s});
  }
  if ((out.back().pose.position() - end.position()).norm() > 1e-5) return {};
  out.back().pose = {end.x, end.y, normalizeAngle(end.yaw)};
  *length = spiral->sf;
  return out;
}

MotionContacts contactStencils(const std::vector<Primitive::Sample>& poses, const RobotModel& robot,
                               double resolution) {
  MotionContacts out;
  const auto contacts = contactPoints(robot);
  bool first = true;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const Pose2& p = poses[k].pose;
    const double c = std::cos(p.yaw);
    const double s = std::sin(p.yaw);
    ContactStencil st{};
    for (std::size_t w = 0; w < 4; ++w) {
      // In cell units from the start cell's centre: cell centres sit on whole numbers.
      const double u = (p.x + c * contacts[w].x() - s * contacts[w].y()) / resolution;
      const double v = (p.y + s * contacts[w].x() + c * contacts[w].y()) / resolution;
      const double i0 = std::floor(u);
      const double j0 = std::floor(v);
      st.di[w] = static_cast<std::int16_t>(i0);
      st.dj[w] = static_cast<std::int16_t>(j0);
      st.fu[w] = static_cast<float>(u - i0);
      st.fv[w] = static_cast<float>(v - j0);
      const int lo_i = st.di[w], lo_j = st.dj[w];
      if (first) {
        out.min_di = out.max_di = lo_i;
        out.min_dj = out.max_dj = lo_j;
        first = false;
      }
      out.min_di = std::min(out.min_di, lo_i);
      out.max_di = std::max(out.max_di, lo_i + 1);
      out.min_dj = std::min(out.min_dj, lo_j);
      out.max_dj = std::max(out.max_dj, lo_j + 1);
    }
    out.poses.push_back(st);
  }
  return out;
}

TerrainView::TerrainView(const CostMap& map, const RobotModel& robot, bool active)
    : active_(active && map.hasElevation()),
      z_(map.hasElevation() ? map.elevation().data() : nullptr),
      width_(map.width()),
      height_(map.height()),
      inv_wheelbase2_(1.0 / (2.0 * robot.terrain.wheelbase)),
      inv_track2_(1.0 / (2.0 * robot.terrain.track)),
      limits_(robot),
      robot_(robot) {
  if (!active_) return;
  knee2_ = robot_.terrain.speed_knee * robot_.terrain.speed_knee;
  inv_sin_max_roll2_ = 1.0 / (limits_.sin_max_roll * limits_.sin_max_roll);
  inv_tan_max_pitch2_ = 1.0 / (limits_.tan_max_pitch * limits_.tan_max_pitch);
  // Within the feasible range (|grade| < 1 / traction) the acceleration only falls as the climb
  // steepens, and the braking as the descent does: each threshold by bisection.
  const auto threshold = [&](const auto& unchanged) {
    if (!unchanged(0.0)) return -1.0;  // changed even on the flat: always the formula
    double lo = 0.0;
    double hi = 1.0;
    if (unchanged(hi)) return hi;  // beyond any feasible pitch
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (unchanged(mid) ? lo : hi) = mid;
    }
    return lo - 1e-9;
  };
  accel_free_grade_ =
      threshold([&](double g) { return slopeLimitsOfGrade(g, robot_).accel >= robot_.max_accel; });
  decel_free_grade_ =
      threshold([&](double g) { return slopeLimitsOfGrade(-g, robot_).decel >= robot_.max_decel; });
  // The patches, elevations from the mean of the known ones.
  double sum = 0.0;
  std::size_t known = 0;
  for (std::size_t c = 0; c < static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_); ++c) {
    if (std::isfinite(z_[c])) {
      sum += static_cast<double>(z_[c]);
      ++known;
    }
  }
  z_ref_ = known > 0 ? sum / static_cast<double>(known) : 0.0;
  constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
  patches_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_),
                  Float4{kNaNf, 0.0F, 0.0F, 0.0F});
  for (int j = 0; j + 1 < height_; ++j) {
    for (int i = 0; i + 1 < width_; ++i) {
      const float* p = z_ + static_cast<std::ptrdiff_t>(j) * width_ + i;
      const double z00 = p[0], z10 = p[1], z01 = p[width_], z11 = p[width_ + 1];
      if (!(std::isfinite(z00) && std::isfinite(z10) && std::isfinite(z01) && std::isfinite(z11))) continue;
      patches_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(i)] =
          Float4{static_cast<float>(z00 - z_ref_), static_cast<float>(z10 - z00),
                 static_cast<float>(z01 - z00), static_cast<float>((z11 - z10) - (z01 - z00))};
    }
  }
  // The steepest grade g0 at which nothing changes: every contact plane's slopes b and c are at
  // most the ground's steepest gradient G under the contacts, so with G <= g0 the use is at most
  // speed_knee and gravity leaves the acceleration and braking limits as they are.
  const auto unchanged = [&](double grade) {
    // Climbing at `grade` leaves the acceleration, descending it the braking, as on the flat.
    return slopeLimitsOfGrade(grade, robot_).accel >= robot_.max_accel &&
           slopeLimitsOfGrade(-grade, robot_).decel >= robot_.max_decel;
  };
  double g0 = robot_.terrain.speed_knee * std::min(limits_.sin_max_roll, limits_.tan_max_pitch);
  for (int k = 0; k < 200 && g0 > 0.0 && !unchanged(g0); ++k) g0 *= 0.95;
  // A tile is steep when one of its cells rises to its right or upper neighbour by more than
  // g0 r / sqrt(2) (then |grad z| <= sqrt(dx^2 + dy^2) / r could exceed g0 there).
  const double r = map.resolution();
  const double rise = g0 * r / std::numbers::sqrt2;
  tiles_w_ = (width_ + kTile - 1) / kTile;
  tiles_h_ = (height_ + kTile - 1) / kTile;
  steep_.assign(static_cast<std::size_t>(tiles_w_) * static_cast<std::size_t>(tiles_h_), 0);
  const auto z = [&](int a, int b) {
    return static_cast<double>(z_[static_cast<std::ptrdiff_t>(b) * width_ + a]);
  };
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) {
      const double here = z(i, j);
      double d = 0.0;
      if (i + 1 < width_) d = std::max(d, std::abs(z(i + 1, j) - here));
      if (j + 1 < height_) d = std::max(d, std::abs(z(i, j + 1) - here));
      // Unknown elevation sets no limit (the stencil answers "unknown"), so NaN rises do not count.
      if (d > rise)
        steep_[static_cast<std::size_t>(j / kTile) * static_cast<std::size_t>(tiles_w_) +
               static_cast<std::size_t>(i / kTile)] = 1;
    }
  }
}

bool TerrainView::gentle(const MotionContacts& c, int i, int j) const {
  if (!active_) return true;
  const int ti0 = std::max(0, (i + c.min_di) / kTile);
  const int tj0 = std::max(0, (j + c.min_dj) / kTile);
  const int ti1 = std::min(tiles_w_ - 1, std::max(0, i + c.max_di) / kTile);
  const int tj1 = std::min(tiles_h_ - 1, std::max(0, j + c.max_dj) / kTile);
  for (int tj = tj0; tj <= tj1; ++tj) {
    const std::uint8_t* row = steep_.data() + static_cast<std::ptrdiff_t>(tj) * tiles_w_;
    for (int ti = ti0; ti <= ti1; ++ti) {
      if (row[ti] != 0) return false;
    }
  }
  return true;
}

TerrainView::Limits TerrainView::at(const ContactStencil& st, int i, int j, bool inside, bool reverse,
                                    double limit) const {
  const Limits unknown{true, static_cast<float>(robot_.max_speed), static_cast<float>(robot_.max_accel),
                       static_cast<float>(robot_.max_decel)};
  if (!active_) return unknown;
  // The least-squares plane through the contacts (terrain.hpp): b along the body's x, c along y,
  // from the front-left, front-right, rear-left and rear-right elevations.
  double b;
  double c;
  if (inside) {
    // Each contact's elevation is its patch weighed by (1, fu, fv, fu fv), summed: the sums and
    // differences the plane needs are taken across the four contacts first, so each of b and c
    // costs one horizontal sum.
    // (The weights are made here rather than stored: the stencils stay 32 bytes a pose, and the
    // search reads many.)
    const auto patch = [&](std::size_t w) {
      return patches_[static_cast<std::size_t>(j + st.dj[w]) * static_cast<std::size_t>(width_) +
                      static_cast<std::size_t>(i + st.di[w])] *
             Float4{1.0F, st.fu[w], st.fv[w], st.fu[w] * st.fv[w]};
    };
    const Float4 fl = patch(0);
    const Float4 fr = patch(1);
    const Float4 rl = patch(2);
    const Float4 rr = patch(3);
    const Float4 along = (fl + fr) - (rl + rr);
    const Float4 across = (fl - fr) + (rl - rr);
    b = (static_cast<double>(along[0]) + static_cast<double>(along[1]) + static_cast<double>(along[2]) +
         static_cast<double>(along[3])) *
        inv_wheelbase2_;
    c = (static_cast<double>(across[0]) + static_cast<double>(across[1]) + static_cast<double>(across[2]) +
         static_cast<double>(across[3])) *
        inv_track2_;
  } else {
    std::array<double, 4> z{};
    for (std::size_t w = 0; w < 4; ++w) {
      const int ci = i + st.di[w];
      const int cj = j + st.dj[w];
      const auto cell = [&](int a, int bb) {
        return a >= 0 && bb >= 0 && a < width_ && bb < height_
                   ? static_cast<double>(z_[static_cast<std::ptrdiff_t>(bb) * width_ + a])
                   : std::numeric_limits<double>::quiet_NaN();
      };
      const double fu = st.fu[w];
      const double fv = st.fv[w];
      z[w] = (1.0 - fv) * ((1.0 - fu) * cell(ci, cj) + fu * cell(ci + 1, cj)) +
             fv * ((1.0 - fu) * cell(ci, cj + 1) + fu * cell(ci + 1, cj + 1));
    }
    b = ((z[0] + z[1]) - (z[2] + z[3])) * inv_wheelbase2_;
    c = ((z[0] + z[2]) - (z[1] + z[3])) * inv_track2_;
  }
  // An unknown elevation under a contact makes both NaN.
  if (!(std::isfinite(b) && std::isfinite(c))) return unknown;
  // attitudeUseOfPlane, compared squared first: below the knee the cap is max_speed whatever the
  // use, so most poses need no square root.
  const double b2 = b * b;
  const double c2 = c * c;
  Limits out = unknown;
  if (c2 * inv_sin_max_roll2_ > knee2_ * (1.0 + b2 + c2) || b2 * inv_tan_max_pitch2_ > knee2_) {
    const double use = attitudeUseOfPlane(b, c, limits_);
    if (use > limit) return {false, 0.0F, 0.0F, 0.0F};
    out.cap = static_cast<float>(speedCapForAttitudeUse(std::min(use, 1.0), robot_));
    out.beyond = use > 1.0 + kLeaveSlack;
  }
  // Gravity along the way of travel: the ground rises ahead (b > 0) when driving forwards.
  const double grade = reverse ? -b : b;
  if (grade > accel_free_grade_ || grade < -decel_free_grade_) {
    const SlopeLimits slope = slopeLimitsOfGrade(grade, robot_);
    out.accel = static_cast<float>(slope.accel);
    out.decel = static_cast<float>(slope.decel);
  }
  return out;
}

bool TerrainView::allFeasible(const MotionContacts& c, int i, int j) const {
  if (!active_ || gentle(c, i, j)) return true;
  const bool in = inside(c, i, j);
  return std::all_of(c.poses.begin(), c.poses.end(),
                     [&](const ContactStencil& st) { return at(st, i, j, in, false).feasible; });
}

namespace {
/// The least duration the search's timing (samples taken in pairs, each pair at the lower cap of
/// its two) can give a motion: a pair of length ds with cap c, entered at v <= max_speed and left
/// at <= c, lasts at least 2 ds / (max_speed + c); terrain only lowers c. Shaved by 1e-4 against
/// float rounding, so it never exceeds the timed duration.
float minCost(const Motion& m, float max_speed) {
  if (m.direction == Direction::kTurnInPlace) return m.turn_duration * (1.0F - 1e-4F);
  const std::size_t n = m.samples.size();
  float t = 0.0F;
  for (std::size_t k = 0; 2 * k < n; ++k) {
    float cap = m.samples[2 * k].curvature_cap;
    float ds = m.samples[2 * k].ds;
    if (2 * k + 1 < n) {
      cap = std::min(cap, m.samples[2 * k + 1].curvature_cap);
      ds += m.samples[2 * k + 1].ds;
    }
    t += 2.0F * ds / (max_speed + std::min(cap, max_speed));
  }
  return m.cost_factor * t * (1.0F - 1e-4F);
}
}  // namespace

EdgeLibrary::EdgeLibrary(const ControlSet& controls, const AdaptationSet& adaptations,
                         const RobotModel& robot, double resolution)
    : controls_(controls),
      adaptations_(adaptations),
      resolution_(resolution),
      cells_per_step_(tseasl::cellsPerLatticeStep(controls.options().lattice_spacing, resolution)) {
  if (auto problem = latticeStepProblem(controls.options().lattice_spacing, resolution); !problem.empty())
    throw Error(problem);
  const double spacing = controls.options().lattice_spacing;
  const int n = adaptations_.size();
  for (int k = 0; k < kNumHeadings; ++k) {
    start_footprint_[static_cast<std::size_t>(k)] =
        footprintCells(robot.footprint, {0.0, 0.0, HeadingSet::angle(k)}, resolution);
    auto& list = by_heading_[static_cast<std::size_t>(k)];
    const auto& prims = controls.forHeading(k);
    list.resize(prims.size() * static_cast<std::size_t>(n * n));
    for (std::size_t p = 0; p < prims.size(); ++p) {
      const Primitive& prim = prims[p];
      for (int a = 0; a < n; ++a) {
        const CellIndex oa = adaptations_.offset(k, a);
        const Pose2 start{oa.i * resolution, oa.j * resolution, HeadingSet::angle(k)};
        for (int b = 0; b < n; ++b) {
          const CellIndex ob = adaptations_.offset(prim.end_heading, b);
          const Pose2 end{prim.dx * spacing + ob.i * resolution, prim.dy * spacing + ob.j * resolution,
                          HeadingSet::angle(prim.end_heading)};
          AdaptedEdge& e = list[(p * static_cast<std::size_t>(n) + static_cast<std::size_t>(a)) *
                                    static_cast<std::size_t>(n) +
                                static_cast<std::size_t>(b)];
          double len = 0.0;
          std::vector<Primitive::Sample> poses;
          if (prim.direction == Direction::kTurnInPlace) {
            // A turn in place stays where it is: only between adaptations at the same position.
            if (oa.i != ob.i || oa.j != ob.j) continue;
            poses = prim.sample(sampleCount(prim, robot, resolution), spacing);
            for (auto& q : poses) {
              q.pose.x += start.x;
              q.pose.y += start.y;
            }
          } else if (a == adaptations_.zero() && b == adaptations_.zero()) {
            poses = prim.sample(sampleCount(prim, robot, resolution), spacing);
            len = prim.length;
          } else {
            poses = connect(start, end, robot.maxCurvature(), resolution, &len,
                            prim.direction == Direction::kReverse);
          }
          if (poses.empty()) continue;
          e.contacts = contactStencils(poses, robot, resolution);
          e.motion = makeMotion(std::move(poses), len, robot, resolution, prim.direction);
          e.motion.end_heading = prim.end_heading;
          e.motion.dx = prim.dx;
          e.motion.dy = prim.dy;
          e.motion.end_di = prim.dx * cells_per_step_ + ob.i;
          e.motion.end_dj = prim.dy * cells_per_step_ + ob.j;
          e.rest_time = restTimeBounds(e.motion);
          e.min_cost = minCost(
              e.motion, static_cast<float>(prim.direction == Direction::kReverse ? robot.reverse.max_speed
                                                                                 : robot.max_speed));
          e.feasible = true;
        }
      }
    }
  }
  for (int k = 0; k < kNumHeadings; ++k) {
    const auto& list = by_heading_[static_cast<std::size_t>(k)];
    auto& heads = heads_[static_cast<std::size_t>(k)];
    auto& offsets = head_offsets_[static_cast<std::size_t>(k)];
    offsets.push_back(0);
    for (std::size_t slot = 0; slot * static_cast<std::size_t>(n) < list.size(); ++slot) {
      for (int b = 0; b < n; ++b) {
        const AdaptedEdge& e = list[slot * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)];
        if (e.feasible) heads.push_back({e.min_cost, e.motion.free_cost, b});
      }
      offsets.push_back(heads.size());
    }
    edges_per_state_ = std::max(edges_per_state_, list.size() / static_cast<std::size_t>(n));
    for (const AdaptedEdge& e : list) reach_cells_ = std::max(reach_cells_, e.motion.reachCells());
  }
}

std::size_t EdgeLibrary::edgeCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) n += v.size();
  return n;
}

std::size_t EdgeLibrary::feasibleCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) {
    for (const auto& e : v) n += e.feasible ? 1 : 0;
  }
  return n;
}

std::size_t EdgeLibrary::swathCellCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) {
    for (const auto& e : v) n += e.motion.swath.size();
  }
  return n;
}

std::vector<float> restTimeBounds(const Motion& m) {
  const std::size_t n = m.samples.size();
  const std::size_t steps = (n + 1) / 2;
  std::vector<float> rest(steps + 1, 0.0F);
  if (m.direction == Direction::kTurnInPlace) return rest;
  // Step k's cap as timeMotion's pair has it, before terrain: the lower curvature cap of the two.
  const auto cap = [&](std::size_t k) {
    float c = m.samples[2 * k].curvature_cap;
    if (2 * k + 1 < n) c = std::min(c, m.samples[2 * k + 1].curvature_cap);
    return c;
  };
  const auto length = [&](std::size_t k) {
    return 2 * k + 1 < n ? m.samples[2 * k].ds + m.samples[2 * k + 1].ds : m.samples[2 * k].ds;
  };
  // Step k (k >= 1) starts at v[k] <= cap(k - 1) and ends at v[k + 1] <= cap(k), whatever the
  // entry speed, so it lasts at least 2 ds / (cap(k - 1) + cap(k)).
  double sum = 0.0;
  for (std::size_t k = steps; k-- > 1;) {
    sum += 2.0 * static_cast<double>(length(k)) /
           (static_cast<double>(cap(k - 1)) + static_cast<double>(cap(k)));
    rest[k] = static_cast<float>(sum * (1.0 - 1e-4));
  }
  rest[0] = rest[steps > 1 ? 1 : 0];  // the first step's own time is not bounded (any entry speed)
  return rest;
}

Timing timeMotion(const Motion& m, const std::uint8_t* cells, std::ptrdiff_t width,
                  const LatticeMapData& data, float v_in, float accel, float decel, TimingScratch& scratch,
                  const EdgeGround* ground, const GiveUp* give_up) {
  const std::size_t n = m.samples.size();
  const std::size_t steps = (n + 1) / 2;
  auto& v = scratch.v;
  auto& ds = scratch.ds;
  v.resize(steps + 1);
  ds.resize(steps);
  v[0] = v_in;
  const bool on_ground = ground != nullptr && ground->view->active() &&
                         !ground->view->gentle(*ground->contacts, ground->i, ground->j);
  const bool inside = on_ground && ground->view->inside(*ground->contacts, ground->i, ground->j);
  const bool reverse = m.direction == Direction::kReverse;
  if (on_ground) scratch.decel.resize(steps);
  // Giving up a hair above the caller's duration keeps float and double rounding on its side.
  const bool may_give_up = give_up != nullptr && !std::isinf(give_up->above);
  const float* rest = may_give_up ? give_up->rest : nullptr;
  const double give_up_above = may_give_up ? give_up->above + 1e-5 * std::abs(give_up->above) + 1e-6 : 0.0;
  // An edge from beyond the limits holds its leading poses to the exit's allowance.
  bool leaving = on_ground && ground->leaving_allowance > 0.0;
  // The ground at sample s (its pose is s + 1): lowers the cap and the step's acceleration and
  // braking; false when the pose is beyond the attitude limits.
  const auto groundAt = [&](std::size_t s, float& cap, float& step_accel, float& step_decel) {
    const TerrainView::Limits g = ground->view->at(
        ground->contacts->poses[s], ground->i, ground->j, inside, reverse,
        leaving ? ground->leaving_allowance - TerrainView::kLeaveSlack : TerrainView::kUseMargin);
    leaving = leaving && g.beyond;
    cap = std::min(cap, g.cap);
    step_accel = std::min(step_accel, g.accel);
    step_decel = std::min(step_decel, g.decel);
    return g.feasible;
  };
  bool braked = false;  // a cap below the speed reached: the backward pass has work to do
  float t = 0.0F;
  for (std::size_t k = 0; k < steps; ++k) {
    const auto& a = m.samples[2 * k];
    float cap = std::min(a.curvature_cap, data.terrainSpeed(cells[a.di + a.dj * width]));
    float step = a.ds;
    float step_accel = accel;
    float step_decel = decel;
    if (on_ground && !groundAt(2 * k, cap, step_accel, step_decel)) {
      return {std::numeric_limits<double>::infinity(), 0.0F};
    }
    if (2 * k + 1 < n) {
      const auto& b = m.samples[2 * k + 1];
      cap = std::min(cap, std::min(b.curvature_cap, data.terrainSpeed(cells[b.di + b.dj * width])));
      step += b.ds;
      if (on_ground && !groundAt(2 * k + 1, cap, step_accel, step_decel)) {
        return {std::numeric_limits<double>::infinity(), 0.0F};
      }
    }
    ds[k] = step;
    if (on_ground) scratch.decel[k] = step_decel;
    if (v[k] >= cap) {  // cruising at or above the cap: no square root needed
      braked = braked || v[k] > cap;
      v[k + 1] = cap;
    } else {
      v[k + 1] = std::min(cap, std::sqrt(v[k] * v[k] + 2.0F * step_accel * step));
    }
    t += 2.0F * step / (v[k] + v[k + 1]);
    // The steps timed only get slower in the backward pass, and the rest last at least rest[k + 1].
    if (may_give_up && static_cast<double>(t) + static_cast<double>(rest[k + 1]) > give_up_above)
      return {std::numeric_limits<double>::infinity(), 0.0F, true};
  }
  if (braked) {
    for (std::size_t k = steps; k-- > 0;) {
      const float d = on_ground ? scratch.decel[k] : decel;
      v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0F * d * ds[k]));
    }
    t = 0.0F;
    for (std::size_t k = 0; k < steps; ++k) t += 2.0F * ds[k] / (v[k] + v[k + 1]);
  }
  // A zero cap (lethal terrain) makes a sum of speeds zero and t infinite; an edge from beyond the
  // limits that does not get back within them leads nowhere.
  if (!std::isfinite(t) || leaving) return {std::numeric_limits<double>::infinity(), 0.0F};
  return {static_cast<double>(t), v[steps]};
}

}  // namespace tseasl::keasl
