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
#ifndef itkTsallisThrownMessage_h
#define itkTsallisThrownMessage_h

#include "itkMacro.h"

#include <string>

namespace itk
{
namespace TsallisTest
{
/** The description of the itk::ExceptionObject a call throws ("" when it throws none), for the unit tests that check
 * a message. */
template <typename TCall>
std::string
ThrownMessage(TCall && call)
{
  try
  {
    call();
  }
  catch (const ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}
} // namespace TsallisTest
} // namespace itk

#endif
