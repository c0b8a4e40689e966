# libFuzzer harnesses (TSEASL_FUZZ=ON, Clang): every parser of outside bytes. scripts/fuzz.sh
# builds and runs them on their seed corpora in fuzz/corpus/<name>.
function(tseasl_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  tseasl_warnings(${name})
endfunction()

tseasl_fuzzer(tseasl_fuzz_client_message SOURCES client_message_fuzzer.cpp LIBS tseasl_server_lib tseasl_core)
target_compile_definitions(tseasl_fuzz_client_message PRIVATE
  TSEASL_FUZZ_PLUGIN_DIR="${TSEASL_PLUGIN_OUTPUT_DIR}")
add_dependencies(tseasl_fuzz_client_message tseasl_state_lattice tseasl_keasl tseasl_tseasl_alpha)
tseasl_fuzzer(tseasl_fuzz_map_reader SOURCES map_reader_fuzzer.cpp LIBS tseasl_core)
tseasl_fuzzer(tseasl_fuzz_config SOURCES config_fuzzer.cpp LIBS tseasl_server_lib tseasl_plugin_host)
# The seed generator of the client_message corpus (run by hand: see its header).
add_executable(tseasl_fuzz_make_seeds make_seeds.cpp)
target_link_libraries(tseasl_fuzz_make_seeds PRIVATE tseasl_api_convert tseasl_core)
tseasl_warnings(tseasl_fuzz_make_seeds)
