# The CLI as a user meets it: exit codes, messages, outputs. Run by CTest with
# -DLUCERNA=<binary> -DOUT=<scratch folder> -DDATA=<tests/data>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

include(${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake)

run(0 "simd: " info)
# What built the binary: version, commit, build type, compiler, SIMD target.
run(0 "^lucerna [0-9]+\\.[0-9]+\\.[0-9]+ \\(git ([0-9a-f]+(-dirty)?|unknown), [A-Za-z]+, (GCC|clang) [0-9][^,]*, (AVX-512|AVX2|SSE4\\.2|scalar)\\)" --version)
run(0 "^lucerna [0-9.]+ \\(git " info)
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
run(2 "expected one of: srgb, linear" render -o ${OUT}/x.png --encoding gamma)

# Runtime errors exit 1 and name the file; a failed render never touches an existing output.
run(0 "wrote" render builtin:cube -o ${OUT}/good.png --size 32x32)
file(SHA256 ${OUT}/good.png before)
run(1 "no-such-scene.toml" render ${OUT}/no-such-scene.toml -o ${OUT}/good.png)
run(1 "built-in scene 'nope'" render builtin:nope -o ${OUT}/good.png)
run(2 "\\.xyz" render builtin:cube -o ${OUT}/good.xyz --size 8x8)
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
run(2 "--exposure: expected a number in \\[-64, 64\\], got '1000'" render builtin:cube -o ${OUT}/x.png --size 8x8 --exposure 1000)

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
# The chart alone, redrawn from that CSV; refused without a folder or with a foreign CSV.
run(0 "wrote .*pipelines.svg, .png \\(4 results of" bench pipelines
    --chart-from ${OUT}/bench/pipelines.csv --out ${OUT}/chart)
foreach(f pipelines.svg pipelines.png)
  if(NOT EXISTS ${OUT}/chart/${f})
    message(FATAL_ERROR "bench pipelines --chart-from did not write ${f}")
  endif()
endforeach()
run(1 "--chart-from needs --out" bench pipelines --chart-from ${OUT}/bench/pipelines.csv)
file(WRITE ${OUT}/foreign.csv "a,b\n1,2\n")
run(1 "foreign.csv: no column 'pipeline'" bench pipelines --chart-from ${OUT}/foreign.csv
    --out ${OUT}/chart)

# The shadow benchmark: time and mismatch per technique and light (a tiny run).
run(0 "raytraced +0 directional" bench shadows --scene builtin:cube --size 64x36 --frames 1
    --lights-to-test 1 --json ${OUT}/shadows.json)
if(NOT EXISTS ${OUT}/shadows.json)
  message(FATAL_ERROR "bench shadows did not write its JSON")
endif()

# Every setting has a flag (scene/settings_schema.h): the fog and the generated lights too.
run(0 "\"fog\":\\{\"mode\":\"exp2\",\"distance\":\"radial\",\"color\":\\[0.5,0.25,0.125\\],\"start\":null,\"end\":null,\"density\":0.05\\}"
    render builtin:cube -o ${OUT}/fog.png --size 16x16 --fog exp2 --fog-density 0.05
    --fog-distance radial --fog-color 0.5,0.25,0.125 --stats json)
run(2 "--fog: unknown fog mode 'thick', expected one of: none, linear, exp, exp2"
    render -o ${OUT}/x.png --fog thick)
run(2 "--fog-density: expected a number >= 0, got '-1'" render -o ${OUT}/x.png --fog-density -1)
run(2 "--fog-color: expected a colour R,G,B" render -o ${OUT}/x.png --fog-color 1,2)
run(0 "\"cull_lights_per_object\":false" render builtin:cube -o ${OUT}/all.png --size 16x16
    --all-lights --stats json)
run(0 "\"vertex_fog\":false" render builtin:cube -o ${OUT}/nvf.png --size 16x16 --no-vertex-fog
    --stats json)
run(0 "\"soft_shadows\":\"hard\"" render builtin:cube -o ${OUT}/hard.png --size 16x16
    --soft-shadows hard --stats json)
run(2 "--pcf: expected an integer in \\[1, 31\\], got '40'" render -o ${OUT}/x.png --pcf 40)
run(2 "--threads: expected an integer in \\[0, 1024\\]" render -o ${OUT}/x.png --threads 100000)
run(0 "wrote" render builtin:cube -o ${OUT}/lights.png --size 32x32 --lights 64
    --light-range large --light-seed 3)
run(2 "--light-range: expected small" render -o ${OUT}/x.png --lights 4 --light-range huge)
# --help lists every enum value of every setting.
run(0 "forward-plus" render --help)
foreach(name gbuffer-normal light-heatmap penumbra volume planar multimap exp2 radial
        last-vertex reinhard bilinear)
  if(NOT last_out MATCHES "${name}")
    message(FATAL_ERROR "render --help does not list '${name}'")
  endif()
endforeach()

# bench: each mode has its own options; one a mode ignores is an error, not dropped.
run(0 "median" bench frame builtin:cube --size 32x32 --frames 2 --fog linear --json ${OUT}/frame.json)
if(NOT EXISTS ${OUT}/frame.json)
  message(FATAL_ERROR "bench frame did not write its JSON")
endif()
run(2 "--lights-to-test" bench raster --lights-to-test 3)
run(2 "paint" bench paint)
run(0 "--budget-ms" bench pipelines --help)

# run_empty(<expected exit code> <regex> <flag> args...): `lucerna args... <flag> ''` (CMake
# drops empty list elements, so the empty value is written out here).
function(run_empty expected pattern flag)
  execute_process(COMMAND ${LUCERNA} ${ARGN} ${flag} "" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 120)
  if(NOT rc STREQUAL "${expected}" OR NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "lucerna ${ARGN} ${flag} '': exit ${rc}, expected ${expected} and "
                        "'${pattern}'\n${out}\n${err}")
  endif()
endfunction()

# Output paths are checked before any work: a name nothing writes is a usage error, a folder
# that does not exist a file error; neither renders nor leaves a file.
run(2 "--output: '.*out.jpg': unknown image extension '.jpg', expected .png, .pfm or .exr"
    render builtin:cube -o ${OUT}/out.jpg --size 8x8)
run(2 "--output: 'out': unknown image extension" render builtin:cube -o out --size 8x8)
run_empty(2 "--output: expected an image file name" -o render builtin:cube --size 8x8)
run(1 "no-such-folder/x.png: cannot write: the folder '.*no-such-folder' does not exist"
    render builtin:cube -o ${OUT}/no-such-folder/x.png --size 8x8)
run(1 "no-such-folder/x.json: cannot write" bench raster --scene builtin:cube --size 8x8
    --frames 1 --threads 1 --json ${OUT}/no-such-folder/x.json)
run_empty(2 "--json: expected a file name" --json bench frame builtin:cube --size 8x8 --frames 1)
run_empty(2 "--out: expected a folder" --out bench pipelines --lights 1)
if(EXISTS ${OUT}/out.jpg OR EXISTS ${OUT}/no-such-folder)
  message(FATAL_ERROR "a refused output was written")
endif()

# Sizes: one parser for every --size and --window; overflow and empty are refused.
foreach(size "4294967297x1" "1x4294967297" "99999999999999999999x1")
  run(2 "--size: each side must be in 1..16384" render -o ${OUT}/x.png --size ${size})
endforeach()
foreach(size "x" "8x" "x8" "-8x8" "+8x8" " 8x8" "8x8x8" "8.5x8" "0x8 ")
  run(2 "--size: expected WIDTHxHEIGHT" render -o ${OUT}/x.png "--size=${size}")
endforeach()
run_empty(2 "--size: expected WIDTHxHEIGHT" --size bench raster)
run_empty(2 "--size: expected WIDTHxHEIGHT" --size render -o ${OUT}/x.png)
run(2 "--size: each side must be in" bench shadows --size 4294967297x1)

# Indices into the scene are checked once it is loaded, as usage errors naming the count.
run(2 "--camera: expected an integer >= -1, got '-5'" render -o ${OUT}/x.png --camera -5)
run(2 "--camera: camera 5 does not exist: the scene has 1 camera" render builtin:cube
    -o ${OUT}/x.png --size 8x8 --camera 5)
run(2 "--shadow-light: light 99 does not exist: the frame has [0-9]+ light" render builtin:cube
    -o ${OUT}/x.png --size 8x8 --shadow-light 99)
# The viewer counts the lights it will generate: 3 replace the scene's, or join them.
run(2 "--shadow-light: light 3 does not exist: the frame has 3 lights \\(0..2" view
    builtin:cube --frames 1 --lights 3 --shadow-light 3)
run(2 "--shadow-light: light 9 does not exist: the frame has [4-9] lights" view builtin:cube
    --frames 1 --lights 3 --keep-scene-lights --shadow-light 9)

# A camera whose depth range a float depth buffer cannot hold is refused, naming the camera;
# a frame in which nothing is rasterized says so.
file(WRITE ${OUT}/deep.toml "[[cameras]]\nname = \"deep\"\neye = [0, 0, 5]\n"
     "target = [0, 0, 0]\nnear = 1e-30\nfar = 3e38\n[[objects]]\nshape = \"box\"\n")
run(1 "camera 'deep' far / near is" render ${OUT}/deep.toml -o ${OUT}/x.png --size 8x8)
file(WRITE ${OUT}/away.toml "[[cameras]]\neye = [0, 0, 5]\ntarget = [0, 0, 10]\n"
     "[[objects]]\nshape = \"box\"\n")
run(0 "warning: nothing was rasterized: all 12 triangles were culled" render ${OUT}/away.toml
    -o ${OUT}/away.png --size 8x8)
run(0 "warning: nothing was rasterized: all 12 triangles were culled" bench frame
    ${OUT}/away.toml --size 8x8 --frames 1)

# A saved view's relative scene is found beside the view, from any working folder.
file(MAKE_DIRECTORY ${OUT}/views)
file(WRITE ${OUT}/views/view.json
     "{\"scene\": \"../away.toml\", \"settings\": {\"width\": 8, \"height\": 8}}")
run(0 "wrote" render --settings ${OUT}/views/view.json -o ${OUT}/from-view.png)
file(WRITE ${OUT}/views/cone.json "{\"scene\": \"builtin:cube\", \"lights\": "
     "[{\"type\": \"spot\", \"inner_deg\": 50, \"outer_deg\": 30}]}")
run(1 "cone.json: lights\\[0\\].outer_deg: expected inner_deg < outer_deg" render
    --settings ${OUT}/views/cone.json -o ${OUT}/x.png)
file(WRITE ${OUT}/views/threads.json "{\"settings\": {\"threads\": 2147483647}}")
run(1 "settings.threads: expected an integer in \\[0, 1024\\]" render
    --settings ${OUT}/views/threads.json -o ${OUT}/x.png)

# The exit-code contract, per subcommand: a bad number, an unknown value or an unknown option
# is exit 2 naming the option; a bad file is exit 1 naming the file.
file(WRITE ${OUT}/broken.toml "[[object]\n")
# render
run(2 "--threads: expected an integer in \\[0, 1024\\], got '-2'" render -o ${OUT}/x.png
    --threads -2)
run(2 "--exposure: expected a number" render -o ${OUT}/x.png --exposure nan)
run(2 "--shadows: unknown" render -o ${OUT}/x.png --shadows bogus)
run(2 "--bogus" render --bogus)
run(2 "--lights: must be in 0..1000000" render -o ${OUT}/x.png --lights -1)
run(2 "--light-intensity: must be a finite number" render -o ${OUT}/x.png --lights 2
    --light-intensity nan)
run(1 "broken.toml" render ${OUT}/broken.toml -o ${OUT}/x.png)
run(1 "missing-view.json" render --settings ${OUT}/missing-view.json -o ${OUT}/x.png)
# view (checked before any window opens)
run(2 "--threads: expected an integer in \\[0, 1024\\]" view --frames 1 --threads 100000)
run(2 "--light-intensity: must be a finite number" view --frames 1 --light-intensity nan)
run(2 "--frames: must be in 0..1000000" view --frames -1)
run(2 "--frames: must be in 0..1000000" view --frames 2147483647)
run(2 "--scale: must be in 0.05..1" view --frames 1 --scale 7)
run(2 "--camera: expected an integer >= -1, got '-5'" view --frames 1 --camera -5)
run(2 "--size: each side must be in" view --frames 1 --size 4294967297x1)
run(2 "--animate-speed: must be a number" view --frames 1 --animate-speed nan)
run_empty(2 "--window: expected WIDTHxHEIGHT" --window view --frames 1)
run(2 "--window: each side must be in" view --frames 1 --window 4294967297x1)
run(2 "--screenshot: expected a file name ending in .png, got '.*x.jpg'" view --frames 1
    --screenshot ${OUT}/x.jpg)
run(1 "no-such-folder: the folder does not exist" view --frames 1
    --screenshot-dir ${OUT}/no-such-folder)
run(2 "--panels" view --frames 1 --panels some)
run(2 "--bogus" view --bogus)
run(1 "broken.toml" view ${OUT}/broken.toml --frames 1)
# bench raster | pipelines | shadows | frame
run(2 "--threads: expected an integer in \\[0, 1024\\] \\(0: all hardware threads\\), got '-2'"
    bench raster --threads -2)
run(2 "--threads: expected an integer in \\[0, 1024\\]" bench raster --threads 100000)
run(2 "--frames: expected an integer in \\[1, 1000000\\], got '0'" bench raster --frames 0)
run(2 "--frames" bench raster --frames abc)
run(2 "--lights: expected counts in \\[1, 1000000\\], got '-1'" bench pipelines --lights -1)
run(2 "--ranges: unknown range 'huge'" bench pipelines --ranges huge)
run(2 "--pipelines: unknown pipeline 'tiled'" bench pipelines --pipelines tiled)
run(2 "--budget-ms: expected a finite number" bench pipelines --budget-ms -5)
run(2 "--techniques: unknown shadow technique 'fuzzy'" bench shadows --techniques fuzzy)
run(2 "--techniques: 'none' has nothing to time" bench shadows --techniques none)
run(2 "--lights-to-test: expected an integer in \\[1, 1024\\], got '0'" bench shadows
    --lights-to-test 0)
run(2 "--frames: expected an integer in \\[1, 1000000\\], got '0'" bench frame --frames 0)
run(2 "--threads: expected an integer in \\[0, 1024\\]" bench frame --threads -2)
run(2 "--camera: expected an integer >= -1, got '-5'" bench frame --camera -5)
run(2 "--camera: camera 3 does not exist" bench frame builtin:cube --size 8x8 --frames 1
    --camera 3)
run(2 "--bogus" bench raster --bogus)
run(2 "--bogus" bench frame --bogus)
run(2 "unknown mode 'paint'" bench paint)
run(1 "no-such-scene.toml" bench raster --scene ${OUT}/no-such-scene.toml --size 8x8 --frames 1
    --threads 1)
run(1 "broken.toml" bench frame ${OUT}/broken.toml --size 8x8 --frames 1)
# info
run(2 "--bogus" info --bogus)
run(1 "bogus: unrecognised scene" info bogus)  # SCENE: the forms loadScene accepts
run(2 "bogus" info builtin:cube bogus)
file(GLOB leftovers ${OUT}/*.tmp* ${OUT}/*/*.tmp*)
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()

# The ray-traced methods: a float output holds the unclamped radiance, --progressive rewrites the
# output after each pass, bad parameters exit 2 naming the setting.
run(0 "\"samples_per_pixel\":4" render builtin:cornell --method path --spp 4 --size 32x32 -o ${OUT}/cornell.exr --stats json)
if(NOT EXISTS ${OUT}/cornell.exr)
  message(FATAL_ERROR "render --method path did not write cornell.exr")
endif()
run(0 "samples per pixel" render builtin:spheres --method distributed --spp 2 --size 32x18 --progressive 1 -o ${OUT}/live.png)
if(NOT EXISTS ${OUT}/live.png)
  message(FATAL_ERROR "render --progressive did not write live.png")
endif()
run(2 "--spp: expected an integer in \\[1, 1048576\\]" render builtin:cube --method whitted --spp 0 -o ${OUT}/x.png)
run(2 "--max-depth: expected an integer in \\[0, 64\\]" render builtin:cube --method path --max-depth -1 -o ${OUT}/x.png)
run(2 "unknown render method 'rays'" render builtin:cube --method rays -o ${OUT}/x.png)
run(2 "--method raster" render builtin:cube --method whitted --view depth -o ${OUT}/x.png)
