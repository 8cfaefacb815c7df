#include "localize/particle_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include "common/error.h"
#include "localize/measurement_model.h"
#include "localize/synthetic.h"

namespace semloc::localize {
namespace {

ParticleFilterOptions Options(int n) {
  ParticleFilterOptions o;
  o.particles = n;
  o.min_particles = 1;
  o.max_particles = n;
  return o;
}

// A model that returns a fixed likelihood per particle x position: for
// tests of the filter's machinery independent of the sensor models.
class FunctionModel : public MeasurementModel {
 public:
  explicit FunctionModel(std::function<double(const Pose2&)> f) : f_(std::move(f)) {}
  int BeginFrame(std::span<const log::Detection> d) override { return n_ = int(d.size()); }
  int matched() const override { return n_; }
  double Likelihood(const Pose2& p) override { return f_(p); }

 private:
  std::function<double(const Pose2&)> f_;
  int n_ = 0;
};

// A model whose frames carry only negative information (no matched
// detection, yet informative): Terms = {1, f(pose)}; or, with detections,
// fixed detection terms times f.
class NegativeOnlyModel : public MeasurementModel {
 public:
  NegativeOnlyModel(std::function<double(const Pose2&)> f, double detections = 1.0)
      : f_(std::move(f)), detections_(detections) {}
  int BeginFrame(std::span<const log::Detection> d) override { return n_ = int(d.size()); }
  int matched() const override { return n_; }
  bool informative() const override { return true; }
  double Likelihood(const Pose2& p) override { return detections_ * f_(p); }
  LikelihoodTerms Terms(const Pose2& p) override { return {detections_, f_(p)}; }

 private:
  std::function<double(const Pose2&)> f_;
  double detections_;
  int n_ = 0;
};

// 20 x 20 m of open floor (no edges: all of it is free space), one tube at
// (3, 0) level with the camera, the default camera (0.3..8 m, fov 1.05 rad)
// with p_detect 0.9 at 0.3 m falling to 0.5 at 8 m.
map::Map OneTubeMap() {
  map::Map m;
  m.symbols = map::DefaultSymbols();
  m.min = {-10, -10};
  m.max = {10, 10};
  map::Landmark l;
  l.id = "t";
  l.cls = "tube";
  l.x = 3;
  l.z = m.camera.mount_height;
  l.has_facing = false;
  m.landmarks.push_back(l);
  m.camera.p_detect_near = 0.9;
  m.camera.p_detect_far = 0.5;
  m.BuildIndex();
  return m;
}

std::vector<Particle> Weighted(std::vector<double> w) {
  std::vector<Particle> ps;
  for (size_t i = 0; i < w.size(); ++i) ps.push_back({{double(i) * 10, 0, 0}, w[i]});
  return ps;
}

TEST(ParticleFilterTest, EffectiveSampleSizeIsInverseSumOfSquares) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(4));
  pf.SetParticles(Weighted({1, 1, 1, 1}));
  EXPECT_NEAR(pf.EffectiveSampleSize(), 4.0, 1e-12);
  // (0.5, 0.25, 0.25, 0): 1 / (0.25 + 0.0625 + 0.0625) = 2.6667.
  pf.SetParticles(Weighted({2, 1, 1, 0}));
  EXPECT_NEAR(pf.EffectiveSampleSize(), 1.0 / 0.375, 1e-12);
}

TEST(ParticleFilterTest, SystematicResamplingIsLowVariance) {
  map::Map m = MakeArena({});
  // Weights (0.5, 0.25, 0.25, 0) resampled to 4: the comb u, u + 1/4, ...
  // (u < 1/4) hits particle 0 twice, 1 and 2 once, 3 never — for every u.
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    ParticleFilterOptions o = Options(4);
    o.seed = seed;
    ParticleFilter pf(m, o);
    pf.SetParticles(Weighted({2, 1, 1, 0}));
    pf.Resample(4, 0.0);
    std::map<double, int> count;
    for (const Particle& p : pf.particles()) {
      count[p.pose.x]++;
      EXPECT_DOUBLE_EQ(p.weight, 0.25);
    }
    EXPECT_EQ(count[0], 2);
    EXPECT_EQ(count[10], 1);
    EXPECT_EQ(count[20], 1);
    EXPECT_EQ(count.count(30), 0u);
  }
}

