add_executable(lucerna main.cpp)
target_link_libraries(lucerna PRIVATE lucerna_render lucerna_io CLI11::CLI11 nlohmann_json::nlohmann_json)
