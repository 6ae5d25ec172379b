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
#include "itkMultiResolutionHillClimbingRegistrationEnums.h"

#include <ostream>

namespace itk
{
std::ostream &
operator<<(std::ostream & out, const MultiResolutionHillClimbingRegistrationEnums::TransformKind value)
{
  switch (value)
  {
    case MultiResolutionHillClimbingRegistrationEnums::TransformKind::Rigid:
      return out << "itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Rigid";
    case MultiResolutionHillClimbingRegistrationEnums::TransformKind::VersorRigid:
      return out << "itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::VersorRigid";
    case MultiResolutionHillClimbingRegistrationEnums::TransformKind::Similarity:
      return out << "itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Similarity";
    case MultiResolutionHillClimbingRegistrationEnums::TransformKind::Affine:
      return out << "itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind::Affine";
  }
  return out << "INVALID VALUE FOR itk::MultiResolutionHillClimbingRegistrationEnums::TransformKind";
}
} // end namespace itk
