// Bearer tokens (server/service/tokens.h) and what the service lets each
// caller do (server/service/authenticator.h): a user sees, watches, cancels
// and downloads only its own jobs, another user's job is NOT_FOUND exactly
// like a missing one, an admin sees all, a call without a token is
// UNAUTHENTICATED, and health checking needs no token.
#include <gtest/gtest.h>

#include "tests/server/service_fixture.h"
#include "server/service/authenticator.h"
#include "server/service/tokens.h"

namespace hxdem::server::service_test {
namespace {

// ---------------------------------------------------------------- TokenSet

TEST(TokenSetTest, NewTokenAuthenticatesAsItsNameAndRole) {
  TokenSet set;
  auto alice = set.NewToken("alice", Role::kUser);
  ASSERT_TRUE(alice.ok()) << alice.status().message();
  set.Add(alice->second);
  auto ops = set.NewToken("ops", Role::kAdmin);
  ASSERT_TRUE(ops.ok());
  set.Add(ops->second);

  EXPECT_EQ(alice->first.rfind("hxd_", 0), 0u);
  EXPECT_EQ(alice->first.size(), 4u + 64u);
  std::optional<Caller> who = set.Authenticate(alice->first);
  ASSERT_TRUE(who.has_value());
  EXPECT_EQ(who->name, "alice");
  EXPECT_FALSE(who->admin);
  who = set.Authenticate(ops->first);
  ASSERT_TRUE(who.has_value());
  EXPECT_EQ(who->name, "ops");
  EXPECT_TRUE(who->admin);

  // One changed digit, a wrong length, another prefix: nobody.
  std::string wrong = alice->first;
  wrong.back() = wrong.back() == '0' ? '1' : '0';
  EXPECT_FALSE(set.Authenticate(wrong).has_value());
  EXPECT_FALSE(set.Authenticate(alice->first.substr(1)).has_value());
  EXPECT_FALSE(set.Authenticate("").has_value());
}

TEST(TokenSetTest, FileHoldsSaltedHashesOnlyAndRoundTrips) {
  TokenSet set;
  auto a = set.NewToken("alice", Role::kUser);
  ASSERT_TRUE(a.ok());
  set.Add(a->second);
  auto b = set.NewToken("bob", Role::kUser);
  ASSERT_TRUE(b.ok());
  set.Add(b->second);
  const std::string text = set.Format();
  EXPECT_EQ(text.find(a->first.substr(4)), std::string::npos) << "the token itself is stored";
  EXPECT_NE(a->second.salt_hex, b->second.salt_hex);

  auto parsed = TokenSet::Parse(text, "tokens");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_EQ(parsed->entries().size(), 2u);
  EXPECT_EQ(parsed->Authenticate(b->first)->name, "bob");
  EXPECT_TRUE(parsed->Remove("bob"));
  EXPECT_FALSE(parsed->Authenticate(b->first).has_value());
  EXPECT_FALSE(parsed->Remove("bob"));
}

TEST(TokenSetTest, RejectsBadNamesDuplicatesAndMalformedLines) {
  TokenSet set;
  EXPECT_FALSE(set.NewToken("", Role::kUser).ok());
  EXPECT_FALSE(set.NewToken("has space", Role::kUser).ok());
  EXPECT_FALSE(set.NewToken(std::string(65, 'a'), Role::kUser).ok());
  auto a = set.NewToken("alice", Role::kUser);
  ASSERT_TRUE(a.ok());
  set.Add(a->second);
  Result<std::pair<std::string, TokenEntry>> again = set.NewToken("alice", Role::kAdmin);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find("token remove alice"), std::string::npos);

  const std::string line = "alice user " + a->second.salt_hex + " " + a->second.digest_hex + "\n";
  auto twice = TokenSet::Parse(line + line, "t");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("t:2"), std::string::npos) << twice.status().message();
  for (const std::string& bad : {"alice root " + a->second.salt_hex + " " + a->second.digest_hex,
                                "alice user nothex " + a->second.digest_hex,
                                "alice user " + a->second.salt_hex,
                                line.substr(0, line.size() - 1) + " extra"}) {
    auto r = TokenSet::Parse("# comment\n\n" + bad + "\n", "tokens");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("tokens:3"), std::string::npos) << r.status().message();
  }
  auto missing = TokenSet::Load("/nonexistent/dir/tokens");
  ASSERT_TRUE(missing.ok());
  EXPECT_TRUE(missing->empty());
}

