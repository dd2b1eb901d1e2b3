// The Simulations service's streams against a real gRPC server: WatchJob
// (finished jobs, many watchers, a watcher that goes away) and
// DownloadArtifact (chunks and checksum), then the one test that runs the
// real engine on the tiny case (built only when the runner library is part of
// the build). Fixture: service_fixture.h.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "hxdem/common/sha256.h"
#include "tests/server/service_fixture.h"
#include "server/service/engine_job_runner.h"
#include "server/service/file_digest.h"

namespace hxdem::server::service_test {
namespace {

using common::Sha256Hex;
using test_support::Download;

TEST_F(ServiceTest, WatchingAFinishedJobReturnsItsFinalStateAtOnce) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  std::vector<v1::JobEvent> events;
  const auto start = Clock::now();
  ASSERT_TRUE(Watch(job.id(), &events).ok());
  EXPECT_LT(Clock::now() - start, 3s);  // "at once": no waiting for events (generous: CI cores are shared)
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].job().state(), v1::JOB_STATE_SUCCEEDED);
}

TEST_F(ServiceTest, EightConcurrentWatchersAllSeeTheTerminalState) {
  fake_.duration = 600ms;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  std::vector<std::thread> threads;
  std::vector<v1::JobState> last(8, v1::JOB_STATE_UNSPECIFIED);
  std::vector<grpc::Status> statuses(8);
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&, i] {
      std::vector<v1::JobEvent> events;
      statuses[i] = Watch(job.id(), &events);
      if (!events.empty() && events.back().has_job()) last[i] = events.back().job().state();
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(statuses[i].ok()) << i << ": " << statuses[i].error_message();
    EXPECT_EQ(last[i], v1::JOB_STATE_SUCCEEDED) << "watcher " << i;
  }
}

TEST_F(ServiceTest, DisconnectedWatcherCostsNothing) {
  fake_.duration = 500ms;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  {
    v1::WatchJobRequest request;
    request.set_job_id(job.id());
    grpc::ClientContext context;
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    ASSERT_TRUE(reader->Read(&event));  // the current Job
    context.TryCancel();
    while (reader->Read(&event)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The job goes on and finishes normally.
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
}

TEST_F(ServiceTest, DownloadedArtifactMatchesFileAndChecksum) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  std::string bytes;
  v1::ArtifactChunk first;
  int chunks = 0;
  ASSERT_TRUE(Download(stub_.get(), job.id(), &bytes, &first, &chunks).ok());
  EXPECT_EQ(chunks, 3);  // 150 KiB in 64 KiB chunks
  EXPECT_EQ(first.total_size(), static_cast<int64_t>(bytes.size()));
  EXPECT_EQ(first.filename(), "results.h5");
  EXPECT_EQ(first.sha256(), Sha256Hex(bytes));

  std::ifstream in(dir_ / "jobs" / job.id() / "results.h5", std::ios::binary);
  const std::string on_disk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, on_disk);
}

// ---------------------------------------------------------------- engine

class EngineServiceTest : public ServiceFixture {
 protected:
  void SetUp() override { StartServer(EngineJobRunner(RunJobOptions{})); }
};

TEST_F(EngineServiceTest, TinyCaseSubmitWatchResultsDownload) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(Watch(job.id(), &events, 120s).ok());
  ASSERT_FALSE(events.empty());
  ASSERT_EQ(events.back().job().state(), v1::JOB_STATE_SUCCEEDED) << events.back().job().error();
  std::set<int> phases;
  for (const v1::JobEvent& e : events) {
    if (e.has_progress()) phases.insert(e.progress().phase());
  }
  EXPECT_TRUE(phases.count(v1::PHASE_DISCHARGING)) << "no discharge progress seen";

  v1::JobResults results;
  ASSERT_TRUE(test_support::GetResults(stub_.get(), job.id(), &results).ok());
  EXPECT_GT(results.stats().particles(), 50);
  EXPECT_GT(results.tracers_total(), 0);
  EXPECT_EQ(results.tracers_size(), results.tracers_total());
  EXPECT_EQ(results.stats().time_scale(), 1500.0);
  EXPECT_FALSE(results.stats().engine_version().empty());

  std::string bytes;
  v1::ArtifactChunk first;
  int chunks = 0;
  ASSERT_TRUE(Download(stub_.get(), job.id(), &bytes, &first, &chunks).ok());
  EXPECT_EQ(first.total_size(), static_cast<int64_t>(bytes.size()));
  EXPECT_EQ(first.sha256(), Sha256Hex(bytes));
  Result<FileDigest> on_disk = Sha256File((dir_ / "jobs" / job.id() / "results.h5").string());
  ASSERT_TRUE(on_disk.ok());
  EXPECT_EQ(on_disk->sha256, first.sha256());
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));  // HDF5 signature
}

}  // namespace
}  // namespace hxdem::server::service_test