TEST(ParticleFilterTest, KldBoundByHand) {
  // k = 10, eps = 0.05, z = 2.326: a = 2/81; (1 - a + sqrt(a) z)^3 = 2.410439;
  // n = 9 / 0.1 * 2.410439 = 216.94 -> 217.
  EXPECT_EQ(ParticleFilter::KldBound(10, 0.05, 2.326), 217);
  EXPECT_EQ(ParticleFilter::KldBound(2, 0.05, 2.326), 66);
  EXPECT_EQ(ParticleFilter::KldBound(1, 0.05, 2.326), 1);
  EXPECT_GT(ParticleFilter::KldBound(100, 0.05, 2.326), ParticleFilter::KldBound(10, 0.05, 2.326));
}

TEST(ParticleFilterTest, ResamplesOnlyWhenEssIsLow) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(100));
  pf.InitAround({5, 4, 0}, 0.5, 0.1);
  std::vector<log::Detection> one(1);
  // A flat likelihood keeps ESS = N: no resampling.
  FunctionModel flat([](const Pose2&) { return 0.5; });
  flat.BeginFrame(one);
  UpdateResult r = pf.Update(flat);
  EXPECT_FALSE(r.resampled);
  EXPECT_NEAR(r.ess, 100, 1e-9);
  // A sharp likelihood drops the ESS below N/2: resampling, equal weights.
  FunctionModel sharp([](const Pose2& p) { return std::exp(-50 * (p.x - 5) * (p.x - 5)); });
  sharp.BeginFrame(one);
  r = pf.Update(sharp);
  EXPECT_TRUE(r.resampled);
  EXPECT_LT(r.ess, 50);
  for (const Particle& p : pf.particles()) EXPECT_DOUBLE_EQ(p.weight, 1.0 / pf.particles().size());
}

TEST(ParticleFilterTest, FrameWithoutDetectionsChangesNothing) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(50));
  pf.InitGlobal();
  auto before = pf.particles();
  FunctionModel model([](const Pose2&) { return 0.0; });
  model.BeginFrame({});
  UpdateResult r = pf.Update(model);
  EXPECT_FALSE(r.resampled);
  ASSERT_EQ(pf.particles().size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(pf.particles()[i].pose.x, before[i].pose.x);
}

// An odometry increment no robot on the map can make (not finite, longer than
// the map, or noise that overflows) is refused and leaves the belief as it
// was; an ordinary one moves it.
TEST(ParticleFilterTest, ImpossibleOdometryIsRefusedAndChangesNothing) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(50));
  pf.InitGlobal();
  const auto before = pf.particles();
  const double inf = std::numeric_limits<double>::infinity();
  const double diagonal = (m.max - m.min).Norm();
  for (const Pose2& bad : {Pose2{1e160, 0, 0}, Pose2{0, std::nan(""), 0}, Pose2{0, 0, inf},
                           Pose2{diagonal * 1.01, 0, 0}, Pose2{0, -diagonal * 1.01, 0}}) {
    try {
      pf.Predict(bad);
      ADD_FAILURE() << bad.x << " " << bad.y << " " << bad.theta << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      EXPECT_NE(std::string(e.what()).find("odometry increment"), std::string::npos) << e.what();
    }
    ASSERT_EQ(pf.particles().size(), before.size());
    for (size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(pf.particles()[i].pose.x, before[i].pose.x);
      EXPECT_EQ(pf.particles()[i].pose.theta, before[i].pose.theta);
    }
  }
  pf.Predict({diagonal * 0.5, 0, 0.1});
  EXPECT_NE(pf.particles()[0].pose.x, before[0].pose.x);
  for (const Particle& p : pf.particles()) EXPECT_TRUE(std::isfinite(p.pose.x));
  // A map built in code without bounds has no extent: only finiteness counts.
  map::Map unbounded = m;
  unbounded.min = unbounded.max = {0, 0};
  ParticleFilter free(unbounded, Options(10));
  free.SetParticles(std::vector<Particle>(10, Particle{{1, 1, 0}, 0.1}));
  free.Predict({diagonal * 2, 0, 0});
  EXPECT_GT(free.particles()[0].pose.x, diagonal);
  EXPECT_THROW(free.Predict({std::nan(""), 0, 0}), Error);
  // A move whose sampled noise overflows is refused after drawing; the
  // random stream is restored too, so the filter goes on as a twin that
  // never saw the bad increment.
  ParticleFilter twin(unbounded, Options(10));
  twin.SetParticles(free.particles());
  ParticleFilter refused(unbounded, Options(10));
  refused.SetParticles(free.particles());
  EXPECT_THROW(refused.Predict({1e300, 0, 0}), Error);
  refused.Predict({1, 0, 0.1});
  twin.Predict({1, 0, 0.1});
  for (size_t i = 0; i < twin.particles().size(); ++i) {
    EXPECT_EQ(refused.particles()[i].pose.x, twin.particles()[i].pose.x) << i;
    EXPECT_EQ(refused.particles()[i].pose.theta, twin.particles()[i].pose.theta) << i;
  }
}

