#!/usr/bin/env bash
# Fuzz the tsallis tool's readers with libFuzzer (apps/tsallis/fuzz/): configures and builds the harnesses with
# clang, AddressSanitizer and UndefinedBehaviorSanitizer in their own build directory, makes seed corpora from valid
# files (a `tsallis phantom`, ITK's example images, each converted to every image family), and runs every harness
# for SECONDS_PER_TARGET seconds, two at a time, at nice 19. Prints per harness: executions per second, libFuzzer's
# coverage counters (cov, ft) at the end, and the inputs that crashed, hung or ran out of memory.
#
#   utilities/fuzz.sh [SECONDS_PER_TARGET]     # default 60
#
# Environment: FUZZ_HARNESSES (space-separated, default all), FUZZ_BUILD (default build-fuzz), FUZZ_PARALLEL (default
# 2), FUZZ_RSS_MB (default 2048), FUZZ_TIMEOUT (seconds per input, default 10), TSALLIS (a built tsallis for the
# phantom, default build/bin/tsallis; without it the seeds come from ITK's example images alone).
# The corpora grow in $FUZZ_BUILD/fuzz/corpus/<harness> from run to run; findings land in
# $FUZZ_BUILD/fuzz/artifacts/<harness>/ (crash-*, timeout-*, oom-*). Reproduce one with
#   $FUZZ_BUILD/bin/tsallis-fuzz-<harness> FILE
# and minimise it with -minimize_crash=1 -runs=10000; a fixed finding goes to test/fuzz-regressions/<harness>/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(pwd)
seconds=${1:-60}
build=${FUZZ_BUILD:-$root/build-fuzz}
parallel=${FUZZ_PARALLEL:-2}
rss=${FUZZ_RSS_MB:-2048}
timeout=${FUZZ_TIMEOUT:-10}
all="image-mha image-nii image-nii.gz image-nrrd image-png image-jpg image-tif image-bmp image-dcm transform study arguments"
harnesses=${FUZZ_HARNESSES:-$all}
tsallis=${TSALLIS:-$root/build/bin/tsallis}
itkData=/usr/share/doc/insighttoolkit5-examples/examples/Data

launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
if [[ ! -f $build/CMakeCache.txt ]]; then
  nice -n 19 cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" -DTsallisRegistration_SANITIZE=address,undefined \
    -DTsallisRegistration_BUILD_FUZZERS=ON -DTsallisRegistration_BUILD_BENCHMARKS=OFF "${launcher[@]}"
fi
nice -n 19 cmake --build "$build" -j2 --target tsallis-fuzzers
bin=$build/bin
work=$build/fuzz
# The harnesses write each input to a file under TMPDIR (tsallisFuzzEntries.cxx): in memory when /dev/shm exists.
if [[ -d /dev/shm && -w /dev/shm ]]; then
  TMPDIR=$(mktemp -d /dev/shm/tsallis-fuzz.XXXXXX)
else
  TMPDIR=$(mktemp -d "$build/tsallis-fuzz-tmp.XXXXXX")
