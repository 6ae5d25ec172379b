#!/usr/bin/env bash
# CheckCaptureStarts.sh TSALLIS TSALLIS_CAPTURE_STARTS WORK_DIR
#
# TsallisCaptureStarts must write the very starts `tsallis capture-range` registers from (utilities/compare-peers.sh
# and compare-capture-range.sh give them to elastix): on a phantom, a 2-start study at 20 mm records its start
# parameters in capture.csv, and the start_S.tfm files of TsallisCaptureStarts with the same truth, level and seed
# must hold the same six numbers; the success threshold it prints must be the study's. A bad argument exits
# non-zero with one line naming it.
set -euo pipefail
tool=$1
starts=$2
work=$3
fail() {
  echo "CheckCaptureStarts: $*" >&2
  exit 1
}
rm -rf "$work"
mkdir -p "$work"
"$tool" phantom --out "$work/phantom" --seed 3 > /dev/null
p=$work/phantom
"$tool" capture-range --fixed "$p/mr.nii.gz" --moving "$p/ct.nii.gz" --truth "$p/ct_truth.tfm" --out "$work/study" \
  --starts 2 --levels 20 --fov 1 --measures nmi --preset fast --jobs 1 --quiet > /dev/null
printed=$("$starts" "$p/ct_truth.tfm" "$p/mr.nii.gz" "$p/ct.nii.gz" 20 2 1 "$work/starts")

# The study's start parameters, by column name, one line per start in start order.
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { print $col["start"], $col["start_ax"], $col["start_ay"], $col["start_az"], $col["start_tx"], $col["start_ty"],
      $col["start_tz"] }' "$work/study/capture.csv" | sort -n > "$work/study-starts.txt"
[ "$(wc -l < "$work/study-starts.txt")" -eq 2 ] || fail "the study has $(wc -l < "$work/study-starts.txt") rows, not 2"
while read -r s ax ay az tx ty tz; do
  file=$work/starts/start_$s.tfm
  [ -f "$file" ] || fail "no $file"
  read -r -a q <<< "$(sed -n 's/^Parameters: //p' "$file")"
  [ ${#q[@]} -eq 6 ] || fail "$file has ${#q[@]} parameters, not 6"
  awk -v a="$ax $ay $az $tx $ty $tz" -v b="${q[*]}" -v s="$s" 'BEGIN {
    n = split(a, x, " "); split(b, y, " ");
    for (i = 1; i <= n; ++i) {
      d = x[i] - y[i]; if (d < 0) d = -d; m = x[i] < 0 ? -x[i] : x[i]; if (m < 1) m = 1;
      if (d > 1e-12 * m) { printf "start %s parameter %d: study %s, TsallisCaptureStarts %s\n", s, i, x[i], y[i]; exit 1 }
    } }' || fail "the starts differ"
done < "$work/study-starts.txt"

study_mm=$(sed -n 's/^ *"success_mm": "\(.*\)",$/\1/p' "$work/study/capture_options.json")
[ "$printed" = "success_mm $study_mm" ] || fail "printed '$printed', the study's threshold is $study_mm mm"

# A bad argument: non-zero exit and one line naming it, nothing written.
set +e
message=$("$starts" "$p/ct_truth.tfm" "$p/mr.nii.gz" "$p/ct.nii.gz" twenty 2 1 "$work/bad" 2>&1)
rc=$?
set -e
[ $rc -ne 0 ] || fail "LEVEL 'twenty' was accepted"
[ "$(printf '%s\n' "$message" | wc -l)" -eq 1 ] || fail "more than one line: $message"
case $message in *"LEVEL must be a number"*) ;; *) fail "unexpected message: $message" ;; esac
[ ! -e "$work/bad" ] || fail "$work/bad was written"
echo "CheckCaptureStarts: 2 starts equal to the study's, success_mm $study_mm"
