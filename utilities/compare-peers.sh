#!/usr/bin/env bash
# compare-peers.sh: this tool against two peers on 3D CT -> MR and PET -> MR pairs with a known truth (issue 3's
# closing note, issues 16 and 17). Run by hand; it is not part of the test suite.
#
# Usage:  utilities/compare-peers.sh BUILD_DIR WORK_DIR
#   BUILD_DIR  a build of this project with the targets tsallis and TsallisCornerError
#              (cmake --build BUILD_DIR --target tsallis TsallisCornerError)
#   WORK_DIR   where the phantoms, the parameter file and every result go (created; phantoms reused if present)
#   Environment:
#     THREADS     (default: all cores) given to every method;
#     SEEDS       phantom seeds (default "1");
#     MODALITIES  moving images, "ct" and/or "pet" (default "ct");
#     METHODS     which methods to run, in this order (default "tsallis elastix mattes-rsgd mattes-hc"; also
#                 tsallis-fast).
#     CAPTURE     LEVEL:STARTS (e.g. 30:20): afterwards, also the capture-range comparison of
#                 utilities/compare-capture-range.sh (this tool's presets and elastix from the very same random
#                 starts) on the same seeds and modalities, for the methods tsallis, tsallis-fast, elastix among
#                 METHODS.
#
# A pair: `tsallis phantom --out WORK_DIR/phantom-SEED --seed SEED` (RIRE-like MR, CT and PET built from Colin27,
# with the true MR -> CT and MR -> PET transforms). Fixed = mr.nii.gz, moving = ct.nii.gz or pet.nii.gz. Methods:
#   tsallis      this project: the paper's pipeline, `tsallis register --metric nmi` (hill climbing, 64 bins,
#                levels 6, 3, 1.5 mm; PET with resolution matching --fixed-fwhm mr --moving-fwhm pet);
#   tsallis-fast the same with `--preset fast` (levels 4, 3 mm, final step 3/32 mm, parabolic refinement,
#                no matching blur and no border left out; see the README);
#   elastix      (Debian package elastix, on PATH): rigid EulerTransform, NormalizedMutualInformation, 64 bins,
#                4 resolutions of a smoothing pyramid, AdaptiveStochasticGradientDescent, 500 iterations per
#                resolution, 4096 random samples, centres aligned at the start (AutomaticTransformInitialization
#                GeometricalCenter). Debian's elastix lacks FinalLinearInterpolator: FinalBSplineInterpolator of
#                order 1 is used. Its result (TransformParameters.0.txt: rx ry rz tx ty tz about
#                CenterOfRotationPoint, fixed -> moving like ITK, the angles in ITK's Euler3DTransform convention)
#                is rewritten as an ITK Euler3DTransform .tfm file;
#   mattes-rsgd  ITK: MattesMutualInformationImageToImageMetricv4 (64 bins) with RegularStepGradientDescentOptimizerv4
#                given the same per-level schedule, `tsallis register --metric mattes --optimizer regular-step`;
#   mattes-hc    the same Mattes metric with the paper's hill climbing, `tsallis register --metric mattes`, to tell
#                the measure from the optimiser.
# Every result is evaluated by the same code (BUILD_DIR/bin/TsallisCornerError: the distances between the true
# and the found positions of the 8 corner voxel centres of the MOVING volume, RIRE's error).
# Prints a Markdown table: pair, method, wall and CPU (user + system) time in s of the whole command (reading the
# images included; wall time depends on the machine's load, CPU time less so), the wall time relative to elastix
# on the same pair (run just before or after it), mean and max corner error (mm); then the totals per modality.
# Logs and results stay in WORK_DIR. Exit code non-zero if a step fails.
set -euo pipefail

if [[ $# -ne 2 ]]; then
  sed -n '2,41p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
# peer_setup, timed (sets wall and cpu) and elastix_result_tfm, shared with compare-corpus.sh.
# shellcheck source-path=SCRIPTDIR source=peer-functions.sh
source "$(dirname "$0")/peer-functions.sh"
peer_setup "$1" "$2" tsallis TsallisCornerError
command -v elastix > /dev/null || { echo "compare-peers.sh: elastix is not on PATH (apt-get install elastix)" >&2; exit 1; }

threads=${THREADS:-$(nproc)}
seeds=${SEEDS:-1}
modalities=${MODALITIES:-ct}
methods=${METHODS:-tsallis elastix mattes-rsgd mattes-hc}
for modality in $modalities; do
  [[ $modality == ct || $modality == pet ]] || { echo "compare-peers.sh: MODALITIES: ct or pet, not $modality" >&2; exit 2; }
done
for method in $methods; do
  case $method in
    tsallis | tsallis-fast | elastix | mattes-rsgd | mattes-hc) ;;
    *) echo "compare-peers.sh: METHODS: tsallis tsallis-fast elastix mattes-rsgd mattes-hc, not $method" >&2; exit 2 ;;
  esac
done


# elastix's parameters (kept in one file for this script and compare-capture-range.sh), copied next to the results.
cp "$(dirname "$0")/elastix-rigid-nmi.txt" "$work/rigid-nmi.txt"

run_elastix() { # out fixed moving
  local out=$1
  mkdir -p "$out"
  timed "$out/stdout.log" elastix -f "$2" -m "$3" -p "$work/rigid-nmi.txt" -out "$out" -threads "$threads"
  elastix_result_tfm "$out/TransformParameters.0.txt" "$out.tfm"
}