TEST(ParticleFilterTest, EmptyFrameMovesWeightAwayFromPosesThatPredictALandmark) {
  // Two particles at the origin: one faces the tube 3 m away, one faces away.
  // A frame with no detection weights them by the negative information of
  // the contextual model: p_detect(3) = 0.9 - 0.4 * 2.7 / 7.7 = 0.759740,
  // factor 0.05 + 0.95 * (1 - 0.759740) = 0.278247 for the one facing it.
  map::Map m = OneTubeMap();
  ParticleFilter pf(m, Options(2));
  pf.SetParticles({{{0, 0, 0}, 0.5}, {{0, 0, std::numbers::pi}, 0.5}});
  ContextualModel model(m);
  model.BeginFrame({});
  UpdateResult r = pf.Update(model);
  EXPECT_FALSE(r.resampled);  // ESS 1.77 of 2
  EXPECT_EQ(r.injected, 0);
  const auto& ps = pf.particles();
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_NEAR(ps[0].weight / ps[1].weight, 0.278247, 1e-6);
  EXPECT_NEAR(ps[0].weight + ps[1].weight, 1.0, 1e-12);
  EXPECT_NEAR(r.mean_likelihood, 0.5 * (0.278247 + 1), 1e-6);
  // The frame had no detection: the recovery averages are not started.
  EXPECT_EQ(pf.w_slow(), 0);
  EXPECT_EQ(pf.w_fast(), 0);
  // Without p_detect in the map the same frame changes nothing.
  map::Map unknown = m;
  unknown.camera.p_detect_near = unknown.camera.p_detect_far = 0;
  ParticleFilter same(unknown, Options(2));
  same.SetParticles({{{0, 0, 0}, 0.5}, {{0, 0, std::numbers::pi}, 0.5}});
  ContextualModel blind(unknown);
  blind.BeginFrame({});
  same.Update(blind);
  EXPECT_DOUBLE_EQ(same.particles()[0].weight, 0.5);
}

TEST(ParticleFilterTest, NegativeInformationNeverTriggersInjection) {
  map::Map m = OneTubeMap();
  ParticleFilter pf(m, Options(500));
  pf.InitAround({5, 4, 0}, 0.2, 0.05);
  std::vector<log::Detection> one(1);
  // Detection frames set w_slow = w_fast = 0.8, then a collapse of the
  // detection likelihood opens w_fast < w_slow (as a kidnapping would).
  NegativeOnlyModel good([](const Pose2&) { return 1.0; }, 0.8);
  good.BeginFrame(one);
  pf.Update(good);
  EXPECT_NEAR(pf.w_slow(), 0.8, 1e-12);
  NegativeOnlyModel bad([](const Pose2&) { return 1.0; }, 0.01);
  bad.BeginFrame(one);
  pf.Update(bad);
  double slow = pf.w_slow(), fast = pf.w_fast();
  ASSERT_LT(fast, slow);
  // Frames with negative information only: weights change and the set is
  // resampled (the ~70% of particles right of x = 4.9 nearly ruled out), but
  // w_slow, w_fast stay and no random particle comes in.
  NegativeOnlyModel empty([](const Pose2& p) { return p.x < 4.9 ? 1.0 : 1e-3; });
  empty.BeginFrame({});
  int resampled = 0;
  for (int i = 0; i < 3; ++i) {
    UpdateResult r = pf.Update(empty);
    resampled += r.resampled;
    EXPECT_EQ(r.injected, 0);
  }
  EXPECT_GT(resampled, 0);
  EXPECT_EQ(pf.w_slow(), slow);
  EXPECT_EQ(pf.w_fast(), fast);
  double right = 0;
  for (const Particle& p : pf.particles()) right += p.pose.x < 4.9 ? 0 : p.weight;
  EXPECT_LT(right, 0.01);
  // On a frame with detections the averages take the detection terms only:
  // a negative factor of 1e-3 everywhere leaves w_avg = 0.8.
  ParticleFilter fresh(m, Options(100));
  fresh.InitAround({5, 4, 0}, 0.2, 0.05);
  NegativeOnlyModel mixed([](const Pose2&) { return 1e-3; }, 0.8);
  mixed.BeginFrame(one);
  fresh.Update(mixed);
  EXPECT_NEAR(fresh.w_slow(), 0.8, 1e-12);
}

