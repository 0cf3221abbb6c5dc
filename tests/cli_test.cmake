# The CLI as a user meets it: exit codes, messages, outputs. Run by CTest with
# -DLUCERNA=<binary> -DOUT=<scratch folder> -DDATA=<tests/data>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

# run(<expected exit code> <regex the combined output must match> args...)
function(run expected pattern)
  execute_process(COMMAND ${LUCERNA} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 120)
  if(NOT rc STREQUAL "${expected}")
    message(FATAL_ERROR "lucerna ${ARGN}: exit ${rc}, expected ${expected}\n${out}\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "lucerna ${ARGN}: output does not match '${pattern}':\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()

run(0 "simd: " info)
run(0 "wrote" render -o ${OUT}/demo.png --size 96x54)
if(NOT EXISTS ${OUT}/demo.png)
  message(FATAL_ERROR "render did not write demo.png")
endif()

# --stats json prints one JSON object with the documented keys.
run(0 "\"frame_ms\"" render builtin:cube -o ${OUT}/cube.png --size 64x48 --stats json --threads 2)
foreach(key frame_ms passes triangles_in triangles_rasterized pixels threads)
  string(JSON value ERROR_VARIABLE json_error GET "${last_out}" ${key})
  if(json_error)
    message(FATAL_ERROR "--stats json lacks '${key}': ${last_out}")
  endif()
endforeach()
string(JSON pixels GET "${last_out}" pixels)
if(NOT pixels EQUAL 3072)
  message(FATAL_ERROR "--stats json pixels is ${pixels}, expected 3072")
endif()

foreach(view depth normal primitive-id overdraw)
  run(0 "wrote" render builtin:cube -o ${OUT}/cube-${view}.png --size 64x48 --view ${view})
endforeach()

# Usage errors exit 2 with a message naming the problem, before any work.
run(2 "each side must be" render -o ${OUT}/x.png --size 100000x100000)
run(2 "WIDTHxHEIGHT" render -o ${OUT}/x.png --size 12by7)
run(2 "each side must be" render -o ${OUT}/x.png --size 0x10)
run(2 "unknown view 'bogus'" render -o ${OUT}/x.png --view bogus)
run(2 "bogus" render --bogus)
run(2 "srgb or linear" render -o ${OUT}/x.png --encoding gamma)

# Runtime errors exit 1 and name the file; a failed render never touches an existing output.
run(0 "wrote" render builtin:cube -o ${OUT}/good.png --size 32x32)
file(SHA256 ${OUT}/good.png before)
run(1 "no-such-scene.toml" render ${OUT}/no-such-scene.toml -o ${OUT}/good.png)
run(1 "built-in scene 'nope'" render builtin:nope -o ${OUT}/good.png)
run(1 "\\.xyz" render builtin:cube -o ${OUT}/good.xyz --size 8x8)
file(SHA256 ${OUT}/good.png after)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "a failed render changed an existing output file")
endif()
file(GLOB leftovers ${OUT}/*.tmp*)
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()

# Shading frequency and specular model.
foreach(mode flat gouraud phong)
  run(0 "\"shading\":\"${mode}\"" render builtin:spheres -o ${OUT}/spheres-${mode}.png --size 64x48 --shading ${mode} --stats json)
endforeach()
run(0 "\"specular\":\"phong\"" render builtin:cube -o ${OUT}/cube-phong.png --size 32x32 --specular phong --stats json)
run(2 "unknown shading mode 'smooth'" render -o ${OUT}/x.png --shading smooth)
run(2 "unknown specular model 'cook'" render -o ${OUT}/x.png --specular cook)

# Tone mapping, exposure, fog distance.
run(0 "\"tonemap\":\"aces\"" render builtin:cube -o ${OUT}/cube-aces.png --size 32x32 --tonemap aces --exposure 1.5 --fog-distance radial --stats json)
run(2 "unknown tone map 'filmic'" render -o ${OUT}/x.png --tonemap filmic)
run(2 "plane" render -o ${OUT}/x.png --fog-distance spherical)
run(2 "exposure must be in" render builtin:cube -o ${OUT}/x.png --size 8x8 --exposure 1000)

# The OpenGL preset (docs/techniques/opengl-preset.md): Gouraud + Blinn, linear PNG; explicit
# options override it; an unknown preset is a usage error naming the valid ones.
run(0 "\"shading\":\"gouraud\",\"specular\":\"blinn\"" render builtin:spheres -o ${OUT}/spheres-opengl.png --size 64x48 --preset opengl --stats json)
if(NOT EXISTS ${OUT}/spheres-opengl.png)
  message(FATAL_ERROR "--preset opengl did not write spheres-opengl.png")
endif()
run(0 "\"shading\":\"flat\",\"specular\":\"phong\"" render builtin:spheres -o ${OUT}/spheres-opengl-flat.png --size 64x48 --preset opengl --shading flat --specular phong --stats json)
run(0 "wrote" render builtin:cube -o ${OUT}/cube-none.png --size 32x32 --preset none)
run(2 "unknown preset 'vulkan', expected one of: none, opengl" render -o ${OUT}/x.png --preset vulkan)

# The term and albedo views, the texture filter and the pipeline options.
foreach(view ambient diffuse specular emission albedo)
  run(0 "wrote" render -o ${OUT}/demo-${view}.png --size 64x36 --view ${view})
endforeach()
run(0 "wrote" render -o ${OUT}/demo-nearest.png --size 64x36 --texture-filter nearest)
run(2 "unknown texture filter 'cubic'" render -o ${OUT}/x.png --texture-filter cubic)
run(2 "unknown pipeline 'tiled'" render -o ${OUT}/x.png --pipeline tiled)
run(0 "wrote" render -o ${OUT}/demo-prepass.png --size 64x36 --depth-prepass --front-to-back)
run(2 "needs pipeline deferred" render -o ${OUT}/x.png --size 64x36 --view gbuffer-normal)

# The method comparison writes its table, CSV, JSON and chart (a tiny run).
run(0 "wrote .*pipelines.csv" bench pipelines --pipelines forward --lights 1,4 --frames 1
    --size 64x36 --out ${OUT}/bench)
foreach(f pipelines.csv pipelines.json pipelines.svg pipelines.png)
  if(NOT EXISTS ${OUT}/bench/${f})
    message(FATAL_ERROR "bench pipelines did not write ${f}")
  endif()
endforeach()
file(STRINGS ${OUT}/bench/pipelines.csv rows)
list(LENGTH rows nrows)
if(NOT nrows EQUAL 5)  # header + 2 counts × 2 ranges
  message(FATAL_ERROR "pipelines.csv has ${nrows} rows, expected 5: ${rows}")
endif()

# The shadow benchmark: time and mismatch per technique and light (a tiny run).
run(0 "raytraced +0 directional" bench shadows --scene builtin:cube --size 64x36 --frames 1
    --lights-to-test 1 --json ${OUT}/shadows.json)
if(NOT EXISTS ${OUT}/shadows.json)
  message(FATAL_ERROR "bench shadows did not write its JSON")
endif()
