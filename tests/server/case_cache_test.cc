// ParsedCaseCache (server/service/case_cache.h): GetJob's parsed cases. A hit
// is the same parse, a different JSON under the same id is parsed afresh,
// bad JSON is never kept, and the byte bound evicts the least recently used.
// Through the service: GetJob's case is field for field the stored JSON's,
// on the first call and on every later one.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "server/service/case_cache.h"
#include "server/service/job_proto.h"
#include "tests/server/service_fixture.h"

namespace hxdem::server::service_test {
namespace {

std::string CaseJson(double width) {
  v1::Case c = TinyCase();
  c.mutable_exchanger()->set_width(width);
  return MessageToStoreJson(c);
}

TEST(ParsedCaseCacheTest, AHitIsTheSameParseOfTheSameJson) {
  ParsedCaseCache cache(1 << 20);
  const std::string json = CaseJson(0.3);
  std::shared_ptr<const v1::Case> first = cache.Get("j-1", json);
  ASSERT_TRUE(first != nullptr);
  v1::Case direct;
  ASSERT_TRUE(MessageFromStoreJson(json, &direct));
  EXPECT_EQ(first->SerializeAsString(), direct.SerializeAsString());
  EXPECT_EQ(cache.Get("j-1", json).get(), first.get());  // not parsed again
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ(cache.json_bytes(), json.size());
}

TEST(ParsedCaseCacheTest, OtherJsonUnderTheSameIdIsParsedAfresh) {
  ParsedCaseCache cache(1 << 20);
  ASSERT_TRUE(cache.Get("j-1", CaseJson(0.3)) != nullptr);
  std::shared_ptr<const v1::Case> wider = cache.Get("j-1", CaseJson(0.6));
  ASSERT_TRUE(wider != nullptr);
  EXPECT_EQ(wider->exchanger().width(), 0.6);
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ(cache.json_bytes(), CaseJson(0.6).size());
}

TEST(ParsedCaseCacheTest, JsonThatDoesNotParseIsNotKept) {
  ParsedCaseCache cache(1 << 20);
  EXPECT_TRUE(cache.Get("j-1", "{not json") == nullptr);
  EXPECT_EQ(cache.size(), 0u);
  ASSERT_TRUE(cache.Get("j-1", CaseJson(0.3)) != nullptr);  // the id still works with good JSON
}

TEST(ParsedCaseCacheTest, TheByteBoundEvictsTheLeastRecentlyUsed) {
  const std::string json = CaseJson(0.3);
  ParsedCaseCache cache(2 * json.size());  // room for two
  std::shared_ptr<const v1::Case> a = cache.Get("a", json);
  std::shared_ptr<const v1::Case> b = cache.Get("b", json);
  EXPECT_EQ(cache.Get("a", json).get(), a.get());  // a is now the most recent
  ASSERT_TRUE(cache.Get("c", json) != nullptr);  // evicts b
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_LE(cache.json_bytes(), 2 * json.size());
  EXPECT_EQ(cache.Get("a", json).get(), a.get());
  EXPECT_NE(cache.Get("b", json).get(), b.get());  // parsed again
  // A case larger than the whole bound is parsed, returned and not kept.
  ParsedCaseCache small(json.size() - 1);
  std::shared_ptr<const v1::Case> big = small.Get("a", json);
  ASSERT_TRUE(big != nullptr);
  EXPECT_EQ(big->exchanger().width(), 0.3);
  EXPECT_EQ(small.size(), 0u);
}

TEST_F(ServiceTest, GetJobReturnsTheStoredCaseOnEveryCall) {
  v1::Job submitted;
  ASSERT_TRUE(Submit(TinyCase(), &submitted).ok());
  Result<JobRecord> record = manager_->GetRecord(submitted.id());
  ASSERT_TRUE(record.ok()) << record.status().message();
  // What GetJob returned before the cache: the stored JSON parsed on the call.
  const v1::Job uncached = JobToProto(record.value(), /*with_case=*/true);
  ASSERT_TRUE(uncached.has_case_());
  for (int call = 0; call < 3; ++call) {
    v1::Job job;
    ASSERT_TRUE(Get(submitted.id(), &job).ok());
    EXPECT_EQ(job.case_().SerializeAsString(), uncached.case_().SerializeAsString()) << "call " << call;
    EXPECT_EQ(job.case_().exchanger().width(), 0.3);
    EXPECT_EQ(job.case_hash(), record->case_hash);
  }
  // Another job's case is its own, not the first one's.
  v1::Case wider = TinyCase();
  wider.mutable_exchanger()->set_width(0.4);
  wider.mutable_tubes(0)->set_x(0.2);
  v1::Job second;
  ASSERT_TRUE(Submit(wider, &second).ok());
  v1::Job job;
  ASSERT_TRUE(Get(second.id(), &job).ok());
  EXPECT_EQ(job.case_().exchanger().width(), 0.4);
  ASSERT_TRUE(Get(submitted.id(), &job).ok());
  EXPECT_EQ(job.case_().exchanger().width(), 0.3);
}

}  // namespace
}  // namespace hxdem::server::service_test
