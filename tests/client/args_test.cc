#include "client/args.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

using Args = std::vector<std::string>;

CommandLine ParseOk(const Args& a, const char* env = nullptr) {
  CliResult<CommandLine> r = ParseCommandLine(a, env);
  if (!r.ok()) {
    ADD_FAILURE() << "unexpected error: " << r.error().message;
    return {};
  }
  return std::move(r).value();
}

// The usage error's message; fails the test if parsing succeeded.
std::string ParseError(const Args& a, const char* env = nullptr) {
  const CliResult<CommandLine> r = ParseCommandLine(a, env);
  if (r.ok()) {
    ADD_FAILURE() << "expected a usage error";
    return "";
  }
  EXPECT_EQ(r.error().code, ExitCode::kUsage);
  return r.error().message;
}

TEST(ArgsTest, TokenAndCaFromFlagsOrEnvironment) {
  ClientEnv env;
  env.token = "env-token";
  env.ca = "env-ca.pem";
  auto from_env = ParseCommandLine({"list"}, env);
  ASSERT_TRUE(from_env.ok());
  EXPECT_EQ(from_env->token, "env-token");
  EXPECT_EQ(from_env->ca, "env-ca.pem");
  // Flags win, anywhere on the line.
  auto flags = ParseCommandLine({"--token", "t1", "list", "--ca=ca.pem"}, env);
  ASSERT_TRUE(flags.ok());
  EXPECT_EQ(flags->token, "t1");
  EXPECT_EQ(flags->ca, "ca.pem");
  const CommandLine none = ParseOk({"list"});
  EXPECT_EQ(none.token, "");
  EXPECT_EQ(none.ca, "");
  EXPECT_NE(ParseError({"list", "--token="}).find("--token must not be empty"), std::string::npos);
  EXPECT_NE(ParseError({"list", "--ca"}).find("--ca needs a value"), std::string::npos);
}

TEST(ArgsTest, DeleteAndInfo) {
  EXPECT_EQ(std::get<DeleteArgs>(ParseOk({"delete", "j-1"}).args).job_id, "j-1");
  EXPECT_TRUE(std::holds_alternative<InfoArgs>(ParseOk({"info"}).args));
  EXPECT_NE(ParseError({"delete"}).find("needs JOB_ID"), std::string::npos);
  EXPECT_NE(ParseError({"info", "x"}).find("unexpected argument"), std::string::npos);
}

TEST(ArgsTest, SubmitWithEverything) {
  const CommandLine cl = ParseOk({"submit", "case.json", "--label", "study=k", "--label=run=2", "--priority",
                                  "-3", "--request-id", "abc", "--watch"});
  const auto& s = std::get<SubmitArgs>(cl.args);
  EXPECT_EQ(s.case_path, "case.json");
  ASSERT_EQ(s.labels.size(), 2u);
  EXPECT_EQ(s.labels[0], (Label{"study", "k"}));
  EXPECT_EQ(s.labels[1], (Label{"run", "2"}));  // only the first '=' splits
  EXPECT_EQ(s.priority, -3);
  EXPECT_EQ(s.request_id, "abc");
  EXPECT_TRUE(s.watch);
  EXPECT_EQ(cl.server, kDefaultServer);
}

TEST(ArgsTest, OptionsMayPrecedePositionals) {
  const CommandLine cl = ParseOk({"submit", "--watch", "c.json"});
  EXPECT_EQ(std::get<SubmitArgs>(cl.args).case_path, "c.json");
  EXPECT_FALSE(std::get<SubmitArgs>(cl.args).priority.has_value());
}

TEST(ArgsTest, ServerPrecedence) {
  EXPECT_EQ(ParseOk({"status", "j-1"}, "h:1").server, "h:1");
  EXPECT_EQ(ParseOk({"--server", "a:2", "status", "j-1"}, "h:1").server, "a:2");
  EXPECT_EQ(ParseOk({"status", "j-1", "--server=b:3"}).server, "b:3");
  EXPECT_EQ(ParseOk({"status", "j-1"}, "").server, kDefaultServer);  // empty env = unset
}

TEST(ArgsTest, BadServerAddresses) {
  EXPECT_NE(ParseError({"--server", "localhost", "list"}).find("HOST:PORT"), std::string::npos);
  EXPECT_NE(ParseError({"--server", "h:0", "list"}).find("1..65535"), std::string::npos);
  EXPECT_NE(ParseError({"list"}, "h:x").find("HXDEM_SERVER"), std::string::npos);
  EXPECT_TRUE(CheckServerAddress("[::1]:50051").ok());
  const CommandStatus bad = CheckServerAddress("::1:50051");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ExitCode::kUsage);
  EXPECT_NE(bad.error().message.find("IPv6 host in brackets"), std::string::npos);
}

