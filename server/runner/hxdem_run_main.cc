// hxdem-run: runs one case file locally, with the same code path as the
// server (RunJob), and prints the results table. The table and the progress
// line are the client's (`hxdem results`, `hxdem watch`): hxdem-run converts
// through the runner's protos (results_proto.h) and prints with them.
//
//   hxdem-run CASE.json --out DIR [--threads N] [--max-particles N] [--quiet]
//             [--checkpoint-minutes M] [--resume]
//   hxdem-run CASE.json --resolved-config
//
// Exit codes: 0 ok, 2 invalid case or usage, 3 run failed, 130 cancelled.
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hxdem/case/case_file.h"
#include "server/runner/resolved_config.h"
#include "client/job_format.h"  // client/: hxdem_cli_format
#include "client/progress_bar.h"
#include "client/results_format.h"
#include "server/runner/results_proto.h"
#include "server/runner/run_job.h"
#include "server/runner/study_from_case.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitFailed = 3;
constexpr int kExitCancelled = 130;  // 128 + SIGINT, as shells report it

// Off a terminal (a log file, CI): one progress line every 5 s and at every
// phase change.
constexpr double kPlainProgressInterval = 5.0;

constexpr const char* kUsage =
    "usage: hxdem-run CASE.json --out DIR [--threads N] [--max-particles N] [--quiet]\n"
    "                 [--checkpoint-minutes M] [--resume]\n"
    "       hxdem-run CASE.json --resolved-config\n"
    "\n"
    "Runs the heat-exchanger study of CASE.json (a hxdem.v1.Case in JSON; see\n"
    "cases/README.md) and writes DIR/results.h5, DIR/results.xmf (open it in\n"
    "ParaView) and DIR/summary.json.\n"
    "\n"
    "  --out DIR            output directory (created if missing; files replaced)\n"
    "  --threads N          engine threads, N >= 0 (0: all cores); default: the case's\n"
    "  --max-particles N    refuse a fill above N particles (default 200000)\n"
    "  --quiet              no progress display, only the results\n"
    "  --checkpoint-minutes M  write the run's whole state to DIR/checkpoint.hxck every\n"
    "                       M minutes (decimals allowed) and when stopped by Ctrl-C;\n"
    "                       removed when the run ends. Default: no checkpoints\n"
    "  --resume             resume from DIR/checkpoint.hxck if it is there and intact\n"
    "                       (same case and build); otherwise start from zero, saying why.\n"
    "                       The results are bitwise those of an uninterrupted run\n"
    "  --resolved-config    print the configuration the case resolves to (defaults,\n"
    "                       tubes, regions, voidage areas, time step) as JSON and\n"
    "                       exit without running (used by validation/liggghts/)\n"
    "  --help               this text\n"
    "\n"
    "Ctrl-C stops the run cleanly (a second Ctrl-C kills it at once).\n"
    "\n"
    "Exit codes: 0 ok, 2 invalid case or usage, 3 run failed, 130 cancelled.\n";

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");

extern "C" void OnSigint(int) {
  g_stop.store(true);
  // write(2) is async-signal-safe; stdio is not.
  constexpr char kMsg[] = "\nhxdem-run: stopping (Ctrl-C again to kill)...\n";
  const ssize_t ignored = write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
  (void)ignored;
}

struct Args {
  std::string case_path;
  std::string out_dir;
  int threads = -1;
  int64_t max_particles = 0;
  bool quiet = false;
  bool help = false;
  bool resolved_config = false;
  double checkpoint_minutes = 0;      // 0: no checkpoints
  int64_t checkpoint_every_steps = 0;  // --checkpoint-every-steps (tests, not in --help)
  bool resume = false;
};

template <typename T>
std::optional<T> ParseNumber(std::string_view s) {
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

hxdem::Status Usage(std::string message) { return hxdem::Status::InvalidArgument(std::move(message)); }

// Parses argv: the arguments, or a usage error naming what is wrong.
hxdem::Result<Args> ParseArgs(int argc, char** argv) {
  Args parsed;
  Args* a = &parsed;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string_view arg = args[i];
    // The value after a flag, consuming it; none at the end of the line.
    auto value = [&]() -> std::optional<std::string_view> {
      if (i + 1 >= args.size()) return std::nullopt;
      return args[++i];
    };
    if (arg == "--help" || arg == "-h") {
      a->help = true;
      return parsed;  // the usage text, whatever else the line holds
    } else if (arg == "--quiet" || arg == "-q") {
      a->quiet = true;
    } else if (arg == "--resolved-config") {
      a->resolved_config = true;
    } else if (arg == "--out") {
      const auto v = value();
      if (!v || v->empty()) return Usage("--out needs a directory, e.g. --out runs/quick");
      a->out_dir = std::string(*v);
    } else if (arg == "--threads") {
      const auto v = value();
      const auto n = v ? ParseNumber<int>(*v) : std::nullopt;
      if (!n || *n < 0) return Usage("--threads needs a whole number >= 0 (0: all cores)");
      a->threads = *n;
    } else if (arg == "--resume") {
      a->resume = true;
    } else if (arg == "--checkpoint-minutes") {
      const auto v = value();
      const std::string text = v ? std::string(*v) : "";
      char* end = nullptr;
      const double m = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !(m > 0 && m <= 1e6)) {
        return "--checkpoint-minutes needs a number of minutes > 0, e.g. 10 or 0.5";
      }
      a->checkpoint_minutes = m;
    } else if (arg == "--checkpoint-every-steps") {
      const auto v = value();
      const auto n = v ? ParseNumber<int64_t>(*v) : std::nullopt;
      if (!n || *n <= 0) return "--checkpoint-every-steps needs a whole number > 0";
      a->checkpoint_every_steps = *n;
    } else if (arg == "--max-particles") {
      const auto v = value();
      const auto n = v ? ParseNumber<int64_t>(*v) : std::nullopt;
      if (!n || *n <= 0) return Usage("--max-particles needs a whole number > 0, e.g. 200000");
      a->max_particles = *n;
    } else if (!arg.empty() && arg[0] == '-') {
      return Usage("unknown option '" + std::string(arg) + "' (see --help)");
    } else if (a->case_path.empty()) {
      a->case_path = std::string(arg);
    } else {
      return Usage("more than one case file given ('" + a->case_path + "' and '" + std::string(arg) +
                   "'); run one case at a time");
    }
  }
  if (a->case_path.empty()) return Usage("no case file given");
  if (a->out_dir.empty() && !a->resolved_config) return Usage("no output directory given: add --out DIR");
  return parsed;
}

double NowSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

int Run(const Args& args) {
  // The wording of `hxdem validate` for a case that does not parse or validate.
  const hxdem::casefile::CaseOrViolations loaded = hxdem::casefile::LoadCaseFile(args.case_path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "hxdem-run: %s\n",
                 hxdem::casefile::InvalidCaseMessage(args.case_path, loaded.error()).c_str());
    return kExitUsage;
  }
  const hxdem::v1::Case& c = *loaded;
  hxdem::casefile::Limits limits;
  if (args.max_particles > 0) limits.max_particles = args.max_particles;
  const std::vector<hxdem::casefile::Violation> violations = hxdem::casefile::ValidateCase(c, limits);
  if (!violations.empty()) {
    std::fprintf(stderr, "hxdem-run: %s\n",
                 hxdem::casefile::InvalidCaseMessage(args.case_path, violations).c_str());
    return kExitUsage;
  }
  if (args.resolved_config) {
    std::vector<std::string> area_notes;
    const hxdem::StudyConfig resolved = hxdem::server::StudyConfigFromCase(c, &area_notes);
    std::fputs(hxdem::server::ResolvedConfigJson(resolved, area_notes).c_str(), stdout);
    return kExitOk;
  }

  struct sigaction sa {};
  sa.sa_handler = OnSigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // the second Ctrl-C gets the default: terminate
  sigaction(SIGINT, &sa, nullptr);

  // The progress line of `hxdem watch`, from the same proto: one format.
  hxdem::cli::ProgressBar display(std::cerr, isatty(STDERR_FILENO) == 1, kPlainProgressInterval);
  hxdem::server::JobProgressObserver observer;
  if (!args.quiet) {
    observer = [&display](const hxdem::v1::Progress& p) {
      display.Update(hxdem::cli::ToSnapshot(p), NowSeconds());
    };
  }
  hxdem::server::RunJobOptions options;
  options.threads = args.threads;
  options.max_particles = args.max_particles;
  const std::string checkpoint = (std::filesystem::path(args.out_dir) / "checkpoint.hxck").string();
  if (args.checkpoint_minutes > 0 || args.checkpoint_every_steps > 0) {
    std::error_code ec;
    std::filesystem::create_directories(args.out_dir, ec);
    options.checkpoint_path = checkpoint;
    options.checkpoint_minutes = args.checkpoint_minutes;
    options.checkpoint_every_steps = args.checkpoint_every_steps;
  }
  if (args.resume) options.resume_from = checkpoint;
  options.log = [](const std::string& m) { std::fprintf(stderr, "hxdem-run: %s\n", m.c_str()); };

  hxdem::Result<hxdem::server::JobRun> out =
      hxdem::server::RunJob(c, args.out_dir, options, observer, &g_stop);
  display.Finish("");
  if (!out.ok()) {
    const hxdem::Status& s = out.status();
    if (s.code() == hxdem::Status::Code::kCancelled) {
      std::fprintf(stderr, "hxdem-run: cancelled: %s\n", s.message().c_str());
      if (!options.checkpoint_path.empty() && std::filesystem::exists(checkpoint)) {
        std::fprintf(stderr, "hxdem-run: the state is in %s; add --resume to carry on\n", checkpoint.c_str());
      }
      return kExitCancelled;
    }
    std::fprintf(stderr, "hxdem-run: %s: %s\n",
                 s.code() == hxdem::Status::Code::kInvalidArgument ? "invalid case" : "run failed",
                 s.message().c_str());
    return s.code() == hxdem::Status::Code::kInvalidArgument ? kExitUsage : kExitFailed;
  }
  // The table of `hxdem results`, from the same proto: one format.
  std::printf("\n%s\n", hxdem::cli::FormatResultsTable(out->results).c_str());
  std::printf("Files:\n  %s\n  %s  (open in ParaView)\n  %s\n", out->h5_path.c_str(),
              out->xmf_path.c_str(), out->summary_json_path.c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  const hxdem::Result<Args> args = ParseArgs(argc, argv);
  if (args.ok() && args->help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  if (!args.ok()) {
    // The first line of the usage text, not all of it: the error is the news.
    const std::string_view usage(kUsage);
    std::fprintf(stderr, "hxdem-run: %s\n%.*s (see --help)\n", args.status().message().c_str(),
                 static_cast<int>(usage.find('\n')), usage.data());
    return kExitUsage;
  }
  return Run(*args);
}
