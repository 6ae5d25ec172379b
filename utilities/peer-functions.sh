# peer-functions.sh: shell functions shared by compare-peers.sh and compare-corpus.sh (sourced, not run): timing a
# command, and elastix's rigid EulerTransform parameter files to and from ITK Euler3DTransform .tfm files.
# A function that fails prints one line "SCRIPT: ..." (SCRIPT the sourcing script's name) and exits 1.
#
# Conventions: ITK's Euler3DTransform (ComputeZYX off, as elastix's EulerTransform with ComputeZYX "false"):
# parameters (a, b, c, tx, ty, tz) and FixedParameters the centre C; R = Rz(c) Rx(a) Ry(b), T(x) = R (x - C) + C + t.
# Both tools' transforms map fixed physical points to moving physical points. elastix combines an initial transform
# T0 (-t0, or InitialTransformParametersFileName) with the one it optimises, T1, as T(x) = T1(T0(x)) when
# HowToCombineTransforms is "Compose" (elastix's AdvancedCombinationTransform).

# shellcheck shell=bash
peer_script=${0##*/}
TIMEFORMAT='%R %U %S'

peer_fail() { # message...: print "SCRIPT: message" on stderr and exit 1
  echo "$peer_script: $*" >&2
  exit 1
}

peer_setup() { # BUILD WORK PROGRAM...: sets build and work (created; absolute paths), tsallis and corner; every
  # PROGRAM (tsallis, TsallisCornerError, ...) must be in BUILD/bin
  build=$(cd "$1" && pwd)
  work=$2
  mkdir -p "$work"
  work=$(cd "$work" && pwd)
  # shellcheck disable=SC2034 # used by the scripts that source this file
  tsallis=$build/bin/tsallis
  # shellcheck disable=SC2034
  corner=$build/bin/TsallisCornerError
  shift 2
  local program
  for program in "$@"; do
    [[ -x $build/bin/$program ]] || peer_fail "missing $build/bin/$program (build the targets $*)"
  done
}

read_times() { # file: sets wall and cpu (user + system) seconds from a `time` report in TIMEFORMAT
  local times
  read -r -a times < "$1"
  # shellcheck disable=SC2034 # wall and cpu are this function's results
  wall=${times[0]}
  # shellcheck disable=SC2034
  cpu=$(awk -v u="${times[1]}" -v s="${times[2]}" 'BEGIN { printf "%.1f", u + s }')
}

timed() { # log command...: run it, stdout and stderr to log, its times to log.time; sets wall and cpu
  local log=$1
  shift
  { time "$@" > "$log" 2>&1; } 2> "$log.time" || peer_fail "failed: $* (see $log)"
  read_times "$log.time"
}

tfm_field() { # file field: the numbers after "field: " in an ITK .tfm file
  sed -n "s/^$2: //p" "$1"
}

elastix_field() { # file field: the value(s) of (field ...) in an elastix parameter file, quotes removed
  sed -n "s/^($2 \(.*\))\$/\1/p" "$1" | tr -d '"'
}

read_euler_tfm() { # file: sets the arrays euler_p (6 parameters) and euler_c (centre) of an Euler3DTransform .tfm
  grep -q '^Transform: Euler3DTransform_double_3_3$' "$1" || peer_fail "$1 is not an Euler3DTransform .tfm file"
  read -r -a euler_p <<< "$(tfm_field "$1" Parameters)"
  read -r -a euler_c <<< "$(tfm_field "$1" FixedParameters)"
  [[ ${#euler_p[@]} -eq 6 && ${#euler_c[@]} -eq 4 && ${euler_c[3]} == 0 ]] ||
    peer_fail "$1: unexpected Euler3DTransform parameters (6 parameters, centre and ComputeZYX 0 expected)"
}

read_elastix_euler() { # TransformParameters.N.txt initial: sets elastix_p and elastix_c of elastix's EulerTransform
  # result; initial is the initial transform file it must name (NoInitialTransform when there was none)
  local parameters=$1
  read -r -a elastix_p <<< "$(elastix_field "$parameters" TransformParameters)"
  read -r -a elastix_c <<< "$(elastix_field "$parameters" CenterOfRotationPoint)"
  if [[ $(elastix_field "$parameters" Transform) != EulerTransform || ${#elastix_p[@]} -ne 6 ||
    ${#elastix_c[@]} -ne 3 || $(elastix_field "$parameters" ComputeZYX) == true ]]; then
    peer_fail "unexpected elastix EulerTransform parameters in $parameters"
  fi
  [[ $(elastix_field "$parameters" InitialTransformParametersFileName) == "$2" ]] ||
    peer_fail "$parameters: initial transform $(elastix_field "$parameters" InitialTransformParametersFileName), not $2"
  if [[ $2 != NoInitialTransform && $(elastix_field "$parameters" HowToCombineTransforms) != Compose ]]; then
    peer_fail "$parameters: the initial transform is not composed (HowToCombineTransforms)"
  fi
}

write_euler_tfm() { # out.tfm "a b c tx ty tz" "cx cy cz": an ITK Euler3DTransform .tfm file
  printf '#Insight Transform File V1.0\n#Transform 0\nTransform: Euler3DTransform_double_3_3\nParameters: %s\nFixedParameters: %s 0\n' \
    "$2" "$3" > "$1"
}

elastix_result_tfm() { # TransformParameters.0.txt out.tfm: elastix's EulerTransform (no initial transform) as .tfm
  read_elastix_euler "$1" NoInitialTransform
  write_euler_tfm "$2" "${elastix_p[*]}" "${elastix_c[*]}"
}

elastix_initial_transform() { # start.tfm out.txt: an Euler3DTransform .tfm as an elastix initial transform (-t0)
  read_euler_tfm "$1"
  cat > "$2" << EOF
(Transform "EulerTransform")
(NumberOfParameters 6)
(TransformParameters ${euler_p[*]})
(InitialTransformParametersFileName "NoInitialTransform")
(HowToCombineTransforms "Compose")
(FixedImageDimension 3)
(MovingImageDimension 3)
(FixedInternalImagePixelType "float")
(MovingInternalImagePixelType "float")
(CenterOfRotationPoint ${euler_c[0]} ${euler_c[1]} ${euler_c[2]})
(ComputeZYX "false")
EOF
}

elastix_composed_tfm() { # start.tfm initial.txt TransformParameters.0.txt out.tfm: T1(T0(x)) as one Euler3DTransform
  # .tfm, T0 = start.tfm (given to elastix as -t0 initial.txt), T1 = elastix's result; centre: T1's
  read_euler_tfm "$1"
  read_elastix_euler "$3" "$2"
  local composed
  composed=$(awk -v A="${euler_p[*]}" -v C="${euler_c[*]}" -v B="${elastix_p[*]}" -v D="${elastix_c[*]}" '
    function rotation(p, M,   ca, sa, cb, sb, cc, sc) { # Rz(p[3]) Rx(p[1]) Ry(p[2])
      ca = cos(p[1]); sa = sin(p[1]); cb = cos(p[2]); sb = sin(p[2]); cc = cos(p[3]); sc = sin(p[3])
      M[1,1] = cc*cb - sc*sa*sb; M[1,2] = -sc*ca; M[1,3] = cc*sb + sc*sa*cb
      M[2,1] = sc*cb + cc*sa*sb; M[2,2] = cc*ca;  M[2,3] = sc*sb - cc*sa*cb
      M[3,1] = -ca*sb;           M[3,2] = sa;     M[3,3] = ca*cb
    }
    function apply(M, p, c, x, y,   i, j) { # y = T(x) = M (x - c) + c + t
      for (i = 1; i <= 3; ++i) { y[i] = c[i] + p[i + 3]; for (j = 1; j <= 3; ++j) y[i] += M[i,j] * (x[j] - c[j]) }
    }
    BEGIN {
      split(A, p0, " "); split(C, c0, " "); split(B, p1, " "); split(D, c1, " ")
      rotation(p0, R0); rotation(p1, R1)
      for (i = 1; i <= 3; ++i) for (j = 1; j <= 3; ++j) { R[i,j] = 0; for (k = 1; k <= 3; ++k) R[i,j] += R1[i,k] * R0[k,j] }
      # the angles of R = Rz Rx Ry as ITK computes them (Euler3DTransform::ComputeMatrixParameters)
      a = atan2(R[3,2], sqrt(1 - R[3,2] * R[3,2]))
      if (cos(a) < 1e-4) { print "gimbal lock"; exit 1 }
      b = atan2(-R[3,1] / cos(a), R[3,3] / cos(a)); c = atan2(-R[1,2] / cos(a), R[2,2] / cos(a))
      # the translation about the centre c1: t = T1(T0(c1)) - c1
      apply(R0, p0, c0, c1, y0); apply(R1, p1, c1, y0, y)
      printf "%.17g %.17g %.17g %.17g %.17g %.17g\n", a, b, c, y[1] - c1[1], y[2] - c1[2], y[3] - c1[3]
    }') || peer_fail "cannot compose $1 with $3 ($composed)"
  write_euler_tfm "$4" "$composed" "${elastix_c[*]}"
}
