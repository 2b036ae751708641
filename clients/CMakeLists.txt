add_subdirectory(radish)
