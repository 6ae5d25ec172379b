"""Metric values from Python: equal to the C++ library's, right on NumPy images, and clear errors on bad input."""
import math
import os
import subprocess

import itk
import numpy as np
import pytest

from conftest import F2, FIXED_NAME, MOVING_NAME, centre, data_file, vector2

METRICS = {
    "mit": itk.TsallisMutualInformationImageToImageMetricv4,
    "nmit": itk.NormalizedTsallisMutualInformationImageToImageMetricv4,
}


def make_metric(name, fixed, moving, transform=None, q=1.0):
    image_type = type(fixed)
    metric = METRICS[name][image_type, image_type].New()
    metric.SetFixedImage(fixed)
    metric.SetMovingImage(moving)
    if transform is not None:
        metric.SetMovingTransform(transform)
    metric.SetEntropicIndex(q)
    metric.Initialize()
    return metric


def euler2d(fixed, angle, tx, ty):
    transform = itk.Euler2DTransform[itk.D].New()
    transform.SetCenter(centre(fixed))
    transform.SetAngle(angle)
    transform.SetTranslation(vector2(tx, ty))
    return transform


def test_values_equal_the_cpp_values(classic_pair):
    """MIT and NMIT at a fixed transform, for three q, against TsallisRegistrationPythonReference (C++)."""
    reference = os.environ.get("TSALLIS_PYTHON_REFERENCE")
    assert reference, "TSALLIS_PYTHON_REFERENCE must name the C++ reference program (CTest sets it)"
    fixed, moving = classic_pair
    angle, tx, ty = 0.15, 12.0, 15.5
    qs = (1.0, 0.8, 1.5)
    out = subprocess.run([reference, data_file(FIXED_NAME), data_file(MOVING_NAME), repr(angle), repr(tx), repr(ty)]
                         + [repr(q) for q in qs], check=True, capture_output=True, text=True).stdout
    expected = {}
    for line in out.splitlines():
        name, q, value = line.split()
        expected[(name, float(q))] = float(value)
    assert len(expected) == 2 * len(qs)
    transform = euler2d(fixed, angle, tx, ty)
    for (name, q), value in expected.items():
        found = make_metric(name, fixed, moving, transform, q).GetValue()
        print(f"{name} q={q}: Python {found!r}, C++ {value!r}")
        assert abs(found - value) <= 1e-12
        assert value < 0.0  # the negated similarity of an informative pair


def test_numpy_images_give_the_closed_form():
    """Images viewed from NumPy arrays. The moving image is an affine function of the fixed one with 64 integer
    levels, so both images have the same 64-bin histogram and the joint histogram is diagonal: at identity
    NMI = 2, Shannon MI = H, and the pseudo-additive MI_q = S_q + (1 - q) S_q^2, with H and S_q computed here."""
    y, x = np.mgrid[0:80, 0:96]
    levels = np.clip(np.floor(32.0 * (1.0 + np.sin(x / 7.0) * np.cos(y / 11.0))), 0, 63).astype(np.float32)
    assert levels.min() == 0 and levels.max() == 63 and len(np.unique(levels)) == 64
    fixed_array = np.ascontiguousarray(levels)
    moving_array = np.ascontiguousarray(2.0 * levels + 10.0).astype(np.float32)
    fixed = itk.image_view_from_array(fixed_array)
    moving = itk.image_view_from_array(moving_array)
    assert itk.size(fixed)[0] == 96 and itk.size(fixed)[1] == 80

    counts = np.bincount(levels.astype(np.int64).ravel(), minlength=64)
    p = counts[counts > 0] / counts.sum()
    shannon = -float(np.sum(p * np.log(p)))

    assert abs(make_metric("nmit", fixed, moving).GetValue() + 2.0) <= 1e-12
    assert abs(make_metric("mit", fixed, moving).GetValue() + shannon) <= 1e-12
    for q in (0.7, 1.5):
        s_q = (1.0 - float(np.sum(p ** q))) / (q - 1.0)
        assert abs(make_metric("mit", fixed, moving, q=q).GetValue() + (s_q + (1.0 - q) * s_q * s_q)) <= 1e-12
    # A shifted view of the same arrays is less similar.
    shifted = itk.TranslationTransform[itk.D, 2].New()
    shifted.SetOffset(vector2(5.0, 3.0))
    assert make_metric("nmit", fixed, moving, shifted).GetValue() > -2.0 + 1e-3


@pytest.mark.parametrize("q", [0.0, -1.0, math.nan])
def test_bad_q_raises_with_the_module_message(q):
    metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[F2, F2].New()
    with pytest.raises(RuntimeError, match="entropic index q must be a finite number greater than 0"):
        metric.SetEntropicIndex(q)
    assert metric.GetEntropicIndex() == 1.0


def test_too_few_bins_raises():
    metric = itk.TsallisMutualInformationImageToImageMetricv4[F2, F2].New()
    with pytest.raises(RuntimeError, match="number of histogram bins must be at least 2"):
        metric.SetNumberOfHistogramBins(1)


def test_no_overlap_raises_with_the_module_message(classic_pair):
    fixed, moving = classic_pair
    far = euler2d(fixed, 0.0, 1.0e4, 0.0)
    for name in METRICS:
        metric = make_metric(name, fixed, moving, far)
        with pytest.raises(RuntimeError, match="No sample lies in the overlap of the images"):
            metric.GetValue()


def test_constant_image_raises():
    fixed = itk.image_view_from_array(np.full((16, 16), 5.0, dtype=np.float32))
    moving = itk.image_view_from_array(np.arange(256, dtype=np.float32).reshape(16, 16))
    metric = itk.NormalizedTsallisMutualInformationImageToImageMetricv4[F2, F2].New()
    metric.SetFixedImage(fixed)
    metric.SetMovingImage(moving)
    with pytest.raises(RuntimeError, match="image is constant"):
        metric.Initialize()
        metric.GetValue()
