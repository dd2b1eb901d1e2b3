#!/usr/bin/env bash
# The report figures of one result, committed under docs/figures/NAME/ and
# shown in docs/reproduction.md: one command, so a new run only needs this.
#
# Usage: scripts/report-figures.sh RESULT NAME
#   RESULT  an hxdem-run --out directory (or its results.h5, or a job id)
#   NAME    the figure set, e.g. quick or paper: files go to docs/figures/NAME/
#
# It makes the report (hxdem.report, what `hxdem report` runs) in
# out/report-NAME/, copies every PNG to
# docs/figures/NAME/, screenshots the page with headless Chromium (where
# installed) as docs/figures/NAME/report-screenshot.png, and replaces the
# part of docs/reproduction.md between the lines
#   <!-- report-figures NAME begin -->  and  <!-- report-figures NAME end -->
# with the summary table and the figure table (hxdem.report --markdown).
# Environment: HXDEM_BUILD_DIR (default ./build), HXDEM_PYTHON (default: the
# python3 the build found, which has numpy, h5py and matplotlib).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${HXDEM_BUILD_DIR:-$here/build}
if [ $# -ne 2 ]; then
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
  exit 1
fi
result=$1
name=$2
case $name in
  *[!a-zA-Z0-9_-]*|'') echo "report-figures: NAME must be letters, digits, - or _ (got '$name')" >&2; exit 1 ;;
esac
doc=$here/docs/reproduction.md
begin="<!-- report-figures $name begin -->"
end="<!-- report-figures $name end -->"
grep -qxF "$begin" "$doc" && grep -qxF "$end" "$doc" || {
  echo "report-figures: $doc has no '$begin' ... '$end' block; add one where the figures go" >&2
  exit 1
}

python=${HXDEM_PYTHON:-$(sed -n 's/^HXDEM_PYTHON:FILEPATH=//p' "$build/CMakeCache.txt" 2>/dev/null || true)}
python=${python:-python3}
report=$here/out/report-$name
figures=$here/docs/figures/$name
mkdir -p "$report" "$figures"
fragment=$report/figures.md
source=$result
if [ ! -e "$result" ]; then  # a job id: its HDF5 file, checksum verified
  "$build/client/hxdem" fetch "$result" --out "$report/results.h5"
  source=$report/results.h5
fi
# hxdem.report is what `hxdem report` runs; called directly for --markdown.
PYTHONPATH="$here/python:$build/python${PYTHONPATH:+:$PYTHONPATH}" MPLBACKEND=Agg \
  "$python" -m hxdem.report "$source" --out "$report" --markdown "$fragment" \
  --image-prefix "figures/$name/"
rm -f "$figures"/*.png
cp "$report"/*.png "$figures"/

browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
if [ -n "$browser" ]; then
  profile=$(mktemp -d)
  "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
    --virtual-time-budget=10000 --window-size=1200,2400 --screenshot="$figures/report-screenshot.png" \
    "file://$report/report.html" > /dev/null 2>&1
  rm -rf "$profile"
  echo "screenshot: $figures/report-screenshot.png"
else
  echo "report-figures: no chromium: the page's screenshot is not updated" >&2
fi

# Splice the fragment into the doc between the markers (kept).
"$python" - "$doc" "$begin" "$end" "$fragment" <<'EOF'
import sys
doc, begin, end, fragment = sys.argv[1:]
text = open(doc, encoding="utf-8").read()
head, rest = text.split(begin + "\n", 1)
_, tail = rest.split(end + "\n", 1)
body = open(fragment, encoding="utf-8").read()
open(doc, "w", encoding="utf-8").write(head + begin + "\n" + body + end + "\n" + tail)
EOF
echo "figures: $figures ($(ls "$figures" | wc -l) files); $doc updated between the '$name' markers"
