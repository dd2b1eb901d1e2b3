// hxdemd as a process: TLS with a CA made at test time (openssl CLI), the
// tokens file written by `hxdemd token add`, SIGHUP reloading it, and the
// refusal to listen beyond loopback without TLS and tokens.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "tests/server/daemon_process.h"
#include "hxdem/v1/service.grpc.pb.h"
#include "tests/server/server_test_support.h"

namespace hxdem::server {
namespace {

using test_support::Daemon;

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs a shell command line; its exit status (or -1).
int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs hxdemd with `args` to completion; stdout and stderr in *out, *err.
int RunHxdemd(const std::filesystem::path& dir, const std::string& args, std::string* out,
              std::string* err) {
  const std::filesystem::path o = dir / "run.out", e = dir / "run.err";
  const int code = Shell(std::string(HXDEMD_PATH) + " " + args + " > " + o.string() + " 2> " +
                         e.string() + " < /dev/null");
  *out = ReadFile(o);
  *err = ReadFile(e);
  return code;
}

class DaemonSecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::FreshTestDir("hxdem_security_test");
    std::filesystem::create_directories(dir_ / "data");
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // A CA `name` and a server certificate it signed for 127.0.0.1 / localhost.
  void MakeCa(const std::string& name) {
    const std::string d = dir_.string() + "/";
    const std::string quiet = " > /dev/null 2>&1";
    ASSERT_EQ(Shell("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj '/CN=" + name +
                    "' -keyout " + d + name + ".key -out " + d + name + ".pem" + quiet),
              0)
        << "the openssl command line tool is needed (Debian package openssl)";
    std::ofstream(d + "ext.cnf") << "subjectAltName=DNS:localhost,IP:127.0.0.1\n";
    ASSERT_EQ(Shell("openssl req -newkey rsa:2048 -nodes -subj /CN=localhost -keyout " + d + name +
                    "-server.key -out " + d + "server.csr" + quiet),
              0);
    ASSERT_EQ(Shell("openssl x509 -req -days 1 -in " + d + "server.csr -CA " + d + name +
                    ".pem -CAkey " + d + name + ".key -CAcreateserial -extfile " + d +
                    "ext.cnf -out " + d + name + "-server.pem" + quiet),
              0);
  }

  std::shared_ptr<grpc::ChannelCredentials> Trusting(const std::string& ca_name) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadFile(dir_ / (ca_name + ".pem"));
    return grpc::SslCredentials(ssl);
  }

  // The token `hxdemd token add` printed for `name`.
  std::string AddToken(const std::string& name, const std::string& role) {
    std::string out, err;
    EXPECT_EQ(RunHxdemd(dir_, "token add " + name + " --role " + role + " --data-dir " +
                                  (dir_ / "data").string(),
                        &out, &err),
              0)
        << err;
    if (!out.empty() && out.back() == '\n') out.pop_back();
    return out;
  }

  static grpc::Status List(const std::shared_ptr<grpc::Channel>& channel, const std::string& token) {
    auto stub = v1::Simulations::NewStub(channel);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
    v1::ListJobsResponse response;
    return stub->ListJobs(&ctx, v1::ListJobsRequest(), &response);
  }

  std::filesystem::path dir_;
};

