# `lucerna bench raytrace` as users run it (apps/cli/bench_raytrace.cpp): a tiny run writes
# raytrace.csv and raytrace.json with the expected columns, the renderer's primary + shadow rays
# beside raw Embree's; a scene this build lacks is skipped with a message; bad options exit 2
# naming the option. Run by CTest with -DLUCERNA=<binary> -DOUT=<scratch folder>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

include(${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake)

set(tiny --size 64x36 --frames 1 --threads 1)
run(0 "wrote .*raytrace.csv, .json" bench raytrace ${tiny} --scenes builtin:spheres
    --methods whitted --out ${OUT}/out --json ${OUT}/rows.json)
if(NOT last_out MATCHES "^machine: simd ")
  message(FATAL_ERROR "bench raytrace prints no machine line first:\n${last_out}")
endif()
if(NOT last_out MATCHES "builtin:spheres +whitted-primary-shadow .*% of raw")
  message(FATAL_ERROR "bench raytrace prints no ratio to raw Embree:\n${last_out}")
endif()
foreach(f out/raytrace.csv out/raytrace.json rows.json)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "bench raytrace did not write ${f}")
  endif()
endforeach()

file(STRINGS ${OUT}/out/raytrace.csv rows)
list(GET rows 0 header)
set(expected_header
    "scene,method,width,height,threads,frames,spp,max_depth,frame_ms,trace_ms,build_ms,primary_rays,shadow_rays,secondary_rays,path_vertices,primary_per_s,shadow_per_s,secondary_per_s,path_vertices_per_s,rays_per_s,ratio_to_raw")
if(NOT header STREQUAL expected_header)
  message(FATAL_ERROR "raytrace.csv header:\n${header}\nexpected:\n${expected_header}")
endif()
# whitted, whitted-primary-shadow and the four raw Embree rows.
list(LENGTH rows nrows)
if(NOT nrows EQUAL 7)
  message(FATAL_ERROR "raytrace.csv has ${nrows} lines, expected 7:\n${rows}")
endif()
foreach(method whitted whitted-primary-shadow embree-intersect16 embree-intersect1
               embree-occluded16 embree-primary-shadow)
  if(NOT rows MATCHES "builtin:spheres,${method},64,36,1,1,1,6,")
    message(FATAL_ERROR "raytrace.csv has no ${method} row at 64x36, 1 thread:\n${rows}")
  endif()
endforeach()
# 64×36 camera rays, every one counted, for the renderer and for raw Embree.
if(NOT rows MATCHES "whitted,64,36,1,1,1,6,[0-9.]+,[0-9.]+,[0-9.]+,2304,")
  message(FATAL_ERROR "the whitted row does not count 2304 primary rays:\n${rows}")
endif()
if(NOT rows MATCHES "embree-intersect16,64,36,1,1,1,6,[0-9.]+,[0-9.]+,[0-9.]+,2304,0,")
  message(FATAL_ERROR "the raw intersect16 row does not count 2304 primary rays:\n${rows}")
endif()

file(READ ${OUT}/out/raytrace.json json)
string(JSON n LENGTH "${json}")
if(NOT n EQUAL 6)
  message(FATAL_ERROR "raytrace.json has ${n} entries, expected 6:\n${json}")
endif()
foreach(key scene method frame_ms trace_ms build_ms rays per_second)
  string(JSON value ERROR_VARIABLE missing GET "${json}" 0 ${key})
  if(missing)
    message(FATAL_ERROR "raytrace.json's first entry has no '${key}':\n${json}")
  endif()
endforeach()
string(JSON ratio ERROR_VARIABLE missing GET "${json}" 1 ratio_to_raw)
if(missing OR NOT ratio GREATER 0)
  message(FATAL_ERROR "raytrace.json's whitted-primary-shadow entry has no ratio_to_raw:\n${json}")
endif()

# A scene this build does not have is skipped with a message; the others are measured.
run(0 "skipped builtin:no-such-scene" bench raytrace ${tiny} --scenes
    builtin:no-such-scene,builtin:cube --methods whitted)
if(NOT last_out MATCHES "builtin:cube +whitted ")
  message(FATAL_ERROR "bench raytrace did not measure the scene after a skipped one:\n${last_out}")
endif()

# Usage errors exit 2 naming the option, before any work.
run(2 "--methods.*unknown render method 'bogus'" bench raytrace ${tiny} --methods bogus)
run(2 "--methods.*'raster' is not ray traced" bench raytrace ${tiny} --methods raster)
run(2 "--spp.*expected an integer in \\[1, 1048576\\], got '0'" bench raytrace ${tiny} --spp 0)
run(2 "--max-depth" bench raytrace ${tiny} --max-depth 65)
run(2 "--frames" bench raytrace --frames 0)
run(2 "--size" bench raytrace --size 0x10)
