#include "client/args.h"

#include <charconv>
#include <cstddef>
#include <limits>
#include <map>
#include <string_view>

namespace hxdem::cli {
namespace {

struct OptionSpec {
  std::string_view name;  // without the leading "--"
  bool takes_value;
};

struct CommandSpec {
  std::string_view name;
  std::vector<OptionSpec> options;
  std::vector<std::string_view> positionals;  // names, for messages
  bool variadic = false;  // the last positional may be repeated
};

const std::vector<CommandSpec>& Commands() {
  static const std::vector<CommandSpec> kCommands = {
      {"help", {}, {}},
      {"submit",
       {{"label", true}, {"priority", true}, {"request-id", true}, {"watch", false}, {"sweep", true}},
       {"CASE.json"}},
      {"list",
       {{"state", true}, {"label", true}, {"page-size", true}, {"page-token", true}, {"all", false},
        {"group", true}},
       {}},
      {"status", {}, {"JOB_ID"}},
      {"watch", {{"group", true}}, {"JOB_ID"}},
      {"cancel", {{"group", true}}, {"JOB_ID"}},
      {"results", {{"format", true}}, {"JOB_ID"}},
      {"fetch", {{"out", true}}, {"JOB_ID"}},
      {"validate", {{"sweep", true}}, {"CASE.json"}},
      {"delete", {}, {"JOB_ID"}},
      {"info", {}, {}},
      {"report", {{"out", true}}, {"JOB_ID|DIR"}},
      {"compare", {{"out", true}, {"group", true}}, {"JOB_ID|DIR", "JOB_ID|DIR"}, true},
  };
  return kCommands;
}

const CommandSpec* FindCommand(std::string_view name) {
  for (const CommandSpec& c : Commands()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

const OptionSpec* FindOption(const CommandSpec& c, std::string_view name) {
  for (const OptionSpec& o : c.options) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

// The command line split into its parts, before per-command interpretation.
struct RawArgs {
  const CommandSpec* command = nullptr;
  std::vector<std::string> positionals;  // after the command name
  std::multimap<std::string, std::string> options;
  std::vector<std::string> option_order;  // names as seen, for repeated-option checks
  bool help = false;
  std::optional<std::string> server, token, ca;  // the connection options
};

bool IsConnectionOption(const std::string& name) {
  return name == "server" || name == "token" || name == "ca";
}

std::string HelpHint(const CommandSpec* c) {
  if (c == nullptr || c->name == "help") return "run `hxdem --help` for usage";
  return "run `hxdem " + std::string(c->name) + " --help` for usage";
}

std::string CommandList() {
  std::string s;
  for (const CommandSpec& c : Commands()) {
    if (!s.empty()) s += ", ";
    s += c.name;
  }
  return s;
}

CliResult<RawArgs> SplitArgs(const std::vector<std::string>& args) {
  RawArgs split;
  RawArgs* raw = &split;
  bool options_ended = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& tok = args[i];
    const bool looks_like_option = !options_ended && tok.size() > 1 && tok[0] == '-';
    if (!looks_like_option) {
      if (raw->command == nullptr) {
        raw->command = FindCommand(tok);
        if (raw->command == nullptr) {
          return CliError::Usage("unknown command '" + tok + "'; commands are: " + CommandList() + " (" +
                                 HelpHint(nullptr) + ")");
        }
      } else {
        raw->positionals.push_back(tok);
      }
      continue;
    }
    if (tok == "--") {
      options_ended = true;
      continue;
    }
    if (tok == "-h" || tok == "--help") {
      raw->help = true;
      continue;
    }
    if (tok.rfind("--", 0) != 0) {
      return CliError::Usage("unknown option '" + tok + "' (options are spelled --name); " +
                             HelpHint(raw->command));
    }
    std::string name = tok.substr(2);
    std::optional<std::string> value;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
    }
    bool takes_value = false;
    if (IsConnectionOption(name)) {
      takes_value = true;
    } else if (raw->command == nullptr) {
      return CliError::Usage("option --" + name + " must come after the command name; " + HelpHint(nullptr));
    } else if (const OptionSpec* spec = FindOption(*raw->command, name); spec != nullptr) {
      takes_value = spec->takes_value;
    } else {
      return CliError::Usage("unknown option --" + name + " for `hxdem " + std::string(raw->command->name) +
                             "`; " + HelpHint(raw->command));
    }
    if (takes_value && !value) {
      if (i + 1 >= args.size()) {
        return CliError::Usage("option --" + name + " needs a value; " + HelpHint(raw->command));
      }
      value = args[++i];
    }
    if (!takes_value && value) {
      return CliError::Usage("option --" + name + " takes no value (drop '=" + *value + "')");
    }
    if (IsConnectionOption(name)) {
      (name == "server" ? raw->server : name == "token" ? raw->token : raw->ca) = *value;
    } else {
      raw->options.emplace(name, value.value_or(""));
      raw->option_order.push_back(name);
    }
  }
  return split;
}

bool Has(const RawArgs& raw, const std::string& name) { return raw.options.count(name) > 0; }

// The value of a non-repeatable option. REQUIRES: CheckNoRepeats passed.
std::optional<std::string> Value(const RawArgs& raw, const std::string& name) {
  const auto it = raw.options.find(name);
  if (it == raw.options.end()) return std::nullopt;
  return it->second;
}

// Every option except --label and --sweep may be given once: a second
// --priority is more likely a mistake than an intended override.
CommandStatus CheckNoRepeats(const RawArgs& raw) {
  for (const std::string& name : raw.option_order) {
    if (name != "label" && name != "sweep" && raw.options.count(name) > 1) {
      return CliError::Usage("option --" + name + " given more than once; give it once");
    }
  }
  return {};
}

CliResult<int32_t> ParseInt(const std::string& name, const std::string& text, int32_t lo, int32_t hi) {
  int32_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || v < lo || v > hi) {
    return CliError::Usage("--" + name + " must be an integer in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "], got '" + text + "'");
  }
  return v;
}

CliResult<std::vector<Label>> Labels(const RawArgs& raw) {
  std::vector<Label> out;
  const auto range = raw.options.equal_range("label");
  for (auto it = range.first; it != range.second; ++it) {
    std::optional<Label> l = ParseLabel(it->second);
    if (!l) {
      return CliError::Usage("--label must be key=value with a non-empty key, got '" + it->second + "'");
    }
    out.push_back(std::move(*l));
  }
  return out;
}

// Every --sweep (submit, validate), in order.
CliResult<std::vector<SweepArg>> Sweeps(const RawArgs& raw) {
  std::vector<SweepArg> out;
  const auto range = raw.options.equal_range("sweep");
  for (auto it = range.first; it != range.second; ++it) {
    CliResult<SweepArg> sweep = ParseSweep(it->second);
    if (!sweep.ok()) return sweep.error();
    out.push_back(std::move(sweep).value());
  }
  return out;
}

// Exactly the declared positionals, or a message naming what is missing/extra.
CommandStatus Positionals(const RawArgs& raw) {
  const CommandSpec& c = *raw.command;
  if (raw.positionals.size() < c.positionals.size()) {
    return CliError::Usage("`hxdem " + std::string(c.name) + "` needs " +
                           std::string(c.positionals[raw.positionals.size()]) + "; " + HelpHint(&c));
  }
  if (raw.positionals.size() > c.positionals.size() && !c.variadic) {
    return CliError::Usage("unexpected argument '" + raw.positionals[c.positionals.size()] + "' for `hxdem " +
                           std::string(c.name) + "`; " + HelpHint(&c));
  }
  return {};
}

// `hxdem watch|cancel|compare --group G` takes no JOB_ID: the group stands
// for them. Returns the group ("" without --group), or the error.
CliResult<std::string> GroupOption(const RawArgs& raw) {
  const std::optional<std::string> group = Value(raw, "group");
  if (!group) return std::string();
  const std::string name(raw.command->name);
  if (group->empty()) return CliError::Usage("--group needs a group id (g-..., printed by `hxdem submit --sweep`)");
  if (!raw.positionals.empty()) {
    return CliError::Usage("`hxdem " + name + " --group " + *group + "` acts on the group's jobs; drop '" +
                           raw.positionals[0] + "' or the --group");
  }
  return *group;
}

CliResult<CommandArgs> Interpret(const RawArgs& raw) {
  const std::string_view name = raw.command->name;
  if (name == "watch" || name == "cancel" || name == "compare") {
    if (CommandStatus s = CheckNoRepeats(raw); !s.ok()) return s.error();
    const CliResult<std::string> group = GroupOption(raw);
    if (!group.ok()) return group.error();
    if (const std::string& g = *group; !g.empty()) {
      if (name == "watch") return WatchArgs{"", g};
      if (name == "cancel") return CancelArgs{"", g};
      const std::string out = Value(raw, "out").value_or("");
      if (out.empty()) return CliError::Usage("`hxdem compare` needs --out DIR (where to write the report)");
      return CompareArgs{{}, out, g};
    }
  }
  if (name == "help") {
    if (raw.positionals.size() > 1) return CliError::Usage("`hxdem help` takes at most one command name");
    HelpArgs h;
    if (!raw.positionals.empty()) {
      if (FindCommand(raw.positionals[0]) == nullptr) {
        return CliError::Usage("no help for unknown command '" + raw.positionals[0] + "'; commands are: " +
                               CommandList());
      }
      h.topic = raw.positionals[0];
    }
    return h;
  }
  if (CommandStatus s = Positionals(raw); !s.ok()) return s.error();
  if (CommandStatus s = CheckNoRepeats(raw); !s.ok()) return s.error();
  const std::string first = raw.positionals.empty() ? "" : raw.positionals[0];
  if (name == "submit") {
    SubmitArgs s;
    s.case_path = first;
    CliResult<std::vector<Label>> labels = Labels(raw);
    if (!labels.ok()) return labels.error();
    s.labels = std::move(labels).value();
    if (auto v = Value(raw, "priority")) {
      CliResult<int32_t> p =
          ParseInt("priority", *v, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max());
      if (!p.ok()) return p.error();
      s.priority = *p;
    }
    s.request_id = Value(raw, "request-id").value_or("");
    if (Has(raw, "request-id") && s.request_id.empty()) {
      return CliError::Usage("--request-id must not be empty; omit it to have one generated");
    }
    s.watch = Has(raw, "watch");
    CliResult<std::vector<SweepArg>> sweeps = Sweeps(raw);
    if (!sweeps.ok()) return sweeps.error();
    s.sweeps = std::move(sweeps).value();
    return s;
  }
  if (name == "list") {
    ListArgs l;
    l.state = Value(raw, "state").value_or("");
    CliResult<std::vector<Label>> labels = Labels(raw);
    if (!labels.ok()) return labels.error();
    l.labels = std::move(labels).value();
    if (auto v = Value(raw, "page-size")) {
      CliResult<int32_t> n = ParseInt("page-size", *v, 1, 1000);
      if (!n.ok()) return n.error();
      l.page_size = *n;
    }
    l.page_token = Value(raw, "page-token").value_or("");
    l.all = Has(raw, "all");
    if (l.all && Has(raw, "page-token")) {
      return CliError::Usage("--all and --page-token exclude each other: --all starts from the first page");
    }
    l.group = Value(raw, "group").value_or("");
    if (Has(raw, "group")) {
      if (l.group.empty()) return CliError::Usage("--group needs a group id (g-...)");
      for (const char* other : {"state", "label", "page-size", "page-token", "all"}) {
        if (Has(raw, other)) {
          return CliError::Usage("--group lists every job of the group; drop --" + std::string(other));
        }
      }
    }
    return l;
  }
  if (name == "status") return StatusArgs{first};
  if (name == "watch") return WatchArgs{first, ""};
  if (name == "cancel") return CancelArgs{first, ""};
  if (name == "delete") return DeleteArgs{first};
  if (name == "info") return InfoArgs{};
  if (name == "results") {
    ResultsArgs r;
    r.job_id = first;
    const std::string f = Value(raw, "format").value_or("table");
    if (f == "table") {
      r.format = OutputFormat::kTable;
    } else if (f == "json") {
      r.format = OutputFormat::kJson;
    } else if (f == "csv") {
      r.format = OutputFormat::kCsv;
    } else {
      return CliError::Usage("--format must be table, json or csv, got '" + f + "'");
    }
    return r;
  }
  if (name == "fetch") {
    FetchArgs f;
    f.job_id = first;
    f.out_path = Value(raw, "out").value_or("");
    if (f.out_path.empty()) {
      return CliError::Usage("`hxdem fetch` needs --out FILE.h5 (where to write the artifact)");
    }
    return f;
  }
  if (name == "report" || name == "compare") {
    const std::string out = Value(raw, "out").value_or("");
    if (out.empty()) {
      return CliError::Usage("`hxdem " + std::string(name) + "` needs --out DIR (where to write the report)");
    }
    if (name == "report") return ReportArgs{first, out};
    return CompareArgs{raw.positionals, out, ""};
  }
  ValidateArgs v{first, {}};  // the only command left
  CliResult<std::vector<SweepArg>> sweeps = Sweeps(raw);
  if (!sweeps.ok()) return sweeps.error();
  v.sweeps = std::move(sweeps).value();
  return v;
}

}  // namespace

std::optional<Label> ParseLabel(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return std::nullopt;
  return Label{text.substr(0, eq), text.substr(eq + 1)};
}

CliResult<SweepArg> ParseSweep(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return CliError::Usage("--sweep must be FIELD=V1,V2,... (e.g. --sweep timeScale=1000,300), got '" + text +
                           "'");
  }
  SweepArg sweep;
  sweep.field = text.substr(0, eq);
  const std::string list = text.substr(eq + 1);
  size_t start = 0;
  for (;;) {
    const size_t comma = list.find(',', start);
    std::string value = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (value.empty()) {
      return CliError::Usage("--sweep " + sweep.field + " has an empty value in '" + list +
                             "'; give the values separated by single commas");
    }
    sweep.values.push_back(std::move(value));
    if (comma == std::string::npos) return sweep;
    start = comma + 1;
  }
}

