#!/usr/bin/env bash
# compare-corpus.sh: this tool's presets against elastix on phantoms of several generators, each registration started
# at the centres and at the truth (how far a method drifts from the right answer). The multi-generator successor of
# compare-peers.sh. Run by hand; it is not part of the test suite.
#
# Usage:  utilities/compare-corpus.sh BUILD_DIR WORK_DIR
#   BUILD_DIR  a build of this project with the targets tsallis and TsallisCornerError
#   WORK_DIR   where the phantoms (WORK_DIR/GENERATOR-SEED), the elastix parameter files and every result
#              (WORK_DIR/GENERATOR-SEED-MODALITY/METHOD-START.*) go; created. Phantoms and complete results found
#              there are reused, so that a killed run resumes (delete the results after changing the tool).
#   Environment:
#     GENERATORS  phantom generators (default "colin-rire fuzzy modern"; inia and itk-head, the held-out
#                 generators, run only when named, for the final held-out measurement: no setting may be chosen on
#                 them);
#     SEEDS       phantom seeds (default "1 2 3 4");
#     MODALITIES  moving images, "ct" and/or "pet" (default "ct pet");
#     METHODS     which methods to run, in this order (default "paper fast accurate elastix-default
#                 elastix-thorough"; also names of VARIANTS);
#     VARIANTS    extra tsallis methods, "NAME=ARGS;NAME2=ARGS2" (e.g. "fast-b32=--preset fast --bins 32"), each
#                 `tsallis register --fixed MR --moving M --metric nmi ARGS` (ARGS split at blanks, no quoting);
#                 the variants not named in METHODS run after METHODS;
#     DRIFT       1 (default): every method also started at the truth; 0: from the centres only;
#     THREADS     (default: all cores) given to every method;
#     OUT_TSV     also append every result to this TSV file (columns generator seed modality method start wall_s
#                 cpu_s mean_mm median_mm max_mm; a header if the file is new; a row already there is not repeated).
#
# A pair: `tsallis phantom --generator GENERATOR --out WORK_DIR/GENERATOR-SEED --seed SEED` (images mr.EXT, ct.EXT,
# pet.EXT (itk-head: mr.mhd with its data in mr.zraw, ...), the true transforms ct_truth.tfm and pet_truth.tfm, MR
# physical -> moving physical, and phantom.json; made unless pet_truth.tfm is there). Fixed = mr.EXT, moving = ct.EXT or pet.EXT. Methods:
#   paper, fast, accurate  `tsallis register --metric nmi --preset NAME` (the presets: see the README);
#   elastix-default        elastix (Debian package, on PATH) with utilities/elastix-rigid-default.txt: the counts of
#                          elastix's default rigid map (256 iterations, 2048 samples per iteration), NMI, 64 bins;
#   elastix-thorough       elastix with utilities/elastix-rigid-nmi.txt (compare-peers.sh's: 500 iterations, 4096
#                          samples); both rewritten as ITK Euler3DTransform .tfm files (utilities/peer-functions.sh);
#   VARIANTS               as above.
# PET pairs: the tsallis methods with --fixed-fwhm mr --moving-fwhm pet (variants: unless ARGS has --moving-fwhm).
# All tsallis methods get --threads THREADS --truth TRUTH, elastix -threads THREADS.
# Starts: "centre", each method's own (the centres aligned), and with DRIFT "truth": tsallis --initial-transform
# TRUTH; elastix -t0 with the truth as an EulerTransform and AutomaticTransformInitialization "false", its result T1
# composed with the truth T0 as elastix combines them (T1(T0(x)), HowToCombineTransforms "Compose") into one .tfm.
# Every result is evaluated by BUILD_DIR/bin/TsallisCornerError (the distances between the true and the found
# positions of the 8 corner voxel centres of the moving volume, RIRE's error: their mean, median and max).
# Resuming: a result counts as complete when METHOD-START.tfm and METHOD-START.log.time exist and METHOD-START.command
# (its command line and checksums of its images, with the data files of detached headers, truth and parameter file)
# is unchanged; the .tfm is moved there only after the command succeeded. Reused results keep the times of the run that made them.
# Prints Markdown: for each start (centre, then truth: the drift) a table of generator, modality, method with the
# pairs, the mean, median and max over the pairs of each pair's mean corner error (mm), the total wall time (s) of
# the whole commands and its ratio to elastix-thorough's and elastix-default's total on the same pairs; then for each
# generator and modality the method with the lowest mean. Progress goes to stderr, logs and results stay in WORK_DIR.
# Exit code 1 with a one-line message naming the log if a step fails, 2 on bad usage.
set -euo pipefail

