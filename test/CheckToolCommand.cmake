# Runs the tsallis tool once with a bad command line or bad input and checks the tool's error contract (see
# apps/tsallis/tsallisCommon.h): the expected exit code, a message matching a pattern, one line on stderr without
# ITK's "ITK ERROR: Class(0x...)" prefix, no output file left behind and no input changed.
#
#   cmake -DTOOL=path/to/tsallis -DWORK_DIR=dir "-DARGS=register;--fixed;@const2d.nrrd;..." -DEXPECT_RC=2
#         "-DEXPECT_STDERR=regex" [-DONE_LINE=OFF] ["-DEXPECT_ABSENT=@out.tfm;..."] ["-DPRESERVE=@grad2d.nrrd"]
#         -P CheckToolCommand.cmake
#
# "@name" in ARGS, EXPECT_ABSENT and PRESERVE stands for WORK_DIR/name. WORK_DIR is emptied and filled with these
# fixtures, all written as text so that no binary data lives in the repository:
#   grad2d.nrrd   2D float 32x32, a smooth pattern;      grad3d.nrrd  3D float 16x16x8, a smooth pattern
#   const2d.nrrd  2D float 32x32, every pixel 5;          nan2d.nrrd   grad2d with a NaN at index [10, 10]
#   junk.nii.gz   a text file with an image's name;       far.tfm      a 2D affine transform shifting 10 km
#   truncated.mha a 32x32 MetaImage whose data stop after 64 of its 1024 bytes;  zero-spacing.mha,
#   negative-spacing.mha, singular-direction.mha, nan-spacing.mha, inf-spacing.mha  32x32 MetaImages with that
#   malformed header field;  short-raw.mhd (+ .raw, 64 of 1024 bytes), missing-raw.mhd (no .raw);
#   truncated.nrrd (64 of 1024 bytes), nan-spacing.nrrd, inf-spacing.nrrd;  empty.EXT  0-byte files for EXT in
#   nii nii.gz mha mhd nrrd png jpg tif bmp;  absurd-ndims.mha (NDims = 1e308, which made MetaIO read for ever),
#   absurd-dimsize.mha (DimSize = 32 1e308);  far-spacing.mha, far-spacing.nrrd  40x40x24 images with a spacing of
#   65536 mm along z (a grid 1.5 km long, which made the cubic resampling allocate 9 GB);  fine-grid.mha  a header
#   of 4000x4000x200 voxels of 0.001 mm (a field of view of 4 mm, 11.9 GiB as float) with 1024 bytes of data;
#   huge-grid.mha  2000000^3 voxels of 1e-6 mm (28 EiB as float: above the default limit on any machine);
#   fine-grid-pairs.csv  a clinical manifest of one pair, grad3d.nrrd and fine-grid.mha;  text-one-slice.mha  an
#   11x11x1 MetaImage with text pixel data
foreach(required TOOL WORK_DIR EXPECT_RC EXPECT_STDERR)
  if(NOT DEFINED ${required})
    message(FATAL_ERROR "CheckToolCommand.cmake needs -D${required}=...")
  endif()
endforeach()
if(NOT DEFINED ONE_LINE)
  set(ONE_LINE ON)
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# A NRRD image with ASCII encoding. kind: grad, const or nan.
function(write_nrrd path kind nx ny nz)
  set(values "")
  if(nz GREATER 1)
    set(header "dimension: 3\nsizes: ${nx} ${ny} ${nz}\nspacings: 1 1 1\n")
  else()
    set(header "dimension: 2\nsizes: ${nx} ${ny}\nspacings: 1 1\n")
  endif()
  math(EXPR lastX "${nx} - 1")
  math(EXPR lastY "${ny} - 1")
  math(EXPR lastZ "${nz} - 1")
  foreach(z RANGE ${lastZ})
    foreach(y RANGE ${lastY})
      set(row "")
      foreach(x RANGE ${lastX})
        if(kind STREQUAL "const")
          set(v 5)
        elseif(kind STREQUAL "nan" AND x EQUAL 10 AND y EQUAL 10)
          set(v nan)
        else()
          math(EXPR v "(${x} * 7 + ${y} * 3 + ${z} * 5) % 17")
        endif()
        string(APPEND row "${v} ")
      endforeach()
      string(APPEND values "${row}\n")
    endforeach()
  endforeach()
  file(WRITE "${path}" "NRRD0004\ntype: float\n${header}encoding: ascii\n\n${values}")