CommandStatus CheckServerAddress(const std::string& address) {
  const size_t colon = address.rfind(':');
  if (address.empty() || colon == std::string::npos || colon == 0) {
    return CliError::Usage("server address '" + address + "' must be HOST:PORT, e.g. 127.0.0.1:50051");
  }
  const std::string host = address.substr(0, colon);
  if (host.find(':') != std::string::npos && (host.front() != '[' || host.back() != ']')) {
    return CliError::Usage("server address '" + address +
                           "': write an IPv6 host in brackets, e.g. [::1]:50051");
  }
  const std::string port = address.substr(colon + 1);
  int p = 0;
  const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || ec != std::errc() || ptr != port.data() + port.size() || p < 1 || p > 65535) {
    return CliError::Usage("server address '" + address + "': port must be a number in 1..65535");
  }
  return {};
}

CliResult<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const char* env_server) {
  ClientEnv env;
  env.server = env_server;
  return ParseCommandLine(args, env);
}

CliResult<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const ClientEnv& env) {
  const char* env_server = env.server;
  CliResult<RawArgs> split = SplitArgs(args);
  if (!split.ok()) return split.error();
  const RawArgs& raw = *split;

  CommandLine cl;
  if (raw.server) {
    cl.server = *raw.server;
    if (CommandStatus s = CheckServerAddress(cl.server); !s.ok()) {
      return CliError::Usage("--server: " + s.error().message);
    }
  } else if (env_server != nullptr && *env_server != '\0') {
    cl.server = env_server;
    if (CommandStatus s = CheckServerAddress(cl.server); !s.ok()) {
      return CliError::Usage("HXDEM_SERVER: " + s.error().message);
    }
  } else {
    cl.server = kDefaultServer;
  }
  cl.token = raw.token.value_or(env.token != nullptr ? env.token : "");
  cl.ca = raw.ca.value_or(env.ca != nullptr ? env.ca : "");
  if (raw.token && raw.token->empty()) {
    return CliError::Usage("--token must not be empty; omit it on a server without tokens");
  }
  if (raw.ca && raw.ca->empty()) return CliError::Usage("--ca needs the PEM file of the server's CA");

  if (raw.command == nullptr) {
    // Bare `hxdem` or `hxdem --help`: the overview. Bare `hxdem` is still a
    // usage error so that scripts notice, but it shows the same text.
    if (!raw.help) return CliError::Usage("");
    cl.args = HelpArgs{};
    return cl;
  }
  if (raw.help) {
    cl.args = HelpArgs{raw.command->name == "help" ? "" : std::string(raw.command->name)};
    return cl;
  }
  CliResult<CommandArgs> typed = Interpret(raw);
  if (!typed.ok()) return typed.error();
  cl.args = std::move(typed).value();
  return cl;
}

}  // namespace hxdem::cli
