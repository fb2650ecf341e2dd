# libFuzzer harnesses (make fuzz, docs/RELIABILITY.md): clang, with ASan + UBSan over the whole
# library (the top-level CMakeLists adds the instrumentation when LUXFIELD_FUZZ is on).
foreach(name lightfield sampler_table tm25 ies ldt scene capture image reference response capture_process)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE luxfield_render luxfield_process)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE LUXFIELD_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()
