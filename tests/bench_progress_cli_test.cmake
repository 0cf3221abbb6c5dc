# The bench modes' progress line as users see it: drawn on stderr only when stderr is a
# terminal. Each mode runs once with its output in pipes (no progress characters at all) and
# once under `script` (util-linux's bsdutils: a pseudo-terminal), where the line appears.
# Run by CTest with -DLUCERNA=<binary> -DOUT=<scratch folder> -DSCRIPT=<script program>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

string(ASCII 13 cr)
string(ASCII 27 esc)
set(modes
    "raster --scene builtin:cube --size 32x32 --frames 1 --threads 1"
    "pipelines --pipelines forward,forward-plus --lights 1,4 --ranges small --frames 1 --size 32x18 --out ${OUT}/pipelines"
    "shadows --scene builtin:cube --size 32x32 --frames 1 --lights-to-test 1"
    "frame builtin:cube --size 32x32 --frames 2")
set(labels raster pipelines shadows frame)
set(totals 1 4 2 3)  # steps: scene × threads, configurations, light × technique, frames + 1
foreach(i RANGE 3)
  list(GET modes ${i} args)
  list(GET labels ${i} label)
  list(GET totals ${i} total)
  separate_arguments(argv UNIX_COMMAND "${args}")

  # Pipes: the output is as before, without a progress character.
  execute_process(COMMAND ${LUCERNA} bench ${argv} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 300)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "bench ${args}: exit ${rc}\n${out}\n${err}")
  endif()
  if("${out}${err}" MATCHES "[${cr}${esc}]|ETA")
    message(FATAL_ERROR "bench ${args} with pipes wrote progress output:\n${out}\n${err}")
  endif()

  # A pseudo-terminal: the line, redrawn in place and cleared at the end.
  if(SCRIPT)
    execute_process(COMMAND ${SCRIPT} -qec "${LUCERNA} bench ${args}" /dev/null
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "script -qec 'bench ${args}': exit ${rc}\n${out}\n${err}")
    endif()
    if(NOT out MATCHES "${cr}${label}  [0-9]+/${total}  [^${cr}]* elapsed [0-9]+:[0-9][0-9]  ETA ")
      message(FATAL_ERROR "bench ${args} on a terminal shows no progress line:\n${out}")
    endif()
    if(NOT out MATCHES "${label}  ${total}/${total}")
      message(FATAL_ERROR "bench ${args} on a terminal never shows ${total}/${total}:\n${out}")
    endif()
    if(NOT out MATCHES "${cr}${esc}\\[K")
      message(FATAL_ERROR "bench ${args} on a terminal does not clear its line:\n${out}")
    endif()
  endif()
endforeach()
