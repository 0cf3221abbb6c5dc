add_library(lucerna_core STATIC parallel.cpp image.cpp memory_budget.cpp)
target_include_directories(lucerna_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_core PUBLIC lucerna_math lucerna_simd TBB::tbb fmt::fmt)
