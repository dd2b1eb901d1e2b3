// Checkpoint files (server/runner/checkpoint_file.h): a real checkpoint,
// taken from a short study half-way into its discharge, survives encoding
// and decoding byte for byte; a damaged, truncated, foreign or future file
// is refused with the reason, never half-read.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "server/runner/checkpoint_file.h"
#include "hxdem/study.h"
#include "hxdem/study_checkpoint.h"

namespace hxdem::server {
namespace {

const std::string kHash = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

// A discharge checkpoint of a small exchanger, taken once two tracers have
// left: particles, contacts, tags, tracer exits and samples.
StudyCheckpoint DischargeCheckpoint() {
  StudyConfig c;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.width = 0.3;
  c.depth = 0.1;
  c.height = 0.2;
  c.fill_height = 0.45;
  c.tubes = {{0.15, 0.1, 0.03}};
  c.time_scale = 1000.0;
  c.tracer_z0 = 0.0;  // every particle below the inlet is a tracer: some leave at once
  c.tracer_z1 = 0.2;
  c.tracked_particles = 2;
  c.threads = 1;
  c.field_dx = c.field_dz = 0.05;
  c.sample_interval_physical = 1.0;
  c.regions = DefaultRegions(c, 0.05, 0.05);
  c.voidage_areas = DefaultVoidageAreas(c);
  std::atomic<bool> stop{false};
  StudyCheckpoint taken;
  StudyCheckpointing cp;
  cp.due = [](int64_t) { return true; };
  cp.save = [&](const StudyCheckpoint& s) {
    if (s.phase != Phase::kDischarging || s.recorder.tracers_out < 2) return;
    taken = s;
    stop = true;
  };
  Result<StudyResult> r = RunStudy(c, nullptr, &stop, cp);
  EXPECT_EQ(r.status().code(), Status::Code::kCancelled) << r.status().message();
  return taken;
}

class CheckpointFileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { checkpoint_ = new StudyCheckpoint(DischargeCheckpoint()); }
  static void TearDownTestSuite() { delete checkpoint_; }
  static StudyCheckpoint* checkpoint_;
};
StudyCheckpoint* CheckpointFileTest::checkpoint_ = nullptr;

TEST_F(CheckpointFileTest, ARealCheckpointRoundTripsByteForByte) {
  const StudyCheckpoint& s = *checkpoint_;
  ASSERT_EQ(s.phase, Phase::kDischarging);
  ASSERT_GT(s.sim.particles.size(), 100u);
  ASSERT_FALSE(s.sim.contacts.empty());
  ASSERT_FALSE(s.recorder.patterns.empty());
  ASSERT_GT(s.recorder.tracers_out, 0);
  ASSERT_FALSE(s.recorder.regions.solid.empty());
  const std::string bytes = EncodeCheckpoint(s, kHash);
  Result<StudyCheckpoint> back = DecodeCheckpoint(bytes, kHash);
  ASSERT_TRUE(back.ok()) << back.status().message();
  // Every field takes part in the encoding (a structured binding lists them
  // all), so equal encodings mean equal checkpoints, NaN exit times too.
  EXPECT_EQ(EncodeCheckpoint(back.value(), kHash), bytes);
  EXPECT_EQ(back->sim.step, s.sim.step);
  EXPECT_EQ(back->walls.size(), s.walls.size());
  EXPECT_EQ(back->walls[0].name, s.walls[0].name);
  EXPECT_EQ(back->recorder.tracers_out, s.recorder.tracers_out);
  EXPECT_EQ(0, std::memcmp(back->sim.particles.x.data(), s.sim.particles.x.data(),
                           s.sim.particles.x.size() * sizeof(Vec3)));
  EXPECT_EQ(back->recorder.patterns.size(), s.recorder.patterns.size());
  EXPECT_EQ(back->tracers.ids, s.tracers.ids);
}

TEST_F(CheckpointFileTest, ADefaultCheckpointRoundTripsAndDiffersFromAPopulatedOne) {
  const StudyCheckpoint empty;
  const std::string bytes = EncodeCheckpoint(empty, kHash);
  Result<StudyCheckpoint> back = DecodeCheckpoint(bytes, kHash);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(EncodeCheckpoint(back.value(), kHash), bytes);
  EXPECT_TRUE(back->sim.particles.x.empty());
  EXPECT_NE(EncodeCheckpoint(*checkpoint_, kHash), bytes);
}

TEST_F(CheckpointFileTest, TruncatedAtAnyLengthIsRefused) {
  const std::string bytes = EncodeCheckpoint(*checkpoint_, kHash);
  for (size_t keep : {size_t{0}, size_t{7}, size_t{40}, size_t{56}, size_t{57}, bytes.size() / 2,
                      bytes.size() - 1}) {
    Result<StudyCheckpoint> r = DecodeCheckpoint(bytes.substr(0, keep), kHash);
    ASSERT_FALSE(r.ok()) << keep;
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
    EXPECT_NE(r.status().message().find("truncated"), std::string::npos) << r.status().message();
  }
}

TEST_F(CheckpointFileTest, AFlippedByteAnywhereIsRefused) {
  const std::string bytes = EncodeCheckpoint(*checkpoint_, kHash);
  for (size_t at : {size_t{0}, size_t{9}, size_t{13}, size_t{30}, size_t{60}, bytes.size() / 3,
                    bytes.size() - 1}) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x20);
    Result<StudyCheckpoint> r = DecodeCheckpoint(bad, kHash);
    ASSERT_FALSE(r.ok()) << "byte " << at;
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  }
  std::string bad = bytes;
  bad[bytes.size() / 2] ^= 1;
  Result<StudyCheckpoint> r = DecodeCheckpoint(bad, kHash);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("SHA-256"), std::string::npos) << r.status().message();
}

