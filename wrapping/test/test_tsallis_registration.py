"""Registrations from Python of ITK's T1 / PD pair, checked against the Software Guide's transform."""
import math
import os
import subprocess
import sys

import itk

from conftest import F2, FIXED_NAME, MOVING_NAME, centre, check_against_truth, data_file, vector2


def test_image_registration_method_v4_with_nmit_and_hill_climbing(classic_pair):
    """ITK's own ImageRegistrationMethodv4 with the module's metric and optimiser and a 3-level pyramid."""
    fixed, moving = classic_pair
    metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[F2, F2].New()
    metric.SetNumberOfHistogramBins(64)

    # Centres aligned, no rotation, rotation about the fixed image's centre (as CenteredTransformInitializer with
    # GeometryOn).
    transform = itk.Euler2DTransform[itk.D].New()
    c_fixed, c_moving = centre(fixed), centre(moving)
    transform.SetCenter(c_fixed)
    transform.SetTranslation(vector2(c_moving[0] - c_fixed[0], c_moving[1] - c_fixed[1]))

    # Steps in mm: a unit step in the angle moves the fixed image's farthest corner by 1 mm.
    size = fixed.GetLargestPossibleRegion().GetSize()
    radius = math.hypot(0.5 * (size[0] - 1) * fixed.GetSpacing()[0], 0.5 * (size[1] - 1) * fixed.GetSpacing()[1])
    scales = itk.OptimizerParameters[itk.D](3)
    scales.SetElement(0, radius * radius)
    scales.SetElement(1, 1.0)
    scales.SetElement(2, 1.0)
    optimizer = itk.HillClimbingOptimizerv4.New()
    optimizer.SetScales(scales)
    optimizer.SetInitialStepLength(4.0)
    optimizer.SetMinimumStepLength(1.0 / 256.0)

    registration = itk.ImageRegistrationMethodv4[F2, F2].New()
    registration.SetFixedImage(fixed)
    registration.SetMovingImage(moving)
    registration.SetMetric(metric)
    registration.SetOptimizer(optimizer)
    registration.SetInitialTransform(transform)
    registration.InPlaceOn()
    # Python lists, as in ITK's own Python examples: ITK 5.2's wrapping turns an itk.Array passed here into an
    # empty array, and ImageRegistrationMethodv4 then reads past its end.
    registration.SetNumberOfLevels(3)
    registration.SetShrinkFactorsPerLevel([4, 2, 1])
    registration.SetSmoothingSigmasPerLevel([2.0, 1.0, 0.0])
    sigmas = registration.GetSmoothingSigmasPerLevel()
    assert [sigmas[k] for k in range(sigmas.Size())] == [2.0, 1.0, 0.0]
    registration.Update()

    print(f"{optimizer.GetNumberOfMetricEvaluations()} evaluations at the last level, "
          f"NMI {-optimizer.GetValue():.6f}")
    check_against_truth(fixed, transform)
    assert -optimizer.GetValue() > 1.0


def test_multi_resolution_hill_climbing_registration(classic_pair):
    """The paper's whole schedule (6, 3, 1.5 mm, final step 1.5/256 mm) in one call."""
    fixed, moving = classic_pair
    registration = itk.MultiResolutionHillClimbingRegistration[F2, F2].New()
    registration.SetFixedImage(fixed)
    registration.SetMovingImage(moving)
    registration.SetMetric(itk.NormalizedTsallisMutualInformationImageToImageMetricv4[F2, F2].New())
    registration.SetOptimizer(itk.HillClimbingOptimizerv4.New())
    registration.Update()
    print(f"{registration.GetNumberOfMetricEvaluations()} evaluations, NMI {-registration.GetFinalMetricValue():.6f}")
    check_against_truth(fixed, registration.GetOutputTransform())
    assert registration.GetNumberOfMetricEvaluations() > 0


def test_multi_resolution_hill_climbing_registration_fast_preset(classic_pair):
    """The paper's and the fast preset, chosen by name, both recover the truth."""
    fixed, moving = classic_pair
    for preset in ("paper", "fast"):
        registration = itk.MultiResolutionHillClimbingRegistration[F2, F2].New()
        registration.SetFixedImage(fixed)
        registration.SetMovingImage(moving)
        registration.SetMetric(itk.NormalizedTsallisMutualInformationImageToImageMetricv4[F2, F2].New())
        registration.SetPresetSchedule(preset)
        registration.Update()
        assert registration.GetScheduleName() == preset
        print(f"{preset}: {registration.GetNumberOfMetricEvaluations()} evaluations")
        check_against_truth(fixed, registration.GetOutputTransform())


def test_readme_example_script(classic_pair, tmp_path):
    """examples/RegisterWithTsallisMetric.py, the README's script: its printed transform is the truth and it writes
    the resampled image on the fixed grid; a bad q ends it with the module's message and a non-zero exit."""
    fixed, _ = classic_pair
    script = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "RegisterWithTsallisMetric.py")
    output = tmp_path / "registered.mha"
    run = subprocess.run([sys.executable, script, data_file(FIXED_NAME), data_file(MOVING_NAME), str(output), "1",
                          "fast"], capture_output=True, text=True, timeout=600)
    print(run.stdout, run.stderr)
    assert run.returncode == 0
    lines = dict(line.split(" ", 1) for line in run.stdout.splitlines() if line.startswith(("parameters", "centre")))
    parameters = [float(v) for v in lines["parameters"].split()]
    centre_point = [float(v) for v in lines["centre"].split()]
    transform = itk.Euler2DTransform[itk.D].New()
    point = itk.Point[itk.D, 2]()
    point[0], point[1] = centre_point
    transform.SetCenter(point)
    transform.SetAngle(parameters[0])
    transform.SetTranslation(vector2(parameters[1], parameters[2]))
    check_against_truth(fixed, transform)
    written = itk.imread(str(output))
    assert tuple(itk.size(written)) == tuple(itk.size(fixed))

    bad = subprocess.run([sys.executable, script, data_file(FIXED_NAME), data_file(MOVING_NAME), str(output), "0"],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode != 0
    assert "entropic index q must be a finite number greater than 0" in bad.stderr
