// End-to-end: the real `hxdem` binary against a real `hxdemd` on a free port
// with a scratch data directory. Every check is on what a user sees: exit
// codes, stdout/stderr text and the downloaded file.
//
// The simulation is a deliberately tiny case (a 0.3 m x 0.1 m periodic slab,
// one tube, a few hundred 40 mm particles, K = 1500) so a full
// submit-to-results run takes seconds on one core.

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/client/subprocess.h"

namespace hxdem::testing {
namespace {

namespace fs = std::filesystem;

constexpr double kCommandTimeout = 30;  // [s] for one unary command
constexpr double kRunTimeout = 240;     // [s] for a whole tiny study

// The tiny case. `time_scale` 1500 makes it fast; `slow` (K = 1) makes the
// discharge last hours so there is something to cancel.
// kePerParticle 1e-6 J: with the default cdt rolling model this small bed
// keeps about 3e-7 J per particle (a slow spin; the largest speed 5e-4 m/s)
// and can miss the default 1e-7 within maxTime.
std::string TinyCase(bool slow) {
  std::ostringstream s;
  s << R"({
  "name": ")" << (slow ? "tiny-slow" : "tiny") << R"(",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": true, "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}],
  "timeScale": )" << (slow ? 1 : 1500) << R"(,
  "numerics": {"threads": 1},
  "settle": {"maxTime": 5, "kePerParticle": 1e-6},
  "stop": {"maxPhysicalTime": 2000}
})";
  return s.str();
}

// Three independent mistakes; validation must report all of them.
constexpr char kBadCase[] = R"({
  "exchanger": {"width": -1, "height": 0.2, "fillHeight": 0.1},
  "timeScale": 0.5
})";

