tseasl_add_test(tseasl_core_tests
  SOURCES costmap_test.cpp map_io_test.cpp geometry_test.cpp lattice_test.cpp search_test.cpp
          pure_pursuit_test.cpp skid_steer_core_test.cpp terrain_test.cpp
  LIBS tseasl_core)
tseasl_add_test(tseasl_movingai_tests SOURCES movingai_test.cpp LIBS tseasl_core)
tseasl_add_test(tseasl_config_tests SOURCES config_test.cpp LIBS tseasl_plugin_host)
tseasl_add_test(tseasl_table_cache_tests SOURCES table_cache_test.cpp LIBS tseasl_plugin)
tseasl_add_test(tseasl_worker_pool_tests SOURCES worker_pool_test.cpp LIBS tseasl_server_lib)
tseasl_add_test(tseasl_auth_limits_tests SOURCES auth_limits_test.cpp LIBS tseasl_server_lib)
tseasl_add_test(tseasl_plugin_convert_tests SOURCES plugin_convert_test.cpp LIBS tseasl_api_plugin_convert)
