// The in-process Simulations server the service_*_test.cc files share (one
// test executable): a FakeRunner, a real gRPC server on 127.0.0.1:<free port>
// over a JobStore in a temp directory, and call helpers.
//
// Not in an anonymous namespace: every file's TEST_F(ServiceTest, ...) must
// see the same fixture type, or GoogleTest refuses the suite.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "hxdem/v1/service.grpc.pb.h"
#include "server/service/job_manager.h"
#include "server/service/simulations_service.h"
#include "server/store/job_store.h"
#include "tests/server/server_test_support.h"

namespace hxdem::server::service_test {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using test_support::IsFinished;
using test_support::IsRunning;
using test_support::TinyCase;

// ---------------------------------------------------------------- fake runner

// A scripted job: reports progress every 20 ms for `duration` (or until the
// stop flag), optionally waits at a gate first, then writes a 150 KiB result
// file (three download chunks) and returns five tracers.
class FakeRunner {
 public:
  std::chrono::milliseconds duration{150};
  std::atomic<bool> hold_at_gate{false};

  JobRunner AsRunner() {
    return [this](const v1::Case&, const std::string& out_dir, const ProgressCallback& observer,
                  const std::atomic<bool>* stop, const JobCheckpoints&) { return Run(out_dir, observer, stop); };
  }
  void OpenGate() {
    std::lock_guard<std::mutex> lock(mu_);
    hold_at_gate = false;
    gate_cv_.notify_all();
  }
  // Job directories of every run started, in order.
  std::vector<std::string> runs() {
    std::lock_guard<std::mutex> lock(mu_);
    return runs_;
  }
  // Waits until at least n runs have entered the runner, or the timeout.
  // A job reads RUNNING before its worker calls the runner, so a test that
  // counts runs after seeing RUNNING must wait for the call, not assume it.
  bool WaitForRuns(size_t n, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::unique_lock<std::mutex> lock(mu_);
    while (runs_.size() < n) {
      if (Clock::now() >= deadline) return false;
      runs_cv_.wait_for(lock, 10ms);
    }
    return true;
  }

 private:
  Result<JobRunOutput> Run(const std::string& out_dir, const ProgressCallback& observer,
                           const std::atomic<bool>* stop) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      runs_.push_back(out_dir);
      runs_cv_.notify_all();
      // Polled as well as notified: the stop flag is raised without our cv.
      while (hold_at_gate && !stop->load()) gate_cv_.wait_for(lock, 10ms);
    }
    const auto start = Clock::now();
    v1::Progress p;
    p.set_phase(v1::PHASE_DISCHARGING);
    p.set_tracers_total(5);
    p.set_time_scale(2000);
    while (Clock::now() - start < duration) {
      if (stop->load()) return Status::Cancelled("stopped");
      p.set_step(p.step() + 100);
      p.set_fraction(std::min(1.0, (Clock::now() - start) / std::chrono::duration<double>(duration)));
      observer(p);
      std::this_thread::sleep_for(20ms);
    }
    std::filesystem::create_directories(out_dir);
    const std::string path = out_dir + "/results.h5";
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 150 * 1024; ++i) out.put(static_cast<char>((i * 7 + i / 1000) & 0xff));
    out.close();
    JobRunOutput output;
    output.artifact_path = path;
    v1::JobResults& r = output.results;
    r.set_tracers_total(5);
    r.set_tracers_out(5);
    r.mutable_stats()->set_particles(150);
    r.mutable_stats()->set_time_scale(2000);
    for (int i = 0; i < 5; ++i) {
      v1::TracerResidence* t = r.add_tracers();
      t->set_id(100 + i), t->set_x0(0.05 * i), t->set_time(10.0 + i), t->set_rt((10.0 + i) / 12.0);
    }
    v1::RtBin* bin = r.add_rt_profile();
    bin->set_label("No. 1"), bin->set_x1(0.1), bin->set_count(2), bin->set_mean(0.9), bin->set_min(0.8),
        bin->set_max(1.0);
    v1::RegionVelocity* region = r.add_regions();
    region->set_name("MFRC"), region->set_vz(-6e-4), region->set_area(0.01), region->set_solid_fraction(0.6);
    v1::Voidage* voidage = r.add_voidages();
    voidage->set_name("A"), voidage->set_voidage(0.4), voidage->set_std_error(0.01), voidage->set_samples(12);
    v1::MassBalance* mb = r.add_mass_balance();
    mb->set_z(0.1), mb->set_measured(1.2e-5), mb->set_expected(1.2e-5);
    return output;
  }

  std::mutex mu_;
  std::condition_variable gate_cv_;
  std::condition_variable runs_cv_;
  std::vector<std::string> runs_;
};