fi
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# Seeds, made once per build directory from valid files (rm -r "$work/seeds" to make them again).
if [[ ! -d $work/seeds ]]; then
  rm -rf "$work/seeds.partial" && mkdir -p "$work/seeds.partial"
  images=()
  texts=()
  if [[ -x $tsallis || -f $work/phantom/phantom.json ]]; then
    # A corpus patient (MetaImage MR, CT, PET; truth as .tfm and RIRE files), or the default Colin27 one (NIfTI).
    if [[ ! -f $work/phantom/phantom.json ]]; then
      nice -n 19 "$tsallis" phantom --out "$work/phantom" --generator fuzzy > /dev/null ||
        nice -n 19 "$tsallis" phantom --out "$work/phantom" > /dev/null
    fi
    for f in "$work"/phantom/*.nii.gz "$work"/phantom/*.mha; do [[ -f $f ]] && images+=("$f"); done
    for f in "$work"/phantom/*.tfm "$work"/phantom/*.txt "$work"/phantom/*.standard; do
      [[ -f $f ]] && texts+=("$f")
    done
  else
    echo "fuzz.sh: no $tsallis (build it, or set TSALLIS): seeds from ITK's example images only" >&2
  fi
  for f in BrainProtonDensitySliceBorder20.png BrainT1SliceBorder20.png RatLungSlice1.mha \
           BrainProtonDensity3Slices.mha BrainProtonDensitySliceBorder20DirectionPlus30.mhd \
           BrainT1SliceBorder20DirectionPlus30.nhdr KmeansTest_T1RawSkullStrip.nii.gz; do
    [[ -f $itkData/$f ]] && images+=("$itkData/$f")
  done
  [[ -f $itkData/IdentityTransform.tfm ]] && texts+=("$itkData/IdentityTransform.tfm")
  nice -n 19 "$bin/tsallis-fuzz-seeds" "$work/seeds.partial" "${images[@]}" --text "${texts[@]}"
  # Files of other writers, as they are.
  for f in "$itkData"/*.png; do [[ $(stat -c %s "$f") -le 20000 ]] && cp "$f" "$work/seeds.partial/image-png/"; done
  for f in "$itkData"/*.mha; do [[ $(stat -c %s "$f") -le 20000 ]] && cp "$f" "$work/seeds.partial/image-mha/"; done
  mv "$work/seeds.partial" "$work/seeds"
fi

dictionary() {
  local d=$root/apps/tsallis/fuzz/dictionaries
  case $1 in
    image-mha) echo "$d/metaimage.dict" ;;
    image-nii | image-nii.gz) echo "$d/nifti.dict" ;;
    image-nrrd) echo "$d/nrrd.dict" ;;
    image-png) echo "$d/png.dict" ;;
    image-jpg) echo "$d/jpeg.dict" ;;
    image-tif) echo "$d/tiff.dict" ;;
    image-bmp) echo "$d/bmp.dict" ;;
    image-dcm) echo "$d/dicom.dict" ;;
    transform) echo "$d/transform.dict" ;;
    study) echo "$d/study.dict" ;;
    arguments) echo "$d/arguments.dict" ;;
  esac
}

run() {
  local h=$1 exe="$bin/tsallis-fuzz-${1//./-}"
  mkdir -p "$work/corpus/$h" "$work/artifacts/$h" "$work/seeds/$h" "$work/logs"
  # -fork-free run; findings do not stop it (each is written to artifacts/ and counted).
  nice -n 19 "$exe" -max_total_time="$seconds" -rss_limit_mb="$rss" -malloc_limit_mb="$rss" -timeout="$timeout" \
    -dict="$(dictionary "$h")" -artifact_prefix="$work/artifacts/$h/" -print_final_stats=1 \
    -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 -fork=1 \
    "$work/corpus/$h" "$work/seeds/$h" > "$work/logs/$h.log" 2>&1 || true
}
export -f run dictionary
export bin work seconds rss timeout root

echo "fuzz.sh: $seconds s per harness, $parallel at once, logs in $work/logs"
printf '%s\n' $harnesses | xargs -P "$parallel" -I{} bash -c 'run {}'

printf '%-14s %8s %10s %8s %8s %8s %s\n' harness seconds exec/s cov ft corpus findings
for h in $harnesses; do
  log=$work/logs/$h.log
  # -fork=1: the workers' "#N ... cov: X ft: Y corp: C ... exec/s: E" lines; the last one is the final state.
  last=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -n 1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<< "$last")
  corp=$(sed -n 's/.*corp: \([0-9]*\).*/\1/p' <<< "$last")
  # executions over the run's time (fork mode's own exec/s is that of the last job only)
  runs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<< "$last")
  took=$(sed -n 's/.* time: \([0-9]*\)s.*/\1/p' <<< "$last")
  execs=$([[ -n $runs && -n $took && $took -gt 0 ]] && echo $((runs / took)) || echo "")
  findings=$(find "$work/artifacts/$h" -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
  printf '%-14s %8s %10s %8s %8s %8s %s\n' "$h" "$seconds" "${execs:--}" "${cov:--}" "${ft:--}" "${corp:--}" "$findings"
done
