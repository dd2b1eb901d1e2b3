#include "client/results_format.h"

#include <cmath>
#include <sstream>
#include <string>

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

hxdem::v1::JobResults Sample() {
  hxdem::v1::JobResults r;
  r.set_job_id("j-1");
  r.set_tracers_total(10);
  r.set_tracers_out(10);
  r.set_mean_residence_time(1234.5);
  auto* b = r.add_rt_profile();
  b->set_label("No. 1, wall");
  b->set_x0(0);
  b->set_x1(0.1);
  b->set_count(4);
  b->set_mean(1.05);
  b->set_min(0.98);
  b->set_max(1.11);
  auto* g = r.add_regions();
  g->set_name("MFRC");
  g->set_vz(-6.5e-4);
  g->set_solid_fraction(0.564);
  g->set_area(0.08);
  auto* v = r.add_voidages();
  v->set_name("areas 3-4");
  v->set_voidage(0.594);
  v->set_std_error(0.004);
  v->set_samples(30);
  auto* m = r.add_mass_balance();
  m->set_z(0.4);
  m->set_measured(1.01e-4);
  m->set_expected(1.0e-4);
  m->set_relative_error(0.01);
  auto* s = r.mutable_stats();
  s->set_particles(1600);
  s->set_time_scale(300);
  s->set_dt(2.5e-5);
  s->set_steps(1000);
  s->set_settle_steps(400);
  s->set_discharge_steps(600);
  return r;
}

TEST(ResultsFormatTest, TableShowsPaperUnits) {
  const std::string t = FormatResultsTable(Sample());
  EXPECT_NE(t.find("Results of job j-1"), std::string::npos) << t;
  EXPECT_NE(t.find("mean 1234.5 s physical (K = 300), 10/10 tracers out"), std::string::npos) << t;
  EXPECT_EQ(t.find("did not leave"), std::string::npos) << t;
  EXPECT_NE(t.find("No. 1, wall"), std::string::npos) << t;
  EXPECT_NE(t.find("1.110"), std::string::npos) << t;
  // -6.5e-4 m/s is shown as -6.50 in units of 1e-4 m/s.
  EXPECT_NE(t.find("MFRC    0.00  -6.50"), std::string::npos) << t;
  EXPECT_NE(t.find("59.4%"), std::string::npos) << t;  // voidage in percent
  EXPECT_NE(t.find("1.00%"), std::string::npos) << t;  // mass-balance error
  EXPECT_NE(t.find("time scale K [-]"), std::string::npos) << t;
  EXPECT_NE(t.find("1000 (400 + 600)"), std::string::npos) << t;
}

// hxdem-run prints the same table for a local run: no job id, and tracers
// that stayed in the bed past the time limit are counted.
TEST(ResultsFormatTest, LocalRunWithTracersLeftBehind) {
  hxdem::v1::JobResults r = Sample();
  r.clear_job_id();
  r.set_tracers_out(7);
  const std::string t = FormatResultsTable(r);
  EXPECT_EQ(t.rfind("Results\n", 0), 0u) << t;
  EXPECT_NE(t.find("7/10 tracers out"), std::string::npos) << t;
  EXPECT_NE(t.find("3 tracers did not leave before the time limit"), std::string::npos) << t;
}

// A default region the bed had no room for is named above the region table,
// with why; a run that left nothing out shows no such block.
TEST(ResultsFormatTest, AreasLeftOutAreSaidAboveTheTables) {
  hxdem::v1::JobResults r = Sample();
  EXPECT_EQ(FormatResultsTable(r).find("Left out"), std::string::npos);
  r.add_area_notes("region MFRL not made: no room between the left BL (to x = 0.08 m) and the FAR about the "
                   "tube column at x = 0.15 m (from x = 0.08 m)");
  const std::string t = FormatResultsTable(r);
  const size_t block = t.find("Left out of the default areas:\n  region MFRL not made: no room between");
  ASSERT_NE(block, std::string::npos) << t;
  EXPECT_LT(block, t.find("Region velocities")) << t;
}

