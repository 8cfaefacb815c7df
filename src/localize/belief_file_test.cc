#include "localize/belief_file.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "support/process.h"

namespace semloc::localize {
namespace {

TEST(BeliefFile, RoundTripsThroughAFile) {
  BeliefFile belief{"corridor", 12.5, {{{1, 2, 0.5}, 0.25}, {{-3, 4.5, -1}, 0.75}}};
  const std::string path = testing::MakeTempDir("belief") + "/belief.json";
  WriteBeliefFile(path, belief);
  BeliefFile back = ReadBeliefFile(path);
  EXPECT_EQ(back.map, "corridor");
  EXPECT_EQ(back.t, 12.5);
  ASSERT_EQ(back.particles.size(), 2u);
  EXPECT_EQ(back.particles[1].pose.x, -3);
  EXPECT_EQ(back.particles[1].pose.theta, -1);
  EXPECT_EQ(back.particles[1].weight, 0.75);
}

void ExpectRejected(const std::string& text, const std::string& fragment) {
  try {
    ParseBeliefFile(text, "b.json");
    FAIL() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(BeliefFile, RejectsBadInputNamingTheField) {
  ExpectRejected("{", "b.json:1:2: error: invalid JSON");
  ExpectRejected("{\"t\": 0,\n \"particles\": [[1, 1, 0, 1e400]]}",
                 "b.json:2:30: error: invalid JSON: number overflow");
  ExpectRejected("[]", "must be an object");
  ExpectRejected(R"({"t": 1})", "particles: missing");
  ExpectRejected(R"({"particles": []})", "at least one particle");
  ExpectRejected(R"({"particles": [[1, 2, 3]]})", "particles[0]: must be [x, y, theta, weight]");
  ExpectRejected(R"({"particles": [[1, "a", 3, 1]]})", "particles[0][1]: must be a finite number");
  ExpectRejected(R"({"particles": [[1, 2, 3, -1]]})", "particles[0][3]: weight must be >= 0");
  ExpectRejected(R"({"particles": [[1, 2, 3, 1], [1, -1e300, 0, 1]]})",
                 "particles[1][1]: must be a coordinate within +-1e+07 m");
  ExpectRejected(R"({"particles": [[1, 2, 3, 0]]})", "must not all be 0");
  ExpectRejected(R"({"particles": [[1, 2, 3, 1]], "weights": 2})", "weights: unknown field");
}

TEST(BeliefFile, WeightsWhoseSumOverflowsKeepTheirProportions) {
  const BeliefFile b = ParseBeliefFile(
      R"({"particles": [[1, 2, 0, 1e308], [3, 4, 0, 1.5e308], [5, 6, 0, 0.5e308]]})", "b.json");
  ASSERT_EQ(b.particles.size(), 3u);
  EXPECT_DOUBLE_EQ(b.particles[0].weight / b.particles[1].weight, 1 / 1.5);
  EXPECT_DOUBLE_EQ(b.particles[2].weight / b.particles[1].weight, 0.5 / 1.5);
  double total = 0;
  for (const Particle& p : b.particles) total += p.weight;
  EXPECT_TRUE(std::isfinite(total));
  // One weight of 1e305 (a finite sum) times a coordinate overflowed the
  // estimate's mean; divided by the largest, none exceeds 1.
  const BeliefFile one =
      ParseBeliefFile(R"({"particles": [[1e4, 2, 0, 1e305], [1, 2, 0, 5e304]]})", "b.json");
  EXPECT_EQ(one.particles[0].weight, 1);
  EXPECT_EQ(one.particles[1].weight, 0.5);
  // Weights of at most 1 are kept as written.
  EXPECT_EQ(ParseBeliefFile(R"({"particles": [[1, 2, 0, 0.25]]})", "b.json").particles[0].weight,
            0.25);
}

}  // namespace
}  // namespace semloc::localize