TEST_F(CheckpointFileTest, AnotherVersionOrCaseIsRefusedWithTheReason) {
  std::string future = EncodeCheckpoint(StudyCheckpoint{}, kHash);
  const uint32_t v = kCheckpointFormatVersion + 1;
  std::memcpy(future.data() + 8, &v, sizeof v);
  Result<StudyCheckpoint> r = DecodeCheckpoint(future, kHash);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("format version " + std::to_string(kCheckpointFormatVersion + 1)), std::string::npos) << r.status().message();

  const std::string other = std::string(64, 'f');
  r = DecodeCheckpoint(EncodeCheckpoint(StudyCheckpoint{}, other), kHash);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("another case"), std::string::npos) << r.status().message();

  r = DecodeCheckpoint(std::string(100, 'x'), kHash);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not an hxdem checkpoint"), std::string::npos) << r.status().message();
}

TEST_F(CheckpointFileTest, WrittenAtomicallyAndReadBack) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hxdem_checkpoint_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "checkpoint.hxck").string();
  EXPECT_EQ(ReadCheckpointFile(path, kHash).status().code(), Status::Code::kNotFound);
  Result<int64_t> size = WriteCheckpointFile(path, *checkpoint_, kHash);
  ASSERT_TRUE(size.ok()) << size.status().message();
  EXPECT_EQ(static_cast<uintmax_t>(size.value()), std::filesystem::file_size(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  Result<StudyCheckpoint> back = ReadCheckpointFile(path, kHash);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->sim.step, checkpoint_->sim.step);
  // A torn file (as a crash without the rename could never leave, but a
  // full disk or a copy might) names the file in the refusal.
  std::filesystem::resize_file(path, static_cast<uintmax_t>(size.value() / 2));
  Result<StudyCheckpoint> torn = ReadCheckpointFile(path, kHash);
  ASSERT_FALSE(torn.ok());
  EXPECT_NE(torn.status().message().find(path), std::string::npos) << torn.status().message();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hxdem::server
