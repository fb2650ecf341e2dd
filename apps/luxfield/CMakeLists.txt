# The command line as a library (luxfield_cli: every subcommand, the report; also linked by the
# Python module) and the binary that runs it.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(luxfield_cli STATIC ${sources})
target_include_directories(luxfield_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(luxfield_cli PUBLIC luxfield_acquire luxfield_process luxfield_photometry luxfield_render CLI11::CLI11)
target_compile_definitions(luxfield_cli PRIVATE LUXFIELD_SOURCE_DATA="${PROJECT_SOURCE_DIR}/tests/data")
set_target_properties(luxfield_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_executable(luxfield main.cpp)
target_link_libraries(luxfield PRIVATE luxfield_cli)
set_target_properties(luxfield PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
