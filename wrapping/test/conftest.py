"""Shared pieces of the TsallisRegistration Python tests: data files, the classic 2D pair and its known answer."""
import math
import os

import itk
import pytest

DATA = os.environ.get("TSALLIS_ITK_EXAMPLES_DATA", "/usr/share/doc/insighttoolkit5-examples/examples/Data")
F2 = itk.Image[itk.F, 2]


def data_file(name):
    """Path of one of ITK's example images; skips the test when it is missing (fails under TSALLIS_REQUIRE_DATA)."""
    path = os.path.join(DATA, name)
    if not os.path.exists(path):
        if os.environ.get("TSALLIS_REQUIRE_DATA"):
            pytest.fail(f"{path} is missing (TSALLIS_REQUIRE_DATA is set)")
        pytest.skip(f"{path} is missing")
    return path


FIXED_NAME = "BrainT1SliceBorder20.png"
MOVING_NAME = "BrainProtonDensitySliceR10X13Y17.png"


@pytest.fixture(scope="session")
def classic_pair():
    """ITK's T1 / proton-density pair, misaligned by 10 degrees and (13.1, 15.9) mm about the fixed centre."""
    fixed = itk.imread(data_file(FIXED_NAME), itk.F)
    moving = itk.imread(data_file(MOVING_NAME), itk.F)
    return fixed, moving


def centre(image):
    """Physical point at the geometric centre of an image's largest region."""
    size = image.GetLargestPossibleRegion().GetSize()
    index = itk.ContinuousIndex[itk.D, image.GetImageDimension()]()
    for d in range(image.GetImageDimension()):
        index[d] = 0.5 * (size[d] - 1.0)
    return image.TransformContinuousIndexToPhysicalPoint(index)


def vector2(x, y):
    v = itk.Vector[itk.D, 2]()
    v[0] = x
    v[1] = y
    return v


# ITK's Software Guide (ImageRegistration6) transform of this pair: angle 0.174527 rad about the fixed image's
# centre of mass (111.204, 131.591), translation (12.4528, 16.0766) mm. The C++ tests use the same ground truth.
TRUTH_ANGLE = 0.174527
TRUTH_CENTRE = (111.204, 131.591)
TRUTH_TRANSLATION = (12.4528, 16.0766)


def truth_map(point):
    """The ground-truth fixed -> moving map of a 2D point."""
    c, s = math.cos(TRUTH_ANGLE), math.sin(TRUTH_ANGLE)
    x, y = point[0] - TRUTH_CENTRE[0], point[1] - TRUTH_CENTRE[1]
    return (c * x - s * y + TRUTH_CENTRE[0] + TRUTH_TRANSLATION[0],
            s * x + c * y + TRUTH_CENTRE[1] + TRUTH_TRANSLATION[1])


def check_against_truth(fixed, transform):
    """Angle (degrees) and error at the fixed image's centre (mm) of a recovered 2D matrix-offset transform."""
    matrix = itk.array_from_matrix(transform.GetMatrix())
    angle = math.degrees(math.atan2(matrix[1][0], matrix[0][0]))
    c = centre(fixed)
    found = transform.TransformPoint(c)
    expected = truth_map(c)
    error = math.hypot(found[0] - expected[0], found[1] - expected[1])
    print(f"angle {angle:.4f} deg (truth {math.degrees(TRUTH_ANGLE):.4f}), centre error {error:.3f} mm")
    assert abs(angle - math.degrees(TRUTH_ANGLE)) < 0.1
    assert error < 0.5
