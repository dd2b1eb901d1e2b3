// hxdem-load: a bounded load test of hxdemd, on loopback only.
//
// It starts its own hxdemd (127.0.0.1:0, a fresh data directory under
// /tmp, one worker, one engine thread) so it can never hit a server someone
// else uses, then for a bounded time runs:
//   - `--submitters` clients (default 50), each submitting `--jobs-each` tiny
//     jobs with a request_id, retrying UNAVAILABLE / DEADLINE_EXCEEDED with the
//     same id, and re-sending every accepted request once (an idempotent
//     retry, which must return the same job);
//   - `--watchers` watch streams (default 200) spread over the first
//     `--watched` jobs (default 10, submitted at a higher priority so they run);
//   - pollers calling GetJob and ListJobs;
//   - a canceller cancelling random jobs.
// At the end it cancels whatever is left, lists every job it made and reports
// p50/p99 latency of Submit, Get and List, the watchers' event lag (how much
// later than the first watcher each watcher got the same published event; a
// stream's first event, the job as it stood at subscription, is reported
// apart), jobs lost or duplicated (must both be 0), the server's RSS before
// and after, how long the watched jobs ran, and the load average. It stops
// by itself after `--seconds` (default 90) at most. Exit 0 when nothing was
// lost or duplicated, 1 otherwise, 2 for bad flags or a server that would not
// start.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <utility>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "hxdem/case/case_file.h"
#include "hxdem/v1/service.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;
using hxdem::v1::Simulations;

constexpr const char* kTinyCase = R"({
  "name": "load-tiny",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": true, "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}],
  "timeScale": 1500,
  "numerics": {"threads": 1}
})";

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Flags {
  std::string hxdemd;
  int submitters = 50, jobs_each = 4, watchers = 200, watched = 10, pollers = 4;
  double seconds = 90;
  std::string store_sync = "full";  // hxdemd --store-sync
  std::string job_nice;             // hxdemd --job-nice; "": the server's default
};

// Latency samples of one kind of call [ms].
class Samples {
 public:
  void Add(double ms) {
    std::lock_guard<std::mutex> lock(mu_);
    v_.push_back(ms);
  }
  std::string Summary() {
    std::lock_guard<std::mutex> lock(mu_);
    if (v_.empty()) return "no samples";
    std::sort(v_.begin(), v_.end());
    auto q = [&](double p) { return v_[std::min(v_.size() - 1, static_cast<size_t>(p * v_.size()))]; };
    char s[160];
    std::snprintf(s, sizeof s, "n=%zu  p50 %.2f ms  p99 %.2f ms  max %.2f ms", v_.size(), q(0.50), q(0.99),
                  v_.back());
    return s;
  }

 private:
  std::mutex mu_;
  std::vector<double> v_;
};

// The 1-minute load average (/proc/loadavg); -1 if unreadable.
double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = -1;
  in >> one;
  return one;
}

int64_t RssKiB(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  }
  return -1;
}

