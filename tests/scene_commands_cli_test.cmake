# `lucerna export` and `lucerna info SCENE [--json]` as a user meets them: outputs, exact
# numbers of a known file, exit codes. Run by CTest with -DLUCERNA=<binary> -DOUT=<scratch
# folder> -DDATA=<tests/data>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

include(${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake)

# info SCENE: two_materials.obj is a unit quad and a triangle over it, 3 triangles in all.
set(obj ${DATA}/io/obj/two_materials.obj)
run(0 "counts: 2 objects, 2 meshes, 3 triangles, 7 vertices" info ${obj})
run(0 "bounds: min \\[0\\.0, 0\\.0, 0\\.0\\], max \\[1\\.0, 1\\.0, 1\\.0\\], size \\[1\\.0, 1\\.0, 1\\.0\\]"
    info ${obj})
run(0 "0 \"red\": ambient \\[0\\.1, 0\\.0, 0\\.0\\], diffuse \\[0\\.8, 0\\.1, 0\\.1\\]" info ${obj})
run(0 "0 directional \"headlight\": direction" info ${obj})
run(0 "\"triangles\": 3" info ${obj} --json)
foreach(check "counts;triangles;3" "counts;vertices;7" "counts;objects;2" "bounds;max;1;1.0"
              "bounds;min;2;0.0" "materials;1;name;glass" "lights;0;type;directional")
  list(POP_BACK check expected)
  string(JSON value GET "${last_out}" ${check})
  if(NOT value STREQUAL expected)
    message(FATAL_ERROR "info --json: ${check} is '${value}', expected '${expected}'")
  endif()
endforeach()

# full.toml: its [render] table, cameras, fog and generated lights.
run(0 "render defaults:\n  width = 320\n  height = 200\n" info ${DATA}/io/full.toml)
run(0 "fog: mode linear, distance radial" info ${DATA}/io/full.toml)
run(0 "cameras: 4 \\(active: 1\\)" info ${DATA}/io/full.toml)
run(0 "\"lights\": 60" info ${DATA}/io/full.toml --json)
string(JSON width GET "${last_out}" render width)
if(NOT width EQUAL 320)
  message(FATAL_ERROR "info --json: render.width is '${width}', expected 320")
endif()
# Without SCENE, info is what it was.
run(0 "^lucerna [0-9.]+ \\(git " info)
run(0 "^\\| key" info --settings)
run(2 "--json: needs a SCENE" info --json)
run(2 "takes no SCENE" info builtin:cube --settings)
run(1 "no-such\\.toml" info ${OUT}/no-such.toml)

# export: the file and its assets, which load and render.
run(0 "wrote .*cube\\.toml and 1 mesh" export builtin:cube -o ${OUT}/cube.toml)
foreach(f cube.toml cube-assets/mesh0-box.obj)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "export did not write ${f}")
  endif()
endforeach()
run(0 "wrote" render ${OUT}/cube.toml -o ${OUT}/cube.png --size 32x24)
run(0 "wrote .*two\\.toml" export ${obj} -o ${OUT}/two.toml)
run(0 "counts: 2 objects, 2 meshes, 3 triangles" info ${OUT}/two.toml)

# Usage errors exit 2; a failed export leaves an existing file as it was.
run(2 "ending in \\.toml" export builtin:cube -o ${OUT}/cube.obj)
run(2 "--output is required" export builtin:cube)
run(2 "scene is required" export -o ${OUT}/x.toml)
file(SHA256 ${OUT}/cube.toml before)
run(1 "built-in scene 'nope'" export builtin:nope -o ${OUT}/cube.toml)
run(1 "no-such-folder" export builtin:cube -o ${OUT}/no-such-folder/x.toml)
file(SHA256 ${OUT}/cube.toml after)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "a failed export changed an existing file")
endif()
file(GLOB_RECURSE leftovers ${OUT}/*.tmp*)
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()
