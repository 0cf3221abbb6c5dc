# Each test file is one executable registered with CTest through gtest_discover_tests.
include(GoogleTest)

add_library(lucerna_test_support STATIC support/golden.cpp)
target_include_directories(lucerna_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lucerna_test_support PUBLIC lucerna_io GTest::gtest)
target_compile_definitions(lucerna_test_support PUBLIC
  LUCERNA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LUCERNA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  LUCERNA_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/output")

# lucerna_test(NAME SOURCES a.cpp ... [LIBS extra libraries])
function(lucerna_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} lucerna_io lucerna_test_support
                        GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

lucerna_test(math_test SOURCES math_test.cpp)
lucerna_test(polygon_triangulation_test SOURCES polygon_triangulation_test.cpp)
lucerna_test(simd_test SOURCES simd_test.cpp LIBS lucerna_simd)
lucerna_test(scene_test SOURCES scene_test.cpp)
lucerna_test(image_io_test SOURCES image_io_test.cpp)
lucerna_test(atomic_write_test SOURCES atomic_write_test.cpp)
lucerna_test(io_toml_test SOURCES io_toml_test.cpp)
lucerna_test(io_gltf_test SOURCES io_gltf_test.cpp)
lucerna_test(io_gltf_hostile_test SOURCES io_gltf_hostile_test.cpp)
lucerna_test(io_file_test SOURCES io_file_test.cpp)
lucerna_test(io_obj_test SOURCES io_obj_test.cpp)
# The inputs the fuzzers found, through the fuzz targets' entry points (docs/fuzzing.md).
lucerna_test(fuzz_regression_test SOURCES fuzz_regression_test.cpp LIBS lucerna_fuzz_entry)
lucerna_test(raster_test SOURCES raster_test.cpp LIBS lucerna_raster)
lucerna_test(debug_view_test SOURCES debug_view_test.cpp LIBS lucerna_shadows)
lucerna_test(render_test SOURCES render_test.cpp LIBS lucerna_render lucerna_shading)
lucerna_test(path_tracer_test SOURCES path_tracer_test.cpp LIBS lucerna_render lucerna_global)
lucerna_test(memory_budget_test SOURCES memory_budget_test.cpp LIBS lucerna_render)
lucerna_test(golden_test SOURCES golden_test.cpp LIBS lucerna_render)
lucerna_test(teaching_scenes_test SOURCES teaching_scenes_test.cpp LIBS lucerna_render)
lucerna_test(texture_test SOURCES texture_test.cpp LIBS lucerna_shading)
lucerna_test(fog_tonemap_test SOURCES fog_tonemap_test.cpp LIBS lucerna_shading)
lucerna_test(shading_test SOURCES shading_test.cpp LIBS lucerna_shading)
lucerna_test(raytrace_test SOURCES raytrace_test.cpp LIBS lucerna_raytrace)
lucerna_test(texture_render_test SOURCES texture_render_test.cpp LIBS lucerna_render)
lucerna_test(shadow_map_test SOURCES shadow_map_test.cpp LIBS lucerna_render lucerna_shadows)
lucerna_test(shadow_volumes_test SOURCES shadow_volumes_test.cpp LIBS lucerna_shadows)
lucerna_test(izb_test SOURCES izb_test.cpp LIBS lucerna_render lucerna_shadows)
lucerna_test(planar_shadows_test SOURCES planar_shadows_test.cpp LIBS lucerna_shadows)
lucerna_test(deferred_test SOURCES deferred_test.cpp LIBS lucerna_render)
lucerna_test(light_culling_test SOURCES light_culling_test.cpp LIBS lucerna_render)
lucerna_test(forward_plus_test SOURCES forward_plus_test.cpp LIBS lucerna_render)
lucerna_test(settings_json_test SOURCES settings_json_test.cpp LIBS lucerna_render)
# Scenes exported as TOML load back and render the same image (src/io/scene_writer.cpp).
lucerna_test(scene_export_test SOURCES scene_export_test.cpp LIBS lucerna_render)
# Every examples/**/*.toml loads and renders; examples/builtin matches the built-in scenes.
lucerna_test(examples_test SOURCES examples_test.cpp LIBS lucerna_render)
target_compile_definitions(examples_test PRIVATE
  LUCERNA_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
lucerna_test(legend_test SOURCES legend_test.cpp LIBS lucerna_render)
# The ray-traced methods (src/global): Whitted, distributed.
lucerna_test(whitted_test SOURCES whitted_test.cpp LIBS lucerna_render lucerna_global)

# The OpenGL preset against real fixed-function OpenGL: Mesa's off-screen renderer
# (libosmesa6-dev, installed by tools/install-deps and in CI). Skipped where it is missing.
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
if(OSMESA_FOUND)
  lucerna_test(opengl_compat_test SOURCES opengl_compat_test.cpp
               LIBS lucerna_render PkgConfig::OSMESA)
else()
  message(STATUS "OSMesa (pkg-config osmesa, libosmesa6-dev) not found: opengl_compat_test skipped")
endif()

# The CLI as users run it: exit codes and messages.
add_test(NAME cli_test COMMAND ${CMAKE_COMMAND}
  -DLUCERNA=$<TARGET_FILE:lucerna> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli
  -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
# lucerna export and lucerna info SCENE [--json] (apps/cli/scene_commands.cpp).
add_test(NAME scene_commands_cli_test COMMAND ${CMAKE_COMMAND}
  -DLUCERNA=$<TARGET_FILE:lucerna> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scene_commands_cli
  -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_commands_cli_test.cmake)
# Every built-in scene and test file under a small --max-memory: refused naming the field.
add_test(NAME memory_budget_cli_test COMMAND ${CMAKE_COMMAND}
  -DLUCERNA=$<TARGET_FILE:lucerna> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/memory_budget_cli
  -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/memory_budget_cli_test.cmake)

# The viewer (built where SDL2 and Dear ImGui are): camera, state, and `lucerna view` headless
# under SDL's dummy driver and under xvfb-run (xvfb, installed by tools/install-deps).
if(LUCERNA_HAVE_VIEWER)
  lucerna_test(viewer_test SOURCES viewer_test.cpp LIBS lucerna_viewer)
  target_link_libraries(viewer_test PRIVATE SDL2::SDL2 nlohmann_json::nlohmann_json)
  add_dependencies(viewer_test lucerna)
  target_compile_definitions(viewer_test PRIVATE LUCERNA_CLI="$<TARGET_FILE:lucerna>")
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    target_compile_definitions(viewer_test PRIVATE LUCERNA_XVFB_RUN="${XVFB_RUN}")
  endif()
endif()

# The settings schema through every front end; the CLI's option generator is compiled in.
lucerna_test(settings_schema_test
             SOURCES settings_schema_test.cpp ${PROJECT_SOURCE_DIR}/apps/cli/settings_options.cpp
                     ${PROJECT_SOURCE_DIR}/apps/cli/option_checks.cpp
             LIBS lucerna_render CLI11::CLI11)
target_include_directories(settings_schema_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli)

# The bench modes' progress line and chart (apps/cli), compiled in.
lucerna_test(progress_test SOURCES progress_test.cpp ${PROJECT_SOURCE_DIR}/apps/cli/progress.cpp)
target_include_directories(progress_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli)
lucerna_test(chart_test SOURCES chart_test.cpp ${PROJECT_SOURCE_DIR}/apps/cli/chart.cpp
             LIBS PkgConfig::CAIRO)
target_include_directories(chart_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli)
# The progress line through the CLI: none into pipes, one on a pseudo-terminal (`script`, from
# bsdutils, essential on Debian; the terminal half is skipped where it is missing).
find_program(SCRIPT_PROGRAM script)
add_test(NAME bench_progress_cli_test COMMAND ${CMAKE_COMMAND}
  -DLUCERNA=$<TARGET_FILE:lucerna> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench_progress_cli
  -DSCRIPT=${SCRIPT_PROGRAM} -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_progress_cli_test.cmake)
# `bench raytrace`: its CSV and JSON, the raw Embree rows, skipped scenes, usage errors.
add_test(NAME bench_raytrace_cli_test COMMAND ${CMAKE_COMMAND}
  -DLUCERNA=$<TARGET_FILE:lucerna> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench_raytrace_cli
  -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_raytrace_cli_test.cmake)
# `bench pipelines --out` interrupted by SIGINT keeps the results measured so far.
add_test(NAME bench_interrupt_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_interrupt_test.sh
  $<TARGET_FILE:lucerna> ${CMAKE_CURRENT_BINARY_DIR}/bench_interrupt)
# Every render command of docs/tour.md runs and writes its image.
add_test(NAME docs_commands_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands_test.sh
  $<TARGET_FILE:lucerna> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs_commands)