// ---------------------------------------------------------------- fixture

// A real server on 127.0.0.1:<free port> over a store in a temp directory.
class ServiceFixture : public ::testing::Test {
 protected:
  // `max_queued`: JobManagerOptions::max_queued (SubmitJob's queue limit).
  void StartServer(JobRunner runner, int64_t max_queued = JobManagerOptions{}.max_queued) {
    dir_ = test_support::FreshTestDir("hxdem_service_test");
    std::filesystem::create_directories(dir_);
    auto store = JobStore::Open((dir_ / "jobs.sqlite").string(), store_options_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    JobManagerOptions options;
    options.data_dir = dir_.string();
    options.poll_interval = 200ms;
    options.log = [](const std::string&) {};
    options.max_queued = max_queued;
    options.retain_days = retain_days_;
    auto manager = JobManager::Start(std::move(store.value()), std::move(runner), options);
    ASSERT_TRUE(manager.ok()) << manager.status().message();
    manager_ = std::move(manager.value());
    service_ = std::make_unique<SimulationsService>(manager_.get(), auth_);

    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_TRUE(server_ != nullptr);
    ASSERT_GT(port, 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Simulations::NewStub(channel_);
  }

  void TearDown() override {
    if (manager_) manager_->BeginShutdown();
    if (server_) server_->Shutdown(std::chrono::system_clock::now() + 2s);
    if (manager_) manager_->Shutdown();
    server_.reset();
    service_.reset();
    manager_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  grpc::Status Submit(const v1::Case& c, v1::Job* job, const std::string& request_id = "",
                      const std::map<std::string, std::string>& labels = {}) {
    return test_support::SubmitJob(stub_.get(), c, job, request_id, labels);
  }

  grpc::Status Get(const std::string& id, v1::Job* job) {
    return test_support::GetJob(stub_.get(), id, job);
  }

  // Reads a whole WatchJob stream (bounded by `deadline`).
  grpc::Status Watch(const std::string& id, std::vector<v1::JobEvent>* events,
                     std::chrono::seconds deadline = 30s) {
    v1::WatchJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + deadline);
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    while (reader->Read(&event)) events->push_back(event);
    return reader->Finish();
  }

  // Polls GetJob until `pred` holds; false after `timeout`.
  template <typename Pred>
  bool WaitFor(const std::string& id, Pred pred, std::chrono::milliseconds timeout,
               v1::Job* job) {
    return test_support::WaitForJob(stub_.get(), id, pred, timeout, job);
  }

  std::filesystem::path dir_;
  const Authenticator* auth_ = nullptr;  // set before StartServer; null: open mode
  JobStoreOptions store_options_;        // set before StartServer (a clock, a VFS)
  int retain_days_ = 0;                  // JobManagerOptions::retain_days
  std::unique_ptr<JobManager> manager_;
  std::unique_ptr<SimulationsService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulations::Stub> stub_;
};

class ServiceTest : public ServiceFixture {
 protected:
  void SetUp() override { StartServer(fake_.AsRunner()); }
  FakeRunner fake_;
};

}  // namespace hxdem::server::service_test
