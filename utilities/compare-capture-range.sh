#!/usr/bin/env bash
# compare-capture-range.sh: the capture range of this tool and of elastix from the very same random starts
# (issue 17). Run by hand (compare-peers.sh runs it when CAPTURE is set); not part of the test suite.
#
# Usage:  utilities/compare-capture-range.sh BUILD_DIR WORK_DIR
#   BUILD_DIR  a build with the targets tsallis, TsallisCornerError and TsallisCaptureStarts
#   WORK_DIR   phantoms (WORK_DIR/phantom-SEED, made if absent) and results (WORK_DIR/capture-MODALITY-SEED)
#   Environment:
#     CAPTURE     LEVEL:STARTS, the misalignment (LEVEL mm and LEVEL degrees) and the number of starts
#                 (default 30:20);
#     SEEDS       phantom seeds (default "1"); MODALITIES "ct" and/or "pet" (default "ct pet");
#     METHODS     any of tsallis (the paper preset), tsallis-fast, elastix (default: all three);
#     THREADS     threads of each registration (default: all cores); START_SEED seed of the starts (default 1).
#
# The starts: BUILD_DIR/bin/TsallisCaptureStarts writes the starts `tsallis capture-range --seed START_SEED
# --levels LEVEL` draws (start = truth composed with a rotation of LEVEL degrees about a random axis and a
# translation of LEVEL mm in a random direction), full field of view. This tool: `tsallis capture-range --fov 1
# --measures nmi` (PET with resolution matching, as in compare-peers.sh), which draws the same starts. elastix:
# compare-peers.sh's rigid NMI parameter file with AutomaticTransformInitialization "false", each start given
# with -t0 as an EulerTransform; the result is the composition T1(T0(x)) elastix reports
# (HowToCombineTransforms "Compose"), written as an Euler3DTransform .tfm file. A start succeeds when the mean
# error at the 8 corners of the moving volume (TsallisCornerError, the code the study uses) is below the
# study's threshold (--success-mm auto: max(2, cbrt(moving voxel volume) rounded up to 0.5)).
# Prints a Markdown table: pair, method, successes / starts, median error of the successes, total wall time.
set -euo pipefail

if [[ $# -ne 2 ]]; then
  sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
# peer_setup, elastix_initial_transform and elastix_composed_tfm, shared with compare-peers.sh and compare-corpus.sh.
# shellcheck source-path=SCRIPTDIR source=peer-functions.sh
source "$(dirname "$0")/peer-functions.sh"
peer_setup "$1" "$2" tsallis TsallisCornerError TsallisCaptureStarts
startsProgram=$build/bin/TsallisCaptureStarts
capture=${CAPTURE:-30:20}
[[ $capture =~ ^([0-9]+(\.[0-9]+)?):([0-9]+)$ ]] || { echo "compare-capture-range.sh: CAPTURE is LEVEL:STARTS, not $capture" >&2; exit 2; }
level=${BASH_REMATCH[1]}
count=${BASH_REMATCH[3]}
seeds=${SEEDS:-1}
modalities=${MODALITIES:-ct pet}
methods=${METHODS:-tsallis tsallis-fast elastix}
threads=${THREADS:-$(nproc)}
startSeed=${START_SEED:-1}
for method in $methods; do
  case $method in
    tsallis | tsallis-fast) ;;
    elastix) command -v elastix > /dev/null || { echo "compare-capture-range.sh: elastix is not on PATH" >&2; exit 1; } ;;
    *) echo "compare-capture-range.sh: METHODS: tsallis tsallis-fast elastix, not $method" >&2; exit 2 ;;
  esac
done

# compare-peers.sh's elastix parameters, with the start given by -t0 instead of the centres aligned.
sed -e 's/^(AutomaticTransformInitialization "true")$/(AutomaticTransformInitialization "false")/' \
  -e '/^(AutomaticTransformInitializationMethod /d' "$(dirname "$0")/elastix-rigid-nmi.txt" \
  > "$work/rigid-nmi-from-start.txt"
