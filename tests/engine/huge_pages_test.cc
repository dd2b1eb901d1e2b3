// The engine's huge-page storage (engine/src/huge_pages.h): large arrays are
// 2 MB-aligned and advised for huge pages, small ones are ordinary, and
// contents survive growth and copies. Whether the kernel advised a range is
// read from /proc/self/smaps ("hg" in VmFlags: VM_HUGEPAGE); where Linux or
// transparent huge pages are absent those checks are skipped and only the
// allocator's own guarantees (alignment, contents) are tested. Not a timing
// test: bench/README.md measures what the pages buy.
#include "engine/src/huge_pages.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hxdem::internal {
namespace {

bool TransparentHugePagesOn() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  if (!std::getline(f, mode)) return false;
  return mode.find("[never]") == std::string::npos;
}

// The VmFlags of the mapping holding `p` in /proc/self/smaps, or "" if none.
std::string VmFlagsAt(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    unsigned long long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (line.find(':') > line.find(' ') && (head >> std::hex >> lo >> dash >> hi) && dash == '-') {
      inside = a >= lo && a < hi;  // a mapping's first line: "lo-hi perms ..."
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

bool Advised(const void* p) { return VmFlagsAt(p).find(" hg") != std::string::npos; }

bool Aligned(const void* p) { return reinterpret_cast<uintptr_t>(p) % kHugePageBytes == 0; }

TEST(HugePagesTest, LargeStorageIsAlignedAndAdvisedBeforeUse) {
  HugeVector<double> v(kHugePageMinBytes / sizeof(double) * 3);  // 12 MB
  EXPECT_TRUE(Aligned(v.data()));
  for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], 0.0) << i;  // value-initialised
  if (!TransparentHugePagesOn()) GTEST_SKIP() << "no transparent huge pages here: advice not checked";
  EXPECT_TRUE(Advised(v.data())) << VmFlagsAt(v.data());
  EXPECT_TRUE(Advised(v.data() + v.size() - 1)) << VmFlagsAt(v.data() + v.size() - 1);
}

TEST(HugePagesTest, SmallStorageIsOrdinary) {
  // Just below the threshold: operator new's storage, as std::allocator's.
  HugeVector<char> small(kHugePageMinBytes - 1, 'a');
  HugeVector<double> tiny(100, 1.5);
  EXPECT_EQ(small.back(), 'a');
  EXPECT_EQ(tiny[99], 1.5);
  if (!TransparentHugePagesOn()) GTEST_SKIP() << "no transparent huge pages here: advice not checked";
  ASSERT_FALSE(VmFlagsAt(small.data()).empty());
  EXPECT_FALSE(Advised(small.data())) << VmFlagsAt(small.data());
  EXPECT_FALSE(Advised(tiny.data())) << VmFlagsAt(tiny.data());
}

TEST(HugePagesTest, ContentsSurviveGrowthAcrossTheThresholdAndCopies) {
  // push_back from empty through ordinary storage into huge-page storage and
  // through several huge reallocations (1M ints = 4 MB is the threshold).
  HugeVector<int32_t> v;
  const int32_t n = 3 << 20;  // 12 MB
  for (int32_t i = 0; i < n; ++i) v.push_back(i * 7 + 1);
  EXPECT_TRUE(Aligned(v.data()));
  for (int32_t i = 0; i < n; ++i) ASSERT_EQ(v[i], i * 7 + 1) << i;
  // Copies, swaps and shrinking below the threshold keep the values.
  HugeVector<int32_t> copy = v;
  EXPECT_TRUE(Aligned(copy.data()));
  EXPECT_EQ(copy, v);
  HugeVector<int32_t> other(10, -1);
  other.swap(copy);
  EXPECT_EQ(other, v);
  EXPECT_EQ(copy, HugeVector<int32_t>(10, -1));
  other.resize(5);
  other.shrink_to_fit();
  EXPECT_EQ(other, HugeVector<int32_t>({1, 8, 15, 22, 29}));
  // From and to the std::vector the public API uses.
  const std::vector<int32_t> plain(v.begin(), v.end());
  HugeVector<int32_t> back;
  back.assign(plain.begin(), plain.end());
  EXPECT_TRUE(Aligned(back.data()));
  EXPECT_TRUE(std::equal(back.begin(), back.end(), plain.begin(), plain.end()));
}

TEST(HugePagesTest, AdviseKeepsAStdVectorsValuesAndAdvisesItsWholePages) {
  std::vector<double> v(3 << 20);  // 24 MB of ordinary storage, touched
  for (size_t i = 0; i < v.size(); ++i) v[i] = 0.5 * static_cast<double>(i);
  AdviseHugePages(v);
  for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], 0.5 * static_cast<double>(i)) << i;
  std::vector<double> small(1000, 2.0);  // below the threshold: left alone
  AdviseHugePages(small);
  EXPECT_EQ(small[999], 2.0);
  if (!TransparentHugePagesOn()) GTEST_SKIP() << "no transparent huge pages here: advice not checked";
  // The first whole 2 MB page inside the storage, and the last.
  const uintptr_t begin = reinterpret_cast<uintptr_t>(v.data());
  const uintptr_t first = (begin + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
  const uintptr_t last = (begin + v.size() * sizeof(double)) / kHugePageBytes * kHugePageBytes - 1;
  EXPECT_TRUE(Advised(reinterpret_cast<const void*>(first))) << VmFlagsAt(reinterpret_cast<const void*>(first));
  EXPECT_TRUE(Advised(reinterpret_cast<const void*>(last))) << VmFlagsAt(reinterpret_cast<const void*>(last));
}

}  // namespace
}  // namespace hxdem::internal
