// Sweeps through the service: SubmitSweep queues the product as one group,
// validates every variant before queuing any, retries idempotently, and the
// group RPCs list and cancel it. (Ownership of groups: auth_test.cc.)
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <thread>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "tests/server/service_fixture.h"

namespace hxdem::server::service_test {
namespace {

v1::SubmitSweepRequest Sweep(const std::vector<std::pair<std::string, std::vector<std::string>>>& axes,
                             const std::string& request_id = "") {
  v1::SubmitSweepRequest request;
  *request.mutable_case_() = TinyCase();
  for (const auto& [field, values] : axes) {
    v1::SweepAxis* axis = request.add_axes();
    axis->set_field(field);
    for (const std::string& v : values) axis->add_values(v);
  }
  request.set_request_id(request_id);
  (*request.mutable_labels())["study"] = "sweep";
  return request;
}

class GroupServiceTest : public ServiceTest {
 protected:
  grpc::Status SubmitSweep(const v1::SubmitSweepRequest& request, v1::JobGroup* group) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    return stub_->SubmitSweep(&ctx, request, group);
  }
  grpc::Status GetGroup(const std::string& id, v1::JobGroup* group) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    v1::GetGroupRequest request;
    request.set_group_id(id);
    return stub_->GetGroup(&ctx, request, group);
  }
  int CountJobs() {
    grpc::ClientContext ctx;
    v1::ListJobsResponse jobs;
    EXPECT_TRUE(stub_->ListJobs(&ctx, v1::ListJobsRequest(), &jobs).ok());
    return jobs.jobs_size();
  }
  int CountGroups() {
    grpc::ClientContext ctx;
    v1::ListGroupsResponse groups;
    EXPECT_TRUE(stub_->ListGroups(&ctx, v1::ListGroupsRequest(), &groups).ok());
    return groups.groups_size();
  }
  // Polls GetGroup until every member has finished; false after `timeout`.
  bool WaitAllFinished(const std::string& id, v1::JobGroup* group, std::chrono::seconds timeout = 20s) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      if (!GetGroup(id, group).ok()) return false;
      bool done = true;
      for (const v1::GroupMember& m : group->members()) done = done && IsFinished(m.job());
      if (done) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
};

TEST_F(GroupServiceTest, ASweepQueuesTheProductAsOneGroup) {
  fake_.duration = 20ms;
  v1::JobGroup group;
  grpc::Status s = SubmitSweep(
      Sweep({{"timeScale", {"1500", "1000", "500"}}, {"tubes[0].diameter", {"0.06", "0.05"}}}, "sweep-1"), &group);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(group.id().rfind("g-", 0), 0u);
  EXPECT_EQ(group.request_id(), "sweep-1");
  ASSERT_EQ(group.axes_size(), 2);
  EXPECT_EQ(group.axes(1).field(), "tubes[0].diameter");
  EXPECT_EQ(group.case_hash(), casefile::CaseHash(TinyCase()));
  ASSERT_EQ(group.members_size(), 6);  // 3 x 2
  std::set<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    const v1::GroupMember& m = group.members(i);
    ids.insert(m.job_id());
    ASSERT_EQ(m.values_size(), 2);
    EXPECT_EQ(m.values(0).field(), "timeScale");
    EXPECT_EQ(m.values(0).value(), (std::vector<std::string>{"1500", "1000", "500"}[i / 2]));
    EXPECT_EQ(m.values(1).value(), (std::vector<std::string>{"0.06", "0.05"}[i % 2]));
    EXPECT_EQ(m.job().id(), m.job_id());
    EXPECT_EQ(m.job().labels().at("study"), "sweep");
    // The member's case is the base case with its values set; GetJob names
    // its group and values.
    v1::Job job;
    ASSERT_TRUE(Get(m.job_id(), &job).ok());
    EXPECT_EQ(job.group_id(), group.id());
    ASSERT_EQ(job.group_values_size(), 2);
    EXPECT_EQ(job.group_values(0).field(), "timeScale");
    EXPECT_EQ(job.group_values(0).value(), m.values(0).value());
    EXPECT_EQ(job.group_values(1).value(), m.values(1).value());
    EXPECT_EQ(job.case_().time_scale(), std::stod(m.values(0).value()));
    EXPECT_EQ(job.case_().tubes(0).diameter(), std::stod(m.values(1).value()));
    EXPECT_EQ(job.case_().exchanger().width(), 0.3);
  }
  EXPECT_EQ(ids.size(), 6u);
  EXPECT_EQ(CountJobs(), 6);
  EXPECT_EQ(CountGroups(), 1);

  ASSERT_TRUE(WaitAllFinished(group.id(), &group));
  for (const v1::GroupMember& m : group.members()) EXPECT_EQ(m.job().state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(fake_.runs().size(), 6u);

  v1::Job alone;
  ASSERT_TRUE(Submit(TinyCase(), &alone).ok());
  ASSERT_TRUE(Get(alone.id(), &alone).ok());
  EXPECT_EQ(alone.group_id(), "") << "a job submitted alone is in no group";
  EXPECT_EQ(alone.group_values_size(), 0);
}

