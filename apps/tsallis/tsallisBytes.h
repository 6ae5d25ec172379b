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
// Reading bytes at an offset of a binary file, for the input checks (tsallisPictureChecks.cxx, tsallisDicomChecks.cxx).
#ifndef tsallisBytes_h
#define tsallisBytes_h

#include <algorithm>
#include <cstdint>
#include <istream>
#include <string>

namespace tsallis
{
/** Up to count bytes of in from offset (fewer at the end of the stream; the stream's error state is cleared first). */
inline std::string
ReadBytesAt(std::istream & in, std::uint64_t offset, std::size_t count)
{
  std::string bytes(count, '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(bytes.data(), static_cast<std::streamsize>(count));
  bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return bytes;
}
} // namespace tsallis

#endif
