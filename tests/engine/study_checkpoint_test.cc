// RunStudy with checkpoints (hxdem/study_checkpoint.h): a run resumed from a
// checkpoint of each phase (after the fill, while settling, while
// discharging; for a poured fill also in the middle of the pour) gives
// bitwise the results of the uninterrupted run, and taking checkpoints
// changes nothing.
//
// The case: a 0.3 m wide, 0.2 m high exchanger with one tube, 40 mm
// particles (about 150), K = 1000 (baffle 0.6 m/s simulated), stopped at
// 200 s physical so a run takes a second or two on one core. Checkpoints
// every 400 steps (the run has a few thousand).
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "hxdem/study.h"
#include "hxdem/study_checkpoint.h"

namespace hxdem {
namespace {

constexpr int64_t kEvery = 400;  // steps between checkpoints

StudyConfig SmallExchanger() {
  StudyConfig c;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.width = 0.3;
  c.depth = 0.1;
  c.height = 0.2;
  c.fill_height = 0.45;
  c.tubes = {{0.15, 0.1, 0.03}};
  c.time_scale = 1000.0;
  c.tracer_z0 = 0.02;  // low: tracers leave within the 200 s
  c.tracer_z1 = 0.1;
  c.tracked_particles = 3;
  c.threads = 1;
  c.seed = 3;
  c.field_dx = c.field_dz = 0.05;
  c.max_physical_time = 200.0;
  c.sample_interval_physical = 5.0;
  c.regions = DefaultRegions(c, 0.05, 0.05);
  c.voidage_areas = DefaultVoidageAreas(c);
  // The constant torque: with the default cdt this bed's kinetic energy
  // stays above settle_ke_per_particle (1.2e-7 J at the 10 s limit, largest
  // speed 2e-6 m/s), so it never counts as settled.
  c.contact.rolling_model = RollingModel::kConstantTorque;
  return c;
}

template <class T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Bitwise equality of everything the study measures (NaN equals NaN); only
// the wall-clock figures may differ.
void ExpectSameResults(const StudyResult& a, const StudyResult& b) {
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.settle_steps, b.stats.settle_steps);
  EXPECT_TRUE(SameBits(a.stats.settle_time, b.stats.settle_time));
  EXPECT_TRUE(SameBits(a.stats.discharge_physical_time, b.stats.discharge_physical_time));
  EXPECT_EQ(a.tracers_out, b.tracers_out);
  EXPECT_TRUE(SameBits(a.mean_residence_time, b.mean_residence_time));
  ASSERT_EQ(a.tracers.size(), b.tracers.size());
  for (size_t k = 0; k < a.tracers.size(); ++k) {
    EXPECT_EQ(a.tracers[k].id, b.tracers[k].id);
    EXPECT_TRUE(SameBits(a.tracers[k].time, b.tracers[k].time)) << "tracer " << a.tracers[k].id;
    EXPECT_TRUE(SameBits(a.tracers[k].rt, b.tracers[k].rt));
  }
  ASSERT_EQ(a.rt_profile.size(), b.rt_profile.size());
  for (size_t k = 0; k < a.rt_profile.size(); ++k) {
    EXPECT_TRUE(SameBits(a.rt_profile[k].mean, b.rt_profile[k].mean)) << "bin " << k;
    EXPECT_TRUE(SameBits(a.rt_profile[k].ci_lo, b.rt_profile[k].ci_lo)) << "bin " << k;
  }
  EXPECT_TRUE(SameBytes(a.field.vx, b.field.vx));
  EXPECT_TRUE(SameBytes(a.field.vz, b.field.vz));
  EXPECT_TRUE(SameBytes(a.field.solid_fraction, b.field.solid_fraction));
  EXPECT_EQ(a.field.samples, b.field.samples);
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t k = 0; k < a.regions.size(); ++k) EXPECT_TRUE(SameBits(a.regions[k].vz, b.regions[k].vz));
  ASSERT_EQ(a.voidages.size(), b.voidages.size());
  for (size_t k = 0; k < a.voidages.size(); ++k) {
    EXPECT_TRUE(SameBits(a.voidages[k].voidage, b.voidages[k].voidage));
  }
  ASSERT_EQ(a.flux.size(), b.flux.size());
  for (size_t k = 0; k < a.flux.size(); ++k) EXPECT_TRUE(SameBits(a.flux[k].measured, b.flux[k].measured));
  EXPECT_TRUE(SameBytes(a.flux_series.measured, b.flux_series.measured));
  ASSERT_EQ(a.patterns.size(), b.patterns.size());
  for (size_t k = 0; k < a.patterns.size(); ++k) {
    EXPECT_TRUE(SameBytes(a.patterns[k].bed_positions, b.patterns[k].bed_positions)) << "pattern " << k;
  }
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (size_t k = 0; k < a.trajectories.size(); ++k) {
    EXPECT_TRUE(SameBytes(a.trajectories[k].positions, b.trajectories[k].positions));
  }
  EXPECT_TRUE(SameBytes(a.final_state.position, b.final_state.position));
  EXPECT_TRUE(SameBytes(a.final_state.velocity, b.final_state.velocity));
  EXPECT_EQ(a.final_state.tags, b.final_state.tags);
}

class StudyCheckpointTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new StudyConfig(SmallExchanger());
    checkpoints_ = new std::vector<StudyCheckpoint>;
    StudyCheckpointing cp;
    int64_t next = 0;
    cp.due = [&next](int64_t step) {
      if (step < next) return false;
      next = step + kEvery;
      return true;
    };
    cp.save = [](const StudyCheckpoint& s) { checkpoints_->push_back(s); };
    Result<StudyResult> r = RunStudy(*config_, nullptr, nullptr, cp);
    ASSERT_TRUE(r.ok()) << r.status().message();
    reference_ = new StudyResult(std::move(r).value());
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete checkpoints_;
    delete config_;
  }
  // A checkpoint of `phase` half-way through that phase's checkpoints.
  static const StudyCheckpoint* Middle(Phase phase) {
    std::vector<const StudyCheckpoint*> of;
    for (const StudyCheckpoint& s : *checkpoints_) {
      if (s.phase == phase) of.push_back(&s);
    }
    return of.empty() ? nullptr : of[of.size() / 2];
  }
  static Result<StudyResult> ResumeFrom(const StudyCheckpoint& s) {
    StudyCheckpointing cp;
    cp.resume = &s;
    return RunStudy(*config_, nullptr, nullptr, cp);
  }

  static StudyConfig* config_;
  static std::vector<StudyCheckpoint>* checkpoints_;
  static StudyResult* reference_;
};
StudyConfig* StudyCheckpointTest::config_ = nullptr;
std::vector<StudyCheckpoint>* StudyCheckpointTest::checkpoints_ = nullptr;
StudyResult* StudyCheckpointTest::reference_ = nullptr;

TEST_F(StudyCheckpointTest, CheckpointsInEveryPhaseAndTheRunIsReal) {
  ASSERT_NE(Middle(Phase::kFilling), nullptr);
  ASSERT_NE(Middle(Phase::kSettling), nullptr);
  ASSERT_NE(Middle(Phase::kDischarging), nullptr);
  EXPECT_EQ(Middle(Phase::kFilling)->sim.step, 0);
  EXPECT_GT(reference_->tracers_out, 0);
  EXPECT_GT(reference_->stats.discharge_steps, 2 * kEvery);
  const StudyCheckpoint& d = *Middle(Phase::kDischarging);
  EXPECT_GT(d.recorder.tracers_out + static_cast<int64_t>(d.recorder.patterns.size()), 0)
      << "the discharge checkpoint carries measurements";
  EXPECT_FALSE(d.sim.contacts.empty());
}

TEST_F(StudyCheckpointTest, TakingCheckpointsChangesNothing) {
  Result<StudyResult> plain = RunStudy(*config_, nullptr, nullptr);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ExpectSameResults(plain.value(), *reference_);
}

TEST_F(StudyCheckpointTest, ResumedAfterTheFillMatchesBitwise) {
  Result<StudyResult> r = ResumeFrom(*Middle(Phase::kFilling));
  ASSERT_TRUE(r.ok()) << r.status().message();
  ExpectSameResults(r.value(), *reference_);
}