// The averaging window used is shown above the tables it covers; when the
// bed surface cut it short, the reason is shown too, once: the window and the
// requested one each appear a single time (the engine's note, which repeats
// the window, stays in the JSON and CSV).
TEST(ResultsFormatTest, AveragingWindowAndWhyItWasShortened) {
  hxdem::v1::JobResults r = Sample();
  auto* w = r.mutable_averaging_window();
  w->set_requested_start(135), w->set_requested_end(1215), w->set_start(135), w->set_end(600);
  w->set_samples(47);
  w->set_shortened(true);
  w->set_inlet_z(0.81), w->set_margin(0.08), w->set_surface_below_at(600);
  w->set_note("averaging window shortened to [135.0, 600.0] s: the bed surface fell below inlet + margin "
              "(0.890 m) at 600.0 s (requested [135.0, 1215.0] s)");
  std::string t = FormatResultsTable(r);
  EXPECT_NE(t.find("Averaging window (regions, voidage, fields, mass balance): [135.0, 600.0] s physical, 47 "
                   "samples\n"
                   "  shortened from the requested [135.0, 1215.0] s: the bed surface fell below inlet + margin "
                   "(0.890 m) at 600.0 s\n"),
            std::string::npos)
      << t;
  auto count = [&t](const std::string& what) {
    int n = 0;
    for (size_t at = t.find(what); at != std::string::npos; at = t.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("[135.0, 600.0]"), 1) << t;
  EXPECT_EQ(count("[135.0, 1215.0]"), 1) << t;
  EXPECT_EQ(count("shortened"), 1) << t;
  EXPECT_LT(t.find("Averaging window"), t.find("Region velocities")) << t;
  const std::string csv = FormatResultsCsv(r);
  EXPECT_NE(csv.find("averaging_window,,end,600,s"), std::string::npos) << csv;
  EXPECT_NE(csv.find("averaging_window,,shortened,1,"), std::string::npos) << csv;

  // Cut by the end of the discharge (the surface never fell below).
  w->set_surface_below_at(std::nan(""));
  w->set_end(900);
  t = FormatResultsTable(r);
  EXPECT_NE(t.find("[135.0, 900.0] s physical, 47 samples\n  shortened from the requested [135.0, 1215.0] s: the "
                   "discharge ended at 900.0 s\n"),
            std::string::npos)
      << t;

  // Empty: the surface lay below before the requested start.
  w->set_surface_below_at(20), w->set_start(20), w->set_end(20), w->set_samples(0);
  t = FormatResultsTable(r);
  EXPECT_NE(t.find("[20.0, 20.0] s physical, 0 samples\n  empty (requested [135.0, 1215.0] s): the bed surface "
                   "lay below inlet + margin (0.890 m) at 20.0 s, before the requested start\n"),
            std::string::npos)
      << t;

  w->set_shortened(false);
  w->set_start(135), w->set_end(1215), w->set_samples(47);
  t = FormatResultsTable(r);
  EXPECT_NE(t.find("[135.0, 1215.0] s physical, 47 samples (as requested)"), std::string::npos) << t;
  EXPECT_EQ(t.find("shortened"), std::string::npos) << t;
}

// Each region number carries its batch-means error ("-6.50 ± 0.21"); results
// from before the errors existed show the mean alone, never a fake ± 0.
TEST(ResultsFormatTest, RegionNumbersCarryTheirErrors) {
  hxdem::v1::JobResults r = Sample();
  std::string t = FormatResultsTable(r);
  EXPECT_EQ(t.find("±"), std::string::npos) << t;
  auto* g = r.mutable_regions(0);
  g->set_vx_std_error(0.0);
  g->set_vz_std_error(0.21e-4);
  g->set_solid_fraction_std_error(0.004);
  g->set_samples(47);
  auto* w = r.mutable_averaging_window();
  w->set_start(135), w->set_end(600), w->set_samples(47);
  w->set_error_batches(6);
  w->set_correlation_time(0.04 / 6e-4);
  t = FormatResultsTable(r);
  EXPECT_NE(t.find("MFRC    0.00 ± 0.00  -6.50 ± 0.21  0.564 ± 0.004"), std::string::npos) << t;
  EXPECT_NE(t.find("Errors (±): standard errors from 6 batch means, batches at least 66.7 s"), std::string::npos)
      << t;
  g->set_vz_std_error(std::nan(""));  // too few batches
  w->set_error_batches(1);
  t = FormatResultsTable(r);
  EXPECT_NE(t.find("MFRC    0.00 ± 0.00  -6.50  "), std::string::npos) << t;
  EXPECT_NE(t.find("Errors: none, the window holds fewer than 2 batches of 66.7 s"), std::string::npos) << t;
  const std::string csv = FormatResultsCsv(r);
  EXPECT_NE(csv.find("region,MFRC,solid_fraction_std_error,0.004,"), std::string::npos) << csv;
}

TEST(ResultsFormatTest, EmptySectionsSaySo) {
  hxdem::v1::JobResults r;
  r.set_job_id("j-2");
  const std::string t = FormatResultsTable(r);
  EXPECT_NE(t.find("(no RT profile)"), std::string::npos);
  EXPECT_NE(t.find("(no regions)"), std::string::npos);
}

TEST(ResultsFormatTest, CsvIsLongFormatInSiUnits) {
  const std::string csv = FormatResultsCsv(Sample());
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "section,item,quantity,value,unit");
  EXPECT_NE(csv.find("\"No. 1, wall\",max_rt,1.11,\n"), std::string::npos) << csv;  // quoted label
  EXPECT_NE(csv.find("region,MFRC,vz,-0.00065,m/s\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("voidage,areas 3-4,voidage,0.594,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("stats,,time_scale,300,\n"), std::string::npos) << csv;
  // Every row has exactly five fields (four commas outside quotes).
  std::string line;
  while (std::getline(lines, line)) {
    int commas = 0;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) ++commas;
    }
    EXPECT_EQ(commas, 4) << line;
  }
}