grep -q '^(AutomaticTransformInitialization "false")$' "$work/rigid-nmi-from-start.txt"

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "-"; else if (NR % 2) printf "%.3f", v[(NR + 1) / 2]; else printf "%.3f", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

rows=()
for seed in $seeds; do
  phantom=$work/phantom-$seed
  if [[ ! -f $phantom/pet_truth.tfm ]]; then
    "$tsallis" phantom --out "$phantom" --seed "$seed" > "$work/phantom-$seed.log"
  fi
  for modality in $modalities; do
    fixed=$phantom/mr.nii.gz
    moving=$phantom/$modality.nii.gz
    truth=$phantom/${modality}_truth.tfm
    extra=()
    [[ $modality == pet ]] && extra=(--fixed-fwhm mr --moving-fwhm pet)
    out=$work/capture-$modality-$seed
    mkdir -p "$out"
    success=$("$startsProgram" "$truth" "$fixed" "$moving" "$level" "$count" "$startSeed" "$out/starts" | awk '{ print $2 }')
    for method in $methods; do
      start_time=$(date +%s.%N)
      errors=()
      case $method in
        tsallis | tsallis-fast)
          preset=paper
          [[ $method == tsallis-fast ]] && preset=fast
          rm -rf "${out:?}/$method"
          "$tsallis" capture-range --fixed "$fixed" --moving "$moving" --truth "$truth" --out "$out/$method" \
            --levels "$level" --starts "$count" --fov 1 --measures nmi --seed "$startSeed" --preset "$preset" \
            "${extra[@]}" --jobs "$threads" --quiet > "$out/$method.log" 2>&1 ||
            { echo "compare-capture-range.sh: tsallis capture-range failed (see $out/$method.log)" >&2; exit 1; }
          mapfile -t errors < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
            { print $col["error_mean"] }' "$out/$method/capture.csv")
          ;;
        elastix)
          for ((s = 0; s < count; ++s)); do
            run=$out/elastix/start_$s
            mkdir -p "$run"
            elastix_initial_transform "$out/starts/start_$s.tfm" "$run/initial.txt"
            elastix -f "$fixed" -m "$moving" -p "$work/rigid-nmi-from-start.txt" -t0 "$run/initial.txt" -out "$run" \
              -threads "$threads" > "$run/stdout.log" 2>&1 ||
              { echo "compare-capture-range.sh: elastix failed (see $run/stdout.log)" >&2; exit 1; }
            elastix_composed_tfm "$out/starts/start_$s.tfm" "$run/initial.txt" "$run/TransformParameters.0.txt" "$run.tfm"
            errors+=("$("$corner" "$truth" "$run.tfm" "$moving" | awk '{ print $2 }')")
          done
          ;;
      esac
      end_time=$(date +%s.%N)
      [[ ${#errors[@]} -eq $count ]] || { echo "compare-capture-range.sh: $method gave ${#errors[@]} results, not $count" >&2; exit 1; }
      hits=$(printf '%s\n' "${errors[@]}" | awk -v t="$success" '$1 < t { ++n } END { print n + 0 }')
      med=$(printf '%s\n' "${errors[@]}" | awk -v t="$success" '$1 < t' | median)
      rows+=("$(printf '| seed %s, %-4s | %-12s | %3d / %-3d | %9s | %8.1f |' "$seed" "$modality" "$method" "$hits" "$count" \
        "$med" "$(echo "$end_time - $start_time" | bc)")")
    done
  done
done

echo "Capture range from the same $count starts at $level mm / $level degrees, full field of view, nmi;" \
  "success: mean corner error below the study's auto threshold (CT 2 mm, PET 4 mm on the phantoms); $threads threads"
echo "| pair          | method       | successes | median error of successes (mm) | wall (s) |"
echo "|---------------|--------------|-----------|-----------:|---------:|"
printf '%s\n' "${rows[@]}"
