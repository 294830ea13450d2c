# `skygvins eval` end to end: writes two TUM files (estimate = ground truth + (1, 2, 2) m),
# expects ATE 3.0000 without alignment and 0.0000 with se3, plots written, and a clear error on bad input.
file(MAKE_DIRECTORY ${WORK})
set(gt "")
set(est "")
foreach(i RANGE 0 9)
  string(APPEND gt "100.${i}00000000 ${i} 0 0 0 0 0 1\n")
  string(APPEND est "100.${i}00000000 ${i}.5 2 2 0 0 0 1\n")
endforeach()
# est x = i + 0.5: offset (0.5, 2, 2) -> |d| = sqrt(0.25 + 8) = 2.8723
file(WRITE ${WORK}/gt.tum "${gt}")
file(WRITE ${WORK}/est.tum "${est}")
execute_process(COMMAND ${SKYGVINS} eval --gt ${WORK}/gt.tum --est ${WORK}/est.tum --plot ${WORK}/plots
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "ATE +rmse 2.8723")
  message(FATAL_ERROR "eval none: rc=${rc}\n${out}\n${err}")
endif()
foreach(f trajectory_xy height_time error_time)
  if(NOT EXISTS ${WORK}/plots/${f}.png)
    message(FATAL_ERROR "missing plot ${f}.png")
  endif()
endforeach()
execute_process(COMMAND ${SKYGVINS} eval --gt ${WORK}/gt.tum --est ${WORK}/est.tum --align se3
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "ATE +rmse 0.0000")
  message(FATAL_ERROR "eval se3: rc=${rc}\n${out}\n${err}")
endif()
file(WRITE ${WORK}/bad.tum "100.0 1 2 3 0 0 0 1\n100.1 1 2 zz 0 0 0 1\n")
execute_process(COMMAND ${SKYGVINS} eval --gt ${WORK}/gt.tum --est ${WORK}/bad.tum
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "bad.tum:2: column tz")
  message(FATAL_ERROR "bad input not reported: rc=${rc}\n${err}")
endif()
