add_subdirectory(extractor/descriptor)
add_subdirectory(common)
add_subdirectory(extractor)
add_subdirectory(index)
