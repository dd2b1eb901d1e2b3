// The JobStore test fixture shared by the store_*_test.cc files (one test
// executable): a store over a fresh temp directory with a controllable clock.
//
// Not in an anonymous namespace: every file's TEST_F(JobStoreTest, ...) must
// see the same fixture type, or GoogleTest refuses the suite.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "server/store/job_store.h"

namespace hxdem::server::store_test {

namespace fs = std::filesystem;

// ASSERT_OK for Status and Result: prints the store's message on failure.
#define ASSERT_OK(expr)                             \
  do {                                              \
    const auto& _r = (expr);                        \
    ASSERT_TRUE(_r.ok()) << StatusOf(_r).message(); \
  } while (0)

inline const Status& StatusOf(const Status& s) { return s; }
template <typename T>
const Status& StatusOf(const Result<T>& r) {
  return r.status();
}

inline JobRecord NewJob(const std::string& case_json, int32_t priority = 0) {
  JobRecord job;
  job.case_json = case_json;
  job.case_hash = "hash:" + case_json;
  job.priority = priority;
  return job;
}

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "hxdem_store_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "jobs.db").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // A store on path_ whose clock is clock_ [ms].
  std::unique_ptr<JobStore> OpenStore(bool fsync = true) {
    JobStoreOptions options;
    options.now_ms = [this] { return clock_.load(); };
    options.fsync_every_commit = fsync;
    Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_, options);
    EXPECT_TRUE(store.ok()) << store.status().message();
    return store.ok() ? std::move(store).value() : nullptr;
  }

  JobRecord MustCreate(JobStore* store, JobRecord job) {
    bool created = false;
    Result<JobRecord> r = store->Create(std::move(job), &created);
    EXPECT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(created);
    return r.ok() ? r.value() : JobRecord{};
  }

  fs::path dir_;
  std::string path_;
  std::atomic<int64_t> clock_{1'700'000'000'000};
};

}  // namespace hxdem::server::store_test