TEST(TokenSetTest, BearerTokenNeedsTheBearerScheme) {
  EXPECT_EQ(BearerToken("Bearer abc").value(), "abc");
  EXPECT_FALSE(BearerToken("Basic abc").has_value());
  EXPECT_FALSE(BearerToken("Bearer ").has_value());
  EXPECT_FALSE(BearerToken("abc").has_value());
}

// ---------------------------------------------------------------- the service

class AuthServiceTest : public ServiceFixture {
 protected:
  void SetUp() override {
    TokenSet set;
    for (const auto& [name, role] : {std::pair{"alice", Role::kUser}, std::pair{"bob", Role::kUser},
                                     std::pair{"ops", Role::kAdmin}}) {
      auto made = set.NewToken(name, role);
      ASSERT_TRUE(made.ok());
      tokens_[name] = made->first;
      set.Add(made->second);
    }
    auth_holder_ = std::make_unique<Authenticator>(std::move(set));
    auth_ = auth_holder_.get();
    StartServer(fake_.AsRunner());
  }

  // A context carrying `who`'s token ("" for none).
  std::unique_ptr<grpc::ClientContext> As(const std::string& who) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + 10s);
    if (!who.empty()) ctx->AddMetadata("authorization", "Bearer " + tokens_.at(who));
    return ctx;
  }

  grpc::Status SubmitAs(const std::string& who, v1::Job* job, const std::string& request_id = "") {
    v1::SubmitJobRequest request;
    *request.mutable_case_() = TinyCase();
    request.set_request_id(request_id);
    return stub_->SubmitJob(As(who).get(), request, job);
  }
  grpc::Status GetAs(const std::string& who, const std::string& id, v1::Job* job) {
    v1::GetJobRequest request;
    request.set_job_id(id);
    return stub_->GetJob(As(who).get(), request, job);
  }
  grpc::Status ListAs(const std::string& who, v1::ListJobsResponse* response) {
    return stub_->ListJobs(As(who).get(), v1::ListJobsRequest(), response);
  }
  grpc::Status CancelAs(const std::string& who, const std::string& id) {
    v1::CancelJobRequest request;
    request.set_job_id(id);
    v1::Job job;
    return stub_->CancelJob(As(who).get(), request, &job);
  }
  grpc::Status ResultsAs(const std::string& who, const std::string& id) {
    v1::GetResultsRequest request;
    request.set_job_id(id);
    v1::JobResults results;
    return stub_->GetResults(As(who).get(), request, &results);
  }
  grpc::Status WatchAs(const std::string& who, const std::string& id, int* events) {
    v1::WatchJobRequest request;
    request.set_job_id(id);
    auto ctx = As(who);
    auto reader = stub_->WatchJob(ctx.get(), request);
    v1::JobEvent event;
    *events = 0;
    while (reader->Read(&event)) ++*events;
    return reader->Finish();
  }
  grpc::Status DownloadAs(const std::string& who, const std::string& id, int64_t* bytes) {
    v1::DownloadArtifactRequest request;
    request.set_job_id(id);
    auto ctx = As(who);
    auto reader = stub_->DownloadArtifact(ctx.get(), request);
    v1::ArtifactChunk chunk;
    *bytes = 0;
    while (reader->Read(&chunk)) *bytes += static_cast<int64_t>(chunk.data().size());
    return reader->Finish();
  }

  // Alice's finished job.
  std::string AlicesFinishedJob() {
    v1::Job job;
    grpc::Status s = SubmitAs("alice", &job);
    EXPECT_TRUE(s.ok()) << s.error_message();
    const auto until = Clock::now() + 30s;
    while (Clock::now() < until && !IsFinished(job)) {
      std::this_thread::sleep_for(20ms);
      EXPECT_TRUE(GetAs("alice", job.id(), &job).ok());
    }
    EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
    return job.id();
  }

  FakeRunner fake_;
  std::unique_ptr<Authenticator> auth_holder_;
  std::map<std::string, std::string> tokens_;
};

