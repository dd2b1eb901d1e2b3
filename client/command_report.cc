// `hxdem report` and `hxdem compare`: figures and an HTML page of results.
//
// The plotting is done by the Python package python/hxdem (matplotlib),
// run as `python3 -m hxdem.report` / `-m hxdem.compare`: a real plotting
// library with vector output, and the same code a user calls from Python.
// This file resolves the inputs (a local result, or a job whose HDF5 file is
// fetched with the checksum-verified `fetch` path), finds the interpreter and
// the package, and runs it, passing its output on.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "client/commands.h"
#include "client/job_format.h"

extern char** environ;

namespace hxdem::cli {
namespace {

namespace fs = std::filesystem;

#ifndef HXDEM_PYTHON_DEFAULT
#define HXDEM_PYTHON_DEFAULT "python3"
#endif
#ifndef HXDEM_PYTHON_SOURCE_DIR
#define HXDEM_PYTHON_SOURCE_DIR ""
#endif
#ifndef HXDEM_PYTHON_BUILD_DIR
#define HXDEM_PYTHON_BUILD_DIR ""
#endif

constexpr char kPackages[] = "python3 python3-numpy python3-h5py python3-matplotlib";

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

// The directories to put on PYTHONPATH: $HXDEM_PYTHONPATH alone when set;
// else the source tree's python/ (the package) and the build tree's python/
// (the generated gRPC stubs), as configured at build time; else an installed
// share/hxdem/python beside the binary.
CliResult<std::vector<std::string>> PackageDirs() {
  if (const std::string env = Env("HXDEM_PYTHONPATH"); !env.empty()) return std::vector<std::string>{env};
  std::vector<std::string> dirs;
  std::error_code ec;
  const std::string src = HXDEM_PYTHON_SOURCE_DIR;
  if (!src.empty() && fs::exists(fs::path(src) / "hxdem" / "__init__.py", ec)) {
    dirs.push_back(src);
    if (const std::string build = HXDEM_PYTHON_BUILD_DIR; !build.empty() && fs::is_directory(build, ec)) {
      dirs.push_back(build);
    }
    return dirs;
  }
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = self.parent_path().parent_path() / "share" / "hxdem" / "python";
    if (fs::exists(installed / "hxdem" / "__init__.py", ec))
      return std::vector<std::string>{installed.string()};
  }
  return CliError{ExitCode::kReportFailed,
                  "cannot find the hxdem Python package (looked in '" + src +
                      "' and share/hxdem/python beside this binary); set HXDEM_PYTHONPATH to the python/ "
                      "directory of the hxdem source tree"};
}

// How a `python -m` run ended: its exit status and its stdout and stderr.
struct PythonRun {
  int exit_status = 0;
  std::string output;
};

// Runs `python -m module args...` with the package on PYTHONPATH; a
// kReportFailed error when python could not start or was killed.
CliResult<PythonRun> RunPython(const std::string& module, const std::vector<std::string>& args,
                               const std::vector<std::string>& package_dirs) {
  std::string python = Env("HXDEM_PYTHON");
  if (python.empty()) python = HXDEM_PYTHON_DEFAULT;
  std::string path;
  for (const std::string& d : package_dirs) path += (path.empty() ? "" : ":") + d;
  if (const std::string old = Env("PYTHONPATH"); !old.empty()) path += ":" + old;

  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0 && std::strncmp(*e, "MPLBACKEND=", 11) != 0) {
      env_strings.emplace_back(*e);
    }
  }
  env_strings.push_back("PYTHONPATH=" + path);
  env_strings.push_back("MPLBACKEND=Agg");  // files only; never a window
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);

  std::vector<std::string> argv_strings = {python, "-m", module};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return CliError{ExitCode::kReportFailed, std::string("cannot create a pipe: ") + std::strerror(errno)};
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (rc != 0) {
    close(pipe_fds[0]);
    return CliError{ExitCode::kReportFailed,
                    "cannot run '" + python + "': " + std::strerror(rc) + "; install " + kPackages +
                        " (scripts/setup.sh does) or point HXDEM_PYTHON at a python3"};
  }
  PythonRun run;
  char buf[4096];
  ssize_t n = 0;
  while ((n = read(pipe_fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0) run.output.append(buf, static_cast<size_t>(n));
  }
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status)) {
    return CliError{ExitCode::kReportFailed,
                    run.output + "\n" + python + " was killed by signal " + std::to_string(WTERMSIG(status))};
  }
  run.exit_status = WEXITSTATUS(status);
  return run;
}

bool LooksLikeJobId(const std::string& s) { return s.rfind("j-", 0) == 0 && s.find('/') == std::string::npos; }

