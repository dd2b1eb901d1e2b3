#!/usr/bin/env bash
# hxdem against LIGGGHTS-PUBLIC on the same bed, side by side, on this machine.
#
# 1. Installs Debian's liggghts (and Open MPI's mpirun) if missing.
# 2. Settles the benchmark bed with LIGGGHTS: 12,000 spheres, d = 40 mm, in a
#    3.0 m slab with periodic depth 0.2 m (bench/liggghts/*.in, bench/slab_bed.h),
#    from a jittered lattice until at rest; writes it out as a text file of
#    positions and radii (WORK/bed.txt) and as a LIGGGHTS data file (WORK/bed.data).
#    An existing bed is reused (--resettle makes a new one).
# 3. Steps that identical bed (zero velocities, no contact history, in both
#    codes) for --steps steps at dt = 2e-5 s, skin 4 mm, Hertz with tangential
#    history and cdt rolling friction (LIGGGHTS's rolling_friction cdt; hxdem
#    --rolling cdt, the same law: like for like): LIGGGHTS on 1 and 2 MPI ranks,
#    hxdem (build/bench/hxdem-bench --bed) on 1 and 2 threads, interleaved in
#    --rounds rounds (the order rotates each round). Prints each run, the load
#    average before and after each round, then medians, spreads (min-max) and
#    ratios. Timed: LIGGGHTS's "Loop time", hxdem's Step() loop (both exclude
#    start-up and reading the bed).
#
# Usage: bench/vs_liggghts.sh [--rounds 5] [--steps 5000] [--build build]
#                             [--work build/vs_liggghts] [--resettle]
#                             [--settle-chunk 2500] [--settle-chunks 40]
#                             [--baseline PATH] [--stress N]
# --baseline PATH: also time another hxdem-bench binary (e.g. one built from an
# earlier commit) in the same rounds, as "baseline"; its rows and its ratio to
# hxdem are printed too. A baseline built before hxdem-bench had --rolling
# steps its constant-torque rolling: the script says so.
# --stress N: run `stress --cpu N` (N busy processes) beside every timed run:
# the loaded-core figures (a core taken by another program, as on a shared
# machine).
# Run from anywhere; a Release build of hxdem-bench must exist (see README.md).
# The machine's other load changes the figures: the script prints it; quote it.
set -euo pipefail
# The whole script is one brace group, read before it runs: editing the file
# while it runs cannot change what a running instance does.
{

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
rounds=5
steps=5000
build="$root/build"
work=""
resettle=0
settle_chunk=2500   # steps between rest checks while settling (dt 4e-5 s: 0.1 s)
settle_chunks=40    # at most 4 s simulated
baseline=""
stress_cpus=0
dt=2e-5
settle_dt=4e-5      # 0.19 Rayleigh time of a 40 mm coke sphere (2.15e-4 s)
# At rest: translational KE below 1e-3 J (8e-8 J a sphere, ~2 mm/s rms) and
# every sphere slower than 0.05 m/s. LIGGGHTS's cdt rolling has no stick
# limit: a few spheres keep chattering at a few cm/s long after the bed has
# stopped, so a tighter speed bound is never met (seen: 0.014 m/s at 2.0 s,
# 0.14 m/s at 2.5 s).
vrest=0.05
kerest=1e-3

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --resettle) resettle=1; shift ;;
    --settle-chunk) settle_chunk="$2"; shift 2 ;;
    --settle-chunks) settle_chunks="$2"; shift 2 ;;
    --baseline) baseline="$2"; shift 2 ;;
    --stress) stress_cpus="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "vs_liggghts.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in rounds steps settle_chunk settle_chunks; do
  if ! [[ "${!v}" =~ ^[1-9][0-9]*$ ]]; then
    echo "vs_liggghts.sh: --${v//_/-} must be a positive integer, got '${!v}'" >&2
    exit 2
  fi
done
[[ -n "$work" ]] || work="$build/vs_liggghts"
bench="$build/bench/hxdem-bench"
if [[ ! -x "$bench" ]]; then
  echo "vs_liggghts.sh: $bench not found: build it first (cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target hxdem-bench)" >&2
  exit 1
