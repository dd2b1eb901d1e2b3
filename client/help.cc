#include "client/help.h"

namespace hxdem::cli {
namespace {

constexpr char kOverview[] = R"(hxdem: submit and follow moving-bed heat-exchanger DEM studies on an hxdemd server.

usage: hxdem [--server HOST:PORT] [--token T] [--ca FILE] COMMAND [ARGS] [OPTIONS]

commands:
  submit CASE.json    queue a study (prints the job id); --watch to follow it;
                      --sweep F=V1,V2 queues every combination as one group
  list                jobs, newest first, filtered by state and labels; --group G
  status ID           one job: state, progress, times
  watch ID|--group G  a live progress bar until the job ends (a line per job of a group)
  cancel ID|--group G stop a queued or running job (every job of a group)
  results ID          residence times, region velocities, voidages, mass balance
  fetch ID --out F    download the job's HDF5 result file (checksum verified)
  validate CASE.json  check a case file with the server's rules and limits
  delete ID           remove a finished job and its result files
  info                the server's limits, disk use and job counts
  report ID|DIR --out D     figures (PNG, SVG) and an HTML page of one result
  compare ID|DIR...|--group G --out D  one page comparing results: RT profiles, summaries
  help [COMMAND]      this text, or a command's

global options:
  --server HOST:PORT  the hxdemd to talk to; default $HXDEM_SERVER, else 127.0.0.1:50051
  --token TOKEN       bearer token from `hxdemd token add`; default $HXDEM_TOKEN (prefer the
                      variable: a command line is visible to other users in `ps`)
  --ca FILE           talk TLS, trusting this PEM CA certificate; default $HXDEM_CA
  -h, --help          help (after a command: that command's help)

exit codes:
  0  ok
  1  usage error (bad command line, or no/unknown token)
  2  invalid case (every violation listed, from the local check or the server)
  3  job failed (the reason is printed)
  4  job cancelled
  5  server unreachable
  6  not found (unknown job id)
  7  other server error
  8  report failed (python3 or its packages missing, or the results unreadable)
)";

constexpr char kSubmit[] = R"(usage: hxdem submit CASE.json [--label k=v]... [--priority N] [--request-id ID] [--watch]
                          [--sweep FIELD=V1,V2,...]...

Reads CASE.json (a hxdem.v1.Case in protobuf JSON; see proto/hxdem/v1/case.proto),
sends it to the server, which validates it and queues a job, and prints the job id.

With --sweep, the server queues one job per combination of the swept values
(the Cartesian product, the last --sweep varying fastest) as one group, and
this prints the group id (g-...). FIELD is a dotted path of the case file's
JSON names: timeScale, tubeGrid.diameter, numerics.seed, tubes[1].x; each
value is parsed as that field's type. Every variant is validated with the
server's rules and limits before any is queued: one bad variant rejects the
whole sweep, naming the variant and the problem (exit 2). At most 100 jobs.
  e.g. hxdem submit cases/quick.json --sweep timeScale=1000,300 --sweep tubeGrid.diameter=0.10,0.12

  --label k=v       tag the job (repeatable); `hxdem list --label k=v` filters on it
  --priority N      higher runs first (default 0)
  --request-id ID   idempotency key; default: a fresh random one. Unreachable-server
                    errors are retried with the same id, so a retry never queues twice
  --watch           then follow the job like `hxdem watch` (exit 0, 3 or 4 as it ends)
  --sweep F=V1,V2   sweep case field F over these values (repeatable: the product)
)";

constexpr char kList[] = R"(usage: hxdem list [--state S] [--label k=v]... [--page-size N] [--page-token T | --all]
       hxdem list --group G

Lists jobs, newest first; with --group, every job of group G (a sweep) with
its swept values, state and progress.

  --state S         only jobs in state S: queued, running, succeeded, failed, cancelled
  --label k=v       only jobs carrying this label (repeatable: all must match)
  --page-size N     jobs per page, 1..1000 (default: the server's, 50)
  --page-token T    continue from a previous page (with the same filters)
  --all             every page
)";

constexpr char kStatus[] = R"(usage: hxdem status ID

Shows the job: state, failure reason, progress (phase, percent, ETA, tracers),
labels, the sweep it belongs to (group id and the variant's values), case hash
and times. Exit 0 whatever the job's state; 6 for an unknown id.
)";

constexpr char kWatch[] = R"(usage: hxdem watch ID
       hxdem watch --group G

Follows the job until it ends: phase, percent done, ETA and tracers out/total.
On a terminal the line is redrawn in place; otherwise (a pipe or a log) a plain
line is printed at most every 2 s and at every phase change.
Exit 0 when the job SUCCEEDED, 3 when it FAILED (the reason is printed), 4 when
it was CANCELLED.

With --group, one line per job of the group (its swept values, state and
progress), redrawn on a terminal and printed on each change otherwise, until
every job has ended. Exit 0 when all SUCCEEDED, 3 when any FAILED, else 4 when
any was CANCELLED.
)";

