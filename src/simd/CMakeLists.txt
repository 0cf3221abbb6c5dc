add_library(lucerna_simd INTERFACE)
target_include_directories(lucerna_simd INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_simd INTERFACE lucerna_options)