fi

# --- 1. LIGGGHTS and mpirun ---------------------------------------------------
if ! command -v liggghts >/dev/null || ! { command -v mpirun || command -v mpirun.openmpi; } >/dev/null; then
  echo "installing Debian's liggghts and openmpi-bin"
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  $sudo apt-get install -y -q liggghts openmpi-bin
fi
mpirun=$(command -v mpirun || command -v mpirun.openmpi)
mkdir -p "$work"
# --bind-to none: neither code is pinned to a core (hxdem's threads are not
# either), so both meet the machine's other load the same way; yield when idle:
# a rank waiting for its neighbour gives the core up instead of spinning (as
# hxdem's workers do), which is what a shared machine needs.
mpi() {
  "$mpirun" --allow-run-as-root --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 -np "$1" \
    liggghts "${@:2}"
}

version=$({ (cd "$work" && liggghts -log none -h 2>/dev/null) || true; } | grep -m1 -o 'LIGGGHTS-PUBLIC [0-9.]*' || true)
echo "vs_liggghts: ${version:-LIGGGHTS}, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"

# --- 2. The bed ---------------------------------------------------------------
# A LIGGGHTS data file: atom-ID type diameter density x y z.
write_data() {  # $1: out; stdin: lines "id x y z radius"
  awk -v out="$1" '
    { id[NR] = $1; x[NR] = $2; y[NR] = $3; z[NR] = $4; r[NR] = $5; if ($4 + $5 > zmax) zmax = $4 + $5 }
    END {
      zhi = zmax + 0.1
      print "LIGGGHTS data file: hxdem benchmark bed (bench/vs_liggghts.sh)\n" > out
      printf "%d atoms\n2 atom types\n\n0.0 3.0 xlo xhi\n0.0 0.2 ylo yhi\n0.0 %.6f zlo zhi\n\nAtoms\n\n", NR, zhi > out
      for (i = 1; i <= NR; ++i) printf "%d 1 %.17g 1000 %.17g %.17g %.17g\n", id[i], 2 * r[i], x[i], y[i], z[i] > out
    }'
}

bed="$work/bed.txt"
if [[ $resettle -eq 1 || ! -s "$bed" ]]; then
  # Jittered staggered lattice as bench/slab_bed.cc's FillSlab: pitch 41 mm,
  # 72 (71) spheres along x, 4 along y, +-0.3 mm jitter, 12,000 spheres.
  awk 'BEGIN {
    srand(1); r = 0.02; p = 0.041; w = 3.0; d = 0.2; n = 12000; j = 0.0003
    nx = int((w - 2 * r - p / 2) / p) + 1; ny = int(d / (2 * r + 2 * 0.0004 + 0.001)); dy = d / ny
    dz = p * sqrt(3) / 2; id = 0
    for (k = 0; id < n; ++k) {
      s = (k % 2) ? p / 2 : 0; m = (k % 2) ? nx - 1 : nx
      for (b = 0; b < ny && id < n; ++b) for (a = 0; a < m && id < n; ++a) {
        ++id
        printf "%d %.9f %.9f %.9f %.3f\n", id, r + 0.001 + s + a * p + (2 * rand() - 1) * j,
               (b + 0.5) * dy + (2 * rand() - 1) * j, r + 0.001 + k * dz + (2 * rand() - 1) * j, r
      }
    }
  }' | write_data "$work/lattice.data"
  echo "settling 12,000 spheres with LIGGGHTS (dt $settle_dt s, rest check every $settle_chunk steps) ..."
  t0=$(date +%s)
  (cd "$work" && mpi 2 -in "$here/liggghts/settle.in" -log settle.log -echo none -screen none \
      -var deckdir "$here/liggghts" -var data lattice.data -var dt "$settle_dt" \
      -var chunk "$settle_chunk" -var chunks "$settle_chunks" -var vrest "$vrest" -var kerest "$kerest" \
      -var out bed.dump)
  if ! grep -q '^SETTLED' "$work/settle.log"; then
    echo "vs_liggghts.sh: LIGGGHTS did not settle the bed to rest within $settle_chunks x $settle_chunk steps (see $work/settle.log); raise --settle-chunks" >&2
    exit 1
  fi
  echo "  $(grep '^SETTLED' "$work/settle.log") after $(( $(date +%s) - t0 )) s wall"
  # write_dump custom: 9 header lines, then "id radius x y z".
  awk 'NR > 9 { printf "%s %s %s %s %s\n", $1, $3, $4, $5, $2 }' "$work/bed.dump" > "$bed.tmp"
  {
    echo "# hxdem benchmark bed settled by LIGGGHTS (bench/vs_liggghts.sh): id x y z radius [m]"
    cat "$bed.tmp"
  } > "$bed"
  rm -f "$bed.tmp"