bool ParseFlags(int argc, char** argv, Flags* f) {
  f->hxdemd = (std::filesystem::path(argv[0]).parent_path() / "../../server/hxdemd").string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](double* out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      *out = std::strtod(argv[++i], &end);
      return end != argv[i] && *end == '\0' && *out >= 0;
    };
    double v = 0;
    if (a == "--hxdemd" && i + 1 < argc) {
      f->hxdemd = argv[++i];
    } else if (a == "--store-sync" && i + 1 < argc) {
      f->store_sync = argv[++i];
    } else if (a == "--job-nice" && next(&v) && v <= 19 && v == static_cast<int>(v)) {
      f->job_nice = std::to_string(static_cast<int>(v));
    } else if (a == "--seconds" && next(&v) && v > 0 && v <= 600) {
      f->seconds = v;
    } else if (a == "--submitters" && next(&v) && v >= 1 && v <= 200) {
      f->submitters = static_cast<int>(v);
    } else if (a == "--jobs-each" && next(&v) && v >= 1 && v <= 100) {
      f->jobs_each = static_cast<int>(v);
    } else if (a == "--watchers" && next(&v) && v <= 1000) {
      f->watchers = static_cast<int>(v);
    } else if (a == "--watched" && next(&v) && v >= 1 && v <= 100) {
      f->watched = static_cast<int>(v);
    } else {
      std::fprintf(stderr,
                   "usage: hxdem-load [--hxdemd PATH] [--seconds S<=600] [--submitters N<=200] "
                   "[--jobs-each N<=100] [--watchers N<=1000] [--watched N<=100] [--store-sync full|normal] "
                   "[--job-nice N<=19]\n(bad or "
                   "out-of-range argument: %s)\n",
                   a.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  if (!ParseFlags(argc, argv, &flags)) return 2;
  const hxdem::casefile::CaseOrViolations parsed = hxdem::casefile::ParseCaseJson(kTinyCase);
  if (!parsed.ok()) return 2;
  const hxdem::v1::Case& tiny = *parsed;

  // ---- the server: ours alone, on loopback.
  char dir_template[] = "/tmp/hxdem-load-XXXXXX";
  if (mkdtemp(dir_template) == nullptr) return 2;
  const std::string dir = dir_template;
  int out_pipe[2];
  if (pipe(out_pipe) != 0) return 2;
  const pid_t server = fork();
  if (server == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    const std::string log = dir + "/hxdemd.log";
    std::freopen(log.c_str(), "w", stderr);
    close(out_pipe[0]);
    const std::string data = dir + "/data";
    std::vector<const char*> args = {"hxdemd",  "--listen", "127.0.0.1:0", "--data-dir",   data.c_str(),
                                     "--workers", "1",      "--threads",   "1",            "--store-sync",
                                     flags.store_sync.c_str()};
    if (!flags.job_nice.empty()) {
      args.push_back("--job-nice");
      args.push_back(flags.job_nice.c_str());
    }
    args.push_back(nullptr);
    execv(flags.hxdemd.c_str(), const_cast<char* const*>(args.data()));
    _exit(127);
  }
  close(out_pipe[1]);
  std::string first_line;
  char c;
  while (read(out_pipe[0], &c, 1) == 1 && c != '\n') first_line += c;
  const size_t at = first_line.find("127.0.0.1:");
  if (at == std::string::npos) {
    std::fprintf(stderr, "hxdem-load: %s did not start (%s); see %s/hxdemd.log\n", flags.hxdemd.c_str(),
                 first_line.c_str(), dir.c_str());
    return 2;
  }
  const std::string address = first_line.substr(at, first_line.find(' ', at) - at);
  std::printf("hxdem-load: hxdemd pid %d on %s, data in %s\n", server, address.c_str(), dir.c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int64_t rss_before = RssKiB(server);
  const double load_before = LoadAverage();

  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  const std::string run = std::to_string(getpid());
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(flags.seconds);
  std::atomic<bool> stop{false};

  Samples submit_ms, get_ms, list_ms, lag_ms, snapshot_skew_ms, progress_lag_ms, job_lag_ms;
  std::mutex mu;
  std::map<std::string, std::string> job_of_request;  // request_id -> job id
  std::vector<std::string> job_ids;                   // in acceptance order
  int64_t retry_mismatches = 0, submit_failures = 0;
  std::atomic<int> accepted{0};

  // ---- submitters: the watched jobs first, at priority 10.
  std::vector<std::thread> threads;
  for (int s = 0; s < flags.submitters; ++s) {
    threads.emplace_back([&, s] {
      auto stub = Simulations::NewStub(channel);
      for (int j = 0; j < flags.jobs_each && Clock::now() < deadline; ++j) {
        hxdem::v1::SubmitJobRequest request;
        *request.mutable_case_() = tiny;
        request.set_request_id("load-" + run + "-" + std::to_string(s) + "-" + std::to_string(j));
        (*request.mutable_labels())["load"] = run;
        const int index = s * flags.jobs_each + j;
        if (index < flags.watched) request.set_priority(10);
        std::string first_id;
        for (int send = 0; send < 2; ++send) {  // the second send is the idempotent retry
          for (int attempt = 0; attempt < 5; ++attempt) {
            grpc::ClientContext ctx;
            ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
            hxdem::v1::Job job;
            const auto t0 = Clock::now();
            const grpc::Status st = stub->SubmitJob(&ctx, request, &job);
            submit_ms.Add(Ms(Clock::now() - t0));
            if (st.ok()) {
              std::lock_guard<std::mutex> lock(mu);
              if (send == 0) {
                first_id = job.id();
                job_of_request[request.request_id()] = job.id();
                job_ids.push_back(job.id());
                ++accepted;
              } else if (job.id() != first_id) {
                ++retry_mismatches;
              }
              break;
            }
            if (st.error_code() != grpc::StatusCode::UNAVAILABLE &&
                st.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
              std::lock_guard<std::mutex> lock(mu);
              ++submit_failures;
              std::fprintf(stderr, "submit %s: %s\n", request.request_id().c_str(), st.error_message().c_str());
              break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(100 << attempt));
          }
        }
      }
    });
  }

  // ---- watchers: each records when it saw (job, event key).
  std::mutex watch_mu;
  std::map<std::string, std::map<std::string, Clock::time_point>> first_seen;  // job -> key -> time
  std::map<std::string, std::map<std::string, Clock::time_point>> first_snapshot;  // the same, first events
  std::atomic<int> watch_streams_ok{0}, watch_streams_failed{0};
  for (int w = 0; w < flags.watchers; ++w) {
    threads.emplace_back([&, w] {
      const int target = w % flags.watched;
      std::string id;
      while (id.empty() && !stop && Clock::now() < deadline) {
        {
          std::lock_guard<std::mutex> lock(mu);
          // The watched jobs: the first `watched` accepted ones.
          if (static_cast<int>(job_ids.size()) > target) id = job_ids[target];
        }
        if (id.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (id.empty()) return;
      auto stub = Simulations::NewStub(channel);
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::seconds>(deadline - Clock::now()) +
                       std::chrono::seconds(5));
      hxdem::v1::WatchJobRequest request;
      request.set_job_id(id);
      auto reader = stub->WatchJob(&ctx, request);
      hxdem::v1::JobEvent event;
      // A stream's first event is the job as it stood when this watcher
      // subscribed, not a published one: how much later than another
      // watcher's it came says when each subscribed (the watchers start
      // at different times), not how fast events go out. Kept apart.
      bool snapshot = true;
      while (reader->Read(&event)) {
        const auto now = Clock::now();
        std::string key;
        if (event.has_progress()) {
          key = "p" + std::to_string(event.progress().step());
        } else {
          key = "j" + std::to_string(event.job().state());
        }
        std::lock_guard<std::mutex> lock(watch_mu);
        auto& seen = (snapshot ? first_snapshot : first_seen)[id];
        auto [it, inserted] = seen.emplace(key, now);
        if (!inserted) {
          const double lag = Ms(now - it->second);
          if (snapshot) {
            snapshot_skew_ms.Add(lag);
          } else {
            lag_ms.Add(lag);
            (event.has_progress() ? progress_lag_ms : job_lag_ms).Add(lag);
          }
        }
        snapshot = false;
      }
      (reader->Finish().ok() ? watch_streams_ok : watch_streams_failed)++;
    });
  }

  // ---- pollers: GetJob and ListJobs against whatever exists.
  for (int p = 0; p < flags.pollers; ++p) {
    threads.emplace_back([&, p] {
      auto stub = Simulations::NewStub(channel);
      std::mt19937 rng(p);
      while (!stop && Clock::now() < deadline) {
        std::string id;
        {
          std::lock_guard<std::mutex> lock(mu);
          if (!job_ids.empty()) id = job_ids[rng() % job_ids.size()];
        }
        if (!id.empty()) {
          grpc::ClientContext ctx;
          ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
          hxdem::v1::GetJobRequest request;
          request.set_job_id(id);
          hxdem::v1::Job job;
          const auto t0 = Clock::now();
          (void)stub->GetJob(&ctx, request, &job);
          get_ms.Add(Ms(Clock::now() - t0));
        }
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
        hxdem::v1::ListJobsRequest request;
        request.set_page_size(50);
        hxdem::v1::ListJobsResponse response;
        const auto t0 = Clock::now();
        (void)stub->ListJobs(&ctx, request, &response);
        list_ms.Add(Ms(Clock::now() - t0));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }

  // ---- a canceller: random jobs beyond the watched ones, about 2 a second.
  std::atomic<int> cancels{0};
  threads.emplace_back([&] {
    auto stub = Simulations::NewStub(channel);
    std::mt19937 rng(12345);
    while (!stop && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      std::string id;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (static_cast<int>(job_ids.size()) > flags.watched) {
          id = job_ids[flags.watched + rng() % (job_ids.size() - flags.watched)];
        }
      }
      if (id.empty()) continue;
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      hxdem::v1::CancelJobRequest request;
      request.set_job_id(id);
      hxdem::v1::Job job;
      if (stub->CancelJob(&ctx, request, &job).ok()) ++cancels;
    }
  });

  // ---- the end: every watched job finished (or the deadline), then stop.
  auto stub = Simulations::NewStub(channel);
  const int expected = flags.submitters * flags.jobs_each;
  // The watched jobs as the server has them now (those GetJob answers).
  const auto watched_jobs = [&] {
    std::vector<std::string> ids;
    {
      std::lock_guard<std::mutex> lock(mu);
      ids.assign(job_ids.begin(), job_ids.begin() + std::min<size_t>(flags.watched, job_ids.size()));
    }
    std::vector<hxdem::v1::Job> jobs;
    for (const std::string& id : ids) {
      grpc::ClientContext ctx;
      hxdem::v1::GetJobRequest request;
      request.set_job_id(id);
      hxdem::v1::Job job;
      if (stub->GetJob(&ctx, request, &job).ok()) jobs.push_back(std::move(job));
    }
    return std::make_pair(ids.size(), jobs);
  };
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    if (accepted.load() + submit_failures < expected) continue;
    const auto [count, jobs] = watched_jobs();
    const auto done = std::count_if(jobs.begin(), jobs.end(), [](const hxdem::v1::Job& job) {
      return job.state() >= hxdem::v1::JOB_STATE_SUCCEEDED;
    });
    if (static_cast<size_t>(done) == count) break;
  }
  const double load_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double load_after = LoadAverage();
  // How long the watched jobs ran (claim to end), from the server's record.
  Samples run_ms;
  for (const hxdem::v1::Job& job : watched_jobs().second) {
    if (job.state() == hxdem::v1::JOB_STATE_SUCCEEDED && job.started_unix_ms() > 0) {
      run_ms.Add(static_cast<double>(job.finished_unix_ms() - job.started_unix_ms()));
    }
  }
  stop = true;
  // Cancel what is left so the server goes idle; the watches end with their jobs.
  std::vector<std::string> all;
  {
    std::lock_guard<std::mutex> lock(mu);
    all = job_ids;
  }
  for (const std::string& id : all) {
    grpc::ClientContext ctx;
    hxdem::v1::CancelJobRequest request;
    request.set_job_id(id);
    hxdem::v1::Job job;
    (void)stub->CancelJob(&ctx, request, &job);
  }
  for (std::thread& t : threads) t.join();

  // ---- lost and duplicated: the server's list of this run's jobs.
  std::map<std::string, int> listed;  // job id -> times listed
  std::string token;
  do {
    grpc::ClientContext ctx;
    hxdem::v1::ListJobsRequest request;
    (*request.mutable_labels())["load"] = run;
    request.set_page_size(1000);
    request.set_page_token(token);
    hxdem::v1::ListJobsResponse response;
    const grpc::Status st = stub->ListJobs(&ctx, request, &response);
    if (!st.ok()) {
      std::fprintf(stderr, "hxdem-load: ListJobs failed: %s\n", st.error_message().c_str());
      break;
    }
    for (const auto& j : response.jobs()) {
      ++listed[j.id()];
    }
    token = response.next_page_token();
  } while (!token.empty());
  int lost = 0, duplicated = 0;
  for (const auto& [request_id, id] : job_of_request) {
    if (!listed.count(id)) ++lost;
  }
  // A job listed twice, a retry that got another job, or more jobs than
  // accepted requests (a retry that made a second job).
  for (const auto& [id, n] : listed) duplicated += n - 1;
  duplicated += static_cast<int>(retry_mismatches);
  duplicated += std::max(0, static_cast<int>(listed.size()) - static_cast<int>(job_of_request.size()));
  const int64_t rss_after = RssKiB(server);

  std::printf("hxdem-load: %d submitters x %d jobs (+1 idempotent retry each), %d watchers on %d jobs, %d "
              "pollers, random cancels; store-sync %s; job nice %s; %.1f s of load\n",
              flags.submitters, flags.jobs_each, flags.watchers, flags.watched, flags.pollers,
              flags.store_sync.c_str(), flags.job_nice.empty() ? "the server's default" : flags.job_nice.c_str(),
              load_seconds);
  std::printf("  Submit   %s\n", submit_ms.Summary().c_str());
  std::printf("  GetJob   %s\n", get_ms.Summary().c_str());
  std::printf("  ListJobs %s\n", list_ms.Summary().c_str());
  std::printf("  watcher lag behind the first watcher of the same event: %s\n", lag_ms.Summary().c_str());
  std::printf("    of which Progress events: %s\n", progress_lag_ms.Summary().c_str());
  std::printf("    of which Job events (state changes): %s\n", job_lag_ms.Summary().c_str());
  std::printf("  (first event of each stream, the job at subscription, behind the first watcher's: %s)\n",
              snapshot_skew_ms.Summary().c_str());
  std::printf("  watch streams ended OK %d, with an error %d\n", watch_streams_ok.load(),
              watch_streams_failed.load());
  std::printf("  jobs accepted %zu, listed %zu, lost %d, duplicated %d, submit errors %lld, cancels %d\n",
              job_of_request.size(), listed.size(), lost, duplicated, static_cast<long long>(submit_failures),
              cancels.load());
  std::printf("  server RSS before %lld KiB, after %lld KiB\n", static_cast<long long>(rss_before),
              static_cast<long long>(rss_after));
  std::printf("  watched jobs' run time (claim to end, SUCCEEDED ones): %s\n", run_ms.Summary().c_str());
  std::printf("  load average (1 min) at the start %.2f, at the end %.2f\n", load_before, load_after);

  kill(server, SIGTERM);
  int status = 0;
  waitpid(server, &status, 0);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return lost == 0 && duplicated == 0 ? 0 : 1;
}
