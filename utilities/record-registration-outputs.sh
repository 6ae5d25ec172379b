#!/usr/bin/env bash
# Records the outputs of a fixed set of registrations, so that a change meant to be faster or cleaner, not
# different, can be proven unchanged: run it with the build before the change and with the build after it, then
# compare the two directories (cmp of every transform file).
#
#   utilities/record-registration-outputs.sh BUILD_DIR OUT_DIR          # record
#   utilities/record-registration-outputs.sh --compare DIR_A DIR_B      # cmp every .tfm; exit 1 on a difference
#
# The registrations (all with `tsallis register`, single-threaded so that the run is the same on any machine):
#   - the README's main job: phantom seed 1, CT -> MR, nmi;
#   - held-out-style pairs: phantom seed 2, CT -> MR and PET -> MR (resolution matching mr / pet), nmi;
#   - ITK's 2D T1 / PD pair (10 degrees, (13.1, 15.9) mm) with each measure: mi nmi ecc mit:0.9 nmit:1.2 ncc mattes;
#   - the fast preset (--preset fast) and the accurate one (--preset accurate) on the seed-2 CT and PET pairs and on
#     the 2D pair with nmi; every other registration with --preset paper.
# OUT_DIR receives one .tfm and one .json per registration, and the phantoms. Nothing else is written.
set -euo pipefail

usage() {
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
if [ $# -ne 3 ] && [ $# -ne 2 ]; then usage; fi

if [ "$1" = "--compare" ]; then
  [ $# -eq 3 ] || usage
  a=$2
  b=$3
  count=0
  differ=0
  for file in "$a"/*.tfm; do
    name=$(basename "$file")
    count=$((count + 1))
    if ! cmp -s "$file" "$b/$name"; then
      echo "differs: $name"
      differ=$((differ + 1))
    fi
  done
  if [ "$count" -eq 0 ]; then
    echo "no .tfm files in $a" >&2
    exit 2
  fi
  echo "$count transform files compared, $differ differ"
  [ "$differ" -eq 0 ]
  exit
fi

[ $# -eq 2 ] || usage
tsallis=$(cd "$1" && pwd)/bin/tsallis
[ -x "$tsallis" ] || {
  echo "$0: no tsallis in $1/bin" >&2
  exit 2
}
out=$2
mkdir -p "$out"
data=/usr/share/doc/insighttoolkit5-examples/examples/Data

for seed in 1 2; do
  [ -f "$out/phantom$seed/ct_truth.tfm" ] || "$tsallis" phantom --out "$out/phantom$seed" --seed "$seed" >/dev/null
done

register() { # name [--preset NAME] args...: the paper preset unless another is given (register's default is accurate)
  local name=$1
  shift
  if [ "${1:-}" != "--preset" ]; then set -- --preset paper "$@"; fi
  echo "$name"
  "$tsallis" register --threads 1 --quiet --output-transform "$out/$name.tfm" --output-json "$out/$name.json" "$@"
}
register main-ct-nmi --fixed "$out/phantom1/mr.nii.gz" --moving "$out/phantom1/ct.nii.gz" --metric nmi \
  --truth "$out/phantom1/ct_truth.tfm"
register seed2-ct-nmi --fixed "$out/phantom2/mr.nii.gz" --moving "$out/phantom2/ct.nii.gz" --metric nmi \
  --truth "$out/phantom2/ct_truth.tfm"
register seed2-pet-nmi --fixed "$out/phantom2/mr.nii.gz" --moving "$out/phantom2/pet.nii.gz" --metric nmi \
  --fixed-fwhm mr --moving-fwhm pet --truth "$out/phantom2/pet_truth.tfm"
for metric in mi nmi ecc mit:0.9 nmit:1.2 ncc mattes; do
  register "pair2d-${metric/:/-q}" --fixed "$data/BrainT1SliceBorder20.png" \
    --moving "$data/BrainProtonDensitySliceR10X13Y17.png" --metric "$metric"
done
# The fast preset (parabolic refinement, quadrature resolution, border exclusion) on the 3D pairs and the 2D pair.
register fast-seed2-ct-nmi --preset fast --fixed "$out/phantom2/mr.nii.gz" --moving "$out/phantom2/ct.nii.gz" \
  --metric nmi --truth "$out/phantom2/ct_truth.tfm"
register fast-seed2-pet-nmi --preset fast --fixed "$out/phantom2/mr.nii.gz" --moving "$out/phantom2/pet.nii.gz" \
  --metric nmi --fixed-fwhm mr --moving-fwhm pet --truth "$out/phantom2/pet_truth.tfm"
register fast-pair2d-nmi --preset fast --fixed "$data/BrainT1SliceBorder20.png" \
  --moving "$data/BrainProtonDensitySliceR10X13Y17.png" --metric nmi
# The accurate preset (register's default: no matching blur, 3-sigma border, parabolic refinement) on the same pairs.
register accurate-seed2-ct-nmi --preset accurate --fixed "$out/phantom2/mr.nii.gz" \
  --moving "$out/phantom2/ct.nii.gz" --metric nmi --truth "$out/phantom2/ct_truth.tfm"
register accurate-seed2-pet-nmi --preset accurate --fixed "$out/phantom2/mr.nii.gz" \
  --moving "$out/phantom2/pet.nii.gz" --metric nmi --fixed-fwhm mr --moving-fwhm pet \
  --truth "$out/phantom2/pet_truth.tfm"
register accurate-pair2d-nmi --preset accurate --fixed "$data/BrainT1SliceBorder20.png" \
  --moving "$data/BrainProtonDensitySliceR10X13Y17.png" --metric nmi
echo "recorded in $out"
