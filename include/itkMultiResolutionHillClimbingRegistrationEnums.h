/*=========================================================================
 *
 *  Copyright NumFOCUS
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/
#ifndef itkMultiResolutionHillClimbingRegistrationEnums_h
#define itkMultiResolutionHillClimbingRegistrationEnums_h

#include "TsallisRegistrationExport.h"

#include <cstdint>
#include <iosfwd>

namespace itk
{
/** \class MultiResolutionHillClimbingRegistrationEnums
 * \brief Options of MultiResolutionHillClimbingRegistration.
 *
 * TransformKind: the transform MultiResolutionHillClimbingRegistration creates when none is set.
 * - Rigid (default, the paper's six parameters): Euler3DTransform in 3D, Euler2DTransform in 2D;
 * - VersorRigid: VersorRigid3DTransform in 3D, Rigid2DTransform in 2D;
 * - Similarity: Similarity3DTransform, Similarity2DTransform (rigid and an isotropic scale);
 * - Affine: AffineTransform.
 *
 * At namespace scope, as ITK's own option enums are, so that they are wrapped: in Python
 * itk.MultiResolutionHillClimbingRegistrationEnums.TransformKind_Similarity. In C++ the registration's
 * TransformKind is this type.
 *
 * \ingroup TsallisRegistration
 */
class MultiResolutionHillClimbingRegistrationEnums
{
public:
  enum class TransformKind : std::uint8_t
  {
    Rigid,
    VersorRigid,
    Similarity,
    Affine
  };
};

extern TsallisRegistration_EXPORT std::ostream &
operator<<(std::ostream & out, const MultiResolutionHillClimbingRegistrationEnums::TransformKind value);
} // end namespace itk

#endif
