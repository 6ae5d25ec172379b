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
#ifndef itkTsallisRegistrationMacro_h
#define itkTsallisRegistrationMacro_h

#include "itkMacro.h"

/** \file itkTsallisRegistrationMacro.h
 * \brief The one place where the module adapts to the ITK version it is built against (5.2 to 6).
 *
 * - \c itkOverrideGetNameOfClassMacro(thisClass) declares \c GetNameOfClass(). ITK 5.4 added it and deprecated
 *   \c itkTypeMacro, which is a \c static_assert under \c ITK_FUTURE_LEGACY_REMOVE; ITK 5.2 has only
 *   \c itkTypeMacro. On ITK 5.2 this header defines it as 5.2's \c itkTypeMacro does, so that the module's classes
 *   use the current macro on every version.
 *
 * The other version difference is local to one class:
 * HillClimbingOptimizerv4Template::StopConditionDescriptionReturnType.
 *
 * \ingroup TsallisRegistration
 */
#ifndef itkOverrideGetNameOfClassMacro
#  define itkOverrideGetNameOfClassMacro(thisClass)                                                                    \
    const char * GetNameOfClass() const override                                                                       \
    {                                                                                                                  \
      return #thisClass;                                                                                               \
    }                                                                                                                  \
    ITK_MACROEND_NOOP_STATEMENT
#endif

#endif