constexpr char kCancel[] = R"(usage: hxdem cancel ID
       hxdem cancel --group G

Cancels the job (with --group, every job of the group): a queued job never
starts; a running one stops within about a second. A finished job is left as
it is.
)";

constexpr char kResults[] = R"(usage: hxdem results ID [--format table|json|csv]

The results of a SUCCEEDED job.
  table (default)   readable: RT profile across the width, region velocities
                    (1e-4 m/s), voidages (%), mass balance, run statistics incl. K
  json              JobResults in protobuf's JSON mapping (SI units)
  csv               one value per row: section,item,quantity,value,unit (SI units)
Exit 3 if the job failed, 4 if it was cancelled, 7 while it is still running.
)";

constexpr char kFetch[] = R"(usage: hxdem fetch ID --out FILE.h5

Downloads the job's HDF5 result file to FILE.h5.part, checks its size and
SHA-256 against the server's, then renames it to FILE.h5. A failed download
leaves neither file behind.
)";

constexpr char kValidate[] = R"(usage: hxdem validate CASE.json [--sweep FIELD=V1,V2,...]...

Checks the case file with the same rules the server applies, and the limits of
the server it would be submitted to (--server; particles, steps, peak memory,
asked with GetServerInfo). When no server answers, it checks against the
default limits and says so. Exit 0 when valid; 2 with one line per problem
otherwise.
With --sweep (as for `hxdem submit`), checks every variant of the sweep.
)";

constexpr char kDelete[] = R"(usage: hxdem delete JOB_ID

Removes a finished (SUCCEEDED, FAILED or CANCELLED) job from the server: its
record, history and result files. A queued or running job must be cancelled
first (exit 1). A user token deletes only its own jobs. Servers may also delete
old jobs by themselves (hxdemd --retain-days); fetch what you need to keep.
)";

constexpr char kInfo[] = R"(usage: hxdem info

The server's version, who you are to it, its disk use and free space, job
counts per state, limits and retention.
)";

constexpr char kReport[] = R"(usage: hxdem report JOB_ID|DIR --out OUT

Writes OUT/report.html and every figure as PNG and SVG: flow pattern, RT
profile with confidence intervals, flow regions and slow zones, velocity
field, horizontal velocity, trajectories, voidage map and bars, mass balance,
and a summary table (the paper's numbers beside ours for the paper case).

  JOB_ID   a SUCCEEDED job on the server: its HDF5 file is fetched to
           OUT/results.h5 (checksum verified) first
  DIR      an `hxdem-run --out DIR` directory, or a results.h5 file

Needs python3 with numpy, h5py and matplotlib (Debian: python3-numpy
python3-h5py python3-matplotlib; scripts/setup.sh installs them). The Python
package is found in $HXDEM_PYTHONPATH, else the source and build trees this
hxdem was built from; the interpreter is $HXDEM_PYTHON, else python3.
Exit 8 when python3 or a package is missing or the report fails.
)";

constexpr char kCompare[] = R"(usage: hxdem compare JOB_ID|DIR JOB_ID|DIR... --out OUT
       hxdem compare --group G --out OUT

One page comparing two or more results (each a job id or a local result, as
for `hxdem report`; jobs are fetched to OUT/<job id>.h5): the RT profiles
overlaid, each curve named by the case parameters in which it differs from
the others, and the summary tables side by side with the difference from the
first result. Same requirements and exit codes as `hxdem report`.

With --group, the group's SUCCEEDED jobs (the others are named and left
out), each curve named by its job's swept values, e.g. "timeScale=300".
)";

constexpr char kHelp[] = R"(usage: hxdem help [COMMAND]
)";

}  // namespace

std::string HelpText(const std::string& topic) {
  if (topic == "submit") return kSubmit;
  if (topic == "list") return kList;
  if (topic == "status") return kStatus;
  if (topic == "watch") return kWatch;
  if (topic == "cancel") return kCancel;
  if (topic == "results") return kResults;
  if (topic == "fetch") return kFetch;
  if (topic == "validate") return kValidate;
  if (topic == "delete") return kDelete;
  if (topic == "info") return kInfo;
  if (topic == "report") return kReport;
  if (topic == "compare") return kCompare;
  if (topic == "help") return kHelp;
  return kOverview;
}

}  // namespace hxdem::cli
