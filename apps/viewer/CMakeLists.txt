# The interactive viewer (`lucerna view`): SDL2 shows the renderer's frame through a streaming
# texture, Dear ImGui draws the controls and the stats overlay. The only GUI dependency of the
# project; without SDL2 or Dear ImGui the CLI is built without `view` and says so.
find_package(SDL2 CONFIG QUIET GLOBAL)  # GLOBAL: the tests link it too
pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
# Debian's libimgui-dev compiles the SDL2 platform backend into libimgui.a but ships the
# SDL_Renderer backend only as source, in its documentation folder.
set(LUCERNA_IMGUI_BACKENDS "/usr/share/doc/libimgui-dev/examples/backends"
    CACHE PATH "folder holding Dear ImGui's imgui_impl_sdlrenderer.cpp")
set(_sdlrenderer "${LUCERNA_IMGUI_BACKENDS}/imgui_impl_sdlrenderer.cpp")

if(NOT TARGET SDL2::SDL2 OR NOT IMGUI_FOUND OR NOT EXISTS "${_sdlrenderer}")
  message(WARNING "lucerna view disabled: needs SDL2 (libsdl2-dev) and Dear ImGui "
                  "(libimgui-dev, with ${_sdlrenderer})")
  set(LUCERNA_HAVE_VIEWER OFF PARENT_SCOPE)
  return()
endif()
set(LUCERNA_HAVE_VIEWER ON PARENT_SCOPE)

# The backend as Debian ships it, compiled without the project's warning flags.
add_library(lucerna_imgui_sdlrenderer STATIC "${_sdlrenderer}")
target_link_libraries(lucerna_imgui_sdlrenderer PUBLIC PkgConfig::IMGUI SDL2::SDL2)
target_include_directories(lucerna_imgui_sdlrenderer PUBLIC /usr/include/imgui/backends)

# The parts that need no window (camera control, viewer state, saved views) are a library of
# their own, so the tests exercise them without SDL.
add_library(lucerna_viewer_core STATIC camera_control.cpp viewer_state.cpp)
target_include_directories(lucerna_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lucerna_viewer_core PUBLIC lucerna_render lucerna_io PRIVATE lucerna_options)

add_library(lucerna_viewer STATIC viewer.cpp controls.cpp frame_worker.cpp)
target_include_directories(lucerna_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lucerna_viewer PUBLIC lucerna_viewer_core
                      PRIVATE lucerna_imgui_sdlrenderer lucerna_options nlohmann_json::nlohmann_json)