TEST(ParticleFilterTest, KldShrinksAConcentratedSet) {
  map::Map m = MakeArena({});
  ParticleFilterOptions o;
  o.particles = 2000;
  o.min_particles = 100;
  o.max_particles = 2000;
  ParticleFilter pf(m, o);
  pf.InitGlobal();
  std::vector<log::Detection> one(1);
  // Everything but a 0.4 m disc around (5, 4) is ruled out.
  FunctionModel disc(
      [](const Pose2& p) { return std::hypot(p.x - 5, p.y - 4) < 0.4 ? 1.0 : 1e-9; });
  disc.BeginFrame(one);
  UpdateResult r = pf.Update(disc);
  ASSERT_TRUE(r.resampled);
  EXPECT_LT(pf.particles().size(), 2000u);
  EXPECT_GE(pf.particles().size(), 100u);
  // Spread over the arena (10 x 8 m, 36 headings) the same count stays at max.
  ParticleFilter wide(m, o);
  wide.InitGlobal();
  FunctionModel noisy([](const Pose2& p) { return p.x < 5 ? 1.0 : 0.01; });
  noisy.BeginFrame(one);
  r = wide.Update(noisy);
  ASSERT_TRUE(r.resampled);
  EXPECT_EQ(wide.particles().size(), 2000u);
}

TEST(ParticleFilterTest, BinsAfterResampleMatchAnActualResample) {
  // The KLD sizing pass counts the bins a same-size resample would occupy
  // without resampling; it must agree with resampling and counting, for
  // uneven weights and for counts other than the set's size.
  map::Map m = MakeArena({});
  for (int count : {2000, 700, 3000}) {
    ParticleFilterOptions o = Options(3000);
    o.particles = 2000;
    ParticleFilter a(m, o), b(m, o);
    a.InitGlobal();
    b.InitGlobal();
    FunctionModel peaked([](const Pose2& p) { return std::exp(-std::hypot(p.x - 3, p.y - 2)); });
    std::vector<log::Detection> one(1);
    peaked.BeginFrame(one);
    std::vector<Particle> weighted = a.particles();
    for (Particle& p : weighted) p.weight = peaked.Likelihood(p.pose);
    a.SetParticles(weighted);
    b.SetParticles(weighted);
    int predicted = a.OccupiedBinsAfterResample(count);
    b.Resample(count, 0.0);
    EXPECT_EQ(predicted, b.OccupiedBins()) << count;
    EXPECT_LT(predicted, 2000);  // the peak drew repeated picks
    EXPECT_GT(predicted, 50);
  }
}

TEST(ParticleFilterTest, InjectsRandomParticlesWhenLikelihoodCollapses) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(500));
  pf.InitAround({5, 4, 0}, 0.2, 0.05);
  std::vector<log::Detection> one(1);
  FunctionModel good([](const Pose2& p) { return p.x < 5 ? 0.9 : 0.8; });
  good.BeginFrame(one);
  for (int i = 0; i < 30; ++i) pf.Update(good);
  // A kidnapping: the likelihood of every particle collapses; w_fast drops
  // below w_slow, so the next resampling injects uniform particles.
  FunctionModel bad([](const Pose2& p) { return p.x < 5 ? 0.01 : 0.001; });
  bad.BeginFrame(one);
  int injected = 0;
  for (int i = 0; i < 5; ++i) injected += pf.Update(bad).injected;
  EXPECT_LT(pf.w_fast(), pf.w_slow());
  EXPECT_GT(injected, 0);
}

// A belief that is right from the start (a tracking run): the likelihood
// peaks where the particles are, but its level scatters from frame to frame
// (how well a frame's detections match their symbols varies). Recovery must
// not read that scatter as a kidnapping, and must still inject once the
// likelihood really collapses.
TEST(ParticleFilterTest, FrameScatterOfARightBeliefInjectsNothingButACollapseDoes) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(500));
  pf.InitAround({2, 4, 0}, 0.2, 0.05);
  std::vector<log::Detection> one(1);
  std::mt19937_64 scatter(5);
  std::uniform_real_distribution<double> level(0.2, 1.0);
  double x_true = 2, c = level(scatter);
  FunctionModel track([&](const Pose2& p) {
    double d = (p.x - x_true) / 0.1, e = (p.y - 4) / 0.1;
    return c * std::exp(-0.5 * (d * d + e * e));
  });
  track.BeginFrame(one);
  int injected = 0, resampled = 0;
  for (int f = 0; f < 300; ++f) {
    pf.Predict({0.02, 0, 0});
    x_true += 0.02;
    UpdateResult r = pf.Update(track);
    injected += r.injected;
    resampled += r.resampled;
    c = level(scatter);
  }
  EXPECT_GT(resampled, 10);                             // the test exercises resampling
  EXPECT_LE(injected, 5) << "resampled " << resampled;  // at most a stray draw
  EXPECT_NEAR(pf.ComputeEstimate().pose.x, x_true, 0.3);
  // Kidnapped: every particle now explains the frames poorly.
  c = 0.02;
  int after = 0;
  for (int f = 0; f < 60; ++f) {
    pf.Predict({0.02, 0, 0});
    x_true += 0.02;
    after += pf.Update(track).injected;
  }
  EXPECT_GT(after, 0);
}

