"""Every wrapped class instantiates for float images in 2D and 3D, and its setters and getters round-trip."""
import itk
import pytest

E = itk.TsallisMetricv4Enums
DIMS = (2, 3)


def image(d):
    return itk.Image[itk.F, d]


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("name", ["TsallisMutualInformationImageToImageMetricv4",
                                  "NormalizedTsallisMutualInformationImageToImageMetricv4"])
def test_metric_options_round_trip(name, d):
    metric = getattr(itk, name)[image(d), image(d)].New()
    assert metric.GetEntropicIndex() == 1.0
    assert metric.GetNumberOfHistogramBins() == 64
    for q in (0.5, 0.9, 1.0, 1.7):
        metric.SetEntropicIndex(q)
        assert metric.GetEntropicIndex() == q
    for bins in (2, 32, 128):
        metric.SetNumberOfHistogramBins(bins)
        assert metric.GetNumberOfHistogramBins() == bins
    assert metric.GetMutualInformationDefinition() == E.MutualInformationDefinition_PseudoAdditive
    for definition in (E.MutualInformationDefinition_Additive, E.MutualInformationDefinition_RelativeEntropy,
                       E.MutualInformationDefinition_PseudoAdditive):
        metric.SetMutualInformationDefinition(definition)
        assert metric.GetMutualInformationDefinition() == definition
    assert metric.GetHistogramEstimation() == E.HistogramEstimation_NearestBin
    metric.SetHistogramEstimation(E.HistogramEstimation_ParzenWindow)
    assert metric.GetHistogramEstimation() == E.HistogramEstimation_ParzenWindow
    # Usable where ITK expects an image metric of these images.
    assert isinstance(metric, itk.ImageToImageMetricv4[image(d), image(d)])


@pytest.mark.parametrize("d", DIMS)
def test_normalisation_round_trips(d):
    metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[image(d), image(d)].New()
    assert metric.GetNormalization() == E.Normalization_EntropyRatio
    for normalization in (E.Normalization_OnePlusMutualInformationOverJointEntropy,
                          E.Normalization_EntropyCorrelationCoefficient, E.Normalization_EntropyRatio):
        metric.SetNormalization(normalization)
        assert metric.GetNormalization() == normalization


@pytest.mark.parametrize("d", DIMS)
def test_fast_correlation_instantiates(d):
    metric = itk.FastCorrelationImageToImageMetricv4[image(d), image(d)].New()
    assert isinstance(metric, itk.ImageToImageMetricv4[image(d), image(d)])


def test_hill_climbing_optimizer_steps_round_trip():
    for optimizer in (itk.HillClimbingOptimizerv4.New(), itk.HillClimbingOptimizerv4Template[itk.D].New()):
        optimizer.SetInitialStepLength(6.0)
        assert optimizer.GetInitialStepLength() == 6.0
        optimizer.SetMinimumStepLength(1.5 / 256)
        assert optimizer.GetMinimumStepLength() == 1.5 / 256
        optimizer.SetStepReductionFactor(0.25)
        assert optimizer.GetStepReductionFactor() == 0.25
        optimizer.SetMaximumNumberOfMetricEvaluations(1234)
        assert optimizer.GetMaximumNumberOfMetricEvaluations() == 1234
        assert optimizer.GetParabolicRefinementStep() == 0.0
        optimizer.SetParabolicRefinementStep(0.5)
        assert optimizer.GetParabolicRefinementStep() == 0.5
        assert not optimizer.GetReuseMetricValues()
        optimizer.ReuseMetricValuesOn()
        assert optimizer.GetReuseMetricValues()
        assert isinstance(optimizer, itk.ObjectToObjectOptimizerBaseTemplate[itk.D])


@pytest.mark.parametrize("d", DIMS)
def test_preprocessing_filters_round_trip(d):
    resample = itk.ResampleToCubicVoxelsImageFilter[image(d), image(d)].New()
    resample.SetVoxelSize(1.5)
    assert resample.GetVoxelSize() == 1.5
    resample.SetMaximumKernelWidth(24)
    assert resample.GetMaximumKernelWidth() == 24
    resample.SetMaximumError(0.02)
    assert resample.GetMaximumError() == 0.02

    matching = itk.GaussianResolutionMatchingImageFilter[image(d), image(d)].New()
    matching.SetSourceFWHM(1.0)
    matching.SetTargetFWHM(8.5)
    assert [matching.GetSourceFWHM()[k] for k in range(d)] == [1.0] * d
    assert [matching.GetTargetFWHM()[k] for k in range(d)] == [8.5] * d


@pytest.mark.parametrize("d", DIMS)
def test_multi_resolution_registration_options_round_trip(d):
    registration_type = itk.MultiResolutionHillClimbingRegistration[image(d), image(d)]
    registration = registration_type.New()
    assert registration.GetScheduleName() == "paper"
    assert tuple(registration.GetSamplingResolutions()) == (6.0, 3.0, 1.5)
    # A preset by name: the fast one's six settings, and an unknown name raises and changes nothing.
    registration.SetPresetSchedule("fast")
    assert registration.GetScheduleName() == "fast"
    assert tuple(registration.GetSamplingResolutions()) == ((4.0, 1.5) if d == 2 else (4.0, 2.0))
    assert registration.GetFinalStepDivisor() == 32.0
    assert registration.GetMatchedBorderExclusion() == 2.0
    assert not registration.GetBlurToMatch()
    assert registration.GetFinalRefinementDivisor() == 4.0
    assert registration.GetQuadratureResolution()
    with pytest.raises(RuntimeError, match="Unknown schedule preset 'quick'"):
        registration.SetPresetSchedule("quick")
    assert registration.GetScheduleName() == "fast"
    registration.SetPresetSchedule("paper")
    assert not registration.GetQuadratureResolution()
    registration.SetSamplingResolutions([8.0, 4.0, 2.0, 1.0])
    assert tuple(registration.GetSamplingResolutions()) == (8.0, 4.0, 2.0, 1.0)
    assert registration.GetFinalStepDivisor() == 256.0
    registration.SetFinalStepDivisor(64.0)
    assert registration.GetFinalStepDivisor() == 64.0
    registration.SetResampleToCubicVoxels(False)
    assert not registration.GetResampleToCubicVoxels()
    registration.SetVoxelSize(1.25)
    assert registration.GetVoxelSize() == 1.25
    registration.SetFixedImageFWHM(1.0)
    registration.SetMovingImageFWHM(8.5)
    assert (registration.GetFixedImageFWHM(), registration.GetMovingImageFWHM()) == (1.0, 8.5)
    kinds = itk.MultiResolutionHillClimbingRegistrationEnums
    assert registration.GetTransformKind() == kinds.TransformKind_Rigid
    for kind in (kinds.TransformKind_Similarity, kinds.TransformKind_Affine, kinds.TransformKind_VersorRigid):
        registration.SetTransformKind(kind)
        assert registration.GetTransformKind() == kind
    metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[image(d), image(d)].New()
    registration.SetMetric(metric)
    assert registration.GetMetric().GetNameOfClass() == "NormalizedTsallisMutualInformationImageToImageMetricv4"
