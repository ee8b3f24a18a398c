# Installs BUILD_DIR into WORK_DIR/prefix, then, from WORK_DIR/elsewhere, runs
# the installed pathview: --help, a headless render of a scene written there,
# and of the installed Cornell box. Fails (FATAL_ERROR) with what went wrong.
if(NOT BUILD_DIR OR NOT WORK_DIR)
  message(FATAL_ERROR "usage: cmake -DBUILD_DIR=... -DWORK_DIR=... -P install_test.cmake")
endif()
set(prefix "${WORK_DIR}/prefix")
set(elsewhere "${WORK_DIR}/elsewhere")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${elsewhere}")

function(run_or_fail what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${elsewhere}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

run_or_fail("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
set(exe "${prefix}/bin/pathview")
if(NOT EXISTS "${exe}")
  message(FATAL_ERROR "${exe} was not installed")
endif()
set(cornell "${prefix}/share/pathview/assets/cornell-box/cornell-box.obj")
foreach(f "${cornell}" "${prefix}/share/pathview/assets/cornell-box/cornell-box.mtl")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "${f} was not installed")
  endif()
endforeach()

run_or_fail("pathview --help" "${exe}" --help)
if(NOT run_out MATCHES "render")
  message(FATAL_ERROR "pathview --help does not mention render:\n${run_out}")
endif()

file(WRITE "${elsewhere}/quad.obj" "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n")
run_or_fail("installed render of a scene in the working folder" "${exe}" render quad.obj --width 8 --height 8
            --spp 1 --eye 0,2,3 --target 0,0,0 --out quad.png)
run_or_fail("installed render of the installed Cornell box" "${exe}" render "${cornell}" --width 8 --height 8
            --spp 1 --out cornell.exr)
foreach(f quad.png cornell.exr)
  if(NOT EXISTS "${elsewhere}/${f}")
    message(FATAL_ERROR "the installed pathview did not write ${f}")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
message(STATUS "installed pathview runs from ${elsewhere}")