TEST_F(GroupServiceTest, OneBadVariantRejectsTheWholeSweepAndIsNamed) {
  v1::JobGroup group;
  const grpc::Status s =
      SubmitSweep(Sweep({{"timeScale", {"1500", "0.5"}}, {"tubes[0].diameter", {"0.06", "0.05"}}}), &group);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("variant 3 of 4 (timeScale=0.5, tubes[0].diameter=0.06)"), std::string::npos)
      << s.error_message();
  EXPECT_NE(s.error_message().find("time scale K must be >= 1"), std::string::npos) << s.error_message();
  google::rpc::Status rich;
  ASSERT_TRUE(rich.ParseFromString(s.error_details()));
  google::rpc::BadRequest bad;
  ASSERT_TRUE(rich.details(0).UnpackTo(&bad));
  EXPECT_EQ(bad.field_violations(0).field(), "timeScale");
  // Nothing was queued or stored.
  EXPECT_EQ(CountJobs(), 0);
  EXPECT_EQ(CountGroups(), 0);
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(fake_.runs().empty());
}

TEST_F(GroupServiceTest, AFieldThatIsNotInTheCaseOrAValueOfTheWrongTypeIsNamed) {
  v1::JobGroup group;
  grpc::Status s = SubmitSweep(Sweep({{"timeScale", {"1500"}}, {"tubeGrid.diamter", {"0.1"}}}), &group);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("sweep[1]: tubeGrid has no field 'diamter'"), std::string::npos)
      << s.error_message();
  s = SubmitSweep(Sweep({{"timeScale", {"1500", "fast"}}}), &group);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("'fast' is not a value of timeScale"), std::string::npos) << s.error_message();
  std::vector<std::string> many;
  for (int i = 0; i < 101; ++i) many.push_back(std::to_string(1000 + i));
  s = SubmitSweep(Sweep({{"timeScale", many}}), &group);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("101 variants"), std::string::npos) << s.error_message();
  EXPECT_EQ(CountJobs(), 0);
}

TEST_F(GroupServiceTest, ARetryWithTheSameRequestIdReturnsTheSameGroup) {
  fake_.duration = 20ms;
  v1::JobGroup first, again;
  const v1::SubmitSweepRequest request = Sweep({{"timeScale", {"1500", "1000"}}}, "req-sweep");
  ASSERT_TRUE(SubmitSweep(request, &first).ok());
  ASSERT_TRUE(SubmitSweep(request, &again).ok());
  EXPECT_EQ(again.id(), first.id());
  EXPECT_EQ(again.members(1).job_id(), first.members(1).job_id());
  ASSERT_TRUE(WaitAllFinished(first.id(), &first));
  ASSERT_TRUE(SubmitSweep(request, &again).ok());  // also after it finished
  EXPECT_EQ(again.id(), first.id());
  std::this_thread::sleep_for(200ms);  // give a wrongly queued duplicate time to start
  EXPECT_EQ(fake_.runs().size(), 2u);
  EXPECT_EQ(CountJobs(), 2);

  v1::JobGroup other;
  EXPECT_EQ(SubmitSweep(Sweep({{"timeScale", {"1500", "500"}}}, "req-sweep"), &other).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
}

TEST_F(GroupServiceTest, CancelGroupCancelsEveryUnfinishedMember) {
  fake_.hold_at_gate = true;  // the first member runs and waits; the rest stay queued
  v1::JobGroup group;
  ASSERT_TRUE(SubmitSweep(Sweep({{"timeScale", {"1500", "1000", "500"}}}), &group).ok());
  v1::Job running;
  ASSERT_TRUE(WaitFor(group.members(0).job_id(), IsRunning, 5s, &running));

  grpc::ClientContext ctx;
  v1::CancelGroupRequest request;
  request.set_group_id(group.id());
  v1::JobGroup after;
  ASSERT_TRUE(stub_->CancelGroup(&ctx, request, &after).ok());
  EXPECT_EQ(after.members(1).job().state(), v1::JOB_STATE_CANCELLED);  // queued: at once
  EXPECT_EQ(after.members(2).job().state(), v1::JOB_STATE_CANCELLED);
  ASSERT_TRUE(WaitAllFinished(group.id(), &after, 5s));
  for (const v1::GroupMember& m : after.members()) EXPECT_EQ(m.job().state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(fake_.runs().size(), 1u);  // the queued ones never started

  v1::JobGroup missing;
  EXPECT_EQ(GetGroup("g-0000000000000000", &missing).error_code(), grpc::StatusCode::NOT_FOUND);
}

// A server whose queue takes two jobs.
class SmallQueueGroupTest : public ServiceFixture {
 protected:
  void SetUp() override {
    fake_.hold_at_gate = true;
    StartServer(fake_.AsRunner(), /*max_queued=*/2);
  }
  FakeRunner fake_;
};

TEST_F(SmallQueueGroupTest, ASweepThatWouldOverfillTheQueueIsRefusedWhole) {
  v1::SubmitSweepRequest request = Sweep({{"timeScale", {"1500", "1000", "500"}}});
  grpc::ClientContext ctx;
  v1::JobGroup group;
  const grpc::Status s = stub_->SubmitSweep(&ctx, request, &group);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(s.error_message().find("would queue 3 jobs"), std::string::npos) << s.error_message();
  grpc::ClientContext list_ctx;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(&list_ctx, v1::ListJobsRequest(), &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 0);
}

}  // namespace
}  // namespace hxdem::server::service_test