TEST_F(AuthServiceTest, EveryMethodWithoutATokenIsUnauthenticated) {
  const std::string id = AlicesFinishedJob();
  v1::Job job;
  EXPECT_EQ(SubmitAs("", &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(GetAs("", id, &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  v1::ListJobsResponse list;
  const grpc::Status listed = ListAs("", &list);
  EXPECT_EQ(listed.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(listed.error_message().find("HXDEM_TOKEN"), std::string::npos) << listed.error_message();
  EXPECT_EQ(CancelAs("", id).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ResultsAs("", id).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  int events = 0;
  EXPECT_EQ(WatchAs("", id, &events).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(events, 0);
  int64_t bytes = 0;
  EXPECT_EQ(DownloadAs("", id, &bytes).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(bytes, 0);

  // A well-formed token the server does not know.
  grpc::ClientContext forged;
  forged.AddMetadata("authorization", "Bearer hxd_" + std::string(64, '0'));
  const grpc::Status s = stub_->ListJobs(&forged, v1::ListJobsRequest(), &list);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(s.error_message().find("not valid"), std::string::npos) << s.error_message();
}

TEST_F(AuthServiceTest, AnotherUsersJobIsNotFoundLikeAMissingOne) {
  const std::string id = AlicesFinishedJob();
  v1::Job job;
  const grpc::Status other = GetAs("bob", id, &job);
  const grpc::Status missing = GetAs("bob", "j-0000000000000000", &job);
  EXPECT_EQ(other.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::NOT_FOUND);
  // Same wording except the id itself: nothing tells the two apart.
  std::string scrubbed = other.error_message();
  scrubbed.replace(scrubbed.find(id), id.size(), "j-0000000000000000");
  EXPECT_EQ(scrubbed, missing.error_message());

  EXPECT_EQ(CancelAs("bob", id).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ResultsAs("bob", id).error_code(), grpc::StatusCode::NOT_FOUND);
  int events = 0;
  EXPECT_EQ(WatchAs("bob", id, &events).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(events, 0);
  int64_t bytes = 0;
  EXPECT_EQ(DownloadAs("bob", id, &bytes).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(bytes, 0);
  v1::ListJobsResponse list;
  ASSERT_TRUE(ListAs("bob", &list).ok());
  EXPECT_EQ(list.jobs_size(), 0);

  // The owner and an admin get everything.
  ASSERT_TRUE(GetAs("alice", id, &job).ok());
  EXPECT_EQ(job.owner(), "alice");
  EXPECT_TRUE(ResultsAs("alice", id).ok());
  EXPECT_TRUE(WatchAs("alice", id, &events).ok());
  EXPECT_EQ(events, 1);  // the terminal job
  EXPECT_TRUE(DownloadAs("alice", id, &bytes).ok());
  EXPECT_EQ(bytes, 150 * 1024);
  EXPECT_TRUE(GetAs("ops", id, &job).ok());
  EXPECT_TRUE(ResultsAs("ops", id).ok());
  EXPECT_TRUE(DownloadAs("ops", id, &bytes).ok());
  ASSERT_TRUE(ListAs("ops", &list).ok());
  EXPECT_EQ(list.jobs_size(), 1);
}

TEST_F(AuthServiceTest, UsersListOnlyTheirOwnJobsAndCancelOnlyTheirOwn) {
  fake_.hold_at_gate = true;  // keep jobs RUNNING/QUEUED
  v1::Job a1, a2, b1;
  ASSERT_TRUE(SubmitAs("alice", &a1).ok());
  ASSERT_TRUE(SubmitAs("alice", &a2).ok());
  ASSERT_TRUE(SubmitAs("bob", &b1).ok());
  v1::ListJobsResponse list;
  ASSERT_TRUE(ListAs("alice", &list).ok());
  ASSERT_EQ(list.jobs_size(), 2);
  for (const v1::Job& j : list.jobs()) EXPECT_EQ(j.owner(), "alice");
  ASSERT_TRUE(ListAs("bob", &list).ok());
  ASSERT_EQ(list.jobs_size(), 1);
  EXPECT_EQ(list.jobs(0).id(), b1.id());
  EXPECT_EQ(CancelAs("alice", b1.id()).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::Job job;
  ASSERT_TRUE(GetAs("bob", b1.id(), &job).ok());
  EXPECT_FALSE(job.cancel_requested());
  EXPECT_NE(job.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_TRUE(CancelAs("bob", b1.id()).ok());
  EXPECT_TRUE(CancelAs("ops", a2.id()).ok());  // an admin may cancel anyone's
  fake_.OpenGate();
}

TEST_F(AuthServiceTest, ARequestIdOfAnotherUserNeitherReturnsNorRevealsTheirJob) {
  v1::Job alices;
  ASSERT_TRUE(SubmitAs("alice", &alices, "shared-key").ok());
  v1::Job bobs;
  const grpc::Status s = SubmitAs("bob", &bobs, "shared-key");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(s.error_message().find(alices.id()), std::string::npos) << s.error_message();
  EXPECT_TRUE(bobs.id().empty());
  v1::Job again;  // alice's own retry still gets her job
  ASSERT_TRUE(SubmitAs("alice", &again, "shared-key").ok());
  EXPECT_EQ(again.id(), alices.id());
}

TEST_F(AuthServiceTest, HealthCheckNeedsNoToken) {
  std::string reply;
  const grpc::Status status = test_support::HealthCheck(channel_, &reply);
  EXPECT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
  EXPECT_EQ(reply, std::string("\x08\x01", 2));  // status: SERVING
}

TEST_F(AuthServiceTest, ReplacedTokensTakeEffectAtOnce) {
  v1::ListJobsResponse list;
  ASSERT_TRUE(ListAs("bob", &list).ok());
  TokenSet without_bob;
  auto made = without_bob.NewToken("carol", Role::kUser);
  ASSERT_TRUE(made.ok());
  without_bob.Add(made->second);
  auth_holder_->Replace(std::move(without_bob));
  EXPECT_EQ(ListAs("bob", &list).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthServiceTest, AnotherUsersGroupIsNotFoundAndUntouchable) {
  fake_.hold_at_gate = true;  // keep the members unfinished
  v1::SubmitSweepRequest sweep;
  *sweep.mutable_case_() = TinyCase();
  v1::SweepAxis* axis = sweep.add_axes();
  axis->set_field("timeScale");
  axis->add_values("1500");
  axis->add_values("1000");
  sweep.set_request_id("alice-sweep");
  v1::JobGroup group;
  ASSERT_TRUE(stub_->SubmitSweep(As("alice").get(), sweep, &group).ok());
  EXPECT_EQ(group.owner(), "alice");

  v1::GetGroupRequest get;
  get.set_group_id(group.id());
  v1::JobGroup seen;
  const grpc::Status theirs = stub_->GetGroup(As("bob").get(), get, &seen);
  EXPECT_EQ(theirs.error_code(), grpc::StatusCode::NOT_FOUND);
  get.set_group_id("g-0000000000000000");
  const grpc::Status missing = stub_->GetGroup(As("bob").get(), get, &seen);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::NOT_FOUND);
  // The same answer as for a missing group, apart from the id it names.
  std::string theirs_text = theirs.error_message();
  theirs_text.replace(theirs_text.find(group.id()), group.id().size(), "g-0000000000000000");
  EXPECT_EQ(theirs_text, missing.error_message());

  v1::CancelGroupRequest cancel;
  cancel.set_group_id(group.id());
  EXPECT_EQ(stub_->CancelGroup(As("bob").get(), cancel, &seen).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::Job job;
  ASSERT_TRUE(GetAs("alice", group.members(1).job_id(), &job).ok());
  EXPECT_EQ(job.state(), v1::JOB_STATE_QUEUED);  // Bob's cancel touched nothing
  // Bob's retry with Alice's request id neither returns nor reveals her group.
  EXPECT_EQ(stub_->SubmitSweep(As("bob").get(), sweep, &seen).error_code(), grpc::StatusCode::ALREADY_EXISTS);

  v1::ListGroupsResponse list;
  ASSERT_TRUE(stub_->ListGroups(As("bob").get(), v1::ListGroupsRequest(), &list).ok());
  EXPECT_EQ(list.groups_size(), 0);
  ASSERT_TRUE(stub_->ListGroups(As("alice").get(), v1::ListGroupsRequest(), &list).ok());
  EXPECT_EQ(list.groups_size(), 1);
  get.set_group_id(group.id());
  EXPECT_TRUE(stub_->GetGroup(As("ops").get(), get, &seen).ok());  // an admin sees every group
  EXPECT_TRUE(stub_->CancelGroup(As("alice").get(), cancel, &seen).ok());
  fake_.OpenGate();
}

}  // namespace
}  // namespace hxdem::server::service_test
