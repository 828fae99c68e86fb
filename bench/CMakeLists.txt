hamon_add_subdirectories()
