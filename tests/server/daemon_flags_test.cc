// server/service/daemon_flags: hxdemd's flags, environment fallbacks and the
// messages for bad values.
#include "server/service/daemon_flags.h"

#include <gtest/gtest.h>

#include <string>

namespace hxdem::server {
namespace {

TEST(DaemonFlagsTest, FlagsOverrideEnvironmentOverrideDefaults) {
  auto no_env = [](const char*) -> const char* { return nullptr; };
  auto defaults = ParseDaemonFlags({}, no_env);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->listen, "127.0.0.1:50051");
  EXPECT_EQ(defaults->workers, 1);

  auto env = [](const char* name) -> const char* {
    return std::string(name) == "HXDEM_LISTEN" ? "0.0.0.0:6000" : nullptr;
  };
  EXPECT_EQ(ParseDaemonFlags({}, env)->listen, "0.0.0.0:6000");
  auto flags = ParseDaemonFlags({"--listen", "127.0.0.1:0", "--workers=3", "--max-steps", "99"}, env);
  ASSERT_TRUE(flags.ok()) << flags.status().message();
  EXPECT_EQ(flags->listen, "127.0.0.1:0");
  EXPECT_EQ(flags->workers, 3);
  EXPECT_EQ(flags->max_steps, 99);
}

TEST(DaemonFlagsTest, JobNice) {
  auto no_env = [](const char*) -> const char* { return nullptr; };
  auto defaults = ParseDaemonFlags({}, no_env);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->job_nice, 0) << "jobs run at the server's priority unless asked";
  auto zero = ParseDaemonFlags({"--job-nice", "0"}, no_env);
  ASSERT_TRUE(zero.ok()) << zero.status().message();
  EXPECT_EQ(zero->job_nice, 0);
  EXPECT_EQ(ParseDaemonFlags({"--job-nice=19"}, no_env)->job_nice, 19);
  for (const char* bad : {"20", "-1", "low"}) {
    auto refused = ParseDaemonFlags({"--job-nice", bad}, no_env);
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_NE(refused.status().message().find("--job-nice"), std::string::npos) << refused.status().message();
    EXPECT_NE(refused.status().message().find("[0, 19]"), std::string::npos) << refused.status().message();
  }
}

TEST(DaemonFlagsTest, TlsTokensAndExposure) {
  auto no_env = [](const char*) -> const char* { return nullptr; };
  auto flags = ParseDaemonFlags({"--data-dir", "d", "--tls-cert", "c.pem", "--tls-key", "k.pem",
                                 "--reflection", "--insecure"},
                                no_env);
  ASSERT_TRUE(flags.ok()) << flags.status().message();
  EXPECT_EQ(flags->tls_cert, "c.pem");
  EXPECT_EQ(flags->tls_key, "k.pem");
  EXPECT_TRUE(flags->reflection);
  EXPECT_TRUE(flags->insecure);
  EXPECT_EQ(flags->TokensPath(), "d/tokens");
  EXPECT_FALSE(ParseDaemonFlags({"--tls-key", "k.pem"}, no_env).ok());
  EXPECT_TRUE(flags->fsync_every_commit);
  EXPECT_FALSE(ParseDaemonFlags({"--store-sync", "normal"}, no_env)->fsync_every_commit);
  EXPECT_FALSE(ParseDaemonFlags({"--store-sync", "off"}, no_env).ok());
  auto caps = ParseDaemonFlags({"--max-interruptions", "0", "--retain-days=30"}, no_env);
  ASSERT_TRUE(caps.ok()) << caps.status().message();
  EXPECT_EQ(caps->max_interruptions, 0);
  EXPECT_EQ(caps->retain_days, 30);
  EXPECT_FALSE(ParseDaemonFlags({"--retain-days", "-1"}, no_env).ok());
  EXPECT_FALSE(ParseDaemonFlags({"--insecure=yes"}, no_env).ok());

  for (const char* loopback : {"127.0.0.1:1", "127.1.2.3:0", "localhost:5", "[::1]:7"}) {
    EXPECT_TRUE(IsLoopbackListen(loopback)) << loopback;
  }
  for (const char* open : {"0.0.0.0:1", "[::]:1", "10.0.0.1:2", "example.org:3"}) {
    EXPECT_FALSE(IsLoopbackListen(open)) << open;
  }
  DaemonFlags f;
  EXPECT_TRUE(CheckExposure(f, false).ok());  // loopback, no tokens: a one-user laptop
  f.listen = "0.0.0.0:50051";
  EXPECT_NE(CheckExposure(f, false).message().find("without TLS and tokens"), std::string::npos);
  EXPECT_NE(CheckExposure(f, true).message().find("without TLS:"), std::string::npos);
  f.tls_cert = "c";
  f.tls_key = "k";
  EXPECT_NE(CheckExposure(f, false).message().find("without tokens"), std::string::npos);
  EXPECT_TRUE(CheckExposure(f, true).ok());
  f.tls_cert = f.tls_key = "";
  f.insecure = true;
  EXPECT_TRUE(CheckExposure(f, false).ok());
}

TEST(DaemonFlagsTest, TokenCommands) {
  auto env = [](const char* name) -> const char* {
    return std::string(name) == "HXDEM_DATA_DIR" ? "/srv/hx" : nullptr;
  };
  auto add = ParseTokenCommand({"add", "alice", "--role", "admin"}, env);
  ASSERT_TRUE(add.ok()) << add.status().message();
  EXPECT_EQ(add->action, "add");
  EXPECT_EQ(add->name, "alice");
  EXPECT_EQ(add->role, "admin");
  EXPECT_EQ(add->tokens_file, "/srv/hx/tokens");
  auto list = ParseTokenCommand({"list", "--tokens", "/etc/t"}, env);
  ASSERT_TRUE(list.ok());
  EXPECT_EQ(list->tokens_file, "/etc/t");
  EXPECT_EQ(ParseTokenCommand({"add", "bob"}, env)->role, "user");
  EXPECT_FALSE(ParseTokenCommand({}, env).ok());
  EXPECT_FALSE(ParseTokenCommand({"add"}, env).ok());
  EXPECT_FALSE(ParseTokenCommand({"list", "x"}, env).ok());
  EXPECT_FALSE(ParseTokenCommand({"rename", "x"}, env).ok());
  EXPECT_NE(ParseTokenCommand({"add", "x", "--role", "root"}, env).status().message().find("root"),
            std::string::npos);
}

TEST(DaemonFlagsTest, BadValuesAndUnknownFlagsNameTheFlag) {
  auto no_env = [](const char*) -> const char* { return nullptr; };
  auto bad = ParseDaemonFlags({"--workers", "zero"}, no_env);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("--workers"), std::string::npos);
  auto unknown = ParseDaemonFlags({"--wrokers", "2"}, no_env);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("--wrokers"), std::string::npos);
  EXPECT_FALSE(ParseDaemonFlags({"--listen", "localhost"}, no_env).ok());
  EXPECT_FALSE(ParseDaemonFlags({"--threads"}, no_env).ok());
  auto zero_queue = ParseDaemonFlags({"--max-queued", "0"}, no_env);
  ASSERT_FALSE(zero_queue.ok());
  EXPECT_NE(zero_queue.status().message().find("--max-queued"), std::string::npos);
}

}  // namespace
}  // namespace hxdem::server
