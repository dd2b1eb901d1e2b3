// SimulationOptions::threads ("OpenMP threads; 0: all cores") and
// min_particles_per_thread: each Simulation resolves its own thread count in
// Prepare() and leaves the process-wide OpenMP setting alone (the server runs
// several studies in one process).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <memory>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"

namespace hxdem {
namespace {

// `n` spheres in a row, 50 mm apart (no contacts).
std::unique_ptr<Simulation> Row(int n, int threads, int min_per_thread) {
  SimulationOptions o;
  o.threads = threads;
  o.min_particles_per_thread = min_per_thread;
  auto sim = std::make_unique<Simulation>(MaterialTable::PaperDefaults(), o);
  for (int i = 0; i < n; ++i) {
    sim->particles().Add(i, Vec3(0.05 * i, 0, 0), test::kRadius, test::kCokeDensity, test::kCoke);
  }
  return sim;
}

TEST(ThreadOptionsTest, ExplicitCountIsApplied) {
  std::unique_ptr<Simulation> sim = Row(16, 2, 1);
  ASSERT_TRUE(sim->Prepare().ok());
  EXPECT_EQ(sim->threads(), 2);
}

TEST(ThreadOptionsTest, ZeroMeansAllCores) {
  const int all = omp_get_num_procs();
  std::unique_ptr<Simulation> sim = Row(std::max(all, 1) * 4, 0, 1);
  ASSERT_TRUE(sim->Prepare().ok());
  EXPECT_EQ(sim->threads(), all);
}

// Regression: Prepare() used to call omp_set_num_threads only for threads > 0,
// so a threads = 0 ("all") simulation prepared after a threads = 1 one
// silently ran on one thread.
TEST(ThreadOptionsTest, ZeroMeansAllEvenAfterASingleThreadedSimulation) {
  const int all = omp_get_num_procs();
  const int process_default = omp_get_max_threads();
  std::unique_ptr<Simulation> single = Row(16, 1, 1);
  ASSERT_TRUE(single->Prepare().ok());
  std::unique_ptr<Simulation> every = Row(std::max(all, 1) * 4, 0, 1);
  ASSERT_TRUE(every->Prepare().ok());
  EXPECT_EQ(single->threads(), 1);
  EXPECT_EQ(every->threads(), all);
  EXPECT_EQ(omp_get_max_threads(), process_default) << "Prepare() must not change the process-wide setting";
}

TEST(ThreadOptionsTest, SmallSystemsUseFewerThreads) {
  std::unique_ptr<Simulation> sim = Row(10, 8, 1000);
  ASSERT_TRUE(sim->Prepare().ok());
  EXPECT_EQ(sim->threads(), 1);
  std::unique_ptr<Simulation> three = Row(30, 8, 10);
  ASSERT_TRUE(three->Prepare().ok());
  EXPECT_EQ(three->threads(), 3);
}

}  // namespace
}  // namespace hxdem
