#!/usr/bin/env bash
# Set-up of TsallisRegistration on a fresh Debian 12 machine, in three steps:
#   1. install the Debian packages the module, its tool, its tests and its figures need;
#   2. configure and build everything into build/ (Release; ccache is used when installed);
#   3. run the main job: synthesise a RIRE-like MR/CT/PET patient from the Colin27 template with known poses,
#      register the CT to the MR with the paper's pipeline (NMI, 64 bins, 6/3/1.5 mm hill climbing), and print
#      the recovered transform next to the true one with the error at the corners of the CT volume.
# Run it from anywhere; it works in the repository that contains it. Re-running it is safe.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(
  build-essential cmake git
  libinsighttoolkit5-dev insighttoolkit5-examples mricron-data
  libvtk9-dev xvfb xauth
  libgtest-dev
  elastix
  ccache dpkg-dev
  slurmctld slurmd slurm-client munge
)
bash utilities/install-debian-packages.sh "${packages[@]}"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

demo=build/demo
build/bin/tsallis phantom --out "$demo" --seed 1
build/bin/tsallis register \
  --fixed "$demo/mr.nii.gz" --moving "$demo/ct.nii.gz" --metric nmi --preset paper \
  --truth "$demo/ct_truth.tfm" \
  --output-transform "$demo/ct_to_mr.tfm" --output-json "$demo/ct_to_mr.json"
echo "setup: done. Run the test suite with: xvfb-run -a ctest --test-dir build --output-on-failure -j2"