fi
grep -v '^#' "$bed" | write_data "$work/bed.data"
particles=$(grep -vc '^#' "$bed")
echo "bed: $particles spheres ($bed)"

# --- 3. Interleaved timed rounds ----------------------------------------------
run_liggghts() {  # $1: ranks; prints particle-steps/s
  local log="$work/step_np$1.log"
  (cd "$work" && mpi "$1" -in "$here/liggghts/step.in" -log "$log" -echo none -screen none \
      -var deckdir "$here/liggghts" -var data bed.data -var dt "$dt" -var steps "$steps")
  awk '/^Loop time of/ { printf "%.6g\n", $12 * $9 / $4 }' "$log"
}
# The rolling law of both codes: LIGGGHTS's decks run rolling_friction cdt.
rolling=cdt
rolling_flags() {  # $1: an hxdem-bench binary; its flags for the cdt law (none if it predates --rolling)
  if "$1" --help | grep -q -- '--rolling'; then echo "--rolling $rolling"; fi
}
bench_rolling=$(rolling_flags "$bench")
[[ -n "$bench_rolling" ]] || { echo "vs_liggghts.sh: $bench has no --rolling: rebuild it" >&2; exit 1; }
run_hxdem() {  # $1: threads, $2: the hxdem-bench binary, $3: its rolling flags; prints particle-steps/s
  # shellcheck disable=SC2086  # $3 is empty or two words
  "$2" --bed "$bed" --threads "$1" --steps "$steps" --dt "$dt" $3 |
    awk '/^bed:/ { for (i = 1; i <= NF; ++i) if ($i ~ /^particle_steps_per_s=/) { sub(/.*=/, "", $i); print $i } }'
}

if ! [[ "$stress_cpus" =~ ^[0-9]+$ ]]; then
  echo "vs_liggghts.sh: --stress must be a count of busy processes, got '$stress_cpus'" >&2
  exit 2
fi
if [[ $stress_cpus -gt 0 ]]; then
  command -v stress >/dev/null || { echo "vs_liggghts.sh: --stress needs 'stress' (apt-get install stress)" >&2; exit 1; }
  setsid stress --cpu "$stress_cpus" >/dev/null 2>&1 &  # its own process group: stopped with its workers
  stress_pid=$!
  trap 'kill -- "-$stress_pid" 2>/dev/null' EXIT
  echo "stress --cpu $stress_cpus running beside every timed run (pid $stress_pid)"
fi
configs=("liggghts 1" "hxdem 1" "liggghts 2" "hxdem 2")
echo "contact laws: Hertz + tangential history + rolling friction $rolling (mu_r 0.05), both codes"
if [[ -n "$baseline" ]]; then
  [[ -x "$baseline" ]] || { echo "vs_liggghts.sh: --baseline $baseline is not an executable" >&2; exit 2; }
  configs+=("baseline 1" "baseline 2")
  baseline_rolling=$(rolling_flags "$baseline")
  if [[ -z "$baseline_rolling" ]]; then
    echo "note: the baseline predates hxdem-bench --rolling: it steps constant-torque rolling, not $rolling"
  fi