usage() { # print the header above as the usage text
  sed -n '2,/^set -euo pipefail$/{/^#/s/^# \{0,1\}//p}' "$0"
}
usage_error() { # message: a bad argument or setting
  echo "compare-corpus.sh: $*" >&2
  exit 2
}
if [[ $# -eq 1 && ($1 == --help || $1 == -h) ]]; then
  usage
  exit 0
fi
if [[ $# -ne 2 ]]; then
  usage
  exit 2
fi
# shellcheck source-path=SCRIPTDIR source=peer-functions.sh
source "$(dirname "$0")/peer-functions.sh"

generators=${GENERATORS:-colin-rire fuzzy modern}
seeds=${SEEDS:-1 2 3 4}
modalities=${MODALITIES:-ct pet}
threads=${THREADS:-$(nproc)}
drift=${DRIFT:-1}
outTsv=${OUT_TSV:-}
builtins=(paper fast accurate elastix-default elastix-thorough)

for generator in $generators; do
  [[ $generator =~ ^[A-Za-z0-9._-]+$ ]] || usage_error "GENERATORS: not a generator name: $generator"
done
for seed in $seeds; do
  [[ $seed =~ ^[0-9]+$ ]] || usage_error "SEEDS: not a seed: $seed"
done
for modality in $modalities; do
  [[ $modality == ct || $modality == pet ]] || usage_error "MODALITIES: ct or pet, not $modality"
done
[[ $drift == 0 || $drift == 1 ]] || usage_error "DRIFT: 0 or 1, not $drift"
[[ $threads =~ ^[1-9][0-9]*$ ]] || usage_error "THREADS: a positive number, not $threads"

# VARIANTS: name -> ARGS.
declare -A variantArgs=()
variantNames=()
IFS=';' read -r -a entries <<< "${VARIANTS:-}"
for entry in "${entries[@]}"; do
  [[ $entry =~ ^[[:space:]]*$ ]] && continue
  [[ $entry =~ ^[[:space:]]*([A-Za-z0-9._+-]+)=(.*)$ ]] || usage_error "VARIANTS: NAME=ARGS;NAME2=ARGS2, not '$entry'"
  name=${BASH_REMATCH[1]}
  [[ " ${builtins[*]} " == *" $name "* ]] && usage_error "VARIANTS: $name is a built-in method"
  [[ -n ${variantArgs[$name]+set} ]] && usage_error "VARIANTS: $name twice"
  variantArgs[$name]=${BASH_REMATCH[2]}
  variantNames+=("$name")
done

# The methods in their order: METHODS, then the variants not named there.
methods=()
for method in ${METHODS:-${builtins[*]}}; do
  [[ " ${builtins[*]} " == *" $method "* || -n ${variantArgs[$method]+set} ]] ||
    usage_error "METHODS: ${builtins[*]} or a name of VARIANTS, not $method"
  [[ " ${methods[*]} " == *" $method "* ]] && usage_error "METHODS: $method twice"
  methods+=("$method")
done
for name in "${variantNames[@]}"; do
  [[ " ${methods[*]} " == *" $name "* ]] || methods+=("$name")
done
starts=(centre)
[[ $drift == 1 ]] && starts+=(truth)

peer_setup "$1" "$2" tsallis TsallisCornerError

if [[ " ${methods[*]} " == *" elastix-default "* || " ${methods[*]} " == *" elastix-thorough "* ]]; then
  command -v elastix > /dev/null || peer_fail "elastix is not on PATH (apt-get install elastix)"
fi

# elastix's parameters, copied next to the results; for the starts at the truth without the centres aligned.
for configuration in default nmi; do
  parameters=$work/elastix-rigid-$configuration.txt
  cp "$(dirname "$0")/elastix-rigid-$configuration.txt" "$parameters"
  sed -e 's/^(AutomaticTransformInitialization "true")$/(AutomaticTransformInitialization "false")/' \
    -e '/^(AutomaticTransformInitializationMethod /d' "$parameters" > "${parameters%.txt}-from-truth.txt"
  grep -q '^(AutomaticTransformInitialization "false")$' "${parameters%.txt}-from-truth.txt" ||
    peer_fail "cannot switch off AutomaticTransformInitialization in ${parameters%.txt}-from-truth.txt"
done

phantomHasGenerator=
make_phantom() { # generator seed: the phantom WORK_DIR/GENERATOR-SEED, made (atomically) unless it is there
  local dir=$work/$1-$2
  [[ -f $dir/pet_truth.tfm ]] && return 0
  if [[ -z $phantomHasGenerator ]]; then
    phantomHasGenerator=no
    [[ $("$tsallis" phantom --help 2>&1 || true) == *--generator* ]] && phantomHasGenerator=yes
  fi
  local args=(phantom --out "$dir.partial" --seed "$2")
  if [[ $phantomHasGenerator == yes ]]; then
    args+=(--generator "$1")
  elif [[ $1 != colin-rire ]]; then
    peer_fail "$tsallis phantom has no --generator option (yet): only the generator colin-rire"
  fi # else the plain `tsallis phantom` is colin-rire
  echo "$peer_script: phantom $1 seed $2" >&2
  rm -rf "$dir.partial"
  "$tsallis" "${args[@]}" > "$dir.log" 2>&1 || peer_fail "failed: tsallis ${args[*]} (see $dir.log)"
  [[ -f $dir.partial/pet_truth.tfm ]] || peer_fail "tsallis phantom wrote no pet_truth.tfm (see $dir.log)"
  rm -rf "$dir"
  mv "$dir.partial" "$dir"
}

phantom_image() { # dir name: the one image dir/name.EXT (EXT nii.gz, nii, mha, mhd, nrrd or nhdr)
  local found=() file
  for file in "$1/$2".*; do
    case ${file#"$1/$2".} in
      nii.gz | nii | mha | mhd | nrrd | nhdr) found+=("$file") ;;
    esac
  done
  [[ ${#found[@]} -eq 1 ]] || peer_fail "$1: not exactly one $2 image ($2.nii.gz, $2.mha, $2.nrrd ...): ${found[*]:-none}"
  echo "${found[0]}"
}

checksums() { # file...: their checksums on one line; a MetaImage header .mhd with the data file beside it (.zraw, .raw)
  local files=() file data
  for file in "$@"; do
    files+=("$file")
    if [[ $file == *.mhd ]]; then
      for data in "${file%.mhd}.zraw" "${file%.mhd}.raw"; do
        [[ -f $data ]] && files+=("$data")
      done
    fi
  done
  cksum "${files[@]}" | awk '{ printf "%s%s", (NR > 1 ? " " : ""), $1 }'
}

# run_method METHOD START: the result $out/METHOD-START.tfm of the current pair (fixed, moving, truth, modality,
# out), run unless it is complete; sets wall and cpu, and reused (1 if the result was there).
run_method() {
  local method=$1 start=$2 base=$out/$1-$2 command=() parameters='' extra=() recipe
  case $method in
    elastix-default | elastix-thorough)
      parameters=$work/elastix-rigid-default.txt
      [[ $method == elastix-thorough ]] && parameters=$work/elastix-rigid-nmi.txt
      command=(elastix -f "$fixed" -m "$moving" -out "$base.elastix" -threads "$threads")
      if [[ $start == truth ]]; then
        parameters=${parameters%.txt}-from-truth.txt
        elastix_initial_transform "$truth" "$base.initial.txt"
        command+=(-t0 "$base.initial.txt")
      fi
      command+=(-p "$parameters")
      ;;
    *)
      local args=()
      if [[ -n ${variantArgs[$method]+set} ]]; then
        read -r -a args <<< "${variantArgs[$method]}"
        [[ $modality == pet && ${variantArgs[$method]} != *--moving-fwhm* ]] && extra=(--fixed-fwhm mr --moving-fwhm pet)
      else
        args=(--preset "$method")
        [[ $modality == pet ]] && extra=(--fixed-fwhm mr --moving-fwhm pet)
      fi
      [[ $start == truth ]] && extra+=(--initial-transform "$truth")
      command=("$tsallis" register --fixed "$fixed" --moving "$moving" --metric nmi "${args[@]}" "${extra[@]}"
        --threads "$threads" --truth "$truth" --output-transform "$base.partial.tfm" --output-json "$base.json")
      ;;
  esac
  recipe="$(printf '%q ' "${command[@]}")# inputs $(checksums "$fixed" "$moving" "$truth" ${parameters:+"$parameters"})"
  if [[ -f $base.tfm && -f $base.log.time && -f $base.command && $(< "$base.command") == "$recipe" ]]; then
    read_times "$base.log.time"
    reused=1
    return 0
  fi
  reused=0
  rm -rf "$base.tfm" "$base.partial.tfm" "$base.errors" "$base.elastix"
  echo "$recipe" > "$base.command"
  [[ -n $parameters ]] && mkdir -p "$base.elastix"
  timed "$base.log" "${command[@]}"
  if [[ -n $parameters && $start == truth ]]; then # elastix from the truth: T1(T0(x)) as one transform
    elastix_composed_tfm "$truth" "$base.initial.txt" "$base.elastix/TransformParameters.0.txt" "$base.partial.tfm"
  elif [[ -n $parameters ]]; then
    elastix_result_tfm "$base.elastix/TransformParameters.0.txt" "$base.partial.tfm"
  fi
  [[ -f $base.partial.tfm ]] || peer_fail "no transform $base.partial.tfm (see $base.log)"
  mv "$base.partial.tfm" "$base.tfm"
}

corner_errors() { # result.tfm: "mean median max" of its corner errors (cached in RESULT.errors)
  local base=${1%.tfm}
  if [[ ! -f $base.errors || $base.errors -ot $1 ]]; then
    "$corner" "$truth" "$1" "$moving" > "$base.errors.partial" 2> "$base.errors.log" ||
      peer_fail "failed: TsallisCornerError $truth $1 $moving (see $base.errors.log)"
    mv "$base.errors.partial" "$base.errors"
  fi
  awk '$1 == "mean" && $3 == "max" && $5 == "median" { print $2, $6, $4; ok = 1 }
    END { exit !ok }' "$base.errors" || peer_fail "unexpected TsallisCornerError output in $base.errors"
}

tsvHeader=$(printf '%s\t' generator seed modality method start wall_s cpu_s mean_mm median_mm max_mm)
tsvHeader=${tsvHeader%$'\t'}
if [[ -n $outTsv && ! -s $outTsv ]]; then
  mkdir -p "$(dirname "$outTsv")"
  echo "$tsvHeader" > "$outTsv"
fi
rows=() # one TSV row per result, as in OUT_TSV
reusedCount=0
for generator in $generators; do
  for seed in $seeds; do
    make_phantom "$generator" "$seed"
    phantom=$work/$generator-$seed
    fixed=$(phantom_image "$phantom" mr)
    for modality in $modalities; do
      moving=$(phantom_image "$phantom" "$modality")
      truth=$phantom/${modality}_truth.tfm
      out=$work/$generator-$seed-$modality
      mkdir -p "$out"
      for start in "${starts[@]}"; do
        for method in "${methods[@]}"; do
          run_method "$method" "$start"
          reusedCount=$((reusedCount + reused))
          read -r mean median max <<< "$(corner_errors "$out/$method-$start.tfm")"
          row=$(printf '%s\t' "$generator" "$seed" "$modality" "$method" "$start" "$wall" "$cpu" "$mean" "$median" "$max")
          row=${row%$'\t'}
          rows+=("$row")
          if [[ -n $outTsv ]] && ! grep -qxF -- "$row" "$outTsv"; then
            echo "$row" >> "$outTsv"
          fi
          printf '%s: %s seed %s %s, %s from the %s: wall %s s, mean corner error %s mm%s\n' "$peer_script" \
            "$generator" "$seed" "$modality" "$method" "$start" "$wall" "$mean" \
            "$( ((reused)) && echo ' (reused)')" >&2
        done
      done
    done
  done
done

# summarise START: the Markdown table of one start over the rows, then the lowest mean per generator and modality.
summarise() {
  printf '%s\n' "${rows[@]}" | awk -F '\t' -v start="$1" '
    function median(list, n,   v, i, j, t) { # list: n numbers separated by blanks
      split(list, v, " "); for (i = 1; i <= n; ++i) v[i] += 0
      for (i = 2; i <= n; ++i) { t = v[i]; for (j = i - 1; j >= 1 && v[j] > t; --j) v[j + 1] = v[j]; v[j + 1] = t }
      return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    }
    function ratio(key, ref,   s, num, den) { # total wall of key over that of ref on the pairs both have
      num = 0; den = 0
      for (s in seedsOf) if ((key SUBSEP s) in wall && (ref SUBSEP s) in wall) { num += wall[key, s]; den += wall[ref, s] }
      return den > 0 ? sprintf("%.2f", num / den) : "-"
    }
    $5 == start {
      key = $1 SUBSEP $3 SUBSEP $4
      if (!(key in n)) { order[++k] = key; if (!(($1 SUBSEP $3) in pairSeen)) { pairSeen[$1, $3] = 1; pairs[++p] = $1 SUBSEP $3 } }
      n[key]++; sum[key] += $8; list[key] = list[key] " " $8; if (!(key in worst) || $8 > worst[key]) worst[key] = $8
      total[key] += $6; wall[key, $2] = $6; seedsOf[$2] = 1
    }
    END {
      printf "| %-12s | %-8s | %-20s | %5s | %9s | %11s | %8s | %8s | %18s | %17s |\n", "generator", "modality", "method",
        "pairs", "mean (mm)", "median (mm)", "max (mm)", "wall (s)", "/ elastix-thorough", "/ elastix-default"
      printf "|--------------|----------|----------------------|------:|----------:|------------:|---------:|---------:|-------------------:|------------------:|\n"
      for (i = 1; i <= k; ++i) {
        key = order[i]; split(key, f, SUBSEP); mean[key] = sum[key] / n[key]
        printf "| %-12s | %-8s | %-20s | %5d | %9.3f | %11.3f | %8.3f | %8.1f | %18s | %17s |\n", f[1], f[2], f[3], n[key],
          mean[key], median(list[key], n[key]), worst[key], total[key],
          ratio(key, f[1] SUBSEP f[2] SUBSEP "elastix-thorough"), ratio(key, f[1] SUBSEP f[2] SUBSEP "elastix-default")
      }
      print ""
      print "Lowest mean per generator and modality:"
      for (j = 1; j <= p; ++j) {
        best = ""
        for (i = 1; i <= k; ++i) {
          key = order[i]; split(key, f, SUBSEP)
          if ((f[1] SUBSEP f[2]) == pairs[j] && (best == "" || mean[key] < mean[best])) best = key
        }
        split(best, f, SUBSEP)
        printf "- %s, %s: %s (%.3f mm over %d pair%s)\n", f[1], f[2], f[3], mean[best], n[best], n[best] == 1 ? "" : "s"
      }
    }'
}

echo "Phantom corpus: generators $generators; seeds $seeds; moving $modalities; $threads threads;" \
  "${#rows[@]} results, $reusedCount of them reused from an earlier run (with that run's times)"
echo
echo "Started at the centres (each method's own start). Per pair the mean corner error; its mean, median and max over"
echo "the pairs; wall: the total over the pairs, and its ratio to elastix's total on the same pairs."
echo
summarise centre
if [[ $drift == 1 ]]; then
  echo
  echo "Started at the truth: the drift, the corner error of where each method ends when it starts at the right answer."
  echo
  summarise truth
fi