// Pooled results of two replicas: the heading names them and their seeds,
// region numbers carry their between-replica error, and a table shows each
// replica's own numbers (csv: replica rows).
TEST(ResultsFormatTest, PooledReplicasShowErrorsAndEachReplica) {
  hxdem::v1::JobResults r = Sample();
  r.set_replica_count(2);
  r.mutable_stats()->set_seed(5);
  auto* g = r.mutable_regions(0);
  g->set_vz(-6.0e-4);
  g->set_vz_std_error(0.5e-4);
  g->set_solid_fraction_std_error(0.004);
  r.mutable_averaging_window()->set_error_batches(6);  // replica 0's batch rule
  r.mutable_averaging_window()->set_correlation_time(66.7);
  for (int i = 0; i < 2; ++i) {
    hxdem::v1::JobResults x = Sample();
    x.clear_job_id();
    x.mutable_stats()->set_seed(5 + i);
    x.mutable_stats()->set_wall_time(10.0 + i);
    x.mutable_regions(0)->set_vz(i == 0 ? -5.5e-4 : -6.5e-4);
    x.mutable_voidages(0)->set_voidage(i == 0 ? 0.59 : 0.598);
    *r.add_replicas() = x;
  }
  const std::string t = FormatResultsTable(r);
  EXPECT_NE(t.find("pooled over 2 replicas (seeds 5 to 6)"), std::string::npos) << t;
  EXPECT_NE(t.find("-6.00 ± 0.50"), std::string::npos) << t;
  EXPECT_NE(t.find("0.564 ± 0.004"), std::string::npos) << t;
  EXPECT_NE(t.find("std error between replicas"), std::string::npos) << t;
  // The errors are between replicas, not replica 0's batch means.
  EXPECT_NE(t.find("Errors (±): between-replica standard errors s / sqrt(2)"), std::string::npos) << t;
  EXPECT_EQ(t.find("batch means, batches at least"), std::string::npos) << t;
  EXPECT_NE(t.find("Replicas (each run on its own"), std::string::npos) << t;
  EXPECT_NE(t.find("MFRC vz"), std::string::npos) << t;
  EXPECT_NE(t.find("-5.50"), std::string::npos) << t;
  EXPECT_NE(t.find("59.8%"), std::string::npos) << t;
  EXPECT_NE(t.find("summed over the replicas"), std::string::npos) << t;

  const std::string csv = FormatResultsCsv(r);
  EXPECT_NE(csv.find("summary,,replica_count,2,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("region,MFRC,vz_std_error,5e-05,m/s\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("replica,1,seed,6,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("replica,0,MFRC.vz,-0.00055,m/s\n"), std::string::npos) << csv;

  // One run (without errors in Sample): no ± and no replica table.
  const std::string one = FormatResultsTable(Sample());
  EXPECT_EQ(one.find("±"), std::string::npos) << one;
  EXPECT_EQ(one.find("Replicas ("), std::string::npos) << one;
}

TEST(ResultsFormatTest, JsonParsesBackToTheSameMessage) {
  const hxdem::v1::JobResults r = Sample();
  const std::string json = FormatResultsJson(r);
  EXPECT_NE(json.find("\"meanResidenceTime\": 1234.5"), std::string::npos) << json;
  hxdem::v1::JobResults back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok());
  EXPECT_EQ(back.SerializeAsString(), r.SerializeAsString());
}

}  // namespace
}  // namespace hxdem::cli
