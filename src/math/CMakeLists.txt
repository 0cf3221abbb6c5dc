add_library(lucerna_math STATIC transform.cpp polygon_triangulation.cpp)
target_include_directories(lucerna_math PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_math PUBLIC lucerna_options)