std::string WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch directory removed at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (fs::temp_directory_path() / "hxdem_e2e_XXXXXX").string();
    if (mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// hxdemd on 127.0.0.1:0 with its own data dir; the chosen port is read from
// the "hxdemd listening on HOST:PORT" line it prints at start.
class Daemon {
 public:
  static std::optional<Daemon> Start(const fs::path& scratch, std::string* error,
                                     const std::string& listen = "127.0.0.1:0",
                                     const std::vector<std::string>& extra = {}) {
    const std::string data_dir = (scratch / "data").string();
    std::vector<std::string> argv = {HXDEMD_PATH, "--listen", listen, "--data-dir", data_dir,
                                     "--workers", "1", "--threads", "1"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::optional<Child> child = Child::Spawn(argv, {}, scratch.string(), error);
    if (!child) return std::nullopt;
    const std::regex listening(R"(listening on ([0-9.]+):([0-9]+))");
    const double deadline = NowSeconds() + 30;
    while (NowSeconds() < deadline) {
      std::smatch m;
      const std::string out = child->StdoutSoFar();
      if (std::regex_search(out, m, listening)) return Daemon(std::move(*child), m[1].str() + ":" + m[2].str());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    *error = "hxdemd did not report its address within 30 s; stderr:\n" + child->StderrSoFar();
    return std::nullopt;
  }

  Daemon(Daemon&&) = default;
  ~Daemon() {
    child_.Signal(SIGTERM);
    (void)child_.Wait(15);
  }

  const std::string& address() const { return address_; }

 private:
  Daemon(Child child, std::string address) : child_(std::move(child)), address_(std::move(address)) {}
  Child child_;
  std::string address_;
};

class ClientE2eTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(scratch_.path().empty()) << "cannot create a scratch directory"; }

  void StartDaemon(const std::string& listen = "127.0.0.1:0", const std::vector<std::string>& extra = {}) {
    std::string error;
    std::optional<Daemon> started = Daemon::Start(scratch_.path(), &error, listen, extra);
    ASSERT_TRUE(started.has_value()) << error;
    daemon_.emplace(std::move(*started));
  }

  // Runs `hxdem ARGS --server <daemon>` with HXDEM_SERVER unset.
  ProcessResult Hxdem(std::vector<std::string> args, double timeout_s = kCommandTimeout) {
    std::vector<std::string> argv = {HXDEM_CLIENT_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    if (daemon_) {
      argv.push_back("--server");
      argv.push_back(daemon_->address());
    }
    return RunProcess(argv, {{"HXDEM_SERVER", std::nullopt}}, scratch_.path().string(), timeout_s);
  }

  std::string CasePath(bool slow) {
    return WriteFile(scratch_.path() / (slow ? "slow.json" : "tiny.json"), TinyCase(slow));
  }

  // Polls `hxdem status` until the state line shows `state` or `timeout_s` passes.
  bool WaitForState(const std::string& id, const std::string& state, double timeout_s) {
    const double deadline = NowSeconds() + timeout_s;
    while (NowSeconds() < deadline) {
      const ProcessResult r = Hxdem({"status", id});
      if (r.exit_code == 0 && r.out.find("state:       " + state) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

  ScratchDir scratch_;
  std::optional<Daemon> daemon_;
};

std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

TEST_F(ClientE2eTest, ValidateGoodAndBadCasesOffline) {
  const std::string nobody = "127.0.0.1:" + std::to_string(UnusedLocalPort());
  const ProcessResult good = Hxdem({"validate", CasePath(false), "--server", nobody});
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find(": valid"), std::string::npos) << good.out;
  EXPECT_NE(good.out.find("checked against the default limits: the server at " + nobody + " did not answer"),
            std::string::npos)
      << good.out;

  const ProcessResult bad =
      Hxdem({"validate", WriteFile(scratch_.path() / "bad.json", kBadCase), "--server", nobody});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("(3 problems)"), std::string::npos) << bad.err;
  for (const char* field : {"\n  exchanger.width: ", "\n  exchanger.fillHeight: ", "\n  timeScale: "}) {
    EXPECT_NE(bad.err.find(field), std::string::npos) << "missing " << field << " in\n" << bad.err;
  }

  const ProcessResult missing = Hxdem({"validate", (scratch_.path() / "absent.json").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
}

// hxdem validate applies the limits of the server it talks to: a server
// with --max-particles 50 refuses the tiny case, and so does validate.
TEST_F(ClientE2eTest, ValidateAppliesTheServersLimits) {
  StartDaemon("127.0.0.1:0", {"--max-particles", "50"});
  const ProcessResult r = Hxdem({"validate", CasePath(false)});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("the limit is 50"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(checked against the limits of the server at " + daemon_->address() + ")"),
            std::string::npos)
      << r.err;
  const ProcessResult info = Hxdem({"info"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("estimated peak memory per job"), std::string::npos) << info.out;
}

TEST_F(ClientE2eTest, UsageErrorsAndHelp) {
  EXPECT_EQ(Hxdem({"frobnicate"}).exit_code, 1);
  const ProcessResult help = Hxdem({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("5  server unreachable"), std::string::npos) << help.out;
  const ProcessResult fetch_help = Hxdem({"fetch", "--help"});
  EXPECT_EQ(fetch_help.exit_code, 0);
  EXPECT_NE(fetch_help.out.find("usage: hxdem fetch ID --out FILE.h5"), std::string::npos);
}

TEST_F(ClientE2eTest, DeadServerIsReportedWithinSeconds) {
  const int port = UnusedLocalPort();
  ASSERT_GT(port, 0);
  const std::string address = "127.0.0.1:" + std::to_string(port);
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"status", "j-0000000000000000"}, {"list"}, {"submit", CasePath(false)}}) {
    std::vector<std::string> argv = {HXDEM_CLIENT_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    const ProcessResult r = RunProcess(argv, {{"HXDEM_SERVER", address}}, scratch_.path().string(), 20);
    EXPECT_EQ(r.exit_code, 5) << args[0] << ": " << r.err;
    EXPECT_LT(r.seconds, 10.0) << args[0];
    EXPECT_NE(r.err.find("cannot reach hxdem server at " + address + " (connection refused): start it with "
                         "`hxdemd` or set --server/HXDEM_SERVER"),
              std::string::npos)
        << r.err;
  }
}

TEST_F(ClientE2eTest, UnknownJobIsNotFound) {
  StartDaemon();
  for (const char* cmd : {"status", "watch", "cancel", "results"}) {
    const ProcessResult r = Hxdem({cmd, "j-0000000000000000"});
    EXPECT_EQ(r.exit_code, 6) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("j-0000000000000000"), std::string::npos) << cmd << ": " << r.err;
  }
  const ProcessResult f = Hxdem({"fetch", "j-0000000000000000", "--out", (scratch_.path() / "x.h5").string()});
  EXPECT_EQ(f.exit_code, 6) << f.err;
  EXPECT_FALSE(fs::exists(scratch_.path() / "x.h5.part"));
}

TEST_F(ClientE2eTest, ServerRejectsAnInvalidCaseListingEveryViolation) {
  StartDaemon();
  const ProcessResult r = Hxdem({"submit", WriteFile(scratch_.path() / "bad.json", kBadCase)});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  for (const char* field : {"exchanger.width: ", "exchanger.fillHeight: ", "timeScale: "}) {
    EXPECT_NE(r.err.find(field), std::string::npos) << "missing " << field << " in\n" << r.err;
  }
}

// The whole happy path on one job: submit --watch, status, list, results in
// every format, fetch with checksum.
TEST_F(ClientE2eTest, SubmitWatchResultsFetch) {
  StartDaemon();
  const ProcessResult submit =
      Hxdem({"submit", CasePath(false), "--label", "suite=e2e", "--priority", "3", "--watch"}, kRunTimeout);
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  const std::string id = FirstLine(submit.out);
  ASSERT_TRUE(std::regex_match(id, std::regex("j-[0-9a-f]{16}"))) << submit.out;
  // Not a terminal: plain lines, no carriage returns; ends with the verdict.
  EXPECT_EQ(submit.out.find('\r'), std::string::npos);
  EXPECT_NE(submit.out.find("job " + id + " SUCCEEDED"), std::string::npos) << submit.out;

  const ProcessResult status = Hxdem({"status", id});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("state:       SUCCEEDED"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("suite=e2e"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("priority:    3"), std::string::npos) << status.out;

  const ProcessResult list = Hxdem({"list", "--state", "succeeded", "--label", "suite=e2e"});
  EXPECT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find(id), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("SUCCEEDED"), std::string::npos) << list.out;
  const ProcessResult none = Hxdem({"list", "--label", "suite=other"});
  EXPECT_EQ(none.exit_code, 0);
  EXPECT_EQ(none.out.find(id), std::string::npos) << "the label filter must exclude the job";
  EXPECT_EQ(Hxdem({"list", "--state", "bogus"}).exit_code, 1);

  const ProcessResult table = Hxdem({"results", id});
  EXPECT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("Residence time"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("time scale K [-]"), std::string::npos) << table.out;

  const ProcessResult json = Hxdem({"results", id, "--format", "json"});
  EXPECT_EQ(json.exit_code, 0) << json.err;
  EXPECT_NE(json.out.find("\"jobId\": \"" + id + "\""), std::string::npos) << json.out;
  std::smatch sha;
  ASSERT_TRUE(std::regex_search(json.out, sha, std::regex(R"re("sha256": "([0-9a-f]{64})")re"))) << json.out;

  const ProcessResult csv = Hxdem({"results", id, "--format", "csv"});
  EXPECT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(FirstLine(csv.out), "section,item,quantity,value,unit");
  EXPECT_NE(csv.out.find("stats,,time_scale,1500,\n"), std::string::npos) << csv.out;

  const fs::path out = scratch_.path() / "result.h5";
  const ProcessResult fetch = Hxdem({"fetch", id, "--out", out.string()}, 60);
  EXPECT_EQ(fetch.exit_code, 0) << fetch.err;
  EXPECT_NE(fetch.out.find("sha256 " + sha[1].str() + " verified"), std::string::npos) << fetch.out;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".part"));
  const std::string h5 = ReadAll(out);
  ASSERT_GE(h5.size(), 8u);
  EXPECT_EQ(h5.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8)) << "not an HDF5 file";

  // A second watch of a finished job returns at once with its verdict.
  const ProcessResult again = Hxdem({"watch", id});
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

// A retried submit (same request id, same case) must not queue a second run.
TEST_F(ClientE2eTest, SubmitWithTheSameRequestIdIsIdempotent) {
  StartDaemon();
  const std::string path = CasePath(true);
  const ProcessResult first = Hxdem({"submit", path, "--request-id", "e2e-retry-1"});
  const ProcessResult second = Hxdem({"submit", path, "--request-id", "e2e-retry-1"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(FirstLine(first.out), FirstLine(second.out));
  EXPECT_EQ(Hxdem({"cancel", FirstLine(first.out)}).exit_code, 0);
}

TEST_F(ClientE2eTest, CancelRunningJobEndsWatchWithExitFour) {
  StartDaemon();
  const ProcessResult submit = Hxdem({"submit", CasePath(true)});
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  const std::string id = FirstLine(submit.out);
  ASSERT_TRUE(WaitForState(id, "RUNNING", 60)) << "job " << id << " never started";

  std::string error;
  std::optional<Child> watch = Child::Spawn({HXDEM_CLIENT_PATH, "watch", id, "--server", daemon_->address()},
                                            {{"HXDEM_SERVER", std::nullopt}}, scratch_.path().string(), &error);
  ASSERT_TRUE(watch.has_value()) << error;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the watch attach

  const ProcessResult cancel = Hxdem({"cancel", id});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.err;
  const ProcessResult watched = watch->Wait(30);
  EXPECT_FALSE(watched.timed_out) << "watch did not end after the cancel";
  EXPECT_EQ(watched.exit_code, 4) << watched.out << watched.err;
  EXPECT_NE(watched.err.find("job " + id + " was CANCELLED"), std::string::npos) << watched.err;

  EXPECT_TRUE(WaitForState(id, "CANCELLED", 10));
  EXPECT_EQ(Hxdem({"results", id}).exit_code, 4);
}

// `hxdem watch` across a server restart: it reconnects with backoff and
// follows the job (re-queued by the SIGTERM) on the new server to its end.
TEST_F(ClientE2eTest, WatchReconnectsAcrossAServerRestart) {
  ASSERT_NO_FATAL_FAILURE(StartDaemon());
  const std::string address = daemon_->address();
  const ProcessResult submitted = Hxdem({"submit", CasePath(/*slow=*/true)});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string id = FirstLine(submitted.out);
  ASSERT_TRUE(WaitForState(id, "RUNNING", 60));
  std::string error;
  std::optional<Child> watch = Child::Spawn({HXDEM_CLIENT_PATH, "watch", id, "--server", address},
                                            {{"HXDEM_SERVER", std::nullopt}}, scratch_.path().string(), &error);
  ASSERT_TRUE(watch.has_value()) << error;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  daemon_.reset();  // SIGTERM: the job goes back to the queue
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the watch is now retrying
  ASSERT_NO_FATAL_FAILURE(StartDaemon(address));
  ASSERT_TRUE(WaitForState(id, "RUNNING", 60));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(Hxdem({"cancel", id}).exit_code, 0);
  const ProcessResult watched = watch->Wait(60);
  EXPECT_EQ(watched.exit_code, 4) << watched.out << watched.err;  // the job's own end: CANCELLED
  EXPECT_NE(watched.err.find("reconnecting with backoff"), std::string::npos) << watched.err;
  EXPECT_NE(watched.err.find("reconnected to " + address), std::string::npos) << watched.err;
  EXPECT_NE(watched.err.find("CANCELLED"), std::string::npos) << watched.err;
}


int Occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A sweep as one submission: the product queued as a group, followed with one
// line per job, listed with its values, compared with each curve named by
// them; a bad variant rejects the whole sweep; a group is cancelled whole.
TEST_F(ClientE2eTest, SweepSubmitWatchListCompare) {
  StartDaemon();
  const ProcessResult submit =
      Hxdem({"submit", CasePath(false), "--sweep", "numerics.seed=1,2", "--watch"}, 2 * kRunTimeout);
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  const std::string group = FirstLine(submit.out);
  ASSERT_TRUE(std::regex_match(group, std::regex("g-[0-9a-f]{16}"))) << submit.out;
  EXPECT_NE(submit.err.find("group " + group + " of 2 jobs"), std::string::npos) << submit.err;
  // Not a terminal: a line per job and state change, ending SUCCEEDED.
  EXPECT_NE(submit.out.find("numerics.seed=1  SUCCEEDED"), std::string::npos) << submit.out;
  EXPECT_NE(submit.out.find("numerics.seed=2  SUCCEEDED"), std::string::npos) << submit.out;
  EXPECT_NE(submit.err.find("every job SUCCEEDED"), std::string::npos) << submit.err;

  const ProcessResult list = Hxdem({"list", "--group", group});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("numerics.seed"), std::string::npos) << list.out;  // a column per swept field
  EXPECT_EQ(Occurrences(list.out, "\nj-"), 2) << list.out;  // a row per job
  EXPECT_NE(list.err.find("2 jobs: 2 SUCCEEDED"), std::string::npos) << list.err;
  EXPECT_EQ(Hxdem({"watch", "--group", group}).exit_code, 0);  // finished: at once

  // A member's status names its group and its variant.
  std::smatch member;
  ASSERT_TRUE(std::regex_search(submit.out, member, std::regex("(j-[0-9a-f]{16})  numerics.seed=2  SUCCEEDED")))
      << submit.out;
  const ProcessResult status = Hxdem({"status", member[1].str()});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("group:       " + group + " (numerics.seed=2)\n"), std::string::npos) << status.out;

  const fs::path out = scratch_.path() / "cmp";
  const ProcessResult cmp = Hxdem({"compare", "--group", group, "--out", out.string()}, 300);
  ASSERT_EQ(cmp.exit_code, 0) << cmp.out << cmp.err;
  EXPECT_NE(cmp.out.find("comparing 2 results (numerics.seed=1, numerics.seed=2)"), std::string::npos) << cmp.out;
  EXPECT_GT(fs::file_size(out / "compare.html"), 1000u);

  // Offline, the same checks: every variant of the sweep.
  const ProcessResult offline = Hxdem({"validate", CasePath(false), "--sweep", "timeScale=1500,0.5"});
  EXPECT_EQ(offline.exit_code, 2) << offline.err;
  EXPECT_NE(offline.err.find("variant 2 of 2 (timeScale=0.5)"), std::string::npos) << offline.err;
  const ProcessResult fine = Hxdem({"validate", CasePath(false), "--sweep", "numerics.seed=1,2"});
  EXPECT_EQ(fine.exit_code, 0) << fine.err;
  EXPECT_NE(fine.out.find("every one of its 2 sweep variants"), std::string::npos) << fine.out;

  // One invalid variant (K = 0.5): exit 2 naming it, and nothing queued.
  const ProcessResult bad = Hxdem({"submit", CasePath(false), "--sweep", "timeScale=1500,0.5"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("variant 2 of 2 (timeScale=0.5)"), std::string::npos) << bad.err;
  const ProcessResult typo = Hxdem({"submit", CasePath(false), "--sweep", "tubes[0].diamter=0.05"});
  EXPECT_EQ(typo.exit_code, 2) << typo.err;
  EXPECT_NE(typo.err.find("tubes[0] has no field 'diamter'"), std::string::npos) << typo.err;
  const ProcessResult all = Hxdem({"list"});
  EXPECT_EQ(Occurrences(all.out, "\nj-"), 2) << all.out;  // still the sweep's 2 jobs

  // A sweep of slow jobs, cancelled as a group: its watcher ends with exit 4.
  const ProcessResult slow = Hxdem({"submit", CasePath(true), "--sweep", "numerics.seed=1,2,3"});
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  const std::string slow_group = FirstLine(slow.out);
  const ProcessResult cancel = Hxdem({"cancel", "--group", slow_group});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.err;
  EXPECT_NE(cancel.out.find("cancel requested"), std::string::npos) << cancel.out;
  const ProcessResult watched = Hxdem({"watch", "--group", slow_group}, 60);
  EXPECT_EQ(watched.exit_code, 4) << watched.out << watched.err;
  EXPECT_NE(watched.err.find("3 jobs: 3 CANCELLED"), std::string::npos) << watched.err;
  EXPECT_EQ(Hxdem({"list", "--group", "g-0000000000000000"}).exit_code, 6);
}

}  // namespace
}  // namespace hxdem::testing