TEST(ParticleFilterTest, EntropyOnTheHistogram) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(4));
  // Particles 10 m apart fall in distinct bins: weights (0.5, 0.25, 0.25, 0):
  // H = -(0.5 ln 0.5 + 2 * 0.25 ln 0.25) = 1.039721.
  pf.SetParticles(Weighted({2, 1, 1, 0}));
  EXPECT_NEAR(pf.Entropy(), 1.039721, 1e-6);
  // All in one bin: zero entropy.
  std::vector<Particle> same(4, Particle{{1, 1, 0}, 1});
  pf.SetParticles(same);
  EXPECT_NEAR(pf.Entropy(), 0.0, 1e-12);
}

TEST(ParticleFilterTest, EstimateIsTheHeaviestCluster) {
  map::Map m = MakeArena({});
  ParticleFilter pf(m, Options(6));
  // Two clusters: three particles around (1, 1) with total weight 0.3, three
  // around (8, 6) with 0.7. The estimate is the second's weighted mean.
  pf.SetParticles({{{1.0, 1.0, 0.1}, 0.1},
                   {{1.1, 1.0, 0.1}, 0.1},
                   {{1.0, 1.1, 0.1}, 0.1},
                   {{8.0, 6.0, 0.5}, 0.3},
                   {{8.2, 6.0, 0.5}, 0.2},
                   {{8.1, 6.2, 0.5}, 0.2}});
  Estimate e = pf.ComputeEstimate();
  ASSERT_EQ(e.hypotheses.size(), 2u);
  EXPECT_NEAR(e.hypotheses[0].weight, 0.7, 1e-12);
  // x = (8.0 * 0.3 + 8.2 * 0.2 + 8.1 * 0.2) / 0.7 = 8.085714.
  EXPECT_NEAR(e.pose.x, 8.085714, 1e-6);
  EXPECT_NEAR(e.pose.theta, 0.5, 1e-12);
  EXPECT_NEAR(e.hypotheses[1].pose.x, 1.033333, 1e-6);
  // The free function is the filter's estimate of any particle set: at the
  // filter's cell the same clusters; at a 10 m cell the two are one.
  Estimate free = EstimateOfParticles(pf.particles(), pf.options().bin_xy);
  ASSERT_EQ(free.hypotheses.size(), 2u);
  EXPECT_EQ(free.pose.x, e.pose.x);
  EXPECT_EQ(free.hypotheses[1].weight, e.hypotheses[1].weight);
  Estimate coarse = EstimateOfParticles(pf.particles(), 10.0);
  ASSERT_EQ(coarse.hypotheses.size(), 1u);
  EXPECT_EQ(coarse.hypotheses[0].particles, 6);
  EXPECT_TRUE(EstimateOfParticles({}, 0.5).hypotheses.empty());
}

TEST(ParticleFilterTest, SameSeedSameParticles) {
  map::Map m = MakeArena({});
  ParticleFilter a(m, Options(200)), b(m, Options(200));
  a.InitGlobal();
  b.InitGlobal();
  a.Predict({0.3, 0.0, 0.1});
  b.Predict({0.3, 0.0, 0.1});
  for (size_t i = 0; i < 200; ++i) ASSERT_EQ(a.particles()[i].pose.x, b.particles()[i].pose.x);
}

TEST(ParticleFilterTest, RejectsInconsistentOptions) {
  map::Map m = MakeArena({});
  ParticleFilterOptions o;
  o.particles = 10;
  o.min_particles = 20;
  o.max_particles = 30;
  EXPECT_THROW(ParticleFilter(m, o), Error);
  o = ParticleFilterOptions{};
  o.alpha_fast = 0.0001;
  EXPECT_THROW(ParticleFilter(m, o), Error);
  o = ParticleFilterOptions{};
  o.recovery_z = -1;
  EXPECT_THROW(ParticleFilter(m, o), Error);
}

}  // namespace
}  // namespace semloc::localize
