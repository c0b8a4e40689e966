add_subdirectory(core)
add_subdirectory(plugin)
add_subdirectory(client)
