#!/usr/bin/env bash
# CTest: studies over MPI ranks (OpenMPI's mpirun, oversubscribed so that 2 cores suffice).
#  1. A sampled sweep and a multi-start optimization give sweep.csv, statistics.json,
#     history.csv and best.json byte for byte equal to a --jobs 1 run without mpirun, for
#     -n 1, -n 3 and -n 3 --jobs 2.
#  2. SIGINT / SIGTERM to mpirun keeps the finished cases and evaluations; --resume under mpirun
#     completes them to the same files.
#  3. A rank killed with SIGKILL stops the study with mpirun's message naming it; --resume
#     completes the study to the same files.
#
#   tests/mpi_studies.sh PSOS_EXE MPIRUN SOURCE_DIR
set -euo pipefail
set -m  # job control: background jobs do not ignore SIGINT
psos=$1
mpirun=$2
src=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/psos_mpi.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # containers run as root
export OMPI_MCA_rmaps_base_oversubscribe=1
export OMPI_MCA_pml=${OMPI_MCA_pml:-ob1}  # one machine: shared memory, no UCX probing (0.25 s)
mpi() { "$mpirun" --oversubscribe "$@"; }  # in the foreground (a background job is mpirun itself)

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
same() {  # same FILE_A FILE_B
  cmp -s "$1" "$2" || fail "$1 and $2 differ"
}
rows() {  # data rows of a CSV file (0 if missing)
  if [ -f "$1" ]; then echo $(($(wc -l < "$1") - 1)); else echo 0; fi
}
wait_rows() {  # wait_rows FILE N: until FILE has N data rows (at most 120 s)
  for _ in $(seq 1200); do
    [ "$(rows "$1")" -ge "$2" ] && return 0
    sleep 0.1
  done
  fail "$1 never reached $2 rows"
}

# 2 sizes x 12 Latin hypercube samples of the impact speed and the belt friction at B2 (the
# chest), 0.1 s each.
cat > "$tmp/sweep.json" <<EOF
{
  "study": "sweep",
  "base": "$src/configs/standard_case.json",
  "set": {"/solver/end_time_s": 0.1, "/output/isomme": false},
  "load_cases": {
    "grid": [{"pointer": "/occupant/scale", "values": [0.9, 1.1]}],
    "sample": {"count": 12, "seed": 5, "variables": [
      {"pointer": "/pulse/delta_v_mps", "distribution": "normal", "mean": 13.4, "sd": 0.5},
      {"pointer": "/belt/friction/0", "distribution": "uniform", "lower": 0.03, "upper": 0.08}]}
  },
  "statistics": {"thresholds": {"chest_deflection_peak_mm": 45}}
}
EOF
# Three starts of COBYLA on one load case, 24 evaluations: the starts run at once over 3 ranks.
cat > "$tmp/optimize.json" <<EOF
{
  "study": "optimize",
  "base": "$src/configs/viscous_belt.json",
  "set": {"/solver/end_time_s": 0.1, "/output/isomme": false},
  "design": [
    {"pointer": "/belt/laws/webbing_viscous/k/0", "lower": 40000, "upper": 200000,
     "start": 80000, "scale": "log"},
    {"pointer": "/belt/laws/webbing_viscous/c/0", "lower": 500, "upper": 8000, "start": 3000}
  ],
  "objective": {"terms": [{"metric": "shoulder_belt_force_peak_kN"}]},
  "algorithm": {"name": "MS:LN_COBYLA", "starts": 3},
  "stop": {"max_evaluations": 24, "x_tol": 1e-3},
  "seed": 1
}
EOF

# 1. Byte for byte against --jobs 1.
"$psos" sweep "$tmp/sweep.json" -o "$tmp/sweep_ref" 2> /dev/null
"$psos" optimize "$tmp/optimize.json" -o "$tmp/opt_ref" 2> /dev/null
for run in "1 1" "3 1" "3 2"; do
  read -r n j <<< "$run"
  mpi -n "$n" "$psos" sweep "$tmp/sweep.json" -o "$tmp/sweep_$n$j" --jobs "$j" 2> /dev/null ||
      fail "mpirun -n $n sweep --jobs $j"
  same "$tmp/sweep_ref/sweep.csv" "$tmp/sweep_$n$j/sweep.csv"
  same "$tmp/sweep_ref/statistics.json" "$tmp/sweep_$n$j/statistics.json"
  mpi -n "$n" "$psos" optimize "$tmp/optimize.json" -o "$tmp/opt_$n$j" --jobs "$j" 2> /dev/null ||
      fail "mpirun -n $n optimize --jobs $j"
  same "$tmp/opt_ref/history.csv" "$tmp/opt_$n$j/history.csv"
  same "$tmp/opt_ref/best.json" "$tmp/opt_$n$j/best.json"
  same "$tmp/opt_ref/best_config.json" "$tmp/opt_$n$j/best_config.json"
