# libFuzzer targets for every reader of outside files (issue 14); built by
# scripts/fuzz.sh with clang and -DBREATHCAM_FUZZ=ON, run under ASan + UBSan.
foreach(target fuzz_mkv fuzz_bag fuzz_session_files fuzz_png)
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE breathcam::io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