TEST(ArgsTest, ListOptions) {
  const CommandLine cl = ParseOk({"list", "--state", "running", "--label", "a=b", "--page-size", "20", "--all"});
  const auto& l = std::get<ListArgs>(cl.args);
  EXPECT_EQ(l.state, "running");
  EXPECT_EQ(l.page_size, 20);
  EXPECT_TRUE(l.all);
  ASSERT_EQ(l.labels.size(), 1u);
  EXPECT_NE(ParseError({"list", "--all", "--page-token", "t"}).find("exclude"), std::string::npos);
  EXPECT_NE(ParseError({"list", "--page-size", "0"}).find("--page-size"), std::string::npos);
  EXPECT_NE(ParseError({"list", "--page-size", "12x"}).find("12x"), std::string::npos);
}

TEST(ArgsTest, ResultsFormats) {
  EXPECT_EQ(std::get<ResultsArgs>(ParseOk({"results", "j"}).args).format, OutputFormat::kTable);
  EXPECT_EQ(std::get<ResultsArgs>(ParseOk({"results", "j", "--format", "csv"}).args).format, OutputFormat::kCsv);
  EXPECT_EQ(std::get<ResultsArgs>(ParseOk({"results", "--format=json", "j"}).args).format, OutputFormat::kJson);
  EXPECT_NE(ParseError({"results", "j", "--format", "xml"}).find("table, json or csv"), std::string::npos);
}

TEST(ArgsTest, FetchNeedsOut) {
  EXPECT_EQ(std::get<FetchArgs>(ParseOk({"fetch", "j", "--out", "r.h5"}).args).out_path, "r.h5");
  EXPECT_NE(ParseError({"fetch", "j"}).find("--out"), std::string::npos);
}

TEST(ArgsTest, ReportAndCompare) {
  const auto r = std::get<ReportArgs>(ParseOk({"report", "out/quick", "--out", "rep"}).args);
  EXPECT_EQ(r.source, "out/quick");
  EXPECT_EQ(r.out_dir, "rep");
  const auto c = std::get<CompareArgs>(ParseOk({"compare", "j-1", "j-2", "dir3", "--out=cmp"}).args);
  EXPECT_EQ(c.sources, (std::vector<std::string>{"j-1", "j-2", "dir3"}));
  EXPECT_EQ(c.out_dir, "cmp");
  EXPECT_NE(ParseError({"report", "j-1"}).find("--out DIR"), std::string::npos);
  EXPECT_NE(ParseError({"report", "a", "b", "--out", "o"}).find("unexpected argument 'b'"), std::string::npos);
  EXPECT_NE(ParseError({"compare", "j-1", "--out", "o"}).find("needs JOB_ID|DIR"), std::string::npos);
}

TEST(ArgsTest, JobIdCommands) {
  EXPECT_EQ(std::get<StatusArgs>(ParseOk({"status", "j-1"}).args).job_id, "j-1");
  EXPECT_EQ(std::get<WatchArgs>(ParseOk({"watch", "j-2"}).args).job_id, "j-2");
  EXPECT_EQ(std::get<CancelArgs>(ParseOk({"cancel", "j-3"}).args).job_id, "j-3");
  EXPECT_NE(ParseError({"status"}).find("needs JOB_ID"), std::string::npos);
  EXPECT_NE(ParseError({"cancel", "a", "b"}).find("unexpected argument 'b'"), std::string::npos);
}

TEST(ArgsTest, Help) {
  EXPECT_EQ(std::get<HelpArgs>(ParseOk({"--help"}).args).topic, "");
  EXPECT_EQ(std::get<HelpArgs>(ParseOk({"submit", "--help"}).args).topic, "submit");
  EXPECT_EQ(std::get<HelpArgs>(ParseOk({"fetch", "-h"}).args).topic, "fetch");  // --out not required
  EXPECT_EQ(std::get<HelpArgs>(ParseOk({"help", "watch"}).args).topic, "watch");
  EXPECT_EQ(std::get<HelpArgs>(ParseOk({"help"}).args).topic, "");
  EXPECT_NE(ParseError({"help", "frobnicate"}).find("frobnicate"), std::string::npos);
}