done
echo "mpi: -n 1, -n 3, -n 3 --jobs 2 equal --jobs 1"

# 2. Interrupt and resume, on longer studies (300 cases, about 6 s; 80 evaluations).
long_cases=300
long_sweep=(--set /load_cases/sample/count=$((long_cases / 2)))
long_opt=(--set /stop/max_evaluations=80 --set /stop/x_tol=0)
"$psos" sweep "$tmp/sweep.json" -o "$tmp/long_ref" --jobs 2 "${long_sweep[@]}" 2> /dev/null
"$psos" optimize "$tmp/optimize.json" -o "$tmp/long_opt_ref" "${long_opt[@]}" 2> /dev/null
for signal in INT TERM; do
  out="$tmp/sweep_sig$signal"
  "$mpirun" --oversubscribe -n 3 "$psos" sweep "$tmp/sweep.json" -o "$out" "${long_sweep[@]}" \
      2> "$tmp/err" &
  pid=$!
  wait_rows "$out/sweep.csv" 1
  kill -"$signal" $pid
  wait $pid && fail "mpirun ended with 0 after SIG$signal"
  kept=$(rows "$out/sweep.csv")
  [ "$kept" -lt "$long_cases" ] || fail "SIG$signal came after the end"
  grep -q "stop requested" "$tmp/err" || fail "no message of rank 0 after SIG$signal"
  mpi -n 3 "$psos" sweep "$tmp/sweep.json" -o "$out" --resume "${long_sweep[@]}" 2> /dev/null ||
      fail "resume after SIG$signal"
  same "$tmp/long_ref/sweep.csv" "$out/sweep.csv"
  same "$tmp/long_ref/statistics.json" "$out/statistics.json"
  echo "mpi: sweep SIG$signal kept $kept of $long_cases cases, resumed to the same files"
done
out="$tmp/opt_sigterm"
"$mpirun" --oversubscribe -n 3 "$psos" optimize "$tmp/optimize.json" -o "$out" "${long_opt[@]}" \
    2> /dev/null &
pid=$!
wait_rows "$out/history.csv" 4
kill -TERM $pid
wait $pid && fail "mpirun ended with 0 after SIGTERM"
kept=$(rows "$out/history.csv")
[ "$kept" -lt 80 ] || fail "SIGTERM came after the end"
mpi -n 3 "$psos" optimize "$tmp/optimize.json" -o "$out" --resume "${long_opt[@]}" 2> /dev/null ||
    fail "optimize resume"
same "$tmp/long_opt_ref/history.csv" "$out/history.csv"
same "$tmp/long_opt_ref/best.json" "$out/best.json"
echo "mpi: optimize SIGTERM kept $kept of 80 evaluations, resumed to the same files"

# 3. A rank that dies.
out="$tmp/sweep_kill"
"$mpirun" --oversubscribe -n 3 "$psos" sweep "$tmp/sweep.json" -o "$out" "${long_sweep[@]}" \
    2> "$tmp/err" &
pid=$!
wait_rows "$out/sweep.csv" 1
victim=""
for child in $(pgrep -P $pid); do
  if tr '\0' '\n' < "/proc/$child/environ" | grep -qx 'OMPI_COMM_WORLD_RANK=2'; then
    victim=$child
  fi
done
[ -n "$victim" ] || fail "no process of rank 2 among the children of mpirun"
kill -KILL "$victim"
wait $pid && fail "mpirun ended with 0 after rank 2 was killed"
grep -q "rank 2 .*exited on signal 9" "$tmp/err" || fail "no message naming rank 2: $(cat "$tmp/err")"
mpi -n 3 "$psos" sweep "$tmp/sweep.json" -o "$out" --resume "${long_sweep[@]}" 2> /dev/null ||
    fail "resume after kill"
same "$tmp/long_ref/sweep.csv" "$out/sweep.csv"
echo "mpi: a killed rank stopped the sweep with mpirun's message; resumed to the same files"
