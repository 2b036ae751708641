target_sources(radish_descriptor PRIVATE mesh.cc)
