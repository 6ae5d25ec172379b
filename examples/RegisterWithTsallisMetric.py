#!/usr/bin/env python3
"""Rigid registration of two images with the normalised Tsallis mutual information (q = 1: Studholme's NMI) and
the paper's multi-resolution hill climber, from Python. Writes the moving image resampled onto the fixed grid.

usage: RegisterWithTsallisMetric.py FIXED MOVING OUTPUT [q [preset]]
  q       entropic index, > 0 (default 1)
  preset  schedule: paper (default; 6, 3, 1.5 mm) or fast

Needs an ITK built with Python wrapping and this module (utilities/build-itk-python.sh, see the README).
"""
import math
import sys

import itk

if len(sys.argv) < 4 or len(sys.argv) > 6:
    sys.exit(__doc__)
fixed_name, moving_name, output_name = sys.argv[1:4]
q = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
preset = sys.argv[5] if len(sys.argv) > 5 else "paper"

fixed = itk.imread(fixed_name, itk.F)
moving = itk.imread(moving_name, itk.F)
ImageType = type(fixed)

metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[ImageType, ImageType].New()
metric.SetEntropicIndex(q)

registration = itk.MultiResolutionHillClimbingRegistration[ImageType, ImageType].New()
registration.SetFixedImage(fixed)
registration.SetMovingImage(moving)
registration.SetMetric(metric)
registration.SetPresetSchedule(preset)
registration.Update()  # raises RuntimeError with the module's message on bad input

transform = registration.GetOutputTransform()
print(f"schedule {registration.GetScheduleName()}: {registration.GetNumberOfMetricEvaluations()} metric "
      f"evaluations, NMI_q {-registration.GetFinalMetricValue():.6f} (q = {q})")
print("parameters", " ".join(f"{p:.6f}" for p in transform.GetParameters()))
print("centre", " ".join(f"{c:.6f}" for c in transform.GetFixedParameters()))
if fixed.GetImageDimension() == 2:
    print(f"rotation {math.degrees(transform.GetParameters()[0]):.3f} degrees, translation "
          f"({transform.GetParameters()[1]:.3f}, {transform.GetParameters()[2]:.3f}) mm about the centre")

resampled = itk.resample_image_filter(moving, transform=transform, use_reference_image=True, reference_image=fixed)
itk.imwrite(resampled, output_name)
print("wrote", output_name)