endfunction()
write_nrrd("${WORK_DIR}/grad2d.nrrd" grad 32 32 1)
write_nrrd("${WORK_DIR}/const2d.nrrd" const 32 32 1)
write_nrrd("${WORK_DIR}/nan2d.nrrd" nan 32 32 1)
write_nrrd("${WORK_DIR}/grad3d.nrrd" grad 16 16 8)
file(WRITE "${WORK_DIR}/junk.nii.gz" "this is not an image\n")
# 32 x 32 MetaImages of bytes (the data are text) with one header field given: the data stop after 64 bytes, or the
# spacing or direction is malformed.
function(write_mha name header data)
  file(WRITE "${WORK_DIR}/${name}"
    "ObjectType = Image\nNDims = 2\nDimSize = 32 32\nElementType = MET_UCHAR\n${header}ElementDataFile = LOCAL\n${data}")
endfunction()
string(REPEAT "abcdefgh" 8 _tr_short_data)
string(REPEAT "${_tr_short_data}" 16 _tr_full_data)
write_mha(truncated.mha "ElementSpacing = 1 1\n" "${_tr_short_data}")
write_mha(zero-spacing.mha "ElementSpacing = 0 1\n" "${_tr_full_data}")
write_mha(negative-spacing.mha "ElementSpacing = 1 -0.5\n" "${_tr_full_data}")
write_mha(singular-direction.mha "ElementSpacing = 1 1\nTransformMatrix = 1 0 1 0\n" "${_tr_full_data}")
write_mha(nan-spacing.mha "ElementSpacing = nan 1\n" "${_tr_full_data}")
write_mha(inf-spacing.mha "ElementSpacing = 1 inf\n" "${_tr_full_data}")
# Implausible geometry, refused when the header is read: an absurd dimension count or size, kilometres of extent.
write_mha(absurd-ndims.mha "ElementSpacing = 1 1\n" "${_tr_full_data}")
file(READ "${WORK_DIR}/absurd-ndims.mha" _tr_text)
string(REPLACE "NDims = 2" "NDims = 1e308" _tr_text "${_tr_text}")
file(WRITE "${WORK_DIR}/absurd-ndims.mha" "${_tr_text}")
write_mha(absurd-dimsize.mha "ElementSpacing = 1 1\n" "${_tr_full_data}")
file(READ "${WORK_DIR}/absurd-dimsize.mha" _tr_text)
string(REPLACE "DimSize = 32 32" "DimSize = 32 1e308" _tr_text "${_tr_text}")
file(WRITE "${WORK_DIR}/absurd-dimsize.mha" "${_tr_text}")
string(REPEAT "${_tr_full_data}" 38 _tr_volume_data) # 38912 bytes: 40 x 40 x 24 = 38400 and a few more
string(SUBSTRING "${_tr_volume_data}" 0 38400 _tr_volume_data)
file(WRITE "${WORK_DIR}/far-spacing.mha"
  "ObjectType = Image\nNDims = 3\nDimSize = 40 40 24\nElementType = MET_UCHAR\nElementSpacing = 1 1 65536\n"
  "ElementDataFile = LOCAL\n${_tr_volume_data}")
file(WRITE "${WORK_DIR}/far-spacing.nrrd"
  "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 40 40 24\nspacings: 1 1 65536\nencoding: raw\n\n${_tr_volume_data}")
file(WRITE "${WORK_DIR}/fine-grid.mha"
  "ObjectType = Image\nNDims = 3\nDimSize = 4000 4000 200\nElementType = MET_UCHAR\n"
  "ElementSpacing = 0.001 0.001 0.02\nElementDataFile = LOCAL\n${_tr_full_data}")
file(WRITE "${WORK_DIR}/huge-grid.mha"
  "ObjectType = Image\nNDims = 3\nDimSize = 2000000 2000000 2000000\nElementType = MET_UCHAR\n"
  "ElementSpacing = 1e-6 1e-6 1e-6\nElementDataFile = LOCAL\n${_tr_full_data}")
# A 3D MetaImage of one slice with text pixel data (BinaryData = False) and four times the numbers of its voxels: the
# tool reads it as 2D, and ITK's MetaImage region reader stored as many numbers as the region has bytes (a heap
# overflow, found by the image-mha fuzz harness).
string(REPEAT "1 2 3 4 5 6 7 8 9 " 54 _tr_text_numbers)
file(WRITE "${WORK_DIR}/text-one-slice.mha"
  "ObjectType = Image\nNDims = 3\nDimSize = 11 11 1\nBinaryData = False\nElementType = MET_FLOAT\n"
  "ElementDataFile = LOCAL\n${_tr_text_numbers}\n")
