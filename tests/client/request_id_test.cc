#include "client/request_id.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

TEST(RequestIdTest, FormatAndUniqueness) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string id = NewRequestId();
    ASSERT_EQ(id.size(), 4u + 32u) << id;
    EXPECT_EQ(id.substr(0, 4), "req-");
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef", 4), std::string::npos) << id;
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 100u);
}

}  // namespace
}  // namespace hxdem::cli
