// JobStore under concurrent workers: threads sharing a store or holding their
// own connections, and two processes, never claim the same job.

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/store_test_fixture.h"

namespace hxdem::server::store_test {
namespace {

// ---- Concurrency -------------------------------------------------------------

constexpr int kConcurrentJobs = 200;

// Claims and finishes jobs until none is left; returns the ids it claimed.
std::vector<std::string> DrainQueue(JobStore* store, std::atomic<int>* errors) {
  std::vector<std::string> ids;
  for (;;) {
    Result<std::optional<JobRecord>> job = store->ClaimNext();
    if (!job.ok()) {
      ADD_FAILURE() << job.status().message();
      if (++*errors > 10) return ids;
      continue;  // e.g. a lock timeout: try again
    }
    if (!job->has_value()) return ids;
    ids.push_back(job.value()->id);
    if (!store->Finish(job.value()->id, JobState::kSucceeded, "", "{}", "").ok()) ++*errors;
  }
}

TEST_F(JobStoreTest, FourThreadsNeverClaimTheSameJob) {
  std::unique_ptr<JobStore> shared = OpenStore(/*fsync=*/false);
  for (int i = 0; i < kConcurrentJobs; ++i) MustCreate(shared.get(), NewJob("{}", i % 3));
  // Two threads share one JobStore (its mutex), two have their own connections
  // (SQLite's locks): both paths must hold.
  std::unique_ptr<JobStore> own1 = OpenStore(false), own2 = OpenStore(false);
  JobStore* stores[] = {shared.get(), shared.get(), own1.get(), own2.get()};
  std::vector<std::vector<std::string>> claimed(4);
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { claimed[t] = DrainQueue(stores[t], &errors); });
  }
  for (std::thread& t : threads) t.join();

  EXPECT_EQ(errors.load(), 0);
  std::set<std::string> unique;
  size_t total = 0;
  for (const auto& ids : claimed) {
    total += ids.size();
    unique.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(total, static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(unique.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(shared->CountQueued().value(), 0);
}

TEST_F(JobStoreTest, TwoProcessesNeverClaimTheSameJob) {
  {
    std::unique_ptr<JobStore> setup = OpenStore(false);
    for (int i = 0; i < kConcurrentJobs; ++i) MustCreate(setup.get(), NewJob("{}"));
  }
  const std::string child_out = (dir_ / "child_ids.txt").string();
  // Fork before any store is open in this test: the child must not inherit a
  // live SQLite connection, only the file path.
  std::fflush(nullptr);  // else the child's exit could repeat the parent's buffered output
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    JobStoreOptions options;
    options.fsync_every_commit = false;
    Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_, options);
    if (!store.ok()) _exit(2);
    std::atomic<int> errors{0};
    std::vector<std::string> ids = DrainQueue(store.value().get(), &errors);
    std::ofstream out(child_out);
    for (const std::string& id : ids) out << id << "\n";
    out.close();
    _exit(errors.load() == 0 && out ? 0 : 1);
  }
  std::unique_ptr<JobStore> store = OpenStore(false);
  std::atomic<int> errors{0};
  std::vector<std::string> mine = DrainQueue(store.get(), &errors);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 0);
  EXPECT_EQ(errors.load(), 0);

  std::vector<std::string> theirs;
  std::ifstream in(child_out);
  for (std::string id; std::getline(in, id);) theirs.push_back(id);
  std::set<std::string> unique(mine.begin(), mine.end());
  unique.insert(theirs.begin(), theirs.end());
  EXPECT_EQ(mine.size() + theirs.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(unique.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(store->CountQueued().value(), 0);
}

}  // namespace
}  // namespace hxdem::server::store_test