TEST_F(DaemonSecurityTest, TlsServesOnlyClientsTrustingItsCa) {
  ASSERT_NO_FATAL_FAILURE(MakeCa("ca"));
  ASSERT_NO_FATAL_FAILURE(MakeCa("other"));
  Daemon daemon;
  std::string error;
  ASSERT_TRUE(daemon.Start((dir_ / "data").string(), &error,
                           {"--tls-cert", (dir_ / "ca-server.pem").string(), "--tls-key",
                            (dir_ / "ca-server.key").string()}))
      << error;
  const grpc::Status trusted = List(daemon.Channel(Trusting("ca")), "");
  EXPECT_TRUE(trusted.ok()) << trusted.error_message();
  // Plain text to a TLS port, and TLS trusting another CA: no connection.
  EXPECT_EQ(List(daemon.Channel(), "").error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(List(daemon.Channel(Trusting("other")), "").error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(DaemonSecurityTest, TokenAddPrintsATokenOnceThatTheServerThenRequires) {
  const std::string alice = AddToken("alice", "user");
  ASSERT_EQ(alice.rfind("hxd_", 0), 0u) << alice;
  const std::string file = ReadFile(dir_ / "data" / "tokens");
  EXPECT_NE(file.find("alice user "), std::string::npos) << file;
  EXPECT_EQ(file.find(alice.substr(4)), std::string::npos) << "the token itself is in the file";
  EXPECT_EQ(std::filesystem::status(dir_ / "data" / "tokens").permissions() &
                std::filesystem::perms::others_read,
            std::filesystem::perms::none);
  std::string out, err;
  EXPECT_EQ(RunHxdemd(dir_, "token add alice --data-dir " + (dir_ / "data").string(), &out, &err), 1);
  EXPECT_NE(err.find("exists"), std::string::npos) << err;
  EXPECT_EQ(RunHxdemd(dir_, "token add x --role root", &out, &err), 2);

  Daemon daemon;
  std::string error;
  ASSERT_TRUE(daemon.Start((dir_ / "data").string(), &error)) << error;
  auto channel = daemon.Channel();
  EXPECT_EQ(List(channel, "").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(List(channel, alice).ok());

  // A token added while the server runs counts after SIGHUP; a removed one
  // stops counting.
  const std::string bob = AddToken("bob", "admin");
  EXPECT_EQ(List(channel, bob).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  ASSERT_EQ(RunHxdemd(dir_, "token remove alice --data-dir " + (dir_ / "data").string(), &out, &err),
            0)
      << err;
  kill(daemon.pid(), SIGHUP);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until && !List(channel, bob).ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(List(channel, bob).ok());
  EXPECT_EQ(List(channel, alice).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  ASSERT_EQ(RunHxdemd(dir_, "token list --data-dir " + (dir_ / "data").string(), &out, &err), 0);
  EXPECT_EQ(out, "bob admin\n");
}

TEST_F(DaemonSecurityTest, BeyondLoopbackNeedsTlsAndTokensOrInsecure) {
  const std::string data = " --data-dir " + (dir_ / "data").string();
  std::string out, err;
  // No TLS, no tokens.
  EXPECT_EQ(RunHxdemd(dir_, "--listen 0.0.0.0:0" + data, &out, &err), 1);
  EXPECT_NE(err.find("refusing to listen on 0.0.0.0:0 without TLS and tokens"), std::string::npos)
      << err;
  EXPECT_EQ(out, "");
  // TLS but no tokens.
  ASSERT_NO_FATAL_FAILURE(MakeCa("ca"));
  const std::string tls = " --tls-cert " + (dir_ / "ca-server.pem").string() + " --tls-key " +
                          (dir_ / "ca-server.key").string();
  EXPECT_EQ(RunHxdemd(dir_, "--listen 0.0.0.0:0" + data + tls, &out, &err), 1);
  EXPECT_NE(err.find("without tokens"), std::string::npos) << err;
  // Tokens but no TLS.
  AddToken("ops", "admin");
  EXPECT_EQ(RunHxdemd(dir_, "--listen 0.0.0.0:0" + data, &out, &err), 1);
  EXPECT_NE(err.find("without TLS:"), std::string::npos) << err;
  EXPECT_EQ(RunHxdemd(dir_, "--tls-cert x.pem" + data, &out, &err), 2);  // key missing

  // Both, or --insecure: the server starts (and stops on SIGTERM).
  for (const std::string& extra : {tls, std::string(" --insecure")}) {
    SCOPED_TRACE(extra);
    std::filesystem::remove(dir_ / "listen.out");
    const std::string cmd = std::string(HXDEMD_PATH) + " --listen 0.0.0.0:0" + data + extra +
                            " > " + (dir_ / "listen.out").string() + " 2>/dev/null & echo $!";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    int pid = 0;
    ASSERT_EQ(fscanf(p, "%d", &pid), 1);
    pclose(p);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < until &&
           ReadFile(dir_ / "listen.out").find("listening on 0.0.0.0:") == std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_NE(ReadFile(dir_ / "listen.out").find("listening on 0.0.0.0:"), std::string::npos);
    kill(pid, SIGTERM);
    for (int i = 0; i < 500 && kill(pid, 0) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

}  // namespace
}  // namespace hxdem::server
