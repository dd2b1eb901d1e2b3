// JobStore::List: filters, newest-first order and page tokens.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "tests/server/store_test_fixture.h"

namespace hxdem::server::store_test {
namespace {

// ---- Listing -----------------------------------------------------------------

TEST_F(JobStoreTest, ListFiltersByStateAndLabelsNewestFirst) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    JobRecord job = NewJob("{\"i\":" + std::to_string(i) + "}", i == 0 ? 10 : 0);
    job.labels["study"] = i % 2 == 0 ? "fig7" : "fig9";
    if (i < 3) job.labels["owner"] = "ana";
    ids.push_back(MustCreate(store.get(), job).id);
    if (i != 4) clock_ += 100;  // jobs 4 and 5 share a millisecond
  }
  ASSERT_EQ(store->ClaimNext().value()->id, ids[0]);  // ids[0] RUNNING, the rest QUEUED

  auto list_ids = [&](const ListFilter& f) {
    std::vector<std::string> out;
    Result<ListPage> page = store->List(f);
    EXPECT_TRUE(page.ok()) << page.status().message();
    if (page.ok()) {
      for (const JobRecord& j : page->jobs) out.push_back(j.id);
      EXPECT_EQ(page->next_page_token, "");
    }
    return out;
  };
  EXPECT_EQ(list_ids({}), (std::vector<std::string>{ids[5], ids[4], ids[3], ids[2], ids[1], ids[0]}));

  ListFilter fig7;
  fig7.labels = {{"study", "fig7"}};
  EXPECT_EQ(list_ids(fig7), (std::vector<std::string>{ids[4], ids[2], ids[0]}));

  ListFilter fig7_ana = fig7;
  fig7_ana.labels["owner"] = "ana";  // both labels must match
  EXPECT_EQ(list_ids(fig7_ana), (std::vector<std::string>{ids[2], ids[0]}));

  ListFilter queued_fig7 = fig7;
  queued_fig7.state = JobState::kQueued;
  EXPECT_EQ(list_ids(queued_fig7), (std::vector<std::string>{ids[4], ids[2]}));

  ListFilter running;
  running.state = JobState::kRunning;
  EXPECT_EQ(list_ids(running), std::vector<std::string>{ids[0]});

  ListFilter nobody;
  nobody.labels = {{"owner", "bob"}};
  EXPECT_TRUE(list_ids(nobody).empty());

  // Listed records carry their labels.
  Result<ListPage> all = store->List({});
  ASSERT_OK(all);
  EXPECT_EQ(all->jobs.back().labels.at("owner"), "ana");
}

// ListJobs' page (JobManager::List) reads the jobs without their results: the
// same jobs, in the same order, with the same page token, and results_json
// empty; the whole read still has them.
TEST_F(JobStoreTest, AListWithoutResultsIsTheSamePageLessTheResults) {
  std::unique_ptr<JobStore> store = OpenStore();
  for (int i = 0; i < 3; ++i) {
    const JobRecord job = MustCreate(store.get(), NewJob("{\"i\":" + std::to_string(i) + "}"));
    ASSERT_TRUE(store->ClaimNext()->has_value());
    ASSERT_OK(store->Finish(job.id, JobState::kSucceeded, "", R"({"rows":[[)" + std::to_string(i) + "]]}", "/j.h5"));
    clock_ += 100;
  }
  ListFilter two;
  two.page_size = 2;
  Result<ListPage> whole = store->List(two);
  Result<ListPage> lean = store->List(two, JobStore::Fields::kWithoutResults);
  ASSERT_OK(whole);
  ASSERT_OK(lean);
  ASSERT_EQ(whole->jobs.size(), 2u);
  ASSERT_EQ(lean->jobs.size(), 2u);
  EXPECT_EQ(lean->next_page_token, whole->next_page_token);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(lean->jobs[k].id, whole->jobs[k].id);
    EXPECT_EQ(lean->jobs[k].case_json, whole->jobs[k].case_json);
    EXPECT_EQ(lean->jobs[k].artifact_path, "/j.h5");
    EXPECT_EQ(whole->jobs[k].results_json, R"({"rows":[[)" + std::to_string(2 - k) + "]]}");
    EXPECT_EQ(lean->jobs[k].results_json, "");
  }
}