rows=()
totals=() # modality method wall cpu mean (one line per result)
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
    pair="seed $seed, $modality"
    out=$work/$modality-$seed
    mkdir -p "$out"
    declare -A walls=()
    declare -A results=()
    declare -A cpus=()
    for method in $methods; do
      case $method in
        tsallis)
          timed "$out/tsallis-nmi.log" "$tsallis" register --fixed "$fixed" --moving "$moving" --metric nmi \
            "${extra[@]}" --truth "$truth" --threads "$threads" --output-transform "$out/tsallis-nmi.tfm" \
            --output-json "$out/tsallis-nmi.json"
          results[$method]="tsallis nmi, hill climbing (the paper's)|$out/tsallis-nmi.tfm" ;;
        tsallis-fast)
          timed "$out/tsallis-fast.log" "$tsallis" register --fixed "$fixed" --moving "$moving" --metric nmi \
            --preset fast "${extra[@]}" --truth "$truth" --threads "$threads" --output-transform "$out/tsallis-fast.tfm" \
            --output-json "$out/tsallis-fast.json"
          results[$method]="tsallis nmi, --preset fast|$out/tsallis-fast.tfm" ;;
        elastix)
          run_elastix "$out/elastix" "$fixed" "$moving"
          results[$method]="elastix NMI, Euler, ASGD, 4 resolutions|$out/elastix.tfm" ;;
        mattes-rsgd)
          timed "$out/mattes-rsgd.log" "$tsallis" register --fixed "$fixed" --moving "$moving" --metric mattes \
            --optimizer regular-step "${extra[@]}" --truth "$truth" --threads "$threads" \
            --output-transform "$out/mattes-rsgd.tfm" --output-json "$out/mattes-rsgd.json"
          results[$method]="ITK Mattes MI, RegularStepGradientDescentv4|$out/mattes-rsgd.tfm" ;;
        mattes-hc)
          timed "$out/mattes-hc.log" "$tsallis" register --fixed "$fixed" --moving "$moving" --metric mattes \
            "${extra[@]}" --truth "$truth" --threads "$threads" --output-transform "$out/mattes-hc.tfm" \
            --output-json "$out/mattes-hc.json"
          results[$method]="ITK Mattes MI, hill climbing (this tool's)|$out/mattes-hc.tfm" ;;
      esac
      walls[$method]=$wall
      cpus[$method]=$cpu
    done
    for method in $methods; do
      name=${results[$method]%%|*}
      transform=${results[$method]#*|}
      errors=$("$corner" "$truth" "$transform" "$moving")
      ratio=-
      [[ -n ${walls[elastix]:-} ]] && ratio=$(awk -v a="${walls[$method]}" -v b="${walls[elastix]}" 'BEGIN { printf "%.2f", a / b }')
      rows+=("$(awk -v p="$pair" -v n="$name" -v w="${walls[$method]}" -v c="${cpus[$method]}" -v r="$ratio" \
        '{ printf "| %-12s | %-44s | %8.1f | %8.1f | %8s | %9.3f | %9.3f |", p, n, w, c, r, $2, $4 }' <<< "$errors")")
      totals+=("$modality $method ${walls[$method]} ${cpus[$method]} $(awk '{ print $2 }' <<< "$errors")")
    done
    unset walls results cpus
  done
done

echo "Phantom pairs (fixed mr.nii.gz), seeds: $seeds; moving: $modalities; $threads threads"
printf '| %-12s | %-44s | %8s | %8s | %8s | %9s | %9s |\n' "pair" "method" "wall (s)" "cpu (s)" "/ elastix" \
  "mean (mm)" "max (mm)"
printf '|%s|%s|%s|%s|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..14})" "$(printf -- '-%.0s' {1..46})" \
  "$(printf -- '-%.0s' {1..10})" "$(printf -- '-%.0s' {1..10})" "$(printf -- '-%.0s' {1..10})" \
  "$(printf -- '-%.0s' {1..11})" "$(printf -- '-%.0s' {1..11})"
printf '%s\n' "${rows[@]}"
echo
echo "Totals per modality and method: wall and cpu time summed over the seeds, mean corner error averaged"
printf '%s\n' "${totals[@]}" | awk '
  { key = $1 " " $2; wall[key] += $3; cpu[key] += $4; err[key] += $5; n[key]++; if (!(key in seen)) { seen[key] = 1; order[++k] = key } }
  END {
    for (i = 1; i <= k; i++) {
      key = order[i]; split(key, a, " "); ref = a[1] " elastix"
      ratio = (ref in wall) ? sprintf("%.2f", wall[key] / wall[ref]) : "-"
      printf "  %-4s %-12s wall %8.1f s  cpu %8.1f s  wall / elastix %5s  mean corner error %.3f mm (%d pairs)\n",
        a[1], a[2], wall[key], cpu[key], ratio, err[key] / n[key], n[key]
    }
  }'

if [[ -n ${CAPTURE:-} ]]; then
  captureMethods=$(for m in $methods; do [[ $m == tsallis || $m == tsallis-fast || $m == elastix ]] && printf '%s ' "$m"; done)
  echo
  CAPTURE=$CAPTURE SEEDS=$seeds MODALITIES=$modalities METHODS=$captureMethods THREADS=$threads \
    "$(dirname "$0")/compare-capture-range.sh" "$build" "$work"
fi
