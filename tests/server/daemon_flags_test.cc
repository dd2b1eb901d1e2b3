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
