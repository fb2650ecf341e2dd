file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(luxfield ${sources})
target_link_libraries(luxfield PRIVATE luxfield_acquire luxfield_process luxfield_photometry luxfield_render CLI11::CLI11)
set_target_properties(luxfield PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