fi
declare -A results
for ((r = 0; r < rounds; ++r)); do
  echo "round $((r + 1))/$rounds (load before: $(cut -d' ' -f1-3 /proc/loadavg))"
  for ((c = 0; c < ${#configs[@]}; ++c)); do
    read -r code n <<<"${configs[(c + r) % ${#configs[@]}]}"
    case $code in
      liggghts) v=$(run_liggghts "$n") ;;
      hxdem) v=$(run_hxdem "$n" "$bench" "$bench_rolling") ;;
      baseline) v=$(run_hxdem "$n" "$baseline" "$baseline_rolling") ;;
    esac
    if [[ -z "$v" ]]; then
      echo "vs_liggghts.sh: $code on $n failed to report a time (see $work)" >&2
      exit 1
    fi
    results["$code $n"]+="$v "
    printf '  %-8s %d: %.3g particle-steps/s\n' "$code" "$n" "$v"
  done
  echo "  load after: $(cut -d' ' -f1-3 /proc/loadavg)"
done

# Median, min and max of a list; per-round ratios pair runs of the same round.
stats() { tr ' ' '\n' | grep . | sort -g | awk '{ v[NR] = $1 } END {
  m = (NR % 2) ? v[(NR + 1) / 2] : 0.5 * (v[NR / 2] + v[NR / 2 + 1]); printf "%.3g %.3g %.3g\n", m, v[1], v[NR] }'; }
ratios() { paste -d' ' <(tr ' ' '\n' <<<"$1" | grep .) <(tr ' ' '\n' <<<"$2" | grep .) | awk '{ print $1 / $2 }' | tr '\n' ' '; }

echo
echo "$particles spheres, $steps steps of $dt s, rolling friction $rolling in both codes, $rounds interleaved rounds$([[ $stress_cpus -gt 0 ]] && echo ", stress --cpu $stress_cpus beside"); particle-steps/s, median (min-max)"
echo "load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '| %-7s | %-26s | %-26s | %-16s | %-22s |\n' threads "LIGGGHTS" "hxdem" "ratio of medians" "per-round ratio"
printf '| %-7s | %-26s | %-26s | %-16s | %-22s |\n' --- --- --- --- ---
for n in 1 2; do
  read -r lm llo lhi <<<"$(stats <<<"${results[liggghts $n]}")"
  read -r hm hlo hhi <<<"$(stats <<<"${results[hxdem $n]}")"
  read -r rm rlo rhi <<<"$(ratios "${results[hxdem $n]}" "${results[liggghts $n]}" | stats)"
  printf '| %-7s | %-26s | %-26s | %-16s | %-22s |\n' "$n" "$lm ($llo-$lhi)" "$hm ($hlo-$hhi)" \
    "$(awk -v a="$hm" -v b="$lm" 'BEGIN { printf "%.2fx", a / b }')" "${rm}x ($rlo-$rhi)"
done
read -r sm slo shi <<<"$(ratios "${results[hxdem 2]}" "${results[hxdem 1]}" | stats)"
read -r lsm lslo lshi <<<"$(ratios "${results[liggghts 2]}" "${results[liggghts 1]}" | stats)"
echo "2-over-1 speed-up, per-round median (min-max): hxdem ${sm}x ($slo-$shi), LIGGGHTS ${lsm}x ($lslo-$lshi)"
if [[ -n "$baseline" ]]; then
  echo "baseline ($baseline):"
  for n in 1 2; do
    read -r bm blo bhi <<<"$(stats <<<"${results[baseline $n]}")"
    read -r qm qlo qhi <<<"$(ratios "${results[hxdem $n]}" "${results[baseline $n]}" | stats)"
    read -r gm glo ghi <<<"$(ratios "${results[baseline $n]}" "${results[liggghts $n]}" | stats)"
    echo "  $n thread(s): baseline $bm ($blo-$bhi); hxdem/baseline per round ${qm}x ($qlo-$qhi); baseline/LIGGGHTS ${gm}x ($glo-$ghi)"
  done
  read -r bsm bslo bshi <<<"$(ratios "${results[baseline 2]}" "${results[baseline 1]}" | stats)"
  echo "  baseline 2-over-1 speed-up ${bsm}x ($bslo-$bshi)"
fi
exit 0
}
