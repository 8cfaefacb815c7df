#include "plan/actions.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "common/error.h"

namespace semloc::plan {
namespace {

constexpr double kPi = std::numbers::pi;

// One 10 m corridor along +x (2 m wide) with a wall across it at x = 6.
map::Map Corridor(bool with_wall) {
  map::Map m;
  m.name = "corridor";
  m.min = {-1, -2};
  m.max = {11, 2};
  m.symbols = map::DefaultSymbols();
  m.nodes = {{"a", 0, 0}, {"b", 10, 0}};
  m.edges = {{0, 1, 2.0}};
  if (with_wall) m.walls = {{{6, -1.5}, {6, 1.5}, "w0"}};
  m.step_length = 1.0;
  m.BuildIndex();
  return m;
}

TEST(ActionsTest, ForwardThenTheSevenTurnsWithCosts) {
  map::Map m = Corridor(false);
  ActionOptions o;
  o.max_forward_steps = 2;
  o.forward_cost = 0.2;
  o.turn_cost = 0.03;
  std::vector<Action> a = MakeActions(m, o);
  ASSERT_EQ(a.size(), 9u);
  EXPECT_EQ(a[0].name, "forward_1");
  EXPECT_EQ(a[1].name, "forward_2");
  EXPECT_EQ(a[1].steps, 2);
  EXPECT_DOUBLE_EQ(a[1].cost, 0.4);
  const char* turns[] = {"turn_left_front", "turn_left",  "turn_left_rear",  "turn_rear",
                         "turn_right_rear", "turn_right", "turn_right_front"};
  for (int s = 1; s <= 7; ++s) {
    EXPECT_EQ(a[1 + s].name, turns[s - 1]);
    EXPECT_EQ(a[1 + s].kind, Action::Kind::kTurn);
    EXPECT_EQ(a[1 + s].sector, s);
    EXPECT_DOUBLE_EQ(a[1 + s].cost, 0.03);
  }
}

TEST(ActionsTest, BadOptionsAreInputErrors) {
  map::Map m = Corridor(false);
  ActionOptions o;
  o.max_forward_steps = 0;
  EXPECT_THROW(MakeActions(m, o), Error);
  o = {};
  o.turn_cost = -1;
  EXPECT_THROW(MakeActions(m, o), Error);
  o = {};
  o.forward_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MakeActions(m, o), Error);
  m.symbols.bearing.pop_back();
  EXPECT_THROW(MakeActions(m, {}), Error);
}

TEST(ActionsTest, TurnsRotateInPlaceBySectorTimesPiOver4) {
  map::Map m = Corridor(false);
  std::vector<Action> a = MakeActions(m, {});
  const Pose2 start{2, 0.5, 0.3};
  for (const Action& action : a) {
    if (action.kind != Action::Kind::kTurn) continue;
    ActionOutcome out = ApplyAction(m, start, action);
    EXPECT_DOUBLE_EQ(out.pose.x, start.x);
    EXPECT_DOUBLE_EQ(out.pose.y, start.y);
    EXPECT_FALSE(out.blocked);
    EXPECT_NEAR(AngleDiff(out.pose.theta, start.theta), NormalizeAngle(action.sector * kPi / 4),
                1e-12)
        << action.name;
    EXPECT_GT(out.pose.theta, -kPi);
    EXPECT_LE(out.pose.theta, kPi);
  }
  // turn_rear from 3/4 pi wraps to -1/4 pi.
  Action rear = a[3 + 3];
  ASSERT_EQ(rear.name, "turn_rear");
  EXPECT_NEAR(ApplyAction(m, {0, 0, 0.75 * kPi}, rear).pose.theta, -0.25 * kPi, 1e-12);
}

TEST(ActionsTest, ForwardMovesStepLengthTimesK) {
  map::Map m = Corridor(false);
  m.step_length = 1.5;
  std::vector<Action> a = MakeActions(m, {});
  ActionOutcome out = ApplyAction(m, {1, 0.2, 0}, a[1]);  // forward_2
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(out.pose.x, 4.0, 1e-9);
  EXPECT_NEAR(out.pose.y, 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(out.pose.theta, 0);
  // Diagonal heading inside the corridor's width.
  out = ApplyAction(m, {1, -0.5, kPi / 4}, a[0]);
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(out.pose.x, 1 + 1.5 / std::sqrt(2.0), 1e-9);
}

TEST(ActionsTest, ForwardStopsAtTheWall) {
  map::Map m = Corridor(true);
  std::vector<Action> a = MakeActions(m, {});
  ActionOutcome out = ApplyAction(m, {4.5, 0, 0}, a[2]);  // forward_3 would cross x = 6
  EXPECT_TRUE(out.blocked);
  EXPECT_LT(out.pose.x, 6.0);
  EXPECT_GE(out.pose.x, 6.0 - kForwardSample - 1e-9);
  // forward_1 does not reach the wall.
  out = ApplyAction(m, {4.5, 0, 0}, a[0]);
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(out.pose.x, 5.5, 1e-9);
  // Without the wall the same move is free.
  map::Map open = Corridor(false);
  EXPECT_FALSE(ApplyAction(open, {4.5, 0, 0}, a[2]).blocked);
}

TEST(ActionsTest, ForwardStopsWhereTheFreeSpaceEnds) {
  map::Map m = Corridor(false);
  std::vector<Action> a = MakeActions(m, {});
  // Facing across the corridor (free to y = 1).
  ActionOutcome out = ApplyAction(m, {3, 0.2, kPi / 2}, a[0]);
  EXPECT_TRUE(out.blocked);
  EXPECT_LE(out.pose.y, 1.0);
  EXPECT_GE(out.pose.y, 1.0 - kForwardSample - 1e-9);
  EXPECT_DOUBLE_EQ(out.pose.x, 3);
  // At the corridor's end.
  out = ApplyAction(m, {9.5, 0, 0}, a[1]);
  EXPECT_TRUE(out.blocked);
  EXPECT_TRUE(m.InFreeSpace(out.pose.position()));
  // A pose outside the free space does not move.
  out = ApplyAction(m, {3, 1.7, 0}, a[0]);
  EXPECT_TRUE(out.blocked);
  EXPECT_DOUBLE_EQ(out.pose.x, 3);
}

// Corridor mode: a heading within 40 degrees of the corridor's axis is turned
// onto it before the robot drives; further off, the move is the straight one.
TEST(ActionsTest, ForwardAlongTheCorridorTurnsOntoItsAxisFirst) {
  map::Map m = Corridor(false);
  ActionOptions o;
  o.along_corridor = true;
  std::vector<Action> a = MakeActions(m, o);
  ASSERT_TRUE(a[1].along_corridor);
  EXPECT_FALSE(a[3].along_corridor);  // a turn
  ActionOutcome out = ApplyAction(m, {1, 0.5, 0.3}, a[1]);
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(out.pose.x, 3, 1e-12);
  EXPECT_NEAR(out.pose.y, 0.5, 1e-12);
  EXPECT_EQ(out.pose.theta, 0.0);
  out = ApplyAction(m, {5, -0.5, 2.6}, a[1]);  // 31 degrees off -x
  EXPECT_NEAR(out.pose.x, 3, 1e-12);
  EXPECT_NEAR(out.pose.y, -0.5, 1e-12);
  EXPECT_EQ(out.pose.theta, kPi);
  // 69 degrees off the axis: straight along the heading, out of the corridor.
  out = ApplyAction(m, {5, 0, 1.2}, a[1]);
  EXPECT_TRUE(out.blocked);
  EXPECT_EQ(out.pose.theta, 1.2);
  EXPECT_LT(out.pose.y, 1.0);
  // Straight mode from the first pose drives along 0.3 rad.
  ActionOutcome straight = ApplyAction(m, {1, 0.5, 0.3}, MakeActions(m, {})[1]);
  EXPECT_TRUE(straight.blocked);
  EXPECT_EQ(straight.pose.theta, 0.3);
  EXPECT_EQ(ForwardHeading(m, {1, 0.5, 0.3}, false), 0.3);
  EXPECT_EQ(ForwardHeading(m, {1, 0.5, 0.3}, true), 0.0);
  // The tolerance is 40 degrees: 39 degrees off the axis snaps, 42 drives
  // straight (the diagonal after a *_front turn, 45, is not decided by rounding).
  constexpr double kDegree = kPi / 180;
  EXPECT_EQ(ForwardHeading(m, {5, 0, 39 * kDegree}, true), 0.0);
  EXPECT_EQ(ForwardHeading(m, {5, 0, -39 * kDegree}, true), 0.0);
  EXPECT_EQ(ForwardHeading(m, {5, 0, 42 * kDegree}, true), 42 * kDegree);
  EXPECT_EQ(ForwardHeading(m, {5, 0, kPi / 4}, true), kPi / 4);
  // The walk gives every k from the turned pose.
  std::vector<ActionOutcome> walk = ForwardWalk(m, {1, 0.5, 0.3}, 3, true);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(walk[k - 1].pose.x, 1 + k, 1e-12);
    EXPECT_EQ(walk[k - 1].pose.theta, 0.0);
  }
}

TEST(ActionsTest, ForwardWalkAgreesWithApplyActionForEachK) {
  map::Map m = Corridor(true);
  ActionOptions o;
  o.max_forward_steps = 4;
  std::vector<Action> a = MakeActions(m, o);
  for (Pose2 start : {Pose2{1, 0, 0}, Pose2{3.3, -0.4, 0.2}, Pose2{5, 0.5, 2.0}}) {
    std::vector<ActionOutcome> walk = ForwardWalk(m, start, 4);
    ASSERT_EQ(walk.size(), 4u);
    for (int k = 1; k <= 4; ++k) {
      ActionOutcome one = ApplyAction(m, start, a[k - 1]);
      EXPECT_DOUBLE_EQ(walk[k - 1].pose.x, one.pose.x);
      EXPECT_DOUBLE_EQ(walk[k - 1].pose.y, one.pose.y);
      EXPECT_EQ(walk[k - 1].blocked, one.blocked);
    }
  }
}

// The planner's fast path gives ApplyAction's results exactly, on the
// shipped map and on the corridor with a wall.
TEST(ActionsTest, ActionModelAgreesWithApplyAction) {
  map::Map paper = map::LoadMap(std::string(SEMLOC_SOURCE_DIR) + "/data/maps/paper_corridor.json");
  // mrclam_semantic: an overlapping grid of corridors of two widths (every
  // free point lies in a horizontal and a vertical corridor).
  map::Map mrclam =
      map::LoadMap(std::string(SEMLOC_SOURCE_DIR) + "/data/maps/mrclam_semantic.json");
  for (const map::Map* m : {&paper, &mrclam})
    for (bool along_corridor : {false, true}) {
      ActionOptions o;
      o.max_forward_steps = 5;
      o.along_corridor = along_corridor;
      std::vector<Action> actions = MakeActions(*m, o);
      ActionModel model(*m, 5, along_corridor);
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<double> x(m->min.x - 1, m->max.x + 1),
          y(m->min.y - 1, m->max.y + 1), theta(-kPi, kPi);
      int blocked = 0, moved = 0, turned = 0;
      for (int i = 0; i < 3000; ++i) {
        // Mostly free-space poses, some anywhere.
        Vec2 p = i % 4 == 0 ? Vec2{x(rng), y(rng)} : m->SampleFreeSpace(rng);
        Pose2 pose{p.x, p.y, theta(rng)};
        for (const Action& a : actions) {
          ActionOutcome fast = model.Apply(pose, a), slow = ApplyAction(*m, pose, a);
          ASSERT_EQ(fast.pose.x, slow.pose.x) << a.name << " from " << p.x << "," << p.y;
          ASSERT_EQ(fast.pose.y, slow.pose.y) << a.name;
          ASSERT_EQ(fast.pose.theta, slow.pose.theta) << a.name;
          ASSERT_EQ(fast.blocked, slow.blocked) << a.name;
          blocked += slow.blocked ? 1 : 0;
          moved += a.kind == Action::Kind::kForward && !slow.blocked ? 1 : 0;
          turned += a.kind == Action::Kind::kForward && slow.pose.theta != pose.theta ? 1 : 0;
        }
        // An action of the other mode than the model's goes through ApplyAction.
        Action other = actions[0];
        other.along_corridor = !along_corridor;
        ActionOutcome fast = model.Apply(pose, other), slow = ApplyAction(*m, pose, other);
        ASSERT_EQ(fast.pose.x, slow.pose.x);
        ASSERT_EQ(fast.pose.y, slow.pose.y);
        ASSERT_EQ(fast.pose.theta, slow.pose.theta);
        ASSERT_EQ(fast.blocked, slow.blocked);
      }
      EXPECT_GT(blocked, 1000);
      EXPECT_GT(moved, 1000);
      // Corridor mode turns most forward moves onto an axis; straight never turns.
      if (along_corridor) {
        EXPECT_GT(turned, 3000);
      } else {
        EXPECT_EQ(turned, 0);
      }
    }
  map::Map corridor = Corridor(true);
  ActionModel model(corridor, 3);
  std::vector<Action> actions = MakeActions(corridor, {});
  for (double x0 = -0.5; x0 < 10.5; x0 += 0.37)
    for (double th = -kPi; th < kPi; th += 0.41) {
      Pose2 pose{x0, 0.3, th};
      for (const Action& a : actions) {
        ActionOutcome fast = model.Apply(pose, a), slow = ApplyAction(corridor, pose, a);
        ASSERT_EQ(fast.pose.x, slow.pose.x);
        ASSERT_EQ(fast.pose.y, slow.pose.y);
        ASSERT_EQ(fast.blocked, slow.blocked);
      }
    }
}

}  // namespace
}  // namespace semloc::plan

namespace semloc::plan {
namespace {

// The planner's fast turn equals ApplyAction's NormalizeAngle bit for bit,
// on random headings, the edges of (-pi, pi] and headings outside it.
TEST(ActionsTest, TurnedHeadingIsNormalizeAngleBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> inside(-kPi, kPi), outside(-20, 20);
  std::vector<double> thetas = {kPi,
                                -kPi,
                                std::nextafter(-kPi, 0.0),
                                std::nextafter(kPi, 0.0),
                                0.0,
                                -0.0,
                                kPi / 4,
                                -3 * kPi / 4,
                                3 * kPi / 4,
                                std::nextafter(kPi / 4, 1.0)};
  for (int i = 0; i < 20000; ++i) thetas.push_back(i % 4 == 0 ? outside(rng) : inside(rng));
  for (double theta : thetas)
    for (int sector = 0; sector < 8; ++sector) {
      const double expected = NormalizeAngle(theta + sector * kPi / 4);
      const double got = TurnedHeading(theta, sector);
      EXPECT_EQ(std::bit_cast<uint64_t>(got), std::bit_cast<uint64_t>(expected))
          << theta << " " << sector;
    }
}

}  // namespace
}  // namespace semloc::plan