TEST_F(JobStoreTest, OwnerIsStoredAndFiltersTheListAndItsPageTokens) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<std::string> alice;
  for (int i = 0; i < 3; ++i) {
    JobRecord job = NewJob("{\"i\":" + std::to_string(i) + "}");
    job.owner = i < 2 ? "alice" : "bob";
    const JobRecord created = MustCreate(store.get(), job);
    EXPECT_EQ(created.owner, job.owner);
    if (i < 2) alice.push_back(created.id);
    clock_ += 10;
  }
  EXPECT_EQ(store->Get(alice[0]).value().owner, "alice");
  ListFilter mine;
  mine.owner = "alice";
  mine.page_size = 1;
  Result<ListPage> first = store->List(mine);
  ASSERT_TRUE(first.ok()) << first.status().message();
  ASSERT_EQ(first->jobs.size(), 1u);
  EXPECT_EQ(first->jobs[0].id, alice[1]);
  ASSERT_FALSE(first->next_page_token.empty());
  // Alice's token does not page through bob's (or everyone's) jobs.
  ListFilter bobs;
  bobs.owner = "bob";
  bobs.page_token = first->next_page_token;
  EXPECT_EQ(store->List(bobs).status().code(), Status::Code::kInvalidArgument);
  ListFilter everyone;
  everyone.page_token = first->next_page_token;
  EXPECT_EQ(store->List(everyone).status().code(), Status::Code::kInvalidArgument);
  mine.page_token = first->next_page_token;
  Result<ListPage> second = store->List(mine);
  ASSERT_TRUE(second.ok());
  ASSERT_EQ(second->jobs.size(), 1u);
  EXPECT_EQ(second->jobs[0].id, alice[0]);
  EXPECT_EQ(second->next_page_token, "");
}

TEST_F(JobStoreTest, PagesThrough25JobsTenAtATime) {
  std::unique_ptr<JobStore> store = OpenStore(/*fsync=*/false);
  std::set<std::string> all;
  for (int i = 0; i < 25; ++i) {
    JobRecord job = NewJob("{}");
    job.labels["batch"] = "b1";
    all.insert(MustCreate(store.get(), job).id);
    if (i % 3 == 0) clock_ += 1;  // some share a millisecond: the cursor must split ties
  }
  ListFilter filter;
  filter.labels = {{"batch", "b1"}};
  filter.page_size = 10;
  std::vector<size_t> sizes;
  std::set<std::string> seen;
  int64_t prev_created = INT64_MAX;
  for (int pages = 0; pages < 10; ++pages) {
    Result<ListPage> page = store->List(filter);
    ASSERT_OK(page);
    sizes.push_back(page->jobs.size());
    for (const JobRecord& job : page->jobs) {
      EXPECT_TRUE(seen.insert(job.id).second) << "duplicate " << job.id;
      EXPECT_LE(job.created_ms, prev_created);
      prev_created = job.created_ms;
    }
    if (page->next_page_token.empty()) break;
    filter.page_token = page->next_page_token;
    if (pages == 0) {
      // A job created mid-listing is newer than the cursor: it never shifts later pages.
      JobRecord late = NewJob("{}");
      late.labels["batch"] = "b1";
      clock_ += 1000;
      MustCreate(store.get(), late);
    }
  }
  EXPECT_EQ(sizes, (std::vector<size_t>{10, 10, 5}));
  EXPECT_EQ(seen, all);
}

TEST_F(JobStoreTest, ListRejectsBadTokensAndPageSizes) {
  std::unique_ptr<JobStore> store = OpenStore();
  for (int i = 0; i < 3; ++i) MustCreate(store.get(), NewJob("{}"));
  ListFilter filter;
  filter.page_size = 1;
  Result<ListPage> first = store->List(filter);
  ASSERT_OK(first);
  ASSERT_FALSE(first->next_page_token.empty());

  for (const std::string& bad :
       {std::string("garbage"), std::string("zz"), std::string("7031"), first->next_page_token.substr(1)}) {
    ListFilter f = filter;
    f.page_token = bad;
    Result<ListPage> r = store->List(f);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
    EXPECT_NE(r.status().message().find("page_token"), std::string::npos);
  }
  // A token is bound to its filter.
  ListFilter other = filter;
  other.page_token = first->next_page_token;
  other.state = JobState::kQueued;
  EXPECT_EQ(store->List(other).status().code(), Status::Code::kInvalidArgument);
  // ... but not to its page size.
  ListFilter bigger = filter;
  bigger.page_token = first->next_page_token;
  bigger.page_size = 0;  // default
  Result<ListPage> rest = store->List(bigger);
  ASSERT_OK(rest);
  EXPECT_EQ(rest->jobs.size(), 2u);

  ListFilter negative;
  negative.page_size = -1;
  EXPECT_EQ(store->List(negative).status().code(), Status::Code::kInvalidArgument);
}

}  // namespace
}  // namespace hxdem::server::store_test
