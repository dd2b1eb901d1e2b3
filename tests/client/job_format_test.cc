#include "client/job_format.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

using hxdem::v1::Job;

Job RunningJob() {
  Job j;
  j.set_id("j-00000000000000ab");
  j.set_state(hxdem::v1::JOB_STATE_RUNNING);
  j.set_priority(2);
  j.mutable_labels()->insert({"study", "k"});  // not operator[]= "k": GCC 12 -Wrestrict false positive
  j.mutable_labels()->insert({"a", "1"});
  j.set_case_hash("0123456789abcdef");
  j.set_created_unix_ms(1714564800000);  // 2024-05-01 12:00:00 UTC
  j.set_started_unix_ms(1714564801000);
  j.set_attempts(1);
  auto* p = j.mutable_progress();
  p->set_phase(hxdem::v1::PHASE_DISCHARGING);
  p->set_fraction(0.25);
  p->set_eta(125);
  p->set_tracers_out(3);
  p->set_tracers_total(12);
  return j;
}

TEST(JobFormatTest, StateNamesRoundTrip) {
  EXPECT_EQ(ParseJobState("running"), hxdem::v1::JOB_STATE_RUNNING);
  EXPECT_EQ(ParseJobState("FAILED"), hxdem::v1::JOB_STATE_FAILED);
  EXPECT_EQ(ParseJobState("job_state_cancelled"), hxdem::v1::JOB_STATE_CANCELLED);
  EXPECT_FALSE(ParseJobState("unspecified").has_value());
  EXPECT_FALSE(ParseJobState("done").has_value());
  EXPECT_EQ(JobStateChoices(), "queued, running, succeeded, failed, cancelled");
  EXPECT_EQ(PhaseName(hxdem::v1::PHASE_SETTLING), "settling");
}

TEST(JobFormatTest, Terminal) {
  EXPECT_TRUE(IsTerminal(hxdem::v1::JOB_STATE_SUCCEEDED));
  EXPECT_TRUE(IsTerminal(hxdem::v1::JOB_STATE_CANCELLED));
  EXPECT_FALSE(IsTerminal(hxdem::v1::JOB_STATE_RUNNING));
}

TEST(JobFormatTest, TimesAndLabels) {
  EXPECT_EQ(FormatUnixMs(1714564800123), "2024-05-01 12:00:00Z");
  EXPECT_EQ(FormatUnixMs(0), "-");
  EXPECT_EQ(FormatLabels(RunningJob().labels()), "a=1,study=k");  // sorted by key
}

TEST(JobFormatTest, Detail) {
  const std::string d = FormatJobDetail(RunningJob());
  EXPECT_NE(d.find("job:         j-00000000000000ab\n"), std::string::npos) << d;
  EXPECT_NE(d.find("state:       RUNNING\n"), std::string::npos) << d;
  EXPECT_NE(d.find("progress:    discharging, 25.0%, ETA 2m05s\n"), std::string::npos) << d;
  EXPECT_NE(d.find("tracers:     3/12 out\n"), std::string::npos) << d;
  EXPECT_NE(d.find("finished:    -\n"), std::string::npos) << d;
  EXPECT_EQ(d.find("error:"), std::string::npos) << "no error line for a healthy job";

  Job failed = RunningJob();
  failed.set_state(hxdem::v1::JOB_STATE_FAILED);
  failed.set_error("the bed did not settle within 10 s; raise settle.maxTime");
  const std::string f = FormatJobDetail(failed);
  EXPECT_NE(f.find("error:       the bed did not settle"), std::string::npos) << f;
  EXPECT_NE(f.find("last report: discharging, 25.0%\n"), std::string::npos) << f;  // no ETA once ended

  Job done = RunningJob();
  done.set_state(hxdem::v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(FormatJobDetail(done).find("progress"), std::string::npos) << "stale progress of a finished job";
}

TEST(JobFormatTest, DetailOfASweepMemberNamesItsGroupAndValues) {
  EXPECT_EQ(FormatJobDetail(RunningJob()).find("group:"), std::string::npos) << "a job submitted alone";
  Job member = RunningJob();
  member.set_group_id("g-00000000000000cd");
  hxdem::v1::SweepValue* k = member.add_group_values();
  k->set_field("timeScale");
  k->set_value("1500");
  hxdem::v1::SweepValue* seed = member.add_group_values();
  seed->set_field("numerics.seed");
  seed->set_value("2");
  const std::string d = FormatJobDetail(member);
  EXPECT_NE(d.find("group:       g-00000000000000cd (timeScale=1500, numerics.seed=2)\n"), std::string::npos) << d;
}

TEST(JobFormatTest, Table) {
  Job queued;
  queued.set_id("j-2");
  queued.set_state(hxdem::v1::JOB_STATE_QUEUED);
  const std::string t = FormatJobTable({RunningJob(), queued});
  std::string expected = "ID                  STATE    PHASE         DONE  PRIORITY  CREATED               LABELS\n";
  expected.append(92, '-');  // the rule spans the widest row
  expected.append(
      "\n"
      "j-00000000000000ab  RUNNING  discharging  25.0%         2  2024-05-01 12:00:00Z  a=1,study=k\n"
      "j-2                 QUEUED   -                -         0  -\n");
  EXPECT_EQ(t, expected);
}

TEST(JobFormatTest, SucceededJobsShowDoneNotTheirLastReport) {
  Job j = RunningJob();
  j.set_state(hxdem::v1::JOB_STATE_SUCCEEDED);
  const std::string t = FormatJobTable({j});
  EXPECT_NE(t.find("SUCCEEDED  done   100.0%"), std::string::npos) << t;
}

TEST(JobFormatTest, Snapshot) {
  const ProgressSnapshot s = ToSnapshot(RunningJob().progress());
  EXPECT_EQ(s.phase, "discharging");
  EXPECT_DOUBLE_EQ(s.fraction, 0.25);
  EXPECT_EQ(s.tracers_total, 12);
}

}  // namespace
}  // namespace hxdem::cli