TEST_F(StudyCheckpointTest, ResumedWhileSettlingMatchesBitwise) {
  const StudyCheckpoint& s = *Middle(Phase::kSettling);
  EXPECT_GT(s.sim.step, 0);
  Result<StudyResult> r = ResumeFrom(s);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ExpectSameResults(r.value(), *reference_);
}

TEST_F(StudyCheckpointTest, ResumedWhileDischargingMatchesBitwiseOnTwoThreads) {
  const StudyCheckpoint& s = *Middle(Phase::kDischarging);
  StudyConfig two = *config_;
  two.threads = 2;  // results do not depend on the thread count
  StudyCheckpointing cp;
  cp.resume = &s;
  Result<StudyResult> r = RunStudy(two, nullptr, nullptr, cp);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ExpectSameResults(r.value(), *reference_);
  EXPECT_GE(r->stats.wall_seconds, s.wall_seconds);  // counts the earlier attempt's time
}

// A poured fill (FillMode::kPoured) of the same exchanger: killed in the
// middle of the pour (some batches in, more to come) or while its bed
// settles, the run resumes bitwise.
TEST(PouredStudyCheckpointTest, ResumedMidPourAndWhileSettlingMatchesBitwise) {
  StudyConfig c = SmallExchanger();
  c.fill_mode = FillMode::kPoured;
  std::vector<StudyCheckpoint> saved;
  StudyCheckpointing cp;
  int64_t next = 0;
  cp.due = [&next](int64_t step) {
    if (step < next) return false;
    next = step + kEvery;
    return true;
  };
  cp.save = [&saved](const StudyCheckpoint& s) { saved.push_back(s); };
  Result<StudyResult> reference = RunStudy(c, nullptr, nullptr, cp);
  ASSERT_TRUE(reference.ok()) << reference.status().message();
  EXPECT_EQ(reference->stats.particles, FillCount(c));

  std::vector<const StudyCheckpoint*> mid_pour, settling;
  for (const StudyCheckpoint& s : saved) {
    const auto n = static_cast<int64_t>(s.sim.particles.size());
    if (s.phase == Phase::kFilling && s.sim.step > 0 && n > 0 && n < FillCount(c)) mid_pour.push_back(&s);
    if (s.phase == Phase::kSettling) settling.push_back(&s);
  }
  ASSERT_FALSE(mid_pour.empty()) << "no checkpoint in the middle of the pour";
  ASSERT_FALSE(settling.empty());
  EXPECT_GT(settling.front()->fill_time, 0.0) << "settling began after the pour";
  for (const StudyCheckpoint* s : {mid_pour[mid_pour.size() / 2], settling[settling.size() / 2]}) {
    SCOPED_TRACE(s->phase == Phase::kFilling ? "resumed mid-pour" : "resumed while settling");
    StudyCheckpointing resume;
    resume.resume = s;
    Result<StudyResult> r = RunStudy(c, nullptr, nullptr, resume);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ExpectSameResults(r.value(), reference.value());
  }
}

TEST_F(StudyCheckpointTest, ACheckpointThatDoesNotFitIsRefused) {
  StudyCheckpoint s = *Middle(Phase::kSettling);
  s.walls.pop_back();
  Result<StudyResult> r = ResumeFrom(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("walls"), std::string::npos) << r.status().message();
}

// A discharge checkpoint of the same case from a build that made other
// default regions (one region fewer here): refused, so the job starts from
// zero (RunJob), rather than summing into the wrong areas or past the end.
TEST_F(StudyCheckpointTest, ACheckpointWithOtherRegionsIsRefused) {
  StudyCheckpoint s = *Middle(Phase::kDischarging);
  ASSERT_EQ(s.recorder.regions.m.size(), config_->regions.size());
  for (auto* series : {&s.recorder.regions.m, &s.recorder.regions.mvx, &s.recorder.regions.mvz,
                       &s.recorder.regions.solid}) {
    series->pop_back();
  }
  Result<StudyResult> r = ResumeFrom(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("regions"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace hxdem
