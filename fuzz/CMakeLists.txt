# libFuzzer harnesses (clang only): configure the whole project with
#   CXX=clang++ cmake -G Ninja -S . -B build-fuzz -DMANYLIGHT_FUZZ=ON
# and run e.g. ./build-fuzz/fuzz/fuzz_obj -max_total_time=60 fuzz/corpus/obj (bench/RESULTS.md).
foreach(target fuzz_mitsuba_xml fuzz_obj fuzz_ply fuzz_image fuzz_pbrt fuzz_gltf)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE manylight_lib)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
