# Every built-in scene and every scene file of tests/data under a small --max-memory: refused
# with exit 1, before the frame, by a message that names the field (or the file) and says the
# estimate and the budget. Then the same scenes under a generous budget render. Run by CTest
# with -DLUCERNA=<binary> -DOUT=<scratch folder> -DDATA=<tests/data>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

include(${CMAKE_CURRENT_LIST_DIR}/cli_run.cmake)

# A refusal names a field with its value, the estimate and the budget with its option.
set(field "(render\\.width × render\\.height = [0-9]+×[0-9]+|render\\.shadow_options\\.map_size|texture|segments|divisions|the scene.s meshes|: a [0-9]+×[0-9]+ image)")
set(refusal "${field}.* needs [0-9.]+ [KMG]iB for .*; the budget is 64\\.0 KiB \\(--max-memory\\)")

set(scenes demo atrium triangles-1m cube spheres)
foreach(name ${scenes})
  run(1 "${refusal}" render builtin:${name} -o ${OUT}/${name}.png --max-memory 64K)
  run(1 "render\\.shadow_options\\.map_size = 16384 .*cube maps of 6 faces.*budget is 4\\.0 GiB"
      render builtin:${name} -o ${OUT}/${name}.png --max-memory 4G --shadows map
      --shadow-map-size 16384 --size 64x64)
endforeach()
run(1 "render\\.width × render\\.height = 16384×16384 needs [0-9.]+ GiB for the frame buffer, the G-buffer and the image"
    render builtin:cube -o ${OUT}/big.png --size 16384x16384 --pipeline deferred --max-memory 2G)

file(GLOB_RECURSE files ${DATA}/*.toml ${DATA}/*.gltf ${DATA}/*.glb ${DATA}/*.obj)
foreach(file ${files})
  run(1 "${refusal}" render ${file} -o ${OUT}/file.png --max-memory 64K)
endforeach()

# Usage: a size that does not parse is exit 2, naming the option; 0 is no limit.
run(2 "--max-memory.*expected a size" render builtin:cube -o ${OUT}/x.png --max-memory 12Q)
run(2 "--max-memory.*expected a size" render builtin:cube -o ${OUT}/x.png --max-memory -1G)
run(0 "wrote" render builtin:cube -o ${OUT}/ok.png --size 32x32 --max-memory 0)
run(0 "wrote" render builtin:cube -o ${OUT}/ok.png --size 32x32 --max-memory 512M)
run(1 "needs .* the budget is 64\\.0 KiB" bench frame builtin:cube --frames 1 --max-memory 64K)
