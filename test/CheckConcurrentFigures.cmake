# Two tsallis processes draw figures on one X server at the same time, ROUNDS times: every run must exit 0 and
# write all its PNG files. An X server started without -noreset (Xvfb under xvfb-run) resets whenever its last
# client leaves and refuses connections meanwhile, so a process that connects during another's reset must retry
# rather than fail (or let VTK abort).
#
#   cmake -DTOOL=path/to/tsallis -DWORK_DIR=dir [-DROUNDS=6] -P CheckConcurrentFigures.cmake
#
# Prints "skipped" (the test's SKIP_REGULAR_EXPRESSION) when no X display is named by DISPLAY.
if(NOT DEFINED TOOL OR NOT DEFINED WORK_DIR)
  message(FATAL_ERROR "CheckConcurrentFigures.cmake needs -DTOOL=... and -DWORK_DIR=...")
endif()
if(NOT DEFINED ROUNDS)
  set(ROUNDS 6)
endif()
if("$ENV{DISPLAY}" STREQUAL "")
  message(STATUS "no X display (DISPLAY is not set): skipped; run the tests under xvfb-run -a")
  return()
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(options "--fov 5,20 --q 1.1 --theta-step 10")
set(expected overlap_ECC.png overlap_MI.png overlap_MIT_q1.1.png overlap_NMI.png overlap_NMIT_q1.1.png
             overlap_fov5.png overlap_fov20.png)
set(failures "")
foreach(round RANGE 1 ${ROUNDS})
  # Two COMMANDs of one execute_process run at the same time (as a pipeline); each writes its output to its own
  # log, so that neither reads or writes the pipe.
  set(run [["$1" overlap --out "$2" $3 > "$2.log" 2>&1]])
  execute_process(
    COMMAND sh -c "${run}" sh "${TOOL}" "${WORK_DIR}/${round}a" "${options}"
    COMMAND sh -c "${run}" sh "${TOOL}" "${WORK_DIR}/${round}b" "${options}"
    RESULTS_VARIABLE codes
    TIMEOUT 300)
  if(NOT codes STREQUAL "0;0")
    file(READ "${WORK_DIR}/${round}a.log" logA)
    file(READ "${WORK_DIR}/${round}b.log" logB)
    list(APPEND failures "round ${round}: exit codes ${codes}:\n${logA}\n${logB}")
  endif()
  foreach(run a b)
    foreach(png IN LISTS expected)
      if(NOT EXISTS "${WORK_DIR}/${round}${run}/${png}")
        list(APPEND failures "round ${round}${run}: ${png} missing")
      endif()
    endforeach()
  endforeach()
endforeach()
if(failures)
  string(REPLACE ";" "\n  " failures "${failures}")
  message(FATAL_ERROR "concurrent figure drawing failed:\n  ${failures}")
endif()
message(STATUS "${ROUNDS} rounds of two concurrent 'tsallis overlap' runs: all figures written")
