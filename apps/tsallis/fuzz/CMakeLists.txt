# libFuzzer harnesses of the tsallis tool's readers: one executable per entry of tsallisFuzzEntries.h, all from
# tsallisFuzzer.cxx (TSALLIS_FUZZ_HARNESS names the entry). Built only with TsallisRegistration_BUILD_FUZZERS;
# utilities/fuzz.sh configures, builds and runs them.
set(_tsallis_fuzz_harnesses
  image-mha image-nii image-nii.gz image-nrrd image-png image-jpg image-tif image-bmp image-dcm
  transform study arguments)
set(TsallisRegistration_FUZZERS "")
foreach(harness IN LISTS _tsallis_fuzz_harnesses)
  string(REPLACE "." "-" target "tsallis-fuzz-${harness}")
  add_executable(${target} tsallisFuzzer.cxx)
  target_compile_definitions(${target} PRIVATE TSALLIS_FUZZ_HARNESS="${harness}")
  target_link_libraries(${target} PRIVATE TsallisFuzzEntries)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  list(APPEND TsallisRegistration_FUZZERS ${target})
endforeach()
# The seed corpora are made at run time from valid files (utilities/fuzz.sh).
add_executable(tsallis-fuzz-seeds tsallisFuzzSeeds.cxx)
target_link_libraries(tsallis-fuzz-seeds PRIVATE TsallisTool)
add_custom_target(tsallis-fuzzers DEPENDS ${TsallisRegistration_FUZZERS} tsallis-fuzz-seeds)
