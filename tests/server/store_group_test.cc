// JobStore's groups: a group and its jobs are created together or not at all,
// survive reopening the file, retry idempotently per request_id, and list
// newest first in pages per owner.
#include <string>
#include <vector>

#include "server/store/sqlite_db.h"
#include "tests/server/store_test_fixture.h"

namespace hxdem::server::store_test {
namespace {

GroupRecord NewGroup(const std::string& request_id = "", const std::string& spec = "{\"axes\":1}") {
  GroupRecord g;
  g.request_id = request_id;
  g.owner = "alice";
  g.spec_json = spec;
  g.spec_hash = "hash:" + spec;
  return g;
}

std::vector<JobRecord> Jobs(int n) {
  std::vector<JobRecord> jobs;
  for (int i = 0; i < n; ++i) {
    JobRecord j = NewJob("{\"variant\":" + std::to_string(i) + "}");
    j.owner = "alice";
    j.labels["study"] = "sweep";
    jobs.push_back(j);
  }
  return jobs;
}

std::vector<std::string> Values(int n) {
  std::vector<std::string> v;
  for (int i = 0; i < n; ++i) v.push_back("{\"k\":" + std::to_string(i) + "}");
  return v;
}

TEST_F(JobStoreTest, GroupAndItsJobsAreCreatedTogetherAndSurviveReopening) {
  std::string group_id;
  std::vector<std::string> job_ids;
  {
    std::unique_ptr<JobStore> store = OpenStore();
    bool created = false;
    Result<GroupRecord> g = store->CreateGroup(NewGroup("req-g"), Jobs(3), Values(3), &created);
    ASSERT_OK(g);
    EXPECT_TRUE(created);
    EXPECT_EQ(g->id.rfind("g-", 0), 0u);
    EXPECT_EQ(g->id.size(), 18u);
    EXPECT_EQ(g->created_ms, clock_.load());
    ASSERT_EQ(g->members.size(), 3u);
    group_id = g->id;
    for (const GroupMemberRecord& m : g->members) job_ids.push_back(m.job_id);
    Result<int64_t> queued = store->CountQueued();
    ASSERT_OK(queued);
    EXPECT_EQ(queued.value(), 3);
  }
  std::unique_ptr<JobStore> store = OpenStore();  // a restart
  Result<GroupRecord> g = store->GetGroup(group_id);
  ASSERT_OK(g);
  EXPECT_EQ(g->owner, "alice");
  EXPECT_EQ(g->request_id, "req-g");
  EXPECT_EQ(g->spec_json, "{\"axes\":1}");
  ASSERT_EQ(g->members.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(g->members[i].job_id, job_ids[i]);
    EXPECT_EQ(g->members[i].values_json, Values(3)[i]);
    Result<JobRecord> job = store->Get(job_ids[i]);
    ASSERT_OK(job);
    EXPECT_EQ(job->state, JobState::kQueued);
    EXPECT_EQ(job->case_json, "{\"variant\":" + std::to_string(i) + "}");
    EXPECT_EQ(job->labels.at("study"), "sweep");
    EXPECT_EQ(job->owner, "alice");
  }
  EXPECT_EQ(store->GetGroup("g-0000000000000000").status().code(), Status::Code::kNotFound);

  // Each member job leads back to its group and its values; a job submitted
  // alone to none.
  for (int i = 0; i < 3; ++i) {
    Result<std::optional<JobGroupMembership>> of = store->GroupOfJob(job_ids[i]);
    ASSERT_OK(of);
    ASSERT_TRUE(of->has_value()) << job_ids[i];
    EXPECT_EQ(of.value()->group_id, group_id);
    EXPECT_EQ(of.value()->values_json, Values(3)[i]);
  }
  Result<JobRecord> alone = store->Create(NewJob("{\"alone\":1}"), nullptr);
  ASSERT_OK(alone);
  Result<std::optional<JobGroupMembership>> none = store->GroupOfJob(alone->id);
  ASSERT_OK(none);
  EXPECT_FALSE(none->has_value());
}

TEST_F(JobStoreTest, GroupRetryWithTheSameRequestIdCreatesNothing) {
  std::unique_ptr<JobStore> store = OpenStore();
  Result<GroupRecord> first = store->CreateGroup(NewGroup("req-1"), Jobs(2), Values(2), nullptr);
  ASSERT_OK(first);
  bool created = true;
  Result<GroupRecord> again = store->CreateGroup(NewGroup("req-1"), Jobs(2), Values(2), &created);
  ASSERT_OK(again);
  EXPECT_FALSE(created);
  EXPECT_EQ(again->id, first->id);
  EXPECT_EQ(again->members[1].job_id, first->members[1].job_id);
  EXPECT_EQ(store->CountQueued().value(), 2);  // no second set of jobs

  Result<GroupRecord> other = store->CreateGroup(NewGroup("req-1", "{\"axes\":2}"), Jobs(2), Values(2), nullptr);
  EXPECT_EQ(other.status().code(), Status::Code::kAlreadyExists);
  EXPECT_NE(other.status().message().find(first->id), std::string::npos) << other.status().message();

  Result<std::optional<GroupRecord>> found = store->FindGroupByRequestId("req-1");
  ASSERT_OK(found);
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ(found.value()->id, first->id);
  EXPECT_FALSE(store->FindGroupByRequestId("req-none").value().has_value());
}

TEST_F(JobStoreTest, AGroupWithOneBadJobStoresNothing) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<JobRecord> jobs = Jobs(3);
  jobs[2].case_json = "";  // refused before anything is written
  EXPECT_EQ(store->CreateGroup(NewGroup(), jobs, Values(3), nullptr).status().code(),
            Status::Code::kInvalidArgument);
  // A job that fails inside the transaction (its request_id collides with an
  // existing job's) rolls back the group and the jobs before it.
  JobRecord taken = NewJob("{\"single\":1}");
  taken.request_id = "req-taken";
  MustCreate(store.get(), taken);
  jobs = Jobs(3);
  jobs[2].request_id = "req-taken";
  EXPECT_FALSE(store->CreateGroup(NewGroup("req-g"), jobs, Values(3), nullptr).ok());
  EXPECT_EQ(store->CountQueued().value(), 1);
  EXPECT_FALSE(store->FindGroupByRequestId("req-g").value().has_value());
  EXPECT_TRUE(store->ListGroups({}).value().groups.empty());
  EXPECT_EQ(store->CreateGroup(NewGroup(), Jobs(2), Values(1), nullptr).status().code(),
            Status::Code::kInvalidArgument);
}

TEST_F(JobStoreTest, GroupsListNewestFirstInPagesPerOwner) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    clock_ += 10;
    ids.push_back(store->CreateGroup(NewGroup(), Jobs(1), Values(1), nullptr).value().id);
  }
  GroupRecord bobs = NewGroup();
  bobs.owner = "bob";
  const std::string bob_id = store->CreateGroup(bobs, Jobs(1), Values(1), nullptr).value().id;

  GroupListFilter alice;
  alice.owner = "alice";
  alice.page_size = 2;
  Result<GroupPage> page = store->ListGroups(alice);
  ASSERT_OK(page);
  ASSERT_EQ(page->groups.size(), 2u);
  EXPECT_EQ(page->groups[0].id, ids[2]);
  EXPECT_EQ(page->groups[1].id, ids[1]);
  EXPECT_EQ(page->groups[0].members.size(), 1u);
  ASSERT_FALSE(page->next_page_token.empty());
  alice.page_token = page->next_page_token;
  page = store->ListGroups(alice);
  ASSERT_OK(page);
  ASSERT_EQ(page->groups.size(), 1u);
  EXPECT_EQ(page->groups[0].id, ids[0]);
  EXPECT_TRUE(page->next_page_token.empty());

  // Alice's token does not page through Bob's groups, nor through jobs.
  GroupListFilter bob;
  bob.owner = "bob";
  bob.page_token = alice.page_token;
  EXPECT_EQ(store->ListGroups(bob).status().code(), Status::Code::kInvalidArgument);
  ListFilter jobs;
  jobs.page_token = alice.page_token;
  EXPECT_EQ(store->List(jobs).status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(store->ListGroups({}).value().groups.size(), 4u);  // an admin sees all
  EXPECT_EQ(store->ListGroups({}).value().groups[0].id, bob_id);
}

TEST_F(JobStoreTest, ADeletedMemberJobLeavesItsVariantInTheGroup) {
  std::unique_ptr<JobStore> store = OpenStore();
  Result<GroupRecord> g = store->CreateGroup(NewGroup(), Jobs(2), Values(2), nullptr);
  ASSERT_OK(g);
  const std::string gone = g->members[0].job_id;
  ASSERT_OK(store->Finish(gone, JobState::kCancelled, "", "", ""));
  ASSERT_OK(store->Delete(gone));
  Result<GroupRecord> after = store->GetGroup(g->id);
  ASSERT_OK(after);
  ASSERT_EQ(after->members.size(), 2u);
  EXPECT_EQ(after->members[0].job_id, gone);
  EXPECT_EQ(store->Get(gone).status().code(), Status::Code::kNotFound);
}

}  // namespace
}  // namespace hxdem::server::store_test
