"""Registrations from Python of ITK's T1 / PD pair, checked against the Software Guide's transform."""
import math

import itk

from conftest import F2, centre, check_against_truth, vector2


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
    shrink = itk.Array[itk.UL](3)
    sigmas = itk.Array[itk.D](3)
    for level, (factor, sigma) in enumerate(((4, 2.0), (2, 1.0), (1, 0.0))):
        shrink.SetElement(level, factor)
        sigmas.SetElement(level, sigma)
    registration.SetNumberOfLevels(3)
    registration.SetShrinkFactorsPerLevel(shrink)
    registration.SetSmoothingSigmasPerLevel(sigmas)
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