file(WRITE "${WORK_DIR}/fine-grid-pairs.csv" "patient,fixed,moving,gold\np1,grad3d.nrrd,fine-grid.mha,\n")
# A MetaImage header with its data in a separate file: 64 of the 1024 bytes, or no data file at all.
foreach(_tr_mhd short-raw missing-raw)
  file(WRITE "${WORK_DIR}/${_tr_mhd}.mhd"
    "ObjectType = Image\nNDims = 2\nDimSize = 32 32\nElementType = MET_UCHAR\nElementSpacing = 1 1\n"
    "ElementDataFile = ${_tr_mhd}.raw\n")
endforeach()
file(WRITE "${WORK_DIR}/short-raw.raw" "${_tr_short_data}")
# NRRD: raw data that stop after 64 of 1024 bytes; a spacing of nan (NRRD's "unknown", which ITK reads as 1) or inf.
function(write_nrrd_header name fields data)
  file(WRITE "${WORK_DIR}/${name}" "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 32 32\n${fields}\n${data}")
endfunction()
write_nrrd_header(truncated.nrrd "spacings: 1 1\nencoding: raw\n" "${_tr_short_data}")
write_nrrd_header(nan-spacing.nrrd "spacings: nan 1\nencoding: raw\n" "${_tr_full_data}")
write_nrrd_header(inf-spacing.nrrd "spacings: 1 inf\nencoding: raw\n" "${_tr_full_data}")
# Empty (0-byte) files of each format.
foreach(_tr_ext nii nii.gz mha mhd nrrd png jpg tif bmp)
  file(WRITE "${WORK_DIR}/empty.${_tr_ext}" "")
endforeach()
file(WRITE "${WORK_DIR}/far.tfm"
  "#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_2_2\n"
  "Parameters: 1 0 0 1 10000 10000\nFixedParameters: 0 0\n")

function(expand out)
  set(result "")
  foreach(item IN LISTS ARGN)
    string(REGEX REPLACE "^@" "${WORK_DIR}/" item "${item}")
    list(APPEND result "${item}")
  endforeach()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()
expand(arguments ${ARGS})
expand(absent ${EXPECT_ABSENT})
expand(preserved ${PRESERVE})

set(hashes "")
foreach(path IN LISTS preserved)
  file(SHA256 "${path}" hash)
  list(APPEND hashes "${hash}")
endforeach()

execute_process(COMMAND "${TOOL}" ${arguments}
  WORKING_DIRECTORY "${WORK_DIR}"
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out
  ERROR_VARIABLE err
  TIMEOUT 120)

set(failures "")
if(NOT rc STREQUAL "${EXPECT_RC}")
  list(APPEND failures "exit code ${rc}, expected ${EXPECT_RC}")
endif()
if(NOT err MATCHES "${EXPECT_STDERR}")
  list(APPEND failures "stderr does not match '${EXPECT_STDERR}'")
endif()
if(err MATCHES "ITK ERROR|\\(0x[0-9a-fA-F]+\\)")
  list(APPEND failures "stderr shows ITK's exception prefix")
endif()
if(ONE_LINE)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  if(NOT lines EQUAL 1 OR NOT err MATCHES "\n$")
    list(APPEND failures "stderr is ${lines} lines, expected one")
  endif()
endif()
foreach(path IN LISTS absent)
  if(EXISTS "${path}")
    list(APPEND failures "'${path}' was written")
  endif()
endforeach()
list(LENGTH preserved count)
if(count GREATER 0)
  math(EXPR last "${count} - 1")
  foreach(i RANGE ${last})
    list(GET preserved ${i} path)
    list(GET hashes ${i} before)
    file(SHA256 "${path}" after)
    if(NOT after STREQUAL before)
      list(APPEND failures "the input '${path}' was changed")
    endif()
  endforeach()
endif()

if(failures)
  string(REPLACE ";" "\n  " failures "${failures}")
  message(FATAL_ERROR "tsallis ${arguments}\n  ${failures}\nstdout:\n${out}\nstderr:\n${err}")
endif()
message(STATUS "exit ${rc}: ${err}")