// The result file to read: a local path as it is; a job id fetched to `fetch_to`.
CliResult<std::string> ResolveSource(const std::string& source, const std::string& fetch_to, Session& session,
                                     const Io& io) {
  std::error_code ec;
  if (fs::exists(source, ec)) return source;
  if (!LooksLikeJobId(source)) {
    return CliError::Usage("'" + source + "' is neither a result on this machine (an hxdem-run --out "
                           "directory or a results.h5 file) nor a job id (j-...)");
  }
  if (CommandStatus s = RunFetch(FetchArgs{source, fetch_to}, session, io); !s.ok()) return s.error();
  return fetch_to;
}

CommandStatus MakeOutDir(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return CliError::Usage("cannot create --out directory '" + out_dir + "': " + ec.message());
  return {};
}

CommandStatus RunModule(const std::string& module, const std::vector<std::string>& args, const Io& io) {
  const CliResult<std::vector<std::string>> dirs = PackageDirs();
  if (!dirs.ok()) return dirs.error();
  CliResult<PythonRun> run = RunPython(module, args, *dirs);
  if (!run.ok()) return run.error();
  const int rc = run->exit_status;
  std::string& output = run->output;
  while (!output.empty() && output.back() == '\n') output.pop_back();
  if (rc == 0) {
    if (!output.empty()) io.out << output << '\n';
    return {};
  }
  // The report script's own messages start with "hxdem report:"; strip it
  // since PrintError adds "hxdem: ".
  const std::string prefix = module == "hxdem.report" ? "hxdem report: " : "hxdem compare: ";
  if (output.rfind(prefix, 0) == 0) output.erase(0, prefix.size());
  if (output.find("No module named") != std::string::npos && output.find("hxdem") == std::string::npos) {
    output += "\n(install " + std::string(kPackages) + "; scripts/setup.sh does)";
  }
  return CliError{ExitCode::kReportFailed,
                  output.empty() ? module + " failed with exit status " + std::to_string(rc) : output};
}

// `hxdem compare --group G`: the group's SUCCEEDED jobs, each curve named
// by the job's swept values; the others are left out with a note.
CommandStatus CompareGroup(const CompareArgs& args, Session& session, const Io& io) {
  hxdem::v1::JobGroup group;
  const grpc::Status status = LookUpGroupForCli(session, args.group, &group);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "look up group " + args.group);
  std::vector<std::string> module_args, left_out;
  std::vector<std::string> labels;
  for (const hxdem::v1::GroupMember& m : group.members()) {
    if (!m.has_job() || m.job().state() != hxdem::v1::JOB_STATE_SUCCEEDED) {
      left_out.push_back(m.job_id() + " (" + (m.has_job() ? JobStateName(m.job().state()) : "deleted") + ")");
      continue;
    }
    const std::string fetched = (fs::path(args.out_dir) / (m.job_id() + ".h5")).string();
    const CliResult<std::string> path = ResolveSource(m.job_id(), fetched, session, io);
    if (!path.ok()) return path.error();
    module_args.push_back(*path);
    labels.push_back(SweptValues(m.values()));
  }
  std::string others;
  for (const std::string& s : left_out) others += (others.empty() ? "" : ", ") + s;
  if (module_args.size() < 2) {
    return CliError{ExitCode::kServerError,
                    "group " + group.id() + " has " + std::to_string(module_args.size()) +
                        " SUCCEEDED jobs and compare needs two or more" +
                        (others.empty() ? std::string() : " (not finished or not succeeded: " + others + ")") +
                        "; wait with `hxdem watch --group " + group.id() + "`"};
  }
  if (!left_out.empty()) io.err << "hxdem: left out of the comparison: " << others << '\n';
  for (const std::string& label : labels) module_args.insert(module_args.end(), {"--label", label});
  module_args.insert(module_args.end(), {"--out", args.out_dir});
  return RunModule("hxdem.compare", module_args, io);
}

}  // namespace

CommandStatus RunReport(const ReportArgs& args, Session& session, const Io& io) {
  if (CommandStatus s = MakeOutDir(args.out_dir); !s.ok()) return s;
  const std::string fetched = (fs::path(args.out_dir) / "results.h5").string();
  const CliResult<std::string> path = ResolveSource(args.source, fetched, session, io);
  if (!path.ok()) return path.error();
  return RunModule("hxdem.report", {*path, "--out", args.out_dir}, io);
}

CommandStatus RunCompare(const CompareArgs& args, Session& session, const Io& io) {
  if (CommandStatus s = MakeOutDir(args.out_dir); !s.ok()) return s;
  if (!args.group.empty()) return CompareGroup(args, session, io);
  std::vector<std::string> module_args;
  for (const std::string& source : args.sources) {
    const std::string fetched = (fs::path(args.out_dir) / (source + ".h5")).string();
    const CliResult<std::string> path = ResolveSource(source, fetched, session, io);
    if (!path.ok()) return path.error();
    module_args.push_back(*path);
  }
  module_args.insert(module_args.end(), {"--out", args.out_dir});
  return RunModule("hxdem.compare", module_args, io);
}

}  // namespace hxdem::cli