TEST(ArgsTest, UsageErrorsNameTheProblem) {
  EXPECT_EQ(ParseError({}), "");  // bare `hxdem`: main prints the overview
  EXPECT_NE(ParseError({"frobnicate"}).find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--bogus"}).find("unknown option --bogus for `hxdem submit`"),
            std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "-x"}).find("'-x'"), std::string::npos);
  EXPECT_NE(ParseError({"--watch", "submit"}).find("after the command"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--priority"}).find("needs a value"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--watch=yes"}).find("takes no value"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--label", "=v"}).find("key=value"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--priority", "1", "--priority", "2"}).find("more than once"),
            std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--request-id="}).find("must not be empty"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--priority", "99999999999"}).find("integer"), std::string::npos);
}

TEST(ArgsTest, DoubleDashEndsOptions) {
  const CommandLine cl = ParseOk({"validate", "--", "--odd-name.json"});
  EXPECT_EQ(std::get<ValidateArgs>(cl.args).case_path, "--odd-name.json");
}

TEST(ArgsTest, ParseLabel) {
  EXPECT_EQ(ParseLabel("k="), (Label{"k", ""}));
  EXPECT_FALSE(ParseLabel("novalue").has_value());
  EXPECT_FALSE(ParseLabel("=v").has_value());
}

TEST(ArgsTest, SweepsAreRepeatableFieldValueLists) {
  const auto s = std::get<SubmitArgs>(
      ParseOk({"submit", "c.json", "--sweep", "timeScale=1000,300,100", "--sweep=tubeGrid.diameter=0.10,0.12"}).args);
  ASSERT_EQ(s.sweeps.size(), 2u);
  EXPECT_EQ(s.sweeps[0].field, "timeScale");
  EXPECT_EQ(s.sweeps[0].values, (std::vector<std::string>{"1000", "300", "100"}));
  EXPECT_EQ(s.sweeps[1].field, "tubeGrid.diameter");
  EXPECT_EQ(s.sweeps[1].values, (std::vector<std::string>{"0.10", "0.12"}));
  EXPECT_NE(ParseError({"submit", "c.json", "--sweep", "timeScale"}).find("FIELD=V1,V2"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--sweep", "=1,2"}).find("FIELD=V1,V2"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--sweep", "timeScale=1,,2"}).find("empty value"), std::string::npos);
  EXPECT_NE(ParseError({"submit", "c.json", "--sweep", "timeScale="}).find("empty value"), std::string::npos);
}

TEST(ArgsTest, ValidateTakesSweepsToo) {
  const auto v = std::get<ValidateArgs>(ParseOk({"validate", "c.json", "--sweep", "numerics.seed=1,2"}).args);
  ASSERT_EQ(v.sweeps.size(), 1u);
  EXPECT_EQ(v.sweeps[0].values, (std::vector<std::string>{"1", "2"}));
  EXPECT_TRUE(std::get<ValidateArgs>(ParseOk({"validate", "c.json"}).args).sweeps.empty());
}

TEST(ArgsTest, GroupFormsOfListWatchCancelCompare) {
  EXPECT_EQ(std::get<ListArgs>(ParseOk({"list", "--group", "g-1"}).args).group, "g-1");
  const auto w = std::get<WatchArgs>(ParseOk({"watch", "--group", "g-1"}).args);
  EXPECT_EQ(w.group, "g-1");
  EXPECT_EQ(w.job_id, "");
  EXPECT_EQ(std::get<WatchArgs>(ParseOk({"watch", "j-1"}).args).job_id, "j-1");
  EXPECT_EQ(std::get<CancelArgs>(ParseOk({"cancel", "--group=g-2"}).args).group, "g-2");
  const auto c = std::get<CompareArgs>(ParseOk({"compare", "--group", "g-3", "--out", "o"}).args);
  EXPECT_EQ(c.group, "g-3");
  EXPECT_TRUE(c.sources.empty());
  EXPECT_EQ(c.out_dir, "o");
  EXPECT_NE(ParseError({"watch", "j-1", "--group", "g-1"}).find("drop 'j-1' or the --group"), std::string::npos);
  EXPECT_NE(ParseError({"compare", "--group", "g-1"}).find("needs --out"), std::string::npos);
  EXPECT_NE(ParseError({"list", "--group", "g-1", "--state", "queued"}).find("drop --state"), std::string::npos);
  EXPECT_NE(ParseError({"cancel", "--group", ""}).find("needs a group id"), std::string::npos);
  EXPECT_NE(ParseError({"watch", "--group", "g-1", "--group", "g-2"}).find("more than once"), std::string::npos);
  EXPECT_NE(ParseError({"watch"}).find("needs JOB_ID"), std::string::npos);
}

}  // namespace
}  // namespace hxdem::cli
