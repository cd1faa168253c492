find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)

add_library(fivebar_plot src/figure.cpp)
add_library(fivebar::plot ALIAS fivebar_plot)
target_include_directories(fivebar_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_plot PRIVATE PkgConfig::CAIRO fivebar::warnings)
